#!/usr/bin/env bash
# Render a timelight project on a shell farm: GNU parallel runs the chunks over ssh hosts
# (docs/farm.md). The same three steps as slurm-render.sh: the preparation once (here, on this
# machine), then one `timelight render --frames A-B --no-prepare` per chunk spread over the hosts,
# then the assembly here. Every host sees PROJECT, its media and cache, OUT, WORK, timelight and
# this folder at the same paths (a shared filesystem), and takes ssh without a password.
set -euo pipefail
farm_help() {
  cat <<EOT
usage: parallel-render.sh $farm_usage_common
                          (-S HOSTS | --sshloginfile FILE) [--jobs N]

  -S HOSTS            hosts, comma-separated, as GNU parallel takes them (N/host for N jobs there;
                      ':' is this machine)
  --sshloginfile FILE one host a line
  --jobs N            chunks at once on each host (default 1: timelight uses every core itself)
  (the other options as slurm-render.sh --help says)

A failed chunk stops the render (no new chunks start) and exits 1. Logs: WORK/logs/.
EOT
}
farm_shift=0
hosts=() jobs=1
farm_option() {
  case "$1" in
    -S|--sshlogin) [ $# -ge 2 ] || die "$1 needs hosts"; hosts+=(-S "$2"); farm_shift=2 ;;
    --sshloginfile) [ $# -ge 2 ] || die "--sshloginfile needs a file"; hosts+=(--sshloginfile "$2"); farm_shift=2 ;;
    --jobs) [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || die "--jobs needs a count"; jobs=$2; farm_shift=2 ;;
    *) return 1 ;;
  esac
}
# shellcheck source=farm-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/farm-common.sh"
farm_parse "$@"
[ ${#hosts[@]} -gt 0 ] || die "no hosts given (-S host1,host2 or --sshloginfile FILE; ':' is this machine)"
command -v parallel > /dev/null || bad "GNU parallel is not on PATH (Debian: apt-get install parallel)"
farm_make_dirs
export TIMELIGHT=$tl

echo "parallel-render: preparing $project"
bash "$task" prepare "$project" "$work" "$a" > "$work/logs/prepare.log" 2>&1 \
  || { tail -5 "$work/logs/prepare.log" >&2; bad "the preparation failed (log: $work/logs/prepare.log)"; }
echo "parallel-render: frames $a-$b in $chunks chunks of $size"
seq 0 $((chunks - 1)) | parallel --will-cite "${hosts[@]}" --jobs "$jobs" --env TIMELIGHT --halt now,fail=1 \
  --joblog "$work/logs/parallel.log" \
  "bash $(printf '%q' "$task") chunk-of $(printf '%q ' "$project" "$work" "$out" "$a" "$b" "$size") {} > $(printf '%q' "$work/logs")/chunk-{}.log 2>&1" \
  || bad "a chunk failed (logs: $work/logs/chunk-*.log, $work/logs/parallel.log)"
bash "$task" assemble "$project" "$work" "$out" "$a" "$b" "$size" 2>&1 | tee "$work/logs/assemble.log"
[ "${PIPESTATUS[0]}" -eq 0 ] || bad "the assembly failed (log: $work/logs/assemble.log)"
echo "parallel-render: wrote $out"
