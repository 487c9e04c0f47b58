#!/usr/bin/env bash
# Opens demla's XDMF output in ParaView and checks what it sees against the HDF5 files.
#   bash scripts/check_paraview.sh [BUILD_DIR]     (from the repository root; default build/release)
# Installs the Debian packages paraview and python3-paraview if pvpython is missing (large:
# about 1 GB; this is why it is a separate check and not part of the test suite). Writes two
# runs - a settling bed with its contact network (demla dem run) and a run whose discs are
# removed between snapshots (the test Output.XdmfFollowsParticleRemoval) - and runs
# scripts/paraview_check.py on their .xmf files: exit 0 when ParaView's time steps, disc
# counts, positions, radii, ids and contact counts equal the HDF5 contents.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build/release}"
say() { echo "check_paraview: $*" >&2; }

bash scripts/deps.sh
if ! command -v pvpython >/dev/null 2>&1; then
  say "pvpython not found: installing the Debian packages paraview python3-paraview"
  bash scripts/deps.sh paraview python3-paraview
fi
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  if [ "$build_dir" = build/release ]; then cmake --preset release >/dev/null
  else cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null; fi
fi
say "building demla and demla_dem_io_tests in $build_dir"
cmake --build "$build_dir" -j2 --target demla demla_dem_io_tests >/dev/null

out=out/check_paraview
rm -rf "$out"
"$build_dir/compare/demla" dem run data/scenes/settling_bed.toml --out "$out/settling_bed" >/dev/null
"$build_dir/tests/dem/demla_dem_io_tests" --gtest_filter=Output.XdmfFollowsParticleRemoval >/dev/null
echo "ParaView: $(pvpython --version 2>/dev/null | head -1)"
pvpython scripts/paraview_check.py "$out/settling_bed/settling_bed.xmf" \
  "$build_dir/test_scratch/output/xdmf_removal/removal.xmf"
