#!/usr/bin/env bash
# The recipe of the shipped model (models/oanet_strecha_small.h5, docs/models.md): dumps the three
# Strecha training scenes of ../shared/data with the published SIFT settings, trains on castle-P19
# and castle-P30, validates on entry-P10 (held out, so that the best checkpoint is picked on data
# it never trained on), and evaluates on the two evaluation scenes, which are never trained on.
#   tools/train_default_model.sh [WORK_DIR] [OANET_BINARY]
# Environment: SHARED (default: <repo>/../shared), TRAIN_ITER (default 600), THREADS (default 0:
# every core). Resumes an interrupted run in WORK_DIR/train.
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
resume=()
[ -f "$work/train/checkpoint_last.h5" ] && resume=(--resume)
# A small model (C 64, K 64) with the ratio and mutual side channels, as the published gl3d model
# uses them; the geometry loss from step 150 (published: 20k of 500k); cosine decay, because
# the run is short.
"$oanet" train --device cpu --threads "${THREADS:-0}" \
  --data "$work/strecha_castle_p19.h5" --data "$work/strecha_castle_p30.h5" \
  --val "$work/strecha_entry_p10.h5" --out "$work/train" \
  --net_channels 64 --clusters 64 --net_depth 12 --iter_num 1 --use_ratio 2 --use_mutual 2 \
  --train_batch_size 8 --train_iter "${TRAIN_ITER:-600}" --train_lr 1e-3 \
  --lr_schedule cosine --lr_min 1e-5 --loss_essential_init_iter 150 \
  --val_intv 50 --save_intv 25 --select map20_ransac --seed 1 "${resume[@]}"
for scene in herzjesu_p8 temple_sparse_ring; do
  "$oanet" eval --device cpu --data "$work/$scene.h5" --checkpoint "$work/train/checkpoint_best.h5" \
    --use_ratio 2 --use_mutual 2 --json "$work/eval_$scene.json" | tee "$work/eval_$scene.txt"
done
