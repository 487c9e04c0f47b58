"""Reading a DEM run file (HDF5, docs/formats/run-files.md) as NumPy arrays and pandas
DataFrames, through h5py (Debian python3-h5py). Read-only: a run being written is read as far
as it got."""
import numpy as np


def _text(v):
    return v.decode() if isinstance(v, bytes) else (v.item() if isinstance(v, np.generic) else v)


class RunFile:
    """A run file (``<name>.h5``) opened for reading; use as a context manager or call close().

    - ``attrs``: the root attributes (format, status, outcome, message, final_step, ...).
    - ``scene_toml``: the scene as TOML text (an exact round trip of the scene run).
    - ``series``: the monitor series, one row per sample (step, time_s, kinetic_energy_J, ...;
      a 2-column monitor such as wall_stress_Pa as columns ``wall_stress_Pa_0``, ``_1``, ...).
    - ``stages``: one row per stage run (stage, name, start_step, end_step, status, reason, ...).
    - ``snapshot_steps``: the steps that have snapshots; ``snapshot(step)``: a dict of arrays
      (position_m [n x 2], radius_m, velocity_m_per_s, contact_ij, ... and the attributes step,
      time_s); ``particles(step)``: the per-disc fields as a DataFrame (x_m, y_m, radius_m,
      vx_m_per_s, ...)."""

    def __init__(self, path):
        import h5py

        self.path = str(path)
        self._f = h5py.File(self.path, "r")

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def attrs(self):
        return {k: _text(v) for k, v in self._f.attrs.items()}

    @property
    def scene_toml(self):
        return _text(self._f["scene/toml"][()])

    @property
    def series(self):
        import pandas as pd

        cols = {}
        g = self._f.get("series")
        if g is None:
            return pd.DataFrame()
        for name, ds in g.items():
            a = ds[()]
            if a.ndim == 1:
                cols[name] = a
            else:
                for k in range(a.shape[1]):
                    cols[f"{name}_{k}"] = a[:, k]
        df = pd.DataFrame(cols)
        first = [c for c in ("step", "time_s", "stage") if c in df.columns]
        return df[first + [c for c in df.columns if c not in first]]

    @property
    def stages(self):
        import pandas as pd

        g = self._f.get("stages")
        rows = []
        if g is not None:
            for k in sorted(g.keys()):
                rows.append({a: _text(v) for a, v in g[k].attrs.items()})
        return pd.DataFrame(rows)

    @property
    def snapshot_steps(self):
        g = self._f.get("snapshots")
        return [] if g is None else sorted(int(k) for k in g.keys())

    def snapshot(self, step=-1):
        """The snapshot at ``step`` (one of snapshot_steps; -1: the last) as a dict of arrays."""
        steps = self.snapshot_steps
        if not steps:
            raise KeyError(f"{self.path} has no snapshots")
        if step == -1:
            step = steps[-1]
        if step not in steps:
            raise KeyError(f"{self.path} has no snapshot at step {step} (it has {len(steps)}: {steps[0]} ... {steps[-1]})")
        g = self._f["snapshots"][f"{step:012d}"]
        out = {name: ds[()] for name, ds in g.items()}
        out.update({k: _text(v) for k, v in g.attrs.items()})
        return out

    def particles(self, step=-1):
        """The discs of a snapshot as a DataFrame: x_m, y_m, then each per-disc field (2-column
        fields as _x and _y columns, e.g. vx_m_per_s is velocity_m_per_s_x)."""
        import pandas as pd

        s = self.snapshot(step)
        n = s["position_m"].shape[0]
        cols = {"x_m": s["position_m"][:, 0], "y_m": s["position_m"][:, 1]}
        for name, a in s.items():
            if name == "position_m" or not isinstance(a, np.ndarray) or a.shape[:1] != (n,) or name.startswith("contact_") \
                    or name.startswith("wall_"):
                continue
            if a.ndim == 1:
                cols[name] = a
            elif a.ndim == 2 and a.shape[1] == 2:
                cols[name + "_x"], cols[name + "_y"] = a[:, 0], a[:, 1]
        return pd.DataFrame(cols)


def open_run(path):
    """RunFile(path)."""
    return RunFile(path)
