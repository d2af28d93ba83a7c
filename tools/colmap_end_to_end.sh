#!/usr/bin/env bash
# COLMAP's mapper after verifications of the same matches, on a scene with ground truth
# (docs/colmap.md, "End to end on the Strecha scenes"): COLMAP's SIFT and exhaustive matching
# once (tools/reconstruct_colmap.sh, focal prior from the GT K), then per variant a copy of the
# database verified by (a) COLMAP itself, (b) `oanet colmap-verify --overwrite`, (c) (b) with
# --ransac, or (n) not at all (every match an inlier: what the mapper's own robustness achieves
# alone), `colmap mapper` on it, and the largest model against the GT (`oanet colmap-compare`).
#   tools/colmap_end_to_end.sh [options] SCENE_DIR WORK_DIR
# SCENE_DIR holds images/ and pairs_with_gt.txt (../shared/data's layout). Options [defaults]:
#   --max-size PX [1024]: SIFT on the images shrunk to this (COLMAP's max_image_size; keypoints,
#     cameras and the mapper stay in the stored images' pixels, where the GT K holds)
#   --features N [2000]: SIFT features an image   --variants LIST [a,b,c; n too]   --repeat K [1]
#   --checkpoint FILE [the shipped model] --label NAME [shipped]: the model of (b) and (c); each
#     label has its own variant folders, WORK_DIR/<variant>.<label>
#   --device D [cpu] --threads T [2]: of colmap-verify
# (a) re-verifies its copy in every run: it deletes COLMAP's two_view_geometries and runs
# exhaustive_matcher again, which verifies the stored matches without matching again; its RANSAC
# makes runs differ, and --repeat K gives the spread. colmap-verify writes the same rows every
# time and the mapper made the same model from the same database in every repeat (2026-12-25),
# so later runs of (b) and (c) map a copy of run1's rows. Re-runnable: a finished run
# (WORK_DIR/<variant>.<label>/run<k>/result.tsv) is skipped, an interrupted one starts again.
# Prints each step's time and, last, the table of every finished run in WORK_DIR, with the wall
# and CPU seconds (user + system) of verification and mapping: on shared cores the wall time is
# mostly the other work's.
# Environment: COLMAP [colmap], OANET [<repo>/build/oanet].
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
usage="usage: tools/colmap_end_to_end.sh [--max-size PX] [--features N] [--variants a,b,c,n] \
[--repeat K] [--checkpoint FILE --label NAME] [--device D] [--threads T] SCENE_DIR WORK_DIR"
max_size=1024 features=2000 variants=a,b,c repeat=1 checkpoint="" label=shipped device=cpu
threads=2
while [ $# -gt 0 ]; do
  case $1 in
    --max-size) max_size=$2; shift 2 ;;
    --features) features=$2; shift 2 ;;
    --variants) variants=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --checkpoint) checkpoint=$2; shift 2 ;;
    --label) label=$2; shift 2 ;;
    --device) device=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    -h|--help) echo "$usage"; exit 0 ;;
    --*) echo "colmap_end_to_end: unknown option $1; $usage" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -eq 2 ] || { echo "$usage" >&2; exit 2; }
fail() { echo "colmap_end_to_end: $*" >&2; exit 2; }
scene=$(cd "$1" && pwd)
images=$scene/images gt=$scene/pairs_with_gt.txt
[ -d "$images" ] && [ -f "$gt" ] || fail "$scene needs images/ and pairs_with_gt.txt"
[[ $repeat =~ ^[1-9][0-9]*$ ]] || fail "--repeat $repeat: a count from 1"
[[ $label =~ ^[A-Za-z0-9_-]+$ ]] || fail "--label '$label': letters, digits, _ and - only"
[ -z "$checkpoint" ] || [ -f "$checkpoint" ] || fail "--checkpoint '$checkpoint' not found"
IFS=, read -r -a variant_list <<< "$variants"
for variant in "${variant_list[@]}"; do
  case $variant in a|b|c|n) ;; *) fail "--variants: $variant is not a, b, c or n" ;; esac
done
mkdir -p "$2"
work=$(cd "$2" && pwd)
colmap=${COLMAP:-colmap} oanet=${OANET:-$repo/build/oanet}
[ -x "$oanet" ] || fail "$oanet is not built (cmake --build build --target oanet)"
command -v sqlite3 >/dev/null || fail "sqlite3 not found: apt-get install sqlite3"
[ -x /usr/bin/time ] || fail "/usr/bin/time not found: apt-get install time"
# The cores are shared: COLMAP and the network alike run at a lower priority.
run_low() { nice -n 10 "$@"; }
# run_low that writes the command's CPU seconds (user + system, children included) to $cpu_log.
timed_low() {
  local rc=0
  /usr/bin/time -f '%U %S' -o "$cpu_log.one" nice -n 10 "$@" || rc=$?
  # The last line: GNU time puts a note of a non-zero exit first.
  tail -1 "$cpu_log.one" | awk '{ printf "%.1f\n", $1 + $2 }' > "$cpu_log"
  rm -f "$cpu_log.one"
  return $rc
}
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
log() { echo "colmap_end_to_end: $*"; }

# The focal prior, `name width height focal` (reconstruct_colmap.sh's format): each image's
# (fx + fy)/2 from the GT K of its pairs, in the stored image's pixels.
prior=$work/camera_prior.txt
if [ ! -f "$prior" ]; then
  awk '{ f[$1] = ($5 + $9) / 2; f[$2] = ($14 + $18) / 2 } END { for (n in f) printf "%s %.6f\n", n, f[n] }' \
    "$gt" | LC_ALL=C sort > "$work/gt_focal.txt"
  while read -r name focal; do
    size=$(file -b "$images/$name" | grep -oE '[0-9]+ ?x ?[0-9]+' | tail -1 | tr -d ' ') ||
      fail "cannot read the size of $images/$name"
    echo "$name ${size%x*} ${size#*x} $focal"
  done < "$work/gt_focal.txt" > "$prior.tmp"
  mv "$prior.tmp" "$prior"
fi
total=$(find "$images" -maxdepth 1 -type f \( -iname '*.jpg' -o -iname '*.jpeg' -o -iname '*.png' \) | wc -l)

start=$(now)
"$repo/tools/reconstruct_colmap.sh" --prior "$prior" --max-size "$max_size" \
  --max-features "$features" --until match "$images" "$work/features"
log "features and matches: $(since "$start") s"
matched=$work/features/database.db

# One run: a copy of the matched database, verified, mapped, compared; its row in result.tsv.
pick() { sed -n "s/^$1.*median \([^ ,]*\).*worst \([^ ,]*\).*/\1 \2/p" "$2"; }
# Verifies |db| in place by |variant|, its log in |dir|/verify.log.
verify() {
  local variant=$1 db=$2 dir=$3
  case $variant in
    a) sqlite3 "$db" "DELETE FROM two_view_geometries;"
       timed_low "$colmap" exhaustive_matcher --database_path "$db" --SiftMatching.use_gpu 0 \
         > "$dir/verify.log" 2>&1 ;;
    # COLMAP's rows (one per matched pair) with every match as an inlier; a pair it left
    # unverified becomes UNCALIBRATED (the mapper reads the inliers and the config alone).
    n) sqlite3 "$db" "UPDATE two_view_geometries SET
         rows = (SELECT m.rows FROM matches m WHERE m.pair_id = two_view_geometries.pair_id),
         cols = 2,
         data = (SELECT m.data FROM matches m WHERE m.pair_id = two_view_geometries.pair_id),
         config = CASE config WHEN 0 THEN 3 ELSE config END
         WHERE pair_id IN (SELECT pair_id FROM matches WHERE rows > 0);" ;;
    b|c) local flags=(--overwrite --device "$device" --threads "$threads")
       [ "$variant" = c ] && flags+=(--ransac)
       [ -z "$checkpoint" ] || flags+=(--checkpoint "$checkpoint")
       timed_low "$oanet" colmap-verify --database "$db" --image_path "$images" "${flags[@]}" \
         > "$dir/verify.log" 2>&1 ||
         { tail -5 "$dir/verify.log" >&2; fail "colmap-verify failed ($dir/verify.log)"; } ;;
  esac
}
one_run() {
  local variant=$1 model_label=$2 dir=$3
  rm -rf "$dir" && mkdir -p "$dir"
  local db=$dir/database.db first=$dir/../run1 t0 verify_s verify_cpu=0
  t0=$(now)
  if [ "$variant" != a ] && [ "$variant" != n ] && [ "$(basename "$dir")" != run1 ] &&
     [ -f "$first/result.tsv" ]; then
    # colmap-verify is deterministic (the same rows on a re-run): later runs map run1's rows.
    sqlite3 "$first/database.db" ".backup '$db'"
    verify_s="($(cut -f10 "$first/result.tsv") in run1)" verify_cpu=$(cut -f12 "$first/result.tsv")
  else
    sqlite3 "$matched" ".backup '$db'"
    cpu_log=$dir/verify.cpu
    echo 0 > "$cpu_log"
    verify "$variant" "$db" "$dir"
    verify_s=$(since "$t0") verify_cpu=$(cat "$cpu_log")
  fi
  log "$variant.$model_label $(basename "$dir"): verification $verify_s s"
  t0=$(now)
  mkdir -p "$dir/sparse"
  # A mapper that finds no initial pair exits non-zero: that run registers nothing.
  cpu_log=$dir/mapper.cpu
  echo 0 > "$cpu_log"
  timed_low "$colmap" mapper --database_path "$db" --image_path "$images" \
    --output_path "$dir/sparse" > "$dir/mapper.log" 2>&1 || true
  local map_s best="" registered=0 error="-"
  map_s=$(since "$t0")
  for model in "$dir"/sparse/*/; do
    [ -f "$model/images.bin" ] || continue
    run_low "$colmap" model_analyzer --path "$model" > "$model/analysis.txt" 2>&1 || continue
    local n e
    n=$(awk -F': ' '/^Registered images:/ { print $2 }' "$model/analysis.txt")
    e=$(awk -F': ' '/^Mean reprojection error:/ { sub(/px/, "", $2); printf "%.3f", $2 }' "$model/analysis.txt")
    if [ "${n:-0}" -gt "$registered" ]; then best=$model registered=$n error=$e; fi
  done
  log "$variant.$model_label $(basename "$dir"): mapper $map_s s, $registered of $total images registered"
  # Rotation and translation direction over the GT pairs, orientations and centres per image.
  local rot="- -" tra="- -" ori="- -" cen="- -"
  local c=$dir/compare.txt
  if [ -n "$best" ] && "$oanet" colmap-compare "$best" "$gt" > "$c" 2>&1; then
    rot=$(pick "rotation error" "$c") tra=$(pick "translation direction" "$c")
    ori=$(pick "camera orientations" "$c") cen=$(pick "camera centres" "$c")
  fi
  printf '%s\t%s\t%s\t%s/%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$variant" "$model_label" \
    "$(basename "$dir")" "$registered" "$total" "$error" "$rot" "$tra" "$ori" "$cen" "$verify_s" \
    "$map_s" "$verify_cpu" "$(cat "$cpu_log")" > "$dir/result.tsv.tmp"
  mv "$dir/result.tsv.tmp" "$dir/result.tsv"
}

for variant in "${variant_list[@]}"; do
  # (a) and (n) take no model: one folder whatever the label.
  model_label=$label
  [ "$variant" = a ] && model_label=colmap
  [ "$variant" = n ] && model_label=none
  for k in $(seq 1 "$repeat"); do
    dir=$work/$variant.$model_label/run$k
    if [ -f "$dir/result.tsv" ]; then log "$variant.$model_label run$k already done (skipped)"; continue; fi
    one_run "$variant" "$model_label" "$dir"
  done
done

echo
echo "| variant | model | run | registered | reprojection (px) | rotation median / worst (deg)" \
  "| translation direction median / worst (deg) | orientation median / worst (deg)" \
  "| centre median / worst (GT units) | verification, wall / CPU (s) | mapper, wall / CPU (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
cat "$work"/*/run*/result.tsv 2>/dev/null | LC_ALL=C sort -k1,1 -k2,2 -k3,3V |
  awk -F'\t' -v OFS=' | ' '{ for (i = 6; i <= 9; ++i) sub(/ /, " / ", $i)
    $10 = $10 " / " ($12 == "" ? "-" : $12); $11 = $11 " / " ($13 == "" ? "-" : $13); NF = 11
    print "| " $0 " |" }'
