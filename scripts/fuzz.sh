#!/usr/bin/env bash
# Fuzz timelight's readers with libFuzzer (docs/building.md, "Fuzzing").
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#
# Configures and builds the clang fuzz build in build-fuzz/ (TL_BUILD_FUZZ: libFuzzer, ASan,
# UBSan), then runs each target (all by default), one after the other, for SECONDS each (default
# 600) on its seeds (tests/fuzz/seeds/TARGET), the inputs that once failed (tests/corpus/TARGET)
# and the corpus it grew on earlier runs (build-fuzz/corpus/TARGET, kept between runs). An input
# that makes a target fail (a crash, a sanitizer report, a broken promise, a timeout, memory
# exhausted) is copied into tests/corpus/TARGET, where the test suite replays it once it is fixed.
# Each target's line (seconds run, inputs executed, corpus size, finding) is appended to
# build-fuzz/fuzz-results.txt; its libFuzzer log is build-fuzz/logs/TARGET.log. Exit status 1
# when any target failed. TL_FUZZ_BUILD=0 runs the programs build-fuzz/ holds without building.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
[ $# -gt 0 ] && shift
all=(sequence_pattern image_reader video_reader mix_project shutter_project motionblur_project lightpaint_project
     retime_project)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  [ -d "tests/fuzz/seeds/$t" ] || { echo "fuzz: no target '$t' (targets: ${all[*]})" >&2; exit 2; }
done
command -v clang++ > /dev/null || { echo "fuzz: clang is needed (scripts/setup.sh installs it)" >&2; exit 1; }

if [ "${TL_FUZZ_BUILD:-1}" != 0 ]; then
  export CCACHE_BASEDIR="$PWD"
  export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DTL_BUILD_FUZZ=ON > build-fuzz.log 2>&1 || { cat build-fuzz.log; exit 1; }
  rm -f build-fuzz.log
  cmake --build build-fuzz -j "${TL_FUZZ_BUILD_JOBS:-$(nproc)}" --target "${targets[@]/#/fuzz_}"
fi

# The project targets' dictionary: every key a mode's field list names, and JSON's tokens.
dict=build-fuzz/project.dict
{
  printf '"{"\n"}"\n"["\n"]"\n":"\n","\n"null"\n"true"\n"false"\n"-1"\n"1e308"\n"0.5"\n'
  printf '"\\"timelight\\": 1"\n"\\"mode\\""\n'
  grep -rhoE '\.(field|required|choice)\("[a-z0-9_]+"' src | sed -E 's/.*\("([a-z0-9_]+)"/"\\"\1\\""/' | sort -u
  grep -rhoE '\{"[a-z0-9_]+", [A-Z][A-Za-z]+::[A-Za-z]+\}' src | sed -E 's/\{"([a-z0-9_]+)".*/"\\"\1\\""/' | sort -u
} > "$dict"

export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp"
mkdir -p build-fuzz/logs
failed=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t
  artifacts=build-fuzz/artifacts/$t
  mkdir -p "$corpus" "$artifacts"
  dirs=("$corpus" "tests/fuzz/seeds/$t")
  [ -d "tests/corpus/$t" ] && dirs+=("tests/corpus/$t")
  extra=()
  [[ $t == *_project ]] && extra+=("-dict=$dict")
  echo "== fuzz $t for ${seconds}s"
  start=$(date +%s)
  rc=0
  "build-fuzz/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "${extra[@]}" "${dirs[@]}" > "build-fuzz/logs/$t.log" 2>&1 || rc=$?
  elapsed=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "build-fuzz/logs/$t.log" | tail -1)
  finding=none
  if [ "$rc" -ne 0 ]; then
    failed=1
    mkdir -p "tests/corpus/$t"
    found=()
    for f in "$artifacts"/*; do
      [ -f "$f" ] || continue
      cp "$f" "tests/corpus/$t/"
      found+=("tests/corpus/$t/$(basename "$f")")
      rm -f "$f"
    done
    finding="exit $rc: ${found[*]:-no input saved} ($(grep -m1 -E 'ERROR:|runtime error|fuzz:|deadly signal' "build-fuzz/logs/$t.log" | cut -c1-160))"
  fi
  line="$(date -u +%FT%TZ) $t ${elapsed}s execs=${execs:-?} corpus=$(ls "$corpus" | wc -l) finding=$finding"
  echo "$line"
  echo "$line" >> build-fuzz/fuzz-results.txt
done
exit "$failed"
