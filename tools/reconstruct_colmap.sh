#!/usr/bin/env bash
# Photos to a sparse reconstruction with Debian's COLMAP 3.8 on the CPU (docs/colmap.md):
# SIFT extraction with a focal prior, matching (exhaustive below 60 images, sequential with
# quadratic overlap otherwise: no vocabulary tree is shipped), the mapper, and the largest model
# exported as text.
#   tools/reconstruct_colmap.sh [--prior FILE] [--max-size PX] [--max-features N] [--until STEP]
#                               PHOTOS_DIR WORK_DIR
# The focal prior is FILE, else PHOTOS_DIR/camera_prior.txt, else PHOTOS_DIR/../camera_prior.txt
# (one line per image: `name width height focal_px`, focal in pixels of the stored image, or
# `unknown`; ../shared/data/photos/README.md). Images with the same size and prior share one
# SIMPLE_RADIAL camera; the others get a camera each, with the EXIF focal where the file has one
# (COLMAP's 1.2·max(w, h) guess otherwise, on which the 3.8 mapper often finds no initial pair).
# --max-features caps SIFT's features an image (default: COLMAP's, 8192); --until extract|match|
# map|export stops after that step (tools/colmap_end_to_end.sh takes the matched database).
# Re-runnable: a finished step is skipped (WORK_DIR/.done_<step>); an interrupted one restarts.
# Output: WORK_DIR/model/{cameras,images,points3D}.txt. Environment: COLMAP (default: colmap).
set -euo pipefail
usage="usage: tools/reconstruct_colmap.sh [--prior FILE] [--max-size PX] [--max-features N] \
[--until extract|match|map|export] PHOTOS_DIR WORK_DIR"
prior="" max_size=1600 max_features=8192 until=export
while [ $# -gt 0 ]; do
  case $1 in
    --prior) prior=$2; shift 2 ;;
    --max-size) max_size=$2; shift 2 ;;
    --max-features) max_features=$2; shift 2 ;;
    --until) until=$2; shift 2 ;;
    -h|--help) echo "$usage"; exit 0 ;;
    --*) echo "reconstruct_colmap: unknown option $1; $usage" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -eq 2 ] || { echo "$usage" >&2; exit 2; }
case $until in extract|match|map|export) ;; *) echo "reconstruct_colmap: --until $until; $usage" >&2; exit 2 ;; esac
photos=$(cd "$1" && pwd)
mkdir -p "$2"
work=$(cd "$2" && pwd)
colmap=${COLMAP:-colmap}
command -v "$colmap" >/dev/null || { echo "reconstruct_colmap: '$colmap' not found: apt-get install colmap" >&2; exit 3; }
if [ -z "$prior" ]; then
  for candidate in "$photos/camera_prior.txt" "$photos/../camera_prior.txt"; do
    [ -f "$candidate" ] && { prior=$candidate; break; }
  done
fi
[ -z "$prior" ] || [ -f "$prior" ] || { echo "reconstruct_colmap: prior file '$prior' not found" >&2; exit 2; }
# The machine's cores are shared: COLMAP runs at a lower priority.
run_colmap() { nice -n 10 "$colmap" "$@"; }
step_start=0
begin() { step_start=$(date +%s); echo "reconstruct_colmap: $1 ..."; }
finish() {
  touch "$work/.done_$1"
  echo "reconstruct_colmap: $1 took $(( $(date +%s) - step_start )) s"
}
done_step() { [ -f "$work/.done_$1" ] && echo "reconstruct_colmap: $1 already done (skipped)"; }
stop_after() { [ "$until" = "$1" ] && exit 0; true; }

mapfile -t images < <(cd "$photos" && find . -maxdepth 1 -type f \
  \( -iname '*.jpg' -o -iname '*.jpeg' -o -iname '*.png' -o -iname '*.tif' -o -iname '*.tiff' \) \
  -printf '%P\n' | LC_ALL=C sort)
[ ${#images[@]} -ge 2 ] || { echo "reconstruct_colmap: fewer than 2 images in $photos" >&2; exit 2; }
db=$work/database.db

if ! done_step extract; then
  begin "extract (${#images[@]} images, prior: ${prior:-none})"
  rm -f "$db" && rm -rf "$work/lists" && mkdir -p "$work/lists"
  # One image list per (width, height, focal) group of the prior; "unknown" for the rest.
  printf '%s\n' "${images[@]}" | awk -v prior="$prior" -v lists="$work/lists" '
    BEGIN { if (prior != "") while ((getline line < prior) > 0) {
              n = split(line, f, " "); if (n == 4 && f[4] != "unknown") key[f[1]] = f[2] "_" f[3] "_" f[4] } }
    { k = ($0 in key) ? key[$0] : "unknown"; print $0 > (lists "/" k ".txt") }'
  for list in "$work"/lists/*.txt; do
    group=$(basename "$list" .txt)
    args=(--database_path "$db" --image_path "$photos" --image_list_path "$list"
          --ImageReader.camera_model SIMPLE_RADIAL --SiftExtraction.use_gpu 0
          --SiftExtraction.max_image_size "$max_size" --SiftExtraction.max_num_features "$max_features")
    if [ "$group" = unknown ]; then
      args+=(--ImageReader.single_camera 0)
    else
      IFS=_ read -r w h f <<< "$group"
      # COLMAP's principal point is the image centre in its pixels (upper-left centre at 0.5).
      args+=(--ImageReader.single_camera 1
             --ImageReader.camera_params "$f,$(awk -v w="$w" -v h="$h" 'BEGIN { print w / 2 "," h / 2 }'),0")
    fi
    run_colmap feature_extractor "${args[@]}"
  done
  finish extract
fi
stop_after extract

if ! done_step match; then
  if [ ${#images[@]} -lt 60 ]; then
    begin "match (exhaustive)"
    run_colmap exhaustive_matcher --database_path "$db" --SiftMatching.use_gpu 0
  else
    begin "match (sequential, overlap 10, quadratic)"
    run_colmap sequential_matcher --database_path "$db" --SiftMatching.use_gpu 0 \
      --SequentialMatching.overlap 10 --SequentialMatching.quadratic_overlap 1
  fi
  finish match
fi
stop_after match

if ! done_step map; then
  begin "map"
  rm -rf "$work/sparse" && mkdir -p "$work/sparse"
  run_colmap mapper --database_path "$db" --image_path "$photos" --output_path "$work/sparse"
  finish map
fi
stop_after map

if ! done_step export; then
  begin "export"
  # The largest model by registered images: the first 8 bytes of images.bin (uint64 LE).
  best="" best_count=0
  for model in "$work"/sparse/*/; do
    [ -f "$model/images.bin" ] || continue
    count=$(od -An -t u8 -N 8 "$model/images.bin" | tr -d ' ')
    echo "reconstruct_colmap: model $(basename "$model"): $count registered images"
    if [ "$count" -gt "$best_count" ]; then best=$model; best_count=$count; fi
  done
  [ -n "$best" ] || { echo "reconstruct_colmap: the mapper made no model (see its output above)" >&2; exit 4; }
  rm -rf "$work/model.tmp" && mkdir -p "$work/model.tmp"
  run_colmap model_converter --input_path "$best" --output_path "$work/model.tmp" --output_type TXT
  rm -rf "$work/model" && mv "$work/model.tmp" "$work/model"
  echo "reconstruct_colmap: kept $best_count of ${#images[@]} images in $work/model"
  finish export
  rm -rf "$work/sparse"  # only the largest model is kept
fi
