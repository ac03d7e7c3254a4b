#!/usr/bin/env bash
# README command 2 (and .ci/run): install the dependencies, build, run the test suite.
# Long validation runs (ctest label `long`) are left out; run them with
#   ctest --test-dir build -L long
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
ctest --test-dir build -LE long -j"$(nproc)" --output-on-failure
