#!/usr/bin/env bash
# The v2 run (docs/models.md, "Model v2"): rerun this to resume; every finished step is skipped.
cd /work/model-v2-run
RECON=/work/recon RECONSTRUCT=0 OANET=/work/model-v2-run/bin/oanet SHARED=/work/shared \
  SYNTH_PAIRS=8000 A_ITER=1000 B_ITER=3000 BATCH=8 THREADS=1 DEVICE=cpu \
  exec bash /work/model-v2-run/repo/tools/train_model_v2.sh /work/model-v2-run
