#!/usr/bin/env bash
# Install what is missing (chromium too: the report's headless-browser test), configure the CI
# preset (release, warnings as errors), build everything and run the whole test suite. This
# is what .ci/run calls. DEMLA_REQUIRE_BROWSER=1: the browser test fails instead of skipping
# when chromium cannot be run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh chromium
export DEMLA_REQUIRE_BROWSER=1
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci
