"""The DEM cliff against limit analysis (``demla compare``): run a comparison, or load one."""
from pathlib import Path

from . import _core, _build
from .record import Record, load as _load_json
from .errors import InputError


def run(scene="cliff-uniform-small", out="out/compare", *, cache=None, lambda_=None, failures=None, threads=1, set=(),
        gates=(), figures=True, ladder=False, ladder_lambdas=(), ladder_seeds=1, ladder_settings=True, packings=1,
        tension_over_cohesion=0.0, calibration=None, workers=1, emit_jobs=None, progress=None):
    """Runs a comparison into the report folder ``out`` (index.html, report.json, report.md,
    figures), its DEM runs as ``demla cliff`` jobs cached in ``cache`` (default OUT/runs: a
    second run reruns nothing). packings: that many packings (the file's seed, then the next)
    judged together, the report's ``verdicts`` (per DEM failure, quantity and reference: the
    mean, its 95 % interval and agrees / disagrees / unresolved; ``demla compare --packings``).
    tension_over_cohesion: the DEM's T / c (``demla tension``), for the LA reference whose cracks
    form against a tension cut-off (``--tension-over-cohesion``; 0: none; "calibration": the T / c
    law of the calibration the runs are judged with). calibration: judge the runs with this
    calibration file or shipped name (``"demla-fine"``, the fine sweep's; ``--calibration``):
    the LA at its phi of the runs' tan(phi_mu), the DEM's c through its c per c_mu, its bands.
    ladder: error against run time over lambdas (ladder_lambdas,
    default 400 200 133 100 66.7) and ladder_seeds packings each; workers: runs at once;
    emit_jobs=DIR: only write the DEM runs as a job list (jobs.txt, slurm_array.sh) and return
    {"emitted": N, "cache": ...}; gates: gate files evaluated on the report. progress(line):
    each progress line. Returns report.json's Record, with ``gates_evaluated``: a list of
    {passed, message}."""
    from . import shipped, executable

    scene = shipped(scene)
    judge = ""
    if calibration:
        p = Path(calibration)
        judge = str(p if p.exists() else shipped(calibration + ("" if str(calibration).endswith(".txt") else ".txt"),
                                                 "calibration", "calibration"))
    t_over_c = float("nan") if tension_over_cohesion == "calibration" else float(tension_over_cohesion)
    if isinstance(set, str):
        set = [set]
    text = _core.compare(scene, Path(out), str(cache) if cache else "", None if lambda_ is None else float(lambda_),
                         failures, int(threads), list(set), [shipped(g, "gates", "gates") for g in gates], bool(figures),
                         bool(ladder), [float(v) for v in ladder_lambdas], int(ladder_seeds), bool(ladder_settings),
                         int(packings), t_over_c, judge, int(workers), str(emit_jobs) if emit_jobs else "", executable(), _build.VERSION, progress)
    import json

    j = json.loads(text)
    if "emitted" in j:
        return Record(j)
    report = dict(j["report"])
    report["gates_evaluated"] = j["gates"]
    return Record(report)


def load(report_dir):
    """An existing comparison: its report.json as a Record (a folder, or the file itself)."""
    p = Path(report_dir)
    if p.is_dir():
        p = p / "report.json"
    if not p.is_file():
        raise InputError(f"no report.json in {report_dir}", "report_dir")
    return _load_json(p)
