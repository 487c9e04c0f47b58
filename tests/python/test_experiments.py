"""The experiments from Python: the biaxial test, the cliff and the comparison give the
command line's records; a ladder run on a Dask cluster gives the command line's ladder."""
import json

import pytest

import demla
from demla import ensemble

LADDER = dict(ladder_lambdas=[400], ladder_seeds=2, ladder_settings=False, failures=1, figures=False)


def without_times(x):
    """x without what depends on run times (and the Pareto front of error against run time)."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items()
                if not ("wall_time" in k or k in ("seconds", "run_time_s", "created", "generated", "command", "pareto"))}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


def test_a_biaxial_test_equals_the_command_lines(cli):
    r = demla.biaxial(tan_phi_mu=0.3, c_mu_N_per_m=500, side_m=0.06)
    j = cli("biaxial", "--tan-phi-mu", "0.3", "--c-mu-N-per-m", "500", "--side-m", "0.06", "--json")
    assert without_times(r.to_dict()) == without_times(j)
    assert r.failure.t_kPa > 0


def test_experiment_errors_name_the_key(tmp_path):
    with pytest.raises(demla.InputError) as e:
        demla.cliff("cliff-uniform-small", tmp_path, set=["cliff.lambda=-3"])
    assert e.value.key == "cliff.lambda"
    with pytest.raises(demla.InputError) as e:
        demla.biaxial(side_m=-1)
    assert e.value.key == "side_m"
    with pytest.raises(demla.InputError, match="nor a file demla ships"):
        demla.cliff("no-such-cliff", tmp_path)
    with pytest.raises(demla.InputError):
        demla.compare.load(tmp_path)
    with pytest.raises(demla.InputError) as e:
        demla.biaxial(scene="bonded_pair")  # a scene, but no biaxial box
    assert e.value.key == "walls"
    with pytest.raises(demla.InputError) as e:
        demla.compare.run("cliff-uniform-small", tmp_path / "c", gates=["no-such-gates"])
    assert e.value.key == "gates"
    with pytest.raises(demla.InputError) as e:
        demla.compare.run("cliff-uniform-small", tmp_path / "c", calibration="no-such-calibration")
    assert e.value.key == "calibration"


def test_a_dask_ladder_equals_the_command_lines_ladder(tmp_path, exe, data):
    import subprocess

    distributed = pytest.importorskip("distributed")
    scene = str(data / "scenes" / "cliff-uniform-small.toml")
    # The command line: its own worker pool.
    cli_out = tmp_path / "cli"
    subprocess.run([exe, "--quiet", "compare", scene, "--ladder", "--ladder-lambda", "400", "--ladder-seeds", "2",
                    "--no-ladder-settings", "--failures", "1", "--no-figures", "--workers", "2", "--out", str(cli_out)],
                   check=True, capture_output=True)
    # Python: the same jobs on a Dask cluster, each a demla.cliff in a worker process.
    py_out = tmp_path / "py"
    jobs = ensemble.ladder_jobs(scene, py_out, **LADDER)
    assert len(jobs) == 2
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        done = client.gather(client.map(ensemble.run_job, jobs))
    assert [d["ran"] for d in done] == [True, True]
    report = ensemble.ladder_report(scene, py_out, **LADDER)
    cli_report = demla.compare.load(cli_out)
    def rows(r):
        return [without_times(x) for x in r.to_dict()["ladder"]["rungs"]]

    assert len(rows(report)) == 2
    assert rows(report) == rows(cli_report)
    assert without_times(report.to_dict()["ladder"]["by_lambda"]) == without_times(cli_report.to_dict()["ladder"]["by_lambda"])
    assert without_times(report.to_dict()["pairs"]) == without_times(cli_report.to_dict()["pairs"])
    # Each run's record, read back as the comparison read it.
    rec = demla.load(jobs[0]["result_file"])
    assert rec["lambda"] == 400
    assert len(rec.failures) == 1


def test_ctrl_c_in_the_weathering_stops_cleanly_and_a_resume_gives_the_same_failure(tmp_path):
    import os
    import signal

    whole = demla.cliff("cliff-uniform-small", tmp_path / "whole", failures=1, threads=2)
    trials = []

    def interrupt_at_the_second_trial(event):
        if event["kind"] == "trial":
            trials.append(event)
            if len(trials) == 2:
                os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        demla.cliff("cliff-uniform-small", tmp_path / "cut", failures=1, threads=2,
                    progress=interrupt_at_the_second_trial)
    assert len(trials) == 2
    resumed = demla.cliff("cliff-uniform-small", tmp_path / "cut", failures=1, threads=2, resume=True)
    a, b = whole.failures[0].to_dict(), resumed.failures[0].to_dict()
    for k in ("c_over_gammaH", "onset_bracket", "L_over_H", "onset_step", "removed_particles", "rest_step"):
        assert a[k] == b[k], k
