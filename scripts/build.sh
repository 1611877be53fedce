#!/usr/bin/env bash
# Configure and build timelight (Release, warnings on) into build/. Extra arguments go to CMake's
# configure step, e.g. scripts/build.sh -DTL_BUILD_BENCH=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j "$jobs"
rm -f build.log
