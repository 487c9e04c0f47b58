#!/usr/bin/env bash
# The main job: install what is missing, build the release preset and run the default
# comparison of the paper's cliff (H = 40 m, gamma = 20 kN/m3, phi = 34 deg, vertical).
# Results go to out/ (JSON, CSV, figures).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target demla
./build/release/compare/demla bound --phi-deg 34 --beta-deg 90 --height-m 40 \
  --unit-weight-kN-m3 20 --failures 10 --out out/bound
