"""The examples and notebooks run as a newcomer runs them (each in a fresh folder), so they
never rot: every script exits 0 and writes its figure; every notebook executes."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = {"01_stability_chart.py": "stability_chart.png", "02_staged_scene.py": "staged_scene.png",
           "03_figure24.py": "figure24.png", "04_calibration_fit.py": "calibration_fit.png",
           "05_dask_ladder.py": None}


def env():
    e = dict(os.environ)
    e["MPLBACKEND"] = "Agg"
    return e


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(SCRIPTS)


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_an_example_script_runs(tmp_path, script):
    p = subprocess.run([sys.executable, str(EXAMPLES / script)], cwd=tmp_path, env=env(), capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    if SCRIPTS[script]:
        assert (tmp_path / SCRIPTS[script]).stat().st_size > 1000


@pytest.mark.parametrize("notebook", sorted(p.name for p in EXAMPLES.glob("*.ipynb")))
def test_a_notebook_executes(tmp_path, notebook):
    # A copy in the fresh folder: nbconvert runs a notebook in the notebook's own folder.
    import shutil

    shutil.copy(EXAMPLES / notebook, tmp_path / notebook)
    p = subprocess.run(["jupyter-nbconvert", "--to", "notebook", "--execute", "--output", "executed.ipynb",
                        "--ExecutePreprocessor.timeout=300", notebook],
                       cwd=tmp_path, env=env(), capture_output=True, text=True, timeout=400)
    assert p.returncode == 0, p.stdout + p.stderr
    assert (tmp_path / "executed.ipynb").stat().st_size > (tmp_path / notebook).stat().st_size
