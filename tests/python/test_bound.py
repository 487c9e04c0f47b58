"""The limit analysis from Python equals the command line's for the same inputs."""
import concurrent.futures as cf
import math
import threading

import numpy as np
import pytest

import demla

VOLATILE = {"wall_time_s", "first_failures_per_s", "threads", "command"}


def same(a, b):
    """a equals b, key for key, except run times."""
    if isinstance(a, dict):
        assert set(a) - VOLATILE == set(b) - VOLATILE
        for k in a:
            if k not in VOLATILE:
                same(a[k], b[k])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            same(x, y)
    else:
        assert a == b


def test_the_sequence_equals_the_command_lines(cli):
    r = demla.bound(phi_deg=34, beta_deg=90, failures=3)
    same(r.to_dict(), cli("bound", "--phi-deg", "34", "--failures", "3", "--json"))
    # Chen's stability number of a vertical cut at phi = 34 deg, as the paper's figure 19 and demla bound give it.
    assert r.failures[0].c_over_gammaH == pytest.approx(0.1377, abs=5e-5)
    assert len(r.failures) == 3


def test_a_sequence_with_a_height_in_kPa(cli):
    r = demla.bound(34, 80, failures=2, height_m=40, unit_weight_kN_m3=20, kh=0.1)
    same(r.to_dict(), cli("bound", "--phi-deg", "34", "--beta-deg", "80", "--failures", "2", "--height-m", "40",
                          "--unit-weight-kN-m3", "20", "--kh", "0.1", "--json"))
    f = r.failures[0]
    assert f.cohesion_kPa == pytest.approx(f.c_over_gammaH * 20 * 40, rel=1e-12)


def test_the_factor_of_safety_and_critical_height_equal_the_command_lines(cli):
    fos = demla.factor_of_safety(cohesion_kPa=150, height_m=40, unit_weight_kN_m3=20, phi_deg=34, beta_deg=90)
    same(fos.to_dict(), cli("bound", "--phi-deg", "34", "--cohesion-kPa", "150", "--height-m", "40",
                            "--unit-weight-kN-m3", "20", "--json"))
    assert fos.factor_of_safety > 1.0  # 150 kPa is above the critical 110 kPa
    hc = demla.critical_height(cohesion_kPa=100, unit_weight_kN_m3=20, phi_deg=34)
    same(hc.to_dict(), cli("bound", "--phi-deg", "34", "--cohesion-kPa", "100", "--unit-weight-kN-m3", "20",
                           "--solve", "height", "--json"))
    # H_cr = c / (gamma N): N = 0.1377 at phi = 34, beta = 90.
    assert hc.critical_height_m == pytest.approx(100 / (20 * 0.1377), rel=1e-3)


def test_a_chart_as_arrays_equals_the_command_lines(cli):
    c = demla.chart([20, 30, 40], [60, 75, 90], threads=2)
    j = cli("bound", "--chart", "--phi-deg", "20:40:10", "--beta-deg", "60:90:15", "--json")
    same(c.record.to_dict()["points"], j["points"])
    assert c.gammaH_over_c.shape == (3, 3)
    for k, p in enumerate(j["points"]):
        i, jj = divmod(k, 3)
        if p["gammaH_over_c"] is None:
            assert math.isnan(c.gammaH_over_c[i, jj])
        else:
            assert c.gammaH_over_c[i, jj] == p["gammaH_over_c"]
    # Chen: a vertical cut at phi = 20 deg stands to gamma H / c = 5.51 (his table, log spiral).
    assert c.gammaH_over_c[0, 2] == pytest.approx(5.51, abs=0.01)


@pytest.mark.parametrize("kwargs,key", [
    ({"phi_deg": 95}, "phi_deg"),
    ({"phi_deg": 40, "beta_deg": 30}, "beta_deg"),
    ({"phi_deg": 34, "kh": 2}, "kh"),
    ({"phi_deg": 34, "failures": 0}, "failures"),
    ({"phi_deg": 34, "height_m": -1}, "height_m"),
])
def test_bad_input_raises_the_command_lines_message_with_the_key(cli_error, kwargs, key):
    with pytest.raises(demla.InputError) as e:
        demla.bound(**kwargs)
    assert e.value.key == key
    assert isinstance(e.value, ValueError)
    args = []
    for k, v in kwargs.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    code, line = cli_error("bound", *args)
    assert code == 2
    # The same sentence, the option spelled as the keyword.
    import re

    assert str(e.value) == re.sub(r"--([A-Za-z][A-Za-z0-9-]*)", lambda m: m.group(1).replace("-", "_"), line)


def test_bad_chart_grids_raise_input_errors():
    for phis, betas, key in [([], [90], "phi_deg"), ([34], [], "beta_deg"), ([34], [95], "beta_deg")]:
        with pytest.raises(demla.InputError) as e:
            demla.chart(phis, betas)
        assert e.value.key == key


def test_threads_run_bounds_in_parallel_with_the_same_results():
    phis = [20.0, 25.0, 30.0, 34.0, 38.0, 42.0]
    serial = [demla.bound(p).failures[0].c_over_gammaH for p in phis]
    with cf.ThreadPoolExecutor(4) as pool:
        parallel = list(pool.map(lambda p: demla.bound(p).failures[0].c_over_gammaH, phis))
    assert parallel == serial


def test_a_chart_releases_the_gil():
    # While a chart computes in a worker thread, this thread keeps running Python: the longest
    # pause between its ticks stays far below the chart's run time. Were the GIL held, one
    # pause would last the whole chart.
    import time

    done = threading.Event()
    span = []

    def work():
        t0 = time.monotonic()
        demla.chart(np.arange(5, 46, 2.5), np.arange(50, 91, 2.5), threads=1)
        span.append((t0, time.monotonic()))
        done.set()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while not done.is_set():
        ticks.append(time.monotonic())
    t.join()
    t0, t1 = span[0]
    inside = [x for x in ticks if t0 <= x <= t1]
    gaps = np.diff([t0] + inside + [t1])
    assert t1 - t0 > 0.2, "the chart is too quick to tell"
    assert gaps.max() < 0.5 * (t1 - t0)
