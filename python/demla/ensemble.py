"""Ensembles: each experiment as a pure, picklable ``run(params) -> result`` (params a dict of
the keyword arguments of demla.cliff, demla.biaxial, demla.bound, demla.compare.run; result
the record as plain dicts), and the job lists `demla compare --ladder` and `demla calibrate`
write, run on any executor: a ``distributed.Client``, a ``concurrent.futures`` pool, or Slurm
(their slurm_array.sh). A job is done when its result file exists, so any mix of routes
collects the same files.

    jobs = demla.ensemble.ladder_jobs("cliff-uniform-small", "out/ladder", ladder_lambdas=[400], ladder_seeds=2)
    client.gather(client.map(demla.ensemble.run_job, jobs))      # a Dask cluster
    report = demla.ensemble.ladder_report("cliff-uniform-small", "out/ladder", ladder_lambdas=[400], ladder_seeds=2)
"""
import os
import shlex
import subprocess
import tempfile
from pathlib import Path


def run_cliff(params):
    """demla.cliff(**params).to_dict()."""
    import demla

    return demla.cliff(**params).to_dict()


def run_biaxial(params):
    """demla.biaxial(**params).to_dict()."""
    import demla

    return demla.biaxial(**params).to_dict()


def run_bound(params):
    """demla.bound(**params).to_dict()."""
    import demla

    return demla.bound(**params).to_dict()


def run_compare(params):
    """demla.compare.run(**params).to_dict()."""
    import demla

    return demla.compare.run(**params).to_dict()


def read_jobs(folder):
    """The jobs of a job list (FOLDER/jobs.txt, as --emit-jobs writes it): a list of dicts
    {"result_file": path, "argv": [program, args...]}, in order."""
    jobs = []
    with open(Path(folder) / "jobs.txt", encoding="utf-8") as f:
        for line in f:
            words = shlex.split(line)
            if not words:
                continue
            # test -e RESULT || PROGRAM ARGS...
            if len(words) < 5 or words[:2] != ["test", "-e"] or words[3] != "||":
                raise ValueError(f"{folder}/jobs.txt: not a job line: {line.strip()}")
            jobs.append({"result_file": words[2], "argv": words[4:]})
    return jobs


def cliff_params(argv):
    """The demla.cliff keyword arguments of a ``demla cliff`` job's argv (the options the
    compare ladder's jobs use); ValueError for one it does not know."""
    args = list(argv[1:])
    while args and args[0] == "--quiet":
        args.pop(0)
    if not args or args[0] != "cliff":
        raise ValueError(f"not a demla cliff job: {' '.join(argv)}")
    args.pop(0)
    p = {"set": []}
    takes = {"--out": "out", "--threads": "threads", "--lambda": "lambda_", "--failures": "failures",
             "--erosion": "erosion", "--set": "set"}
    flags = {"--resume": ("resume", True), "--force": ("force", True)}
    ignored = {"--json", "--no-figures"}  # what the command prints and draws, not what it computes
    while args:
        a = args.pop(0)
        if a in takes:
            key, v = takes[a], args.pop(0)
            if key == "set":
                p["set"].append(v)
            elif key in ("threads", "failures"):
                p[key] = int(v)
            elif key == "lambda_":
                p[key] = float(v)
            else:
                p[key] = v
        elif a in flags:
            p[flags[a][0]] = flags[a][1]
        elif a in ignored:
            continue
        elif a.startswith("-"):
            raise ValueError(f"demla cliff job option {a} is not known here: {' '.join(argv)}")
        elif "scene" not in p:
            p["scene"] = a
        else:
            raise ValueError(f"demla cliff job has two scene files: {' '.join(argv)}")
    return p


def run_job(job):
    """Runs one job of a job list unless its result exists: a ``demla cliff`` job in this
    process (run_cliff of its cliff_params), any other by running its argv. Returns
    {"result_file", "ran": bool}. Picklable: send it to any executor."""
    result = Path(job["result_file"])
    if result.exists():
        return {"result_file": str(result), "ran": False}
    argv = job["argv"]
    try:
        params = cliff_params(argv)
    except ValueError:
        params = None
    if params is not None:
        run_cliff(params)
    else:
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    if not result.exists():
        raise RuntimeError(f"job wrote no result {result}: {' '.join(argv)}")
    return {"result_file": str(result), "ran": True}


def ladder_jobs(scene, out, **options):
    """The DEM runs of a comparison (demla.compare.run's keyword options: ladder_lambdas,
    ladder_seeds, failures, set, ...; ladder=True), as a list of jobs for run_job; the job
    list is also written in OUT/jobs (jobs.txt, slurm_array.sh)."""
    from . import compare

    options.setdefault("ladder", True)
    folder = Path(out) / "jobs"
    compare.run(scene, out, emit_jobs=folder, **options)
    return read_jobs(folder)


def ladder_report(scene, out, **options):
    """The comparison of a ladder whose jobs have run (ladder_jobs, same options): its
    report.json as a Record, built from the cached runs as `demla compare` builds it."""
    from . import compare

    options.setdefault("ladder", True)
    return compare.run(scene, out, **options)
