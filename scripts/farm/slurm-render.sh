#!/usr/bin/env bash
# Render a timelight project on a Slurm cluster as a job array (docs/farm.md):
#   1. prepare    one job: the project's preparation (full-exposure frames, a light-painting
#                 capture, retime masks) into the project's cache, made once;
#   2. chunks     a job array, one task per chunk of --chunk frames, each `timelight render
#                 --frames A-B --no-prepare` after the preparation succeeded (afterok);
#   3. assemble   one job after every chunk succeeded: checks the sequence, or joins the movie.
# A failed job cancels those that depend on it. PROJECT, its media, its cache, OUT and WORK must
# be on storage every node sees at the same path; so must timelight and this folder.
set -euo pipefail
farm_help() {
  cat <<EOT
usage: slurm-render.sh $farm_usage_common
                       [--sbatch ARG]... [--max-running N] [--wait]

  -o OUT          a sequence pattern (out.%04d.exr, out.####.png) or a movie (.mp4 .mov .mkv)
  --frames A-B    the output frames of the whole job
  --chunk N       frames per array task (default 10)
  --work DIR      logs and movie chunks (default: OUT's folder/farm-PROJECTNAME)
  --timelight P   the program on the nodes (default: timelight on PATH here)
  --sbatch ARG    passed to every sbatch (e.g. --sbatch --partition=render --sbatch --cpus-per-task=8)
  --max-running N at most N chunks at once (the array's %N)
  --wait          wait for the assembly and exit with its status

Prints the three job ids. Logs: WORK/logs/prepare.log, chunk-I.log, assemble.log.
EOT
}
farm_shift=0
max_running=""
sbatch_args=()
farm_option() {
  case "$1" in
    --sbatch) [ $# -ge 2 ] || die "--sbatch needs an argument"; sbatch_args+=("$2"); farm_shift=2 ;;
    --max-running) [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || die "--max-running needs a count"; max_running="%$2"; farm_shift=2 ;;
    *) return 1 ;;
  esac
}
# shellcheck source=farm-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/farm-common.sh"
farm_parse "$@"
command -v sbatch > /dev/null || bad "sbatch is not on PATH (Debian: apt-get install slurm-client)"
farm_make_dirs

name=$(basename "$project" .json)
wrap() { printf '%q ' "$@"; }
common=(--parsable --kill-on-invalid-dep=yes --export=ALL,TIMELIGHT="$tl" "${sbatch_args[@]}")

prep=$(sbatch "${common[@]}" --job-name="tl-prepare-$name" --output="$work/logs/prepare.log" \
         --wrap="$(wrap bash "$task" prepare "$project" "$work" "$a")")
prep=${prep%%;*}
array=$(sbatch "${common[@]}" --job-name="tl-chunks-$name" --dependency="afterok:$prep" \
          --array="0-$((chunks - 1))$max_running" --output="$work/logs/chunk-%a.log" \
          --wrap="$(wrap bash "$task" chunk-of "$project" "$work" "$out" "$a" "$b" "$size")")
array=${array%%;*}
echo "slurm-render: prepare job $prep; chunk array $array (frames $a-$b in $chunks tasks of $size)"
assemble_cmd=(sbatch "${common[@]}" --job-name="tl-assemble-$name" --dependency="afterok:$array"
              --output="$work/logs/assemble.log"
              --wrap="$(wrap bash "$task" assemble "$project" "$work" "$out" "$a" "$b" "$size")")
if [ "$wait" -eq 0 ]; then
  assemble=$("${assemble_cmd[@]}")
  echo "slurm-render: assemble job ${assemble%%;*} writes $out (logs in $work/logs)"
  exit 0
fi
assemble=$("${assemble_cmd[@]}")
assemble=${assemble%%;*}
echo "slurm-render: assemble job $assemble writes $out; waiting"
# The job's final state from slurmctld, polled each second (sbatch --wait polls slowly, and
# reports 0 for a job cancelled because a job it depends on failed).
state=""
while :; do
  info=$(scontrol -o show job "$assemble" 2> /dev/null || true)
  state=$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$info")
  case "$state" in
    PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|RESIZING) ;;
    "") [ -z "$info" ] || { state=UNKNOWN; break; } ;;
    *) break ;;
  esac
  if [ -z "$info" ]; then
    # Forgotten by slurmctld (MinJobAge): the assembly's log says whether it completed.
    grep -q '^farm-task: \(joined\|.* holds all\)' "$work/logs/assemble.log" 2> /dev/null && state=COMPLETED || state=UNKNOWN
    break
  fi
  sleep 1
done
echo "slurm-render: assemble job $assemble: $state"
if [ "$state" != COMPLETED ]; then
  for log in "$work/logs/prepare.log" "$work/logs"/chunk-*.log "$work/logs/assemble.log"; do
    if [ -f "$log" ] && grep -q 'timelight:\|farm-task:.*\(missing\|must\|cannot\|not\)' "$log"; then
      echo "--- $log"
      tail -5 "$log"
    fi
  done
  bad "the render did not complete (logs in $work/logs)"
fi
echo "slurm-render: wrote $out"
