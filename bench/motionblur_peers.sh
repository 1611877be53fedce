#!/usr/bin/env bash
# Whole-image linear motion blur, 40 px at 30°, side by side on the same PNG:
#   gegl in.png -o out.png -- gegl:motion-blur-linear length=40 angle=30
#   timelight render blur.json -o out.png   (a motionblur project: the background moving 40 px at 30°)
# at 960x540 and 1920x1080 (ffmpeg's testsrc2 pattern). Both commands are timed end to end
# (start-up, decode, blur, encode: timelight writes a 16-bit sRGB PNG, in linear light inside);
# best of 3. Beside them, the same commands without the blur (gegl:nop; a project with no
# motion), so "blur" = end to end − that baseline: the blur itself with the same start-up and
# I/O taken out (timelight's start-up loads Qt and the GL loaders, ~0.7 s on a loaded machine).
# The target: timelight at least 3× faster. Run with nothing else busy; note `uptime`.
#
#   bench/motionblur_peers.sh [BUILD_DIR]      (default build-motionblur)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build-motionblur}
TL="$BUILD/timelight"
[ -x "$TL" ] || { echo "no $TL: build the timelight target first" >&2; exit 2; }
command -v gegl >/dev/null || { echo "gegl is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

best() {  # best wall time of 3 runs of "$@", in seconds
    local b=999
    for _ in 1 2 3; do
        local t0 t1
        t0=$(date +%s.%N)
        "$@" >/dev/null 2>&1
        t1=$(date +%s.%N)
        b=$(echo "$t1 - $t0" | bc -l | awk -v b="$b" '{ print ($1 < b) ? $1 : b }')
    done
    printf '%.3f' "$b"
}

echo "uptime: $(uptime)"
printf '%-10s %10s %10s %9s | %10s %10s %9s | %8s %8s %8s\n' size gegl_s tl_s speedup gegl_nop tl_nomove '' gegl_blur tl_blur speedup
for size in 960x540 1920x1080; do
    ffmpeg -loglevel error -y -f lavfi -i "testsrc2=size=$size" -frames:v 1 "$tmp/in_$size.png"
    printf '{"timelight": 1, "mode": "motionblur", "photo": {"path": "in_%s.png"},\n "background": {"motion": {"type": "vector", "vector": [34.641, -20.0]}}}\n' \
        "$size" > "$tmp/blur_$size.json"
    printf '{"timelight": 1, "mode": "motionblur", "photo": {"path": "in_%s.png"}}\n' "$size" > "$tmp/still_$size.json"
    g=$(best gegl "$tmp/in_$size.png" -o "$tmp/gegl_$size.png" -- gegl:motion-blur-linear length=40 angle=30)
    t=$(best "$TL" render "$tmp/blur_$size.json" -o "$tmp/tl_$size.png" --quiet)
    [ -s "$tmp/tl_$size.png" ] || { echo "timelight wrote no output for $size" >&2; exit 1; }
    g0=$(best gegl "$tmp/in_$size.png" -o "$tmp/gegl0_$size.png" -- gegl:nop)
    t0=$(best "$TL" render "$tmp/still_$size.json" -o "$tmp/tl0_$size.png" --quiet)
    gb=$(echo "$g - $g0" | bc -l)
    tb=$(echo "$t - $t0" | bc -l)
    printf '%-10s %10s %10s %8.1fx | %10s %10s %9s | %8.3f %8.3f %7.1fx\n' "$size" "$g" "$t" "$(echo "$g / $t" | bc -l)" \
        "$g0" "$t0" '' "$gb" "$tb" "$(echo "$gb / ($tb + 0.001)" | bc -l)"
done
