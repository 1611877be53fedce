#!/usr/bin/env bash
# Box shutters side by side with ffmpeg's tmix, same input and same output: a 1080p clip of
# 8-bit RGB frames (a lossless PNG sequence, tagged linear for timelight so both average the same
# code values), every 8th output frame kept, written as a PNG sequence by both.
#   timelight: window N, output step 8 (it computes only the frames it keeps; a box of N ≥ 8
#              advances a running sum);
#   ffmpeg:    -vf "tmix=frames=N,select=not(mod(n\,8))" (tmix computes every frame).
# Usage: bench/shutter_peers.sh BUILD_DIR [FRAMES] [SIZE]   (defaults: 136 frames, 1920x1080)
set -euo pipefail
build=${1:?usage: shutter_peers.sh BUILD_DIR [FRAMES] [SIZE]}
frames=${2:-136}
size=${3:-1920x1080}
tl="$build/timelight"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "load: $(uptime)"
ffmpeg -loglevel error -f lavfi -i "testsrc2=size=$size:rate=240" -frames:v "$frames" -pix_fmt rgb24 "$work/in_%05d.png"
for n in 8 64; do
  outputs=$(( (frames - n) / 8 + 1 ))
  cat > "$work/box$n.json" <<JSON
{ "timelight": 1, "mode": "shutter", "input": { "path": "in_%05d.png", "color_space": "linear" },
  "window": $n, "output": { "step": 8 }, "default_shutter": { "preset": "box" } }
JSON
  rm -rf "$work/tl" "$work/ff"; mkdir -p "$work/tl" "$work/ff"
  t0=$(date +%s.%N)
  "$tl" render "$work/box$n.json" -o "$work/tl/out_%05d.png" --quiet --gpu none
  t1=$(date +%s.%N)
  ffmpeg -loglevel error -start_number 1 -i "$work/in_%05d.png" \
    -vf "tmix=frames=$n,select='not(mod(n-$((n-1))\,8))*gte(n\,$((n-1)))'" -vsync 0 -pix_fmt rgb24 "$work/ff/out_%05d.png"
  t2=$(date +%s.%N)
  tlc=$(ls "$work/tl" | wc -l); ffc=$(ls "$work/ff" | wc -l)
  awk -v n="$n" -v a="$t0" -v b="$t1" -v c="$t2" -v o="$outputs" -v tc="$tlc" -v fc="$ffc" 'BEGIN {
    printf "box %2d: timelight %.2f s (%d frames, %.1f ms/output)   ffmpeg tmix %.2f s (%d frames, %.1f ms/output)\n",
      n, b - a, tc, 1000 * (b - a) / tc, c - b, fc, 1000 * (c - b) / fc }'
done
# Decoding and PNG encoding dominate both; the compute alone is in bench/shutter_bench
# (BM_ShutterBox) next to the issue's ffmpeg figures (tmix 1080p: 15 ms/frame for 8, 97 ms for 64).
