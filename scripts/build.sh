#!/usr/bin/env bash
# Configure and build timelight (Release, warnings on) into build/. Extra arguments go to CMake's
# configure step, e.g. scripts/build.sh -DTL_BUILD_BENCH=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
# ccache: paths under the checkout count as relative, so another clone of the project (CI's)
# reuses the cache; precompiled headers need the sloppiness settings to be cacheable.
export CCACHE_BASEDIR="$PWD"
export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j "$jobs"
rm -f build.log
