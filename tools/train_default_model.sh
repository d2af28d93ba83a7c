#!/usr/bin/env bash
# The recipe of model v1 (models/training/v1/oanet_strecha_small.h5, the default model until
# 2026-12-25; docs/models.md): dumps the three Strecha training scenes of ../shared/data with the
# published SIFT settings, trains on castle-P19 and castle-P30, validates on entry-P10 (held out,
# so that the best checkpoint is picked on data it never trained on), and evaluates on the two
# evaluation scenes, which are never trained on.
#   tools/train_default_model.sh [WORK_DIR] [OANET_BINARY]
# Environment: SHARED (default: <repo>/../shared), STAGE1_ITER (600), STAGE2_ITER (1500), THREADS
# (default 0: every core). Resumes an interrupted run.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$repo/model-run}
oanet=${2:-$repo/build/oanet}
shared=${SHARED:-$repo/../shared}
data=$shared/data
if [ ! -d "$data/strecha_castle_p19" ]; then
  echo "train_default_model: $data/strecha_castle_p19 not found; the recipe needs the shared" \
       "Strecha scenes (set SHARED=<folder holding data/>)" >&2
  exit 3
fi
mkdir -p "$work"
for scene in strecha_castle_p19 strecha_castle_p30 strecha_entry_p10 herzjesu_p8 temple_sparse_ring; do
  [ -f "$work/$scene.h5" ] || "$oanet" dump "$data/$scene/pairs_with_gt.txt" "$work/$scene.h5"
done
common=(--device cpu --threads "${THREADS:-0}"
  --data "$work/strecha_castle_p19.h5" --data "$work/strecha_castle_p30.h5"
  --val "$work/strecha_entry_p10.h5"
  --net_channels 64 --clusters 64 --net_depth 12 --iter_num 1 --use_ratio 2 --use_mutual 2
  --train_batch_size 8 --train_lr 1e-3 --lr_schedule cosine --lr_min 1e-5 --val_intv 50
  --save_intv 25)
# Resumes whichever stage an interrupted run left unfinished.
resume_if_started() { [ -f "$1/checkpoint_last.h5" ] && echo --resume; true; }
# Stage 1: a small model (C 64, K 64) with the ratio and mutual side channels, as the published
# gl3d model uses them; the geometry loss from step 150 (published: 20k of 500k); cosine decay,
# because the run is short. The best checkpoint by mAP@20 after RANSAC.
"$oanet" train "${common[@]}" --out "$work/train" --train_iter "${STAGE1_ITER:-600}" \
  --loss_essential_init_iter 150 --select map20_ransac --seed 1 $(resume_if_started "$work/train")
# Stage 2: from stage 1's last weights (--init: fresh Adam, a new data order), the geometry loss on
# from the start, a second cosine cycle; picked by mAP@20 of the network alone, because the RANSAC
# score of the held-out scene saturated at 100% in stage 1.
"$oanet" train "${common[@]}" --out "$work/train2" --train_iter "${STAGE2_ITER:-1500}" \
  --init "$work/train/checkpoint_last.h5" --loss_essential_init_iter 0 --select map20 --seed 2 \
  $(resume_if_started "$work/train2")
# The evaluation table of docs/models.md: the model, and the two RANSAC baselines on the same
# dumps (every 1-NN match; the matches passing the 0.8 ratio test).
model=$work/train2/checkpoint_best.h5
for scene in herzjesu_p8 temple_sparse_ring; do
  "$oanet" eval "$work/$scene.h5" --device cpu --checkpoint "$model" --use_ratio 2 --use_mutual 2 \
    --json "$work/eval_$scene.json" > "$work/eval_$scene.txt"
  "$oanet" eval "$work/$scene.h5" --baseline-only --json "$work/baseline_$scene.json" \
    > "$work/baseline_$scene.txt"
  "$oanet" eval "$work/$scene.h5" --baseline-only --use_ratio 1 \
    --json "$work/baseline_ratio_$scene.json" \
    > "$work/baseline_ratio_$scene.txt"
done
out=$repo/models/training/v1
mkdir -p "$out"
cp "$model" "$out/oanet_strecha_small.h5.tmp"
mv "$out/oanet_strecha_small.h5.tmp" "$out/oanet_strecha_small.h5"
echo "train_default_model: wrote $out/oanet_strecha_small.h5; tables in $work/eval_*.txt"
