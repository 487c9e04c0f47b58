#!/usr/bin/env bash
# The main job: install what is missing, build the release preset, then
#  1. the limit-analysis calculator on the paper's cliff (H = 40 m, gamma = 20 kN/m3,
#     phi = 34 deg, vertical; out/bound: JSON, CSV, figures), and
#  2. the default DEM-against-LA comparison on the small cliff (lambda = 400, about 1 900
#     discs; a few minutes): the DEM cliff weathered to five failures against the LA sequence,
#     the report in out/compare (index.html, report.md, report.json, CSVs, figures) and the
#     project's physics gates (exit 1 if one fails).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target demla
./build/release/compare/demla bound --phi-deg 34 --beta-deg 90 --height-m 40 \
  --unit-weight-kN-m3 20 --failures 10 --out out/bound
./build/release/compare/demla compare data/scenes/cliff-uniform-small.toml \
  --gates data/gates/cliff-uniform-small.physics.toml --out out/compare --threads "$(nproc)"
echo "report: $(pwd)/out/compare/index.html"
