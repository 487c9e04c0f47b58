"""demla from Python: the log-spiral limit analysis of a cliff, the bonded DEM, and the
experiments that compare them (the cliff under weathering, the biaxial test, the DEM-vs-LA
comparison), with the same inputs, results and messages as the ``demla`` command line.

    import demla
    r = demla.bound(phi_deg=34, beta_deg=90, failures=3)
    print(r.failures[0].c_over_gammaH, r.failures[0].L_over_H)

Results are Records (demla.record.Record): the JSON the command line writes (bound.json,
cliff.json, biaxial.json, report.json), with attribute access and the JSON's names and units.
Input that cannot be used raises demla.InputError (a ValueError) with ``key`` naming the
keyword or scene key; numerical trouble raises RuntimeError. The long runs take ``progress``,
a callable given a dict (or a line of text, for compare) while they go, and stop cleanly on
Ctrl-C (KeyboardInterrupt, their files written, resumable where the command line's are).
Every call releases the GIL while it computes, so threads run charts or bounds in parallel.
Reference: docs/guide/python.md.
"""
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from . import _build

# The C++ side looks for the data (the calibration a cliff file's calibration = "auto" reads)
# beside the running program, which is python3 here: it is told this build's or installation's.
if not os.environ.get("DEMLA_DATA_DIR") and Path(_build.DATA, "calibration", "demla.txt").is_file():
    os.environ["DEMLA_DATA_DIR"] = _build.DATA

from . import _core
from .errors import InputError
from .record import Record, from_text, load
from .runfile import RunFile, open_run
from . import compare  # noqa: F401  (demla.compare.run, demla.compare.load)
from . import ensemble  # noqa: F401

__version__ = _build.VERSION
__all__ = ["bound", "factor_of_safety", "critical_height", "chart", "Chart", "run_scene", "write_scene", "cliff",
           "biaxial", "compare", "ensemble", "RunFile", "open_run", "Record", "load", "InputError", "data_dir",
           "shipped", "executable"]


def data_dir():
    """The project's data folder (scenes, gates, calibration): DEMLA_DATA_DIR when set, else
    this build's or installation's."""
    env = os.environ.get("DEMLA_DATA_DIR")
    if env:
        return Path(env)
    return Path(_core.data_dir() or _build.DATA)


def executable():
    """The ``demla`` program the ensembles' jobs run: DEMLA_EXE when set, else this build's or
    installation's."""
    return os.environ.get("DEMLA_EXE") or _build.EXE


def shipped(name, folder="scenes", key="scene"):
    """A file given by path, or the name of one demla ships (``"cliff-uniform-small"`` is
    data/scenes/cliff-uniform-small.toml), as the command line resolves it; InputError naming
    ``key`` when there is neither."""
    p = Path(name)
    if p.exists():
        return p
    for cand in (data_dir() / folder / p.name, data_dir() / folder / (p.name + ".toml")):
        if cand.is_file():
            return cand
    raise InputError(f"no such file '{name}' (nor a file demla ships in {folder}/)", key)


# ---- The limit analysis ----------------------------------------------------------------------

def bound(phi_deg=34.0, beta_deg=90.0, *, failures=None, kh=0.0, height_m=None, unit_weight_kN_m3=None):
    """The critical cohesion of a straight slope and its successive failures under uniform
    weathering with strong erosion (``demla bound``): the log-spiral upper bound.

    phi_deg in [0, 90), beta_deg (the face) in (phi - atan(kh), 90], failures in [1, 1000]
    (default 1), kh the pseudo-static seismic coefficient in [0, 1). With height_m and
    unit_weight_kN_m3 the record gives lengths in m and cohesions in kPa too.
    Returns the record of bound.json: ``failures`` (one per failure: c_over_gammaH,
    L_over_H, the spiral's geometry in units of H, ...), ``stop_reason``, ``evaluations``,
    ``wall_time_s``."""
    return from_text(_core.bound(float(phi_deg), float(beta_deg), float(kh), None, _opt(height_m),
                                 _opt(unit_weight_kN_m3), failures, "cohesion"))


def factor_of_safety(cohesion_kPa, height_m, unit_weight_kN_m3, phi_deg=34.0, beta_deg=90.0, *, kh=0.0, failures=None):
    """The factor of safety F of a slope of cohesion c (strength reduction: c / F and
    tan(phi) / F just critical), ``demla bound --cohesion-kPa C --height-m H``. Returns the
    record: ``factor_of_safety`` (F) and ``factor_of_safety_details`` (cohesions in kPa), and
    the weathering's first failure (``failures``)."""
    return from_text(_core.bound(float(phi_deg), float(beta_deg), float(kh), float(cohesion_kPa), float(height_m),
                                 float(unit_weight_kN_m3), failures, "factor"))


def critical_height(cohesion_kPa, unit_weight_kN_m3, phi_deg=34.0, beta_deg=90.0, *, kh=0.0, failures=None):
    """The critical height H_cr = c / (gamma N) of a slope, ``demla bound --solve height``.
    Returns the record: ``critical_height_m`` and ``critical_height_details``, and the
    weathering sequence at H_cr (``failures``)."""
    return from_text(_core.bound(float(phi_deg), float(beta_deg), float(kh), float(cohesion_kPa), None,
                                 float(unit_weight_kN_m3), failures, "height"))


class Chart:
    """A stability chart: ``gammaH_over_c[i, j]`` at ``phi_deg[i]``, ``beta_deg[j]`` (NaN where
    the face needs no cohesion or none holds it), ``L_over_H`` likewise, and ``record``, the
    chart.json of ``demla bound --chart``."""

    def __init__(self, record):
        self.record = record
        self.phi_deg = np.asarray(record.phi_deg, dtype=float)
        self.beta_deg = np.asarray(record.beta_deg, dtype=float)
        shape = (len(self.phi_deg), len(self.beta_deg))
        self.gammaH_over_c = np.full(shape, math.nan)
        self.L_over_H = np.full(shape, math.nan)
        for k, p in enumerate(record.to_dict()["points"]):
            i, j = divmod(k, shape[1])
            g = p.get("gammaH_over_c")
            if g is not None:
                self.gammaH_over_c[i, j] = g
            if p.get("L_over_H") is not None:
                self.L_over_H[i, j] = p["L_over_H"]


def chart(phi_deg, beta_deg, *, kh=0.0, threads=0):
    """gamma H / c over a grid of friction angles and face angles (Chen's chart),
    ``demla bound --chart``: phi_deg and beta_deg are sequences (or single numbers) of
    degrees; threads 0 = every core. Returns a Chart."""
    phis = [float(v) for v in np.atleast_1d(phi_deg)]
    betas = [float(v) for v in np.atleast_1d(beta_deg)]
    return Chart(from_text(_core.chart(phis, betas, float(kh), int(threads))))


def _opt(v):
    return None if v is None else float(v)


# ---- DEM -------------------------------------------------------------------------------------

def write_scene(scene, path):
    """Writes a scene given as a dict of its tables (the keys of data/scenes/README.md) as a
    TOML scene file; returns its path."""
    from .toml import dumps

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(scene), encoding="utf-8")
    return path


def run_scene(scene, out=None, *, steps=None, threads=None, restart=None, force=False, progress=None,
              progress_every_s=10.0):
    """Runs a DEM scene (``demla dem run``): a scene file's path, or a dict of its tables
    (written as OUT/<name>.toml first, name the dict's ``name`` or "scene"). Writes
    OUT/<name>.h5 (read it with RunFile) and its .xmf (ParaView); OUT defaults to
    out/<scene stem>. steps: run that many steps (a scene without stages); restart: continue
    from a run or checkpoint file; force: overwrite an earlier run. progress(dict) is called
    at most every progress_every_s s within a stage ("kind": "progress": stage, label,
    kinetic_energy_J, unbalanced_force_ratio, fraction, eta_s, step, ...) and at each stage's
    end ("kind": "stage_end": name, status, reason). Returns a Record: outcome, status,
    message, run_file, xdmf_file, snapshots, checkpoints, step, time_s, stages, warnings."""
    if isinstance(scene, dict):
        name = scene.get("name", "scene")
        folder = Path(out) if out is not None else Path("out") / name
        scene = write_scene(scene, folder / f"{name}.toml")
        if out is None:
            out = folder
    else:
        scene = shipped(scene)
    r = Record(_core.run_scene(Path(scene), "" if out is None else str(out), steps, threads,
                               str(restart) if restart else "", bool(force), progress, float(progress_every_s)))
    if r.outcome == "failed":
        raise RuntimeError(f"{scene}: run stopped at step {r.step}: {r.message} (the run so far is in {r.run_file})")
    return r


# ---- Experiments -----------------------------------------------------------------------------

def cliff(scene="cliff-uniform-small", out=None, *, lambda_=None, failures=None, threads=None, set=(), erosion=None,
          force=False, resume=False, progress=None, progress_every_s=10.0):
    """The DEM cliff of Utili & Nova (2008), figure 20 (``demla cliff``): a cliff file (or the
    name of a shipped one) prepared by its stages, then weathered uniformly to ``failures``
    failures (default: the file's; 0: the preparation only). lambda_ overrides cliff.lambda;
    set: "KEY=VALUE" overrides of the file's keys; erosion "strong" or "none"; resume:
    continue the run in OUT from its last checkpoint. Files in OUT (default out/<stem>):
    cliff.json, the run files. progress(dict): the preparation's progress and stage ends (as
    run_scene), each weathering trial ("kind": "trial": failure, c_over_gammaH, stood) and
    each onset and rest ("kind": "onset" / "rest"). Returns cliff.json's Record, with the
    limit-analysis sequence of the same cliff (``limit_analysis``). No figures (the command
    line draws them)."""
    scene = shipped(scene)
    if isinstance(set, str):
        set = [set]
    text = _core.cliff(scene, "" if out is None else str(out), _opt(lambda_), failures, threads, list(set),
                       erosion, bool(force), bool(resume), progress, float(progress_every_s))
    return from_text(text)


def biaxial(scene=None, *, tan_phi_mu=0.0, c_mu_N_per_m=None, p_kPa=100.0, rate_per_s=0.1, seed=1, side_m=0.2, ed_max=0.1,
            threads=1):
    """A biaxial test (``demla biaxial``): a staged biaxial scene file, or the paper's preset
    specimen with these micro parameters (tan_phi_mu, c_mu_N_per_m: bonded DF contacts when
    given, p_kPa the confining pressure, rate_per_s the axial strain rate, the box's side in
    m, ed_max the axial strain at the end), the defaults of ``demla biaxial``. Returns biaxial.json's Record (peak and residual strengths, the quasi-static check,
    the series summary)."""
    scene = "" if scene is None else str(shipped(scene))
    return from_text(_core.biaxial(scene, float(tan_phi_mu), _opt(c_mu_N_per_m), float(p_kPa), float(rate_per_s), int(seed), float(side_m),
                                   float(ed_max), int(threads)))
