#!/usr/bin/env bash
# One step of a farm render of a timelight project (docs/farm.md). The Slurm recipe
# (slurm-render.sh) and the shell-farm recipe (parallel-render.sh) run the same three steps:
#
#   farm-task.sh prepare  PROJECT WORK FIRST          the project's preparation, once
#   farm-task.sh chunk    PROJECT WORK OUT A B        output frames A..B, with --no-prepare
#   farm-task.sh chunk-of PROJECT WORK OUT A B SIZE I chunk I (0-based) of A..B cut in SIZE frames
#                                                     (I defaults to $SLURM_ARRAY_TASK_ID)
#   farm-task.sh assemble PROJECT WORK OUT A B SIZE   the chunks into OUT, checked
#
# OUT is a sequence pattern (out.%04d.exr, out.####.png): every chunk writes its frames into it
# by output frame number, and the assembly checks that each of A..B is there. Or OUT is a movie:
# every chunk writes WORK/chunks/NNNNNN-MMMMMM.<ext> in OUT's codec, and the assembly joins them
# with ffmpeg's concat demuxer, copying the packets (no re-encode).
#
# TIMELIGHT names the program (default: timelight on PATH). WORK is a folder on storage that every
# node sees at the same path, as are PROJECT, its media and its cache folder.
set -euo pipefail

die() { echo "farm-task: $*" >&2; exit 1; }
tl=${TIMELIGHT:-timelight}
command -v "$tl" > /dev/null || die "the timelight program '$tl' is not found (set TIMELIGHT)"

# --threads from what the scheduler granted, else all cores.
threads=()
if [ -n "${SLURM_CPUS_PER_TASK:-}" ]; then threads=(--threads "$SLURM_CPUS_PER_TASK"); fi

is_sequence() { [[ $1 =~ %0?[0-9]*d ]] || [[ $1 == *'#'* ]]; }
# The file a sequence pattern names for frame N: %05d / %d by printf, a run of # by its length.
frame_path() {
  local pattern=$1 n=$2
  if [[ $pattern =~ %0?[0-9]*d ]]; then
    # shellcheck disable=SC2059
    printf -- "$pattern\n" "$n"
  else
    local hashes=${pattern//[^#]/}
    local width=${#hashes}
    printf '%s%0*d%s\n' "${pattern%%#*}" "$width" "$n" "${pattern##*#}"
  fi
}
chunk_movie() { printf '%s/chunks/%06d-%06d.%s\n' "$1" "$2" "$3" "${4##*.}"; }
number() { [[ $2 =~ ^[0-9]+$ ]] || die "$1 must be a whole number, not '$2'"; }

# The project's mode, from its top-level "mode" field (timelight saves it right after the format
# version; a hand-written project may place it anywhere, so the whole object is searched).
project_mode() {
  local mode
  mode=$(tr -d '\n' < "$1" | grep -o '"mode"[[:space:]]*:[[:space:]]*"[a-z]*"' | head -1 | sed 's/.*"\([a-z]*\)"$/\1/')
  [ -n "$mode" ] || die "\"$1\": no \"mode\" field; is it a timelight project?"
  echo "$mode"
}

step=${1:-}
[ $# -ge 1 ] && shift
case "$step" in
  prepare)
    [ $# -eq 3 ] || die "usage: farm-task.sh prepare PROJECT WORK FIRST"
    project=$1 work=$2 first=$3
    number FIRST "$first"
    [ -r "$project" ] || die "\"$project\": cannot be read"
    mode=$(project_mode "$project")
    mkdir -p "$work/prepare"
    case "$mode" in
      retime)
        # Propagates every object's masks through the clip into the project's cache.
        "$tl" retime segment "$project" --quiet ;;
      shutter|lightpaint)
        # The full-exposure frames (shutter) or the capture (light painting) are made by any
        # render that finds them missing, for the whole clip: one frame is rendered to make them.
        "$tl" render "$project" -o "$work/prepare/probe.%06d.exr" --frames "$first-$first" --quiet "${threads[@]}" ;;
      *)
        echo "farm-task: a $mode project has nothing to prepare" ;;
    esac
    echo "farm-task: prepared $project ($mode)"
    ;;
  chunk|chunk-of)
    if [ "$step" = chunk-of ]; then
      [ $# -ge 6 ] && [ $# -le 7 ] || die "usage: farm-task.sh chunk-of PROJECT WORK OUT A B SIZE [I]"
      project=$1 work=$2 out=$3 a=$4 b=$5 size=$6 i=${7:-${SLURM_ARRAY_TASK_ID:-}}
      [ -n "$i" ] || die "chunk-of needs a chunk index (or SLURM_ARRAY_TASK_ID)"
      number A "$a"; number B "$b"; number SIZE "$size"; number I "$i"
      [ "$size" -ge 1 ] || die "SIZE must be at least 1"
      a=$((a + i * size))
      [ "$a" -le "$b" ] || die "chunk $i starts at frame $a, past the last frame $5"
      b=$((a + size - 1 < $5 ? a + size - 1 : $5))
    else
      [ $# -eq 5 ] || die "usage: farm-task.sh chunk PROJECT WORK OUT A B"
      project=$1 work=$2 out=$3 a=$4 b=$5
      number A "$a"; number B "$b"
    fi
    [ "$a" -le "$b" ] || die "the range $a-$b is empty"
    if is_sequence "$out"; then target=$out; else target=$(chunk_movie "$work" "$a" "$b" "$out"); mkdir -p "$work/chunks"; fi
    where="on $(hostname)"
    [ -z "${SLURM_ARRAY_JOB_ID:-}" ] || where+=", Slurm array job $SLURM_ARRAY_JOB_ID task ${SLURM_ARRAY_TASK_ID:-?}"
    echo "farm-task: frames $a-$b of $project -> $target $where"
    start=$SECONDS
    "$tl" render "$project" -o "$target" --frames "$a-$b" --no-prepare --quiet "${threads[@]}"
    echo "farm-task: frames $a-$b done in $((SECONDS - start)) s"
    ;;
  assemble)
    [ $# -eq 6 ] || die "usage: farm-task.sh assemble PROJECT WORK OUT A B SIZE"
    project=$1 work=$2 out=$3 a=$4 b=$5 size=$6
    number A "$a"; number B "$b"; number SIZE "$size"
    if is_sequence "$out"; then
      missing=0
      for ((n = a; n <= b; ++n)); do
        f=$(frame_path "$out" "$n")
        [ -s "$f" ] || { echo "farm-task: missing frame $n ($f)" >&2; missing=$((missing + 1)); }
      done
      [ "$missing" -eq 0 ] || die "$missing of the $((b - a + 1)) frames of $out are missing"
      echo "farm-task: $out holds all $((b - a + 1)) frames $a-$b"
    else
      command -v ffmpeg > /dev/null || die "joining movie chunks needs ffmpeg"
      list="$work/chunks/concat.txt"
      : > "$list"
      for ((c = a; c <= b; c += size)); do
        e=$((c + size - 1 < b ? c + size - 1 : b))
        f=$(chunk_movie "$work" "$c" "$e" "$out")
        [ -s "$f" ] || die "the chunk of frames $c-$e ($f) is missing"
        printf "file '%s'\n" "${f//\'/\'\\\'\'}" >> "$list"
      done
      tmp="$(dirname "$out")/.$(basename "$out").partial.${out##*.}"
      ffmpeg -nostdin -loglevel error -y -f concat -safe 0 -i "$list" -map 0 -c copy "$tmp" || { rm -f "$tmp"; die "ffmpeg could not join the chunks"; }
      mv -f "$tmp" "$out"
      echo "farm-task: joined $(grep -c . "$list") chunks into $out"
    fi
    ;;
  *)
    die "usage: farm-task.sh prepare|chunk|chunk-of|assemble ... (see the top of this script)" ;;
esac
