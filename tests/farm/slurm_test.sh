#!/usr/bin/env bash
# The Slurm recipe on a real, one-node cluster started here (tests/farm/slurm_cluster.sh): the
# demo's shutter project made into a 48-frame render whose clip needs its full-exposure frames
# prepared (a 180° source), submitted by scripts/farm/slurm-render.sh as a preparation job, an
# array of 4 chunk tasks and an assembly. The assembled frames must equal, byte for byte, the
# frames of one `timelight render` of a copy of the project that prepares for itself; the
# preparation is made once, by its own job (the chunks run with --no-prepare, so a chunk that
# found it missing would fail); and a project whose preparation fails makes the whole submission
# fail, with no assembly. Skips (77) when Slurm cannot start (not root, or not installed); under
# CI (CI is set) that is a failure instead.
#
# usage: slurm_test.sh TIMELIGHT SOURCE_DIR
set -euo pipefail
tl=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
source_dir=$(cd "$2" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/timelight-slurm-test.XXXXXX")
# shellcheck source=slurm_cluster.sh
source "$source_dir/tests/farm/slurm_cluster.sh"
cleanup() { slurm_cluster_stop; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
t0=$SECONDS

status=0
slurm_cluster_start "$work/cluster" || status=$?
if [ "$status" -eq 77 ]; then
  [ -z "${CI:-}" ] || fail "CI must run the farm test, but Slurm could not start (see above)"
  exit 77
fi
[ "$status" -eq 0 ] || fail "the Slurm cluster did not start"
echo "a one-node Slurm cluster is up in $((SECONDS - t0)) s: $(sinfo -h -o '%P %D %c %t')"

# --- the project: the shutter demo, 48 output frames, from a 180° clip --------------------------
"$tl" demo --batch -o "$work/demo" > "$work/demo.log" 2>&1 || { tail -5 "$work/demo.log"; fail "timelight demo --batch failed"; }
mkdir -p "$work/farm" "$work/single"
cp -r "$work/demo/projects/media" "$work/farm/media"
cp -r "$work/demo/projects/media" "$work/single/media"
python3 - "$work/demo/projects/shutter-speeds.json" "$work/farm/shot.json" "$work/single/shot.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["output"] = {"first": 0, "step": 1, "count": 48}
d["source"] = {"fps": 240.0, "fully_exposed": False, "shutter_angle": 180}
for path in sys.argv[2:]:
    json.dump(d, open(path, "w"), indent=2)
PY

# --- one process --------------------------------------------------------------------------------
t1=$SECONDS
"$tl" render "$work/single/shot.json" -o "$work/single/out/frame.%04d.exr" --quiet || fail "the single-process render failed"
echo "single-process render (with its preparation): $((SECONDS - t1)) s"

# --- the farm -----------------------------------------------------------------------------------
t1=$SECONDS
bash "$source_dir/scripts/farm/slurm-render.sh" "$work/farm/shot.json" -o "$work/farm/out/frame.%04d.exr" \
     --frames 0-47 --chunk 12 --timelight "$tl" --sbatch --cpus-per-task=1 --wait > "$work/submit.log" 2>&1 \
  || { cat "$work/submit.log"; tail -n 5 "$work"/farm/out/farm-shot/logs/*.log; fail "slurm-render.sh failed"; }
cat "$work/submit.log"
echo "Slurm render (prepare, 4 chunks, assemble): $((SECONDS - t1)) s"
logs="$work/farm/out/farm-shot/logs"
grep -q "prepared $work/farm/shot.json (shutter)" "$logs/prepare.log" || fail "the preparation job did not prepare the project: $(cat "$logs/prepare.log")"
ranges=(0-11 12-23 24-35 36-47)
for i in 0 1 2 3; do
  log="$logs/chunk-$i.log"
  [ -f "$log" ] || fail "array task $i left no log"
  grep -q "frames ${ranges[i]} of .*, Slurm array job [0-9]* task $i$" "$log" || fail "array task $i did not render frames ${ranges[i]}: $(cat "$log")"
  grep -q "frames ${ranges[i]} done" "$log" || fail "array task $i did not finish: $(cat "$log")"
done
[ ! -e "$logs/chunk-4.log" ] || fail "the array had more than 4 tasks"
grep -q "holds all 48 frames 0-47" "$logs/assemble.log" || fail "the assembly did not check the frames: $(cat "$logs/assemble.log")"
entries=$(find "$work/farm/shot.cache" -mindepth 1 -maxdepth 1 -type d -name '*shutter-full-exposure*' | wc -l)
[ "$entries" -eq 1 ] || fail "the cache holds $entries full-exposure preparations, not 1: $(ls "$work/farm/shot.cache")"

# --- the same frames, byte for byte -------------------------------------------------------------
have=$(cd "$work/farm/out" && ls frame.*.exr)
want=$(cd "$work/single/out" && ls frame.*.exr)
[ "$(wc -l <<<"$want")" -eq 48 ] || fail "the single-process render wrote $(wc -l <<<"$want") frames, not 48"
[ "$have" = "$want" ] || fail "the farm wrote other frames than one process: $(diff <(echo "$want") <(echo "$have") | head -5)"
for f in $want; do
  cmp "$work/farm/out/$f" "$work/single/out/$f" || fail "$f differs between the farm and one process"
done
echo "the farm's 48 frames equal the single-process render's"

# --- a failed preparation stops the submission --------------------------------------------------
sed 's|media/speeds.####.exr|media/missing.####.exr|' "$work/farm/shot.json" > "$work/farm/broken.json"
if bash "$source_dir/scripts/farm/slurm-render.sh" "$work/farm/broken.json" -o "$work/farm/broken/frame.%04d.exr" \
        --frames 0-47 --chunk 12 --timelight "$tl" --wait > "$work/broken.log" 2>&1; then
  cat "$work/broken.log"; fail "a submission whose preparation fails succeeded"
fi
grep -q "did not complete" "$work/broken.log" || { cat "$work/broken.log"; fail "the failed submission did not say so"; }
[ ! -e "$work/farm/broken/farm-broken/logs/chunk-0.log" ] || fail "a chunk ran after the preparation failed"
[ -z "$(ls "$work/farm/broken/"frame.* 2> /dev/null)" ] || fail "a failed submission wrote frames"
echo "a failed preparation cancels the chunks and the assembly"
echo "farm test passed in $((SECONDS - t0)) s"
