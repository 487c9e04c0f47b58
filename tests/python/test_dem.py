"""DEM runs from Python: a scene written from a dict, its run file read back, progress,
errors and Ctrl-C."""
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import demla

G = 9.81


def free_fall(end_time_s=0.5):
    return {
        "name": "free fall",
        "material": {"density_kg_per_m3": 2650.0, "stiffness_kN_per_m": 5.0e4, "tan_phi_mu": 0.5},
        "gravity": {"acceleration_m_per_s2": [0.0, -G]},
        "particles": {"x_m": [0.0], "y_m": [10.0], "radius_m": [0.01], "vx_m_per_s": [1.0], "vy_m_per_s": [0.0]},
        "time_step": {"dt_s": 1.0e-4},
        "output": {"snapshot_every_steps": 1000, "series_every_steps": 100,
                   "snapshot_fields": ["x_m", "y_m", "radius_m", "vx_m_per_s", "vy_m_per_s"]},
        "stop": {"end_time_s": end_time_s},
        "guards": {"domain_m": [-1.0e6, -1.0e9, 1.0e6, 1.0e3]},
    }


def test_a_scene_from_a_dict_falls_as_the_analytic_free_fall(tmp_path):
    r = demla.run_scene(free_fall(), tmp_path)
    assert r.outcome == "finished"
    assert (tmp_path / "free fall.toml").is_file()
    with demla.RunFile(r.run_file) as f:
        p = f.particles(-1)
        t = f.snapshot(-1)["time_s"]
        assert t == pytest.approx(0.5, abs=1e-9)
        # Velocity Verlet integrates a constant force exactly.
        assert p.y_m[0] == pytest.approx(10.0 - 0.5 * G * t * t, rel=1e-12)
        assert p.x_m[0] == pytest.approx(1.0 * t, rel=1e-12)
        assert p.velocity_m_per_s_y[0] == pytest.approx(-G * t, rel=1e-12)
        s = f.series
        assert list(s.step[:3]) == [0, 100, 200]
        assert s.step.iloc[-1] == r.step
        assert f.attrs["outcome"] == "finished"
        assert "free fall" in f.scene_toml
        assert f.snapshot_steps == list(range(0, r.step + 1, 1000))


def test_a_staged_scene_reports_progress_and_stages(tmp_path, data):
    seen = []
    r = demla.run_scene(data / "scenes" / "staged_settle_bond.toml", tmp_path, progress=seen.append,
                        progress_every_s=0.0)
    assert r.outcome == "finished"
    ends = [e for e in seen if e["kind"] == "stage_end"]
    assert [e["name"] for e in ends] == [s.name for s in r.stages]
    assert any(e["kind"] == "progress" for e in seen)
    with demla.RunFile(r.run_file) as f:
        st = f.stages
        assert list(st.name) == [s.name for s in r.stages]
        assert list(st.end_step) == [s.end_step for s in r.stages]


def test_the_same_scene_as_the_command_line_gives_the_same_file(tmp_path, exe, data):
    scene = data / "scenes" / "settling_bed.toml"
    py = demla.run_scene(scene, tmp_path / "py", steps=2000)
    subprocess.run([exe, "--quiet", "dem", "run", str(scene), "--out", str(tmp_path / "cli"), "--steps", "2000"],
                   check=True, capture_output=True)
    cli_file = tmp_path / "cli" / os.path.basename(py.run_file)
    with demla.RunFile(py.run_file) as a, demla.RunFile(cli_file) as b:
        assert a.series.equals(b.series)
        sa, sb = a.snapshot(-1), b.snapshot(-1)
        assert np.array_equal(sa["position_m"], sb["position_m"])


def test_bad_scenes_raise_input_errors_and_write_nothing(tmp_path):
    bad = free_fall()
    bad["particles"]["radius_m"] = [-0.01]
    with pytest.raises(demla.InputError) as e:
        demla.run_scene(bad, tmp_path)
    assert "radius" in str(e.value)
    assert not list(tmp_path.glob("*.h5*"))
    nostop = free_fall()
    del nostop["stop"]
    with pytest.raises(demla.InputError, match="no \\[stop\\]"):
        demla.run_scene(nostop, tmp_path / "b")
    with pytest.raises(demla.InputError):
        demla.run_scene(tmp_path / "missing.toml", tmp_path / "c")
    # A second run into the same file is refused unless force.
    demla.run_scene(free_fall(0.01), tmp_path / "d")
    with pytest.raises(demla.InputError, match="force"):
        demla.run_scene(free_fall(0.01), tmp_path / "d")
    demla.run_scene(free_fall(0.01), tmp_path / "d", force=True)


def test_a_progress_callback_that_raises_stops_the_run_and_raises(tmp_path, data):
    def boom(event):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError):
        demla.run_scene(data / "scenes" / "staged_settle_bond.toml", tmp_path, progress=boom, progress_every_s=0.0)
    # The file is written (interrupted), as after Ctrl-C.
    with demla.RunFile(tmp_path / "staged_settle_bond.h5") as f:
        assert f.attrs["outcome"] == "interrupted"


def test_ctrl_c_stops_a_run_cleanly_with_its_file(tmp_path):
    # SIGINT from outside while the run is in C++ (after its first progress report).
    script = textwrap.dedent(f"""
        import sys
        import demla
        scene = {free_fall(1.0e4)!r}
        said = []
        def progress(event):
            if not said:
                print("running", flush=True)
                said.append(1)
        try:
            demla.run_scene(scene, {str(tmp_path)!r}, progress=progress, progress_every_s=0.0)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(0)
        sys.exit(3)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "running"
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    assert "interrupted" in out
    with demla.RunFile(tmp_path / "free fall.h5") as f:
        assert f.attrs["outcome"] == "interrupted"
        assert f.attrs["final_step"] < 1.0e8
