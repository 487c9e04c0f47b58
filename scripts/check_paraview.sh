#!/usr/bin/env bash
# Opens demla's XDMF output in ParaView and checks what it sees against the HDF5 files.
#   bash scripts/check_paraview.sh [BUILD_DIR]     (from the repository root; default build/release)
# Installs the Debian packages paraview, python3-paraview and xvfb if missing (large: about
# 1 GB; this is why it is a separate check and not part of the test suite). Writes three
# runs - a settling bed with its contact network, the staged settle-bond scene (its right wall
# withdraws) (demla dem run) and a run whose discs are removed between snapshots (the test
# Output.XdmfFollowsParticleRemoval) - and runs, under its own Xvfb server:
#   scripts/paraview_check.py on their .xmf files: ParaView's time steps, disc counts,
#     positions, radii, ids, contact counts and wall segments equal the HDF5 contents;
#   scripts/paraview_check_view.py on the staged run: the picture scripts/paraview_view.py
#     draws (PNG, and its .pvsm state re-rendered) holds the discs as circles where and as
#     large as the file says, and the walls as lines (pictures in out/check_paraview/view).
# Exit 0 when both pass.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build/release}"
say() { echo "check_paraview: $*" >&2; }

bash scripts/deps.sh
if ! command -v pvpython >/dev/null 2>&1 || ! command -v Xvfb >/dev/null 2>&1; then
  say "pvpython or Xvfb not found: installing the Debian packages paraview python3-paraview xvfb"
  bash scripts/deps.sh paraview python3-paraview xvfb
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
"$build_dir/compare/demla" dem run data/scenes/staged_settle_bond.toml --out "$out/staged" >/dev/null 2>&1
"$build_dir/tests/dem/demla_dem_io_tests" --gtest_filter=Output.XdmfFollowsParticleRemoval >/dev/null

# One Xvfb server of our own for every pvpython below (xvfb-run per call now and then failed
# to connect: "bad X server connection"); -displayfd reports its display once it listens.
display_file=$(mktemp)
Xvfb -displayfd 3 -screen 0 2048x2048x24 -nolisten tcp 3>"$display_file" >/dev/null 2>&1 &
xvfb_pid=$!
trap 'kill "$xvfb_pid" 2>/dev/null || true; rm -f "$display_file"' EXIT
for _ in $(seq 100); do [ -s "$display_file" ] && break; sleep 0.1; done
[ -s "$display_file" ] || { say "Xvfb did not start"; exit 1; }
export DISPLAY=":$(cat "$display_file")"

# pvpython, again (twice at most) if it aborts: on a loaded machine ParaView 5.11 now and then
# fails to connect to Xvfb ("bad X server connection", SIGABRT); said on stderr.
pv() {
  local attempt rc=0
  for attempt in 1 2 3; do
    rc=0
    pvpython "$@" 2>"$out/pvpython.err" || rc=$?
    [ "$rc" -ne 134 ] && return "$rc"
    say "pvpython aborted ($(grep -o 'bad X server connection' "$out/pvpython.err" | head -1)), attempt $attempt of 3"
  done
  return "$rc"
}

echo "ParaView: $(pvpython --version 2>/dev/null | head -1)"
status=0
pv scripts/paraview_check.py "$out/settling_bed/settling_bed.xmf" "$out/staged/staged_settle_bond.xmf" \
  "$build_dir/test_scratch/output/xdmf_removal/removal.xmf" || status=1
pv scripts/paraview_check_view.py "$out/staged/staged_settle_bond.xmf" "$out/view" || status=1
exit "$status"
