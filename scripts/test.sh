#!/usr/bin/env bash
# Install what is missing, configure the CI preset (release, warnings as errors), build
# everything and run the whole test suite. This is what .ci/run calls.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci
