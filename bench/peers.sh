#!/usr/bin/env bash
# End-to-end jobs side by side with their peers, in one run, with ratios and memory peaks:
#   help        timelight --help                               (no peer: the goal is <= 40 ms)
#   box8        box shutter over 8 frames, every output frame, 16-bit PNG in and out
#               vs ffmpeg -vf tmix=frames=8 on the same frames          (ms per output frame)
#   box8-exr    the same with EXR out (timelight only)
#   blur        whole-image linear blur of one 1080p PNG vs gegl:motion-blur-linear
#   noop        the same project with no motion (the fixed cost)       vs gegl:nop
# Each command is timed end to end (start-up, decode, work, encode), best of RUNS, with its peak
# resident memory (GNU time's %M). Ratio = peer / timelight: above 1, timelight is faster.
# Note the load printed at the top: on a busy machine the ratios count, not the absolute times.
#
#   bench/peers.sh [BUILD_DIR] [SIZE] [FRAMES] [RUNS]     (defaults: build 1920x1080 40 3)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
SIZE=${2:-1920x1080}
FRAMES=${3:-40}
RUNS=${4:-3}
TL="$BUILD/timelight"
[ -x "$TL" ] || { echo "no $TL: build the timelight target first" >&2; exit 2; }
command -v ffmpeg >/dev/null || { echo "ffmpeg is not installed (scripts/setup.sh installs it)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "GNU time (/usr/bin/time) is not installed" >&2; exit 2; }
have_gegl=1; command -v gegl >/dev/null || have_gegl=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# best "$@": the best wall time (s) and the peak memory (MB) of RUNS runs, as "SECONDS MB".
best() {
    local b=999 m=0
    for _ in $(seq "$RUNS"); do
        rm -rf "$tmp/out"; mkdir -p "$tmp/out"
        /usr/bin/time -f '%e %M' -o "$tmp/time" "$@" >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
        read -r s k < "$tmp/time"
        b=$(awk -v s="$s" -v b="$b" 'BEGIN { print (s < b) ? s : b }')
        m=$(awk -v k="$k" -v m="$m" 'BEGIN { print (k / 1024 > m) ? k / 1024 : m }')
    done
    echo "$b $m"
}
row() {  # row JOB UNITS_DIVISOR "TL_SECONDS TL_MB" ["PEER_SECONDS PEER_MB" PEER_NAME]
    local job=$1 div=$2 tl=$3 peer=${4:-} name=${5:-}
    read -r ts tm <<< "$tl"
    if [ -n "$peer" ]; then
        read -r ps pm <<< "$peer"
        awk -v j="$job" -v d="$div" -v ts="$ts" -v tm="$tm" -v ps="$ps" -v pm="$pm" -v n="$name" 'BEGIN {
            printf "%-10s timelight %8.1f ms %6.0f MB   %-22s %8.1f ms %6.0f MB   ratio %5.2f\n",
                   j, 1000 * ts / d, tm, n, 1000 * ps / d, pm, ps / ts }'
    else
        awk -v j="$job" -v d="$div" -v ts="$ts" -v tm="$tm" 'BEGIN {
            printf "%-10s timelight %8.1f ms %6.0f MB\n", j, 1000 * ts / d, tm }'
    fi
}

echo "load: $(uptime | sed 's/.*load average: //')   cores: $(nproc)   size: $SIZE   frames: $FRAMES"
ffmpeg -loglevel error -f lavfi -i "testsrc2=size=$SIZE:rate=24" -frames:v "$FRAMES" -pix_fmt rgb48be "$tmp/in_%05d.png"
ffmpeg -loglevel error -f lavfi -i "testsrc2=size=$SIZE" -frames:v 1 "$tmp/photo.png"
outputs=$((FRAMES - 7))

row help 1 "$(best "$TL" --help)"

cat > "$tmp/box8.json" <<JSON
{ "timelight": 1, "mode": "shutter", "input": { "path": "in_%05d.png", "color_space": "linear" },
  "window": 8, "output": { "step": 1 }, "default_shutter": { "preset": "box" } }
JSON
tl=$(best "$TL" render "$tmp/box8.json" -o "$tmp/out/o_%05d.png" --quiet --gpu none)
ff=$(best ffmpeg -loglevel error -start_number 1 -i "$tmp/in_%05d.png" -vf "tmix=frames=8,select='gte(n\,7)'" \
       -vsync 0 -pix_fmt rgb48be "$tmp/out/f_%05d.png")
row box8 "$outputs" "$tl" "$ff" "ffmpeg tmix=frames=8"
row box8-exr "$outputs" "$(best "$TL" render "$tmp/box8.json" -o "$tmp/out/o_%05d.exr" --quiet --gpu none)"

printf '{"timelight": 1, "mode": "motionblur", "photo": {"path": "photo.png"},\n "background": {"motion": {"type": "vector", "vector": [34.641, -20.0]}}}\n' > "$tmp/blur.json"
printf '{"timelight": 1, "mode": "motionblur", "photo": {"path": "photo.png"}}\n' > "$tmp/noop.json"
tb=$(best "$TL" render "$tmp/blur.json" -o "$tmp/out/blur.png" --quiet --gpu none)
t0=$(best "$TL" render "$tmp/noop.json" -o "$tmp/out/noop.png" --quiet --gpu none)
if [ "$have_gegl" = 1 ]; then
    row blur 1 "$tb" "$(best gegl "$tmp/photo.png" -o "$tmp/out/g.png" -- gegl:motion-blur-linear length=40 angle=30)" "gegl motion-blur-linear"
    row noop 1 "$t0" "$(best gegl "$tmp/photo.png" -o "$tmp/out/g0.png" -- gegl:nop)" "gegl nop"
else
    row blur 1 "$tb"; row noop 1 "$t0"
    echo "(gegl is not installed: no peer for blur and noop)"
fi
