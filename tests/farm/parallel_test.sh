#!/usr/bin/env bash
# The shell-farm recipe: scripts/farm/parallel-render.sh with GNU parallel on this machine (-S :,
# which runs the chunks as a remote host would, minus ssh). The demo's shutter project made into a
# 48-frame render from a 180° clip goes to an FFV1 movie in 4 chunks joined by ffmpeg's concat
# demuxer; every frame of the joined movie (decoded, with its timestamp) equals the same frame of
# one `timelight render` to a movie. The demo's retime project goes to a PNG sequence in 4 chunks,
# its masks prepared by `timelight retime segment`, and equals one process's frames byte for
# byte. Then the recipes' bad input: each is refused with one line
# and exit status 2 (usage) or 1 (a file), before anything is submitted.
#
# usage: parallel_test.sh TIMELIGHT SOURCE_DIR
set -euo pipefail
tl=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
source_dir=$(cd "$2" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/timelight-parallel-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
t0=$SECONDS
for tool in parallel ffmpeg python3; do
  command -v "$tool" > /dev/null || fail "$tool is not installed (scripts/setup.sh installs it)"
done

"$tl" demo --batch -o "$work/demo" > "$work/demo.log" 2>&1 || { tail -5 "$work/demo.log"; fail "timelight demo --batch failed"; }
mkdir -p "$work/farm"
cp -r "$work/demo/projects/media" "$work/farm/media"
python3 - "$work/demo/projects/shutter-speeds.json" "$work/farm/shot.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["output"] = {"first": 0, "step": 1, "count": 48}
d["source"] = {"fps": 240.0, "fully_exposed": False, "shutter_angle": 180}
json.dump(d, open(sys.argv[2], "w"), indent=2)
PY

t1=$SECONDS
bash "$source_dir/scripts/farm/parallel-render.sh" "$work/farm/shot.json" -o "$work/farm/out/movie.mkv" \
     --frames 0-47 --chunk 12 -S : --timelight "$tl" > "$work/farm.log" 2>&1 \
  || { cat "$work/farm.log"; fail "parallel-render.sh failed"; }
cat "$work/farm.log"
echo "parallel render (prepare, 4 chunks, join): $((SECONDS - t1)) s"
grep -q "joined 4 chunks" "$work/farm.log" || fail "the movie was not joined from 4 chunks"
[ "$(grep -c '^file ' "$work/farm/out/farm-shot/chunks/concat.txt")" -eq 4 ] || fail "the concat list does not name 4 chunks"
"$tl" render "$work/farm/shot.json" -o "$work/single.mkv" --no-prepare --quiet || fail "the single-process render failed"

frames() {  # one line per decoded frame: its timestamp and the MD5 of its pixels
  ffmpeg -nostdin -loglevel error -i "$1" -map 0:v -f framemd5 - | grep -v '^#' | awk -F, '{print $3, $6}'
}
frames "$work/farm/out/movie.mkv" > "$work/farm.md5"
frames "$work/single.mkv" > "$work/single.md5"
[ "$(wc -l < "$work/single.md5")" -eq 48 ] || fail "the single-process movie has $(wc -l < "$work/single.md5") frames, not 48"
diff "$work/single.md5" "$work/farm.md5" > "$work/diff" || fail "the joined movie's frames differ from one process's: $(head -4 "$work/diff")"
echo "the joined movie's 48 frames equal the single-process movie's"

# --- a retime project to a PNG sequence: its masks prepared once by `timelight retime segment` ---
mkdir -p "$work/retime" "$work/retime-single"
for d in retime retime-single; do
  cp -r "$work/demo/projects/media" "$work/$d/media"
  cp "$work/demo/projects/retime-crossing.json" "$work/$d/shot.json"
done
bash "$source_dir/scripts/farm/parallel-render.sh" "$work/retime/shot.json" -o "$work/retime/out/f.%04d.png" \
     --frames 0-31 --chunk 8 -S : --timelight "$tl" > "$work/retime.log" 2>&1 \
  || { cat "$work/retime.log"; fail "parallel-render.sh failed on the retime project"; }
grep -q "prepared $work/retime/shot.json (retime)" "$work/retime/out/farm-shot/logs/prepare.log" \
  || fail "the retime project was not prepared by retime segment: $(cat "$work/retime/out/farm-shot/logs/prepare.log")"
grep -q "holds all 32 frames 0-31" "$work/retime.log" || fail "the retime sequence was not checked: $(cat "$work/retime.log")"
"$tl" render "$work/retime-single/shot.json" -o "$work/retime-single/out/f.%04d.png" --quiet || fail "the single retime render failed"
want=$(cd "$work/retime-single/out" && ls)
[ "$(wc -l <<<"$want")" -eq 32 ] || fail "the single retime render wrote $(wc -l <<<"$want") frames, not 32"
[ "$(cd "$work/retime/out" && ls f.*.png)" = "$want" ] || fail "the farm wrote other retime frames than one process"
for f in $want; do cmp "$work/retime/out/$f" "$work/retime-single/out/$f" || fail "retime $f differs between the farm and one process"; done
echo "the retime project's 32 frames, chunked, equal one process's"

# --- bad input ----------------------------------------------------------------------------------
refuse() {  # refuse STATUS MESSAGE ARGS...: the recipe exits STATUS with MESSAGE on stderr
  local want=$1 message=$2
  shift 2
  local got=0
  bash "$source_dir/scripts/farm/$1" "${@:2}" > "$work/refused.out" 2> "$work/refused.err" || got=$?
  [ "$got" -eq "$want" ] || fail "$* exited $got, not $want: $(cat "$work/refused.err")"
  grep -qF "$message" "$work/refused.err" || fail "$* did not say '$message': $(cat "$work/refused.err")"
  [ "$(wc -l < "$work/refused.err")" -eq 1 ] || fail "$* said more than one line: $(cat "$work/refused.err")"
}
p="$work/farm/shot.json"
for recipe in slurm-render.sh "parallel-render.sh -S :"; do
  # shellcheck disable=SC2086
  set -- $recipe
  refuse 2 "A must not be after B" "$@" "$p" -o "$work/bad/f.%04d.exr" --frames 9-3 --timelight "$tl"
  refuse 2 "is not a range A-B" "$@" "$p" -o "$work/bad/f.%04d.exr" --frames 0-x --timelight "$tl"
  refuse 2 "is a still image" "$@" "$p" -o "$work/bad/still.png" --frames 0-3 --timelight "$tl"
  refuse 2 "needs an image extension" "$@" "$p" -o "$work/bad/f.%04d.mp4" --frames 0-3 --timelight "$tl"
  refuse 2 "no --frames A-B given" "$@" "$p" -o "$work/bad/f.%04d.exr" --timelight "$tl"
  refuse 2 "is not a frame count" "$@" "$p" -o "$work/bad/f.%04d.exr" --frames 0-3 --chunk 0 --timelight "$tl"
  refuse 1 "cannot be read" "$@" "$work/nothing.json" -o "$work/bad/f.%04d.exr" --frames 0-3 --timelight "$tl"
done
refuse 2 "no hosts given" parallel-render.sh "$p" -o "$work/bad/f.%04d.exr" --frames 0-3 --timelight "$tl"
[ ! -e "$work/bad" ] || fail "a refused render made its output folder"
echo "the recipes refuse bad input"
echo "parallel test passed in $((SECONDS - t0)) s"
