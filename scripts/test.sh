#!/usr/bin/env bash
# Install what is missing (chromium too: the report's headless-browser test; the Python
# module's packages), configure the CI
# preset (release, warnings as errors), build everything and run the whole test suite. This
# is what .ci/run calls. DEMLA_REQUIRE_BROWSER=1: the browser test fails instead of skipping
# when chromium cannot be run.
set -euo pipefail
cd "$(dirname "$0")/.."
# The Python module and its tests (pybind11, NumPy, h5py, pandas, matplotlib, pytest, the
# notebooks' nbconvert and kernel, Dask's distributed) and a one-node Slurm (the ensembles test).
bash scripts/deps.sh chromium pybind11-dev python3-dev python3-numpy python3-h5py python3-pandas python3-matplotlib \
  python3-pytest jupyter-nbconvert python3-ipykernel python3-distributed slurm-wlm munge
export DEMLA_REQUIRE_BROWSER=1
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci
