#!/usr/bin/env bash
# The whole test suite: set up, build (Release), run every test through ctest, then build the
# tests of core/ and the CPU solvers with AddressSanitizer + UndefinedBehaviorSanitizer and run them.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
jobs=$(nproc)
export CCACHE_BASEDIR="$PWD"
export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"

echo "== tests (Release) =="
(cd build && ctest -j "$jobs" --output-on-failure --timeout 600 -LE app)

# The studio's tests need a display: a virtual one (Xvfb) started for them alone. Their
# screenshots land in build/test-artifacts/.
echo "== tests (studio, under Xvfb) =="
(cd build && xvfb-run -a -s "-screen 0 1920x1080x24" ctest --output-on-failure --timeout 600 -L app)

echo "== tests (AddressSanitizer + UndefinedBehaviorSanitizer: core, solvers) =="
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTL_SANITIZE=ON -DTL_CORE_ONLY=ON > build-asan.log 2>&1 \
  || { cat build-asan.log; exit 1; }
rm -f build-asan.log
cmake --build build-asan -j "$jobs"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
   LSAN_OPTIONS=suppressions="$PWD/../tests/sanitizers/lsan.supp" \
   ctest -j "$jobs" --output-on-failure --timeout 900)
