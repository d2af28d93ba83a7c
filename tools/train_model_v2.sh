#!/usr/bin/env bash
# The recipe of model v2 (docs/models.md, "Model v2 (in progress)"): real training data from the
# photo collections of ../shared/data/photos (reconstructed by COLMAP, checked against GT where a
# scene has poses) and the Strecha training scenes (their GT), synthetic pretraining (stage A),
# fine-tuning on the real dumps (stage B), an essential-mode and a fundamental-mode model, and
# the evaluation tables on the two evaluation scenes, which are never trained or selected on.
#   tools/train_model_v2.sh [WORK_DIR]
# Environment (defaults in brackets):
#   SHARED [<repo>/../shared]  RECON [WORK_DIR/recon]: one tools/reconstruct_colmap.sh work folder
#   per photo scene, RECON/<scene>/model the text model   OANET [<repo>/build/oanet]
#   RECONSTRUCT [1]: reconstruct the scenes RECON lacks; 0: use only finished reconstructions
#   STOP_AFTER [none]: "data" stops after the dumps and the manifest
#   DEVICE [cpu: at a load average of 10-12 the CPU reference trained 1.3x faster than Vulkan
#   fast on lavapipe (docs/models.md, "Model v2")] PRECISION [fast; Vulkan only] BATCH [8]
#   THREADS [1: the 2 cores are shared with other work]
#   SYNTH_PAIRS [8000] A_ITER [1000] B_ITER [3000] A_LR [1e-3] B_LR [5e-4] VAL_INTV [250]
#   SAVE_INTV [50] B_SYNTH_SHARE [0: stage B on real data alone; e.g. 0.2 mixes synthetic in]
#   MODES ["essential fundamental"]
#   STAGES ["a b": synthetic pretraining, then the real dumps; "r" trains the ablation
#   WORK/<mode>/real_only: stage B's data, steps and schedule from fresh weights, and evaluates it]
# Every step is skipped when done; every training stage resumes from its checkpoint_last.h5
# (--resume), so an interrupted run continues exactly where it stopped. The data step is frozen
# once done (WORK_DIR/train_data.txt): delete it, and the stages, to rebuild the data.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mkdir -p "${1:-$repo/model-v2-run}" && cd "${1:-$repo/model-v2-run}" && pwd)
oanet=${OANET:-$repo/build/oanet}
shared=${SHARED:-$repo/../shared}
data=$shared/data
photos=$data/photos
recon=${RECON:-$work/recon}
log() { echo "train_model_v2: $*"; }
for need in "$data/strecha_castle_p19" "$photos"; do
  [ -d "$need" ] || { log "$need not found; set SHARED=<folder holding data/>" >&2; exit 3; }
done
[ -x "$oanet" ] || { log "$oanet is not built (cmake --build build --target oanet)" >&2; exit 3; }

# The split. Validation: strecha_entry_p10 (35 pairs), in neither training nor evaluation: its GT
# is registered to a LiDAR scan (not pseudo-GT), and it is an outdoor facade taken with the camera
# and resolution of herzjesu_p8, so the checkpoint it picks is picked on the evaluation's domain.
strecha_train=(strecha_castle_p19 strecha_castle_p30)
val_scene=strecha_entry_p10
eval_scenes=(herzjesu_p8 temple_sparse_ring)
# Thresholds of the checks (docs/models.md, "Model v2 (in progress)"): a reconstruction of a scene
# with GT poses is dropped when its relative poses are off by a median of more than 0.5° in
# rotation or 2° in translation direction (an error of 0.5° moves epipolar lines by ~0.009 in
# normalized units, the width of the 1e-4 episym label band); a dump is dropped when the matches
# its labels call inliers and that pass the ratio test (mostly true matches; all inliers would
# measure the label band, 33 px wide at the dino's and the rig's f = 3,300) lie a median of more
# than 1 px (Sampson) from their epipolar lines (good GT: 0.2-0.35 px, 2026-12-25).
max_rotation_error=0.5 max_translation_error=2 max_sampson_px=1
pairs_per_image=8  # no image, and so no large collection, dominates the pairs
# The fewest 3-D points both images of a COLMAP pair observe: the small collections' models are
# sparse (766-1,504 points for 9-11 images: kermit, buddha, E.T., Sacre-Coeur), where the default
# 100 kept 6 pairs of buddha's 55.
min_shared=30
# The collections whose calibrated poses are the GT themselves (their poses.txt passed the
# epipolar check of ../shared/data/photos/README.md; reconstructing their 144 images would spend
# hours of CPU on what the poses already give), with the pair selection of tools/poses_to_pairs.py:
# the dino's 48 ring views 7.5° apart, its 8 nearest neighbours (up to 30°); the rig's 12 cameras
# 30° apart, within one capture (captures show different objects from the same camera poses).
declare -A gt_pose_selection=(
  [middlebury_dino_ring]="--max-rotation 45 --max-pairs-per-image $pairs_per_image"
  [robovision_rig]="--max-rotation 45 --group ^(.*)__camera"
)

dumps=$work/dumps verify=$work/verify
mkdir -p "$dumps" "$verify" "$recon"
json_field() {  # json_field FILE PYTHON_EXPRESSION_OF_j
  python3 -c "import json, sys; j = json.load(open(sys.argv[1])); print($2)" "$1"
}
licence_of() {  # the licence line of a photo scene's SOURCE.md
  sed -n 's/^- Licence as stated in the source: //p' "$photos/$1/SOURCE.md" | head -1
}
dump_gt() {  # dump_gt SCENE: a shared scene's GT pairs file
  [ -f "$dumps/$1.h5" ] ||
    "$oanet" dump "$data/$1/pairs_with_gt.txt" "$dumps/$1.h5" > "$dumps/$1.log" 2>&1
}
# The epipolar check of a dump: "ok MEDIAN" or "fail MEDIAN".
epipolar_check() {
  "$oanet" stats "$1" --json > "$1.stats.json"
  local median
  median=$(json_field "$1.stats.json" "j[0]['inlier_sampson_px_ratio_test']['p50']")
  python3 -c "import sys; print('ok' if float(sys.argv[1]) <= float(sys.argv[2]) else 'fail', \
round(float(sys.argv[1]), 3))" "$median" "$max_sampson_px"
}
pairs_in() { json_field "$1.stats.json" "j[0]['pairs']"; }

if [ ! -f "$work/train_data.txt" ]; then
  manifest=$work/data_manifest.txt.tmp
  {
    echo "# model v2 training data, $(date -u +%FT%TZ), $("$oanet" --version | head -1)"
    echo "# scene | role | source | check | pairs | licence"
  } > "$manifest"
  train_args=()
  add_scene() {  # add_scene SCENE ROLE SOURCE CHECK DUMP LICENCE
    local pairs=-
    [ -f "$5.stats.json" ] && pairs=$(pairs_in "$5")
    echo "$1 | $2 | $3 | $4 | $pairs | $6" >> "$manifest"
    [ "$2" = train ] && train_args+=("$5:$pairs")
    true
  }
  # Photo collections: reconstruct, check against GT poses where there are some, dump.
  for dir in "$photos"/*/; do
    scene=$(basename "$dir")
    licence=$(licence_of "$scene")
    model=$recon/$scene/model
    if [ -n "${gt_pose_selection[$scene]:-}" ]; then
      out=$dumps/$scene.h5
      read -r -a selection <<< "${gt_pose_selection[$scene]}"
      if [ ! -f "$out" ] && ! { python3 "$repo/tools/poses_to_pairs.py" "${selection[@]}" \
            "$dir/poses.txt" "$verify/${scene}_gt_pairs.txt" 2> "$verify/$scene.log" &&
          "$oanet" dump "$verify/${scene}_gt_pairs.txt" "$out" --images "$dir/images" \
            > "$dumps/$scene.log" 2>&1; }; then
        add_scene "$scene" dropped "GT poses" "dump failed: $(tail -1 "$dumps/$scene.log")" - \
          "$licence"
        continue
      fi
      read -r verdict sampson <<< "$(epipolar_check "$out")"
      role=train
      [ "$verdict" = ok ] || role=dropped
      add_scene "$scene" "$role" "GT poses (poses.txt, ${gt_pose_selection[$scene]})" \
        "epipolar $verdict (median Sampson after the ratio test $sampson px)" "$out" "$licence"
      continue
    fi
    if [ ! -f "$recon/$scene/.done_export" ]; then
      if [ "${RECONSTRUCT:-1}" = 1 ]; then
        log "reconstructing $scene (log: $recon/$scene.log)"
        "$repo/tools/reconstruct_colmap.sh" "$dir/images" "$recon/$scene" > "$recon/$scene.log" 2>&1 ||
          log "$scene: the reconstruction failed (see $recon/$scene.log)"
      fi
      if [ ! -f "$recon/$scene/.done_export" ]; then
        add_scene "$scene" dropped "no reconstruction" - - "$licence"
        continue
      fi
    fi
    registered=$(sed -n 's/^# Number of images: \([0-9]*\).*/\1/p' "$model/images.txt")
    images=$(find "$dir/images" -maxdepth 1 -type f | wc -l)
    source="COLMAP, $registered of $images images"
    check="-"
    if [ -f "$dir/poses.txt" ]; then
      python3 "$repo/tools/poses_to_pairs.py" "$dir/poses.txt" "$verify/${scene}_gt_pairs.txt" \
        2> "$verify/$scene.log"
      if ! "$oanet" colmap-compare "$model" "$verify/${scene}_gt_pairs.txt" --json \
          > "$verify/$scene.json" 2>> "$verify/$scene.log"; then
        add_scene "$scene" dropped "$source" "comparison failed: $(tail -1 "$verify/$scene.log")" \
          - "$licence"
        continue
      fi
      rot=$(json_field "$verify/$scene.json" "round(j['rotation_deg']['median'], 3)")
      trans=$(json_field "$verify/$scene.json" "round(j['translation_deg']['median'], 3)")
      compared=$(json_field "$verify/$scene.json" "j['compared_pairs']")
      check="vs GT poses over $compared pairs: median rotation $rot°, translation $trans°"
      if python3 -c "import sys; sys.exit(not (float(sys.argv[1]) > float(sys.argv[3]) or \
float(sys.argv[2]) > float(sys.argv[4])))" "$rot" "$trans" "$max_rotation_error" "$max_translation_error"; then
        add_scene "$scene" dropped "$source" "FAILED $check" - "$licence"
        continue
      fi
    fi
    out=$dumps/$scene.h5
    if [ ! -f "$out" ] && ! "$oanet" dump --colmap "$model" --images "$dir/images" "$out" \
        --max-pairs-per-image "$pairs_per_image" --min-shared "$min_shared" > "$dumps/$scene.log" 2>&1; then
      add_scene "$scene" dropped "$source" "dump failed: $(tail -1 "$dumps/$scene.log")" - "$licence"
      continue
    fi
    result=$(epipolar_check "$out")
    read -r verdict sampson <<< "$result"
    role=train
    [ "$verdict" = ok ] || role=dropped
    add_scene "$scene" "$role" "$source" "$check; epipolar $verdict (median Sampson after the ratio test $sampson px)" \
      "$out" "$licence"
  done
  # The shared Strecha scenes: their GT pairs files.
  strecha_licence="no licence found for the EPFL data (../shared/data/README.md, Licence notes)"
  for scene in "${strecha_train[@]}" "$val_scene" "${eval_scenes[@]}"; do
    dump_gt "$scene"
    out=$dumps/$scene.h5
    result=$(epipolar_check "$out")
    read -r verdict sampson <<< "$result"
    role=train
    [ "$scene" = "$val_scene" ] && role=validation
    for e in "${eval_scenes[@]}"; do [ "$scene" = "$e" ] && role=evaluation; done
    if [ "$verdict" != ok ]; then
      [ "$role" = train ] || { log "$scene's GT fails the epipolar check ($sampson px)" >&2; exit 4; }
      role=dropped
    fi
    check="GT pairs file; epipolar $verdict (median Sampson after the ratio test $sampson px)"
    # A reconstruction of a GT scene, where RECON has one, checks the pseudo-GT pipeline itself.
    if [ -f "$recon/$scene/.done_export" ]; then
      "$oanet" colmap-compare "$recon/$scene/model" "$data/$scene/pairs_with_gt.txt" --json \
        > "$verify/$scene.json"
      check="$check; its COLMAP model vs GT: median rotation \
$(json_field "$verify/$scene.json" "round(j['rotation_deg']['median'], 3)")°"
    fi
    licence=$strecha_licence
    [ "$scene" = temple_sparse_ring ] && licence="Middlebury MVS, no licence text (../shared/data/README.md)"
    add_scene "$scene" "$role" "GT ($data/$scene)" "$check" "$out" "$licence"
  done
  train_pairs=0
  for spec in "${train_args[@]}"; do train_pairs=$(( train_pairs + ${spec##*:} )); done
  {
    echo "# training: ${#train_args[@]} scenes, $train_pairs pairs; validation: $val_scene," \
         "$(pairs_in "$dumps/$val_scene.h5") pairs; evaluation: ${eval_scenes[*]}"
  } >> "$manifest"
  mv "$manifest" "$work/data_manifest.txt"
  printf '%s\n' "${train_args[@]}" > "$work/train_data.txt.tmp"
  mv "$work/train_data.txt.tmp" "$work/train_data.txt"
  log "data: ${#train_args[@]} training scenes, $train_pairs pairs ($work/data_manifest.txt)"
fi
[ "${STOP_AFTER:-}" = data ] && exit 0

mapfile -t real_data < "$work/train_data.txt"
[ -f "$work/synth.h5" ] ||
  "$oanet" synth "$work/synth.h5" --pairs "${SYNTH_PAIRS:-8000}" --seed 1 > "$work/synth.log"
val=$dumps/$val_scene.h5
device=(--device "${DEVICE:-cpu}" --threads "${THREADS:-1}")
[ "${DEVICE:-cpu}" = vulkan ] && device+=(--precision "${PRECISION:-fast}")
# The shipped model's topology and side channels (docs/models.md).
common=("${device[@]}" --val "$val" --net_channels 64 --clusters 64 --net_depth 12 --iter_num 1
  --use_ratio 2 --use_mutual 2 --train_batch_size "${BATCH:-8}" --lr_schedule cosine
  --lr_min 1e-5 --val_intv "${VAL_INTV:-250}" --save_intv "${SAVE_INTV:-50}" --select map20)
# run_stage OUT INIT ARGS...: trains into OUT from the weights INIT ("" for fresh ones), resuming
# where a checkpoint_last.h5 is (then without INIT: the checkpoint holds the weights, the Adam
# state and the data order); OUT/.done once finished, so a rerun skips it.
run_stage() {
  local out=$1 init=$2
  shift 2
  [ -f "$out/.done" ] && { log "$out already done (skipped)"; return; }
  local start=()
  if [ -f "$out/checkpoint_last.h5" ]; then
    start=(--resume)
  elif [ -n "$init" ]; then
    start=(--init "$init")
  fi
  log "training $out ${start[*]}"
  "$oanet" train "${common[@]}" --out "$out" "$@" "${start[@]}" >> "$out.log" 2>&1 ||
    { log "$out failed or stopped; rerun to resume (log: $out.log)" >&2; exit 5; }
  touch "$out/.done"
}
b_synth=()
if [ "${B_SYNTH_SHARE:-0}" != 0 ]; then
  real_pairs=0
  for spec in "${real_data[@]}"; do real_pairs=$(( real_pairs + ${spec##*:} )); done
  b_synth=(--data "$work/synth.h5:$(python3 -c "import sys; s = float(sys.argv[1]); \
print(int(s / (1 - s) * int(sys.argv[2])))" "${B_SYNTH_SHARE}" "$real_pairs")")
fi
real_args=()
for spec in "${real_data[@]}"; do real_args+=(--data "$spec"); done
a_iter=${A_ITER:-1000}
for mode in ${MODES:-essential fundamental}; do
  fundamental=()
  [ "$mode" = fundamental ] && fundamental=(--use_fundamental)
  mkdir -p "$work/$mode"
  stages=${STAGES:-a b}
  # Stage A: synthetic pairs alone; the geometry loss from a quarter of the steps (the shipped
  # recipe's 150 of 600).
  [[ $stages == *a* ]] && run_stage "$work/$mode/stage_a" "" "${fundamental[@]}" \
    --data "$work/synth.h5" --train_iter "$a_iter" --train_lr "${A_LR:-1e-3}" \
    --loss_essential_init_iter $(( a_iter / 4 )) --seed 1
  # Stage B: the real dumps, each pair equally likely (weights = pair counts), from stage A's
  # last weights (--init: fresh Adam and data order), the geometry loss on from the start.
  stage_b=("${fundamental[@]}" "${real_args[@]}" "${b_synth[@]}" --train_iter "${B_ITER:-3000}"
    --train_lr "${B_LR:-5e-4}" --loss_essential_init_iter 0 --seed 2)
  [[ $stages == *b* ]] &&
    run_stage "$work/$mode/stage_b" "$work/$mode/stage_a/checkpoint_last.h5" "${stage_b[@]}"
  # The ablation: what synthetic pretraining gives over real data alone (issue #27, item 2).
  if [[ $stages == *r* ]]; then
    run_stage "$work/$mode/real_only" "" "${stage_b[@]}"
    for scene in "${eval_scenes[@]}"; do
      "$oanet" eval "$dumps/$scene.h5" "${device[@]}" \
        --checkpoint "$work/$mode/real_only/checkpoint_best.h5" \
        --json "$work/$mode/real_only_eval_$scene.json" > "$work/$mode/real_only_eval_$scene.txt"
    done
  fi
  [[ $stages == *b* ]] || continue
  # The evaluation tables: the model (alone, + RANSAC, and "∩ ratio + RANSAC": RANSAC on its
  # matches that also pass the ratio test, the network seeing all of them), and the RANSAC
  # baselines on every 1-NN match and on the ratio-test matches, on the same dumps. The RANSAC
  # rows at the published logit threshold 0, and at the T whose RANSAC mAP@20 is best on the
  # validation dump's logit-threshold curve (ties: the T nearest 0, then the lower), chosen
  # there and never on the evaluation scenes.
  model=$work/$mode/stage_b/checkpoint_best.h5
  "$oanet" eval "$val" "${device[@]}" --checkpoint "$model" --pr-curve "$work/$mode/val_curve.csv" \
    --pr-curve-png "$work/$mode/val_curve.png" > "$work/$mode/val_curve.txt"
  threshold=$(python3 -c "import csv, sys; rows = list(csv.DictReader(open(sys.argv[1]))); \
print(max(rows, key=lambda r: (float(r['ransac_map20']), -abs(float(r['threshold']))))['threshold'])" \
    "$work/$mode/val_curve.csv")
  echo "$threshold" > "$work/$mode/logit_threshold.txt"
  log "$mode: logit threshold $threshold (best RANSAC mAP@20 on $val_scene)"
  for scene in "${eval_scenes[@]}"; do
    "$oanet" eval "$dumps/$scene.h5" "${device[@]}" --checkpoint "$model" \
      --json "$work/$mode/eval_$scene.json" > "$work/$mode/eval_$scene.txt"
    "$oanet" eval "$dumps/$scene.h5" "${device[@]}" --checkpoint "$model" \
      --logit-threshold "$threshold" --json "$work/$mode/eval_${scene}_threshold.json" \
      > "$work/$mode/eval_${scene}_threshold.txt"
  done
  mkdir -p "$work/models"
  cp "$model" "$work/models/$mode.h5.tmp" && mv "$work/models/$mode.h5.tmp" "$work/models/$mode.h5"
done
for scene in "${eval_scenes[@]}"; do
  "$oanet" eval "$dumps/$scene.h5" --baseline-only --json "$work/baseline_$scene.json" \
    > "$work/baseline_$scene.txt"
  "$oanet" eval "$dumps/$scene.h5" --baseline-only --use_ratio 1 \
    --json "$work/baseline_ratio_$scene.json" > "$work/baseline_ratio_$scene.txt"
done
log "models in $work/models; tables in $work/*/eval_*.txt (*_threshold: at the T of" \
  "$work/*/logit_threshold.txt) and $work/baseline*_*.txt"
