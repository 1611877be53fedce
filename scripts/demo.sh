#!/usr/bin/env bash
# Set up, build and run `timelight demo`: the studio on the demo projects where a display exists
# (once the studio is built), otherwise every demo project rendered into ./demo-out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
exec ./build/timelight demo "$@"
