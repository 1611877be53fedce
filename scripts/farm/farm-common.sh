# shellcheck shell=bash disable=SC2034,SC2154
# (The variables are set for, and by, the recipe that sources this file.)
# Argument parsing shared by slurm-render.sh and parallel-render.sh (sourced, not run).
# Sets: project out a b size chunks work tl task wait; the paths made absolute.
farm_usage_common="PROJECT.json -o OUT --frames A-B [--chunk N] [--work DIR] [--timelight PATH]"
die() { echo "$(basename "$0"): $*" >&2; exit 2; }
bad() { echo "$(basename "$0"): $*" >&2; exit 1; }
abspath() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }

task="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/farm-task.sh"
project="" out="" frames="" size=10 work="" tl=${TIMELIGHT:-} wait=0
farm_parse() {
  while [ $# -gt 0 ]; do
    case "$1" in
      -h|--help) farm_help; exit 0 ;;
      -o|--output) [ $# -ge 2 ] || die "$1 needs a path"; out=$2; shift 2 ;;
      --frames) [ $# -ge 2 ] || die "--frames needs a range A-B"; frames=$2; shift 2 ;;
      --chunk) [ $# -ge 2 ] || die "--chunk needs a frame count"; size=$2; shift 2 ;;
      --work) [ $# -ge 2 ] || die "--work needs a folder"; work=$2; shift 2 ;;
      --timelight) [ $# -ge 2 ] || die "--timelight needs the program's path"; tl=$2; shift 2 ;;
      --wait) wait=1; shift ;;
      *) if farm_option "$@"; then shift "$farm_shift"
         elif [ -z "$project" ] && [[ $1 != -* ]]; then project=$1; shift
         else die "unknown argument '$1' (see --help)"; fi ;;
    esac
  done
  [ -n "$project" ] || die "no project given"
  [ -n "$out" ] || die "no output given (-o OUT)"
  [ -n "$frames" ] || die "no --frames A-B given: the farm needs the whole range of output frames"
  [[ $frames =~ ^([0-9]+)-([0-9]+)$ ]] || die "--frames '$frames' is not a range A-B of frame numbers"
  a=${BASH_REMATCH[1]} b=${BASH_REMATCH[2]}
  a=$((10#$a)) b=$((10#$b))
  [ "$a" -le "$b" ] || die "--frames '$frames': A must not be after B"
  [[ $size =~ ^[0-9]+$ ]] && [ "$size" -ge 1 ] || die "--chunk '$size' is not a frame count of at least 1"
  [ -r "$project" ] || bad "\"$project\": cannot be read"
  if [[ $out =~ %0?[0-9]*d ]] || [[ $out == *'#'* ]]; then
    case "${out##*.}" in exr|png|tif|tiff|jpg|jpeg) ;; *) die "\"$out\": a sequence pattern needs an image extension (.exr .png .tif .jpg)" ;; esac
  else
    case "${out##*.}" in
      mp4|mov|mkv) ;;
      png|exr|tif|tiff|jpg|jpeg|hdr) die "\"$out\" is a still image; a farm splits a sequence (out.%04d.exr) or a movie (.mp4 .mov .mkv)" ;;
      *) die "\"$out\": unknown output type (a sequence pattern out.%04d.exr or a movie .mp4 .mov .mkv)" ;;
    esac
  fi
  [ -n "$tl" ] || tl=$(command -v timelight || true)
  [ -n "$tl" ] || die "timelight is not on PATH (give --timelight PATH)"
  tl=$(abspath "$tl")
  [ -x "$tl" ] || bad "\"$tl\" is not an executable"
  project=$(abspath "$project")
  out=$(abspath "$out")
  if [ -z "$work" ]; then
    local name
    name=$(basename "$project" .json)
    work="$(dirname "$out")/farm-$name"
  fi
  work=$(abspath "$work")
  chunks=$(((b - a) / size + 1))
}
# The output's folder and WORK/logs, once every check has passed.
farm_make_dirs() { mkdir -p "$(dirname "$out")" "$work/logs" || bad "could not create $work/logs"; }
