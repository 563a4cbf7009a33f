"""rutgrid: terramechanics of tracked vehicles on soft ground, from Python.

The Rust core (the soil grid's WGSL kernels on a wgpu device, or their CPU twins) does the
work; this package hands scenes in and numpy arrays out.

    >>> import rutgrid
    >>> scene = rutgrid.Scene.load("scenes/xia2023_four_track.toml")
    >>> scene.set("terrain.cell_m", 0.04)
    >>> sim = rutgrid.Simulation(scene, adapter="auto")
    >>> ts = sim.run()                      # dict of numpy arrays, one per column
    >>> depth = sim.field("depth")          # 2-D float32 [m], row 0 at the -y edge

Units are SI and stated in every column name (``_m``, ``_mps``, ``_deg``, ``_N``, ``_W``).
Errors raise :class:`RutgridError` with the CLI's one-line message.
"""

from __future__ import annotations

import json
import sys
from typing import Dict, Iterable, Optional, Sequence

import numpy as np

from ._rutgrid import (
    RutgridError,
    Scene,
    State,
    Terrain,
    __version__,
    adapters,
    field_names,
    load_state,
)
from ._rutgrid import soils as _soils
from ._rutgrid import _remove_runtime_dir

# The core makes a private runtime folder for Mesa when XDG_RUNTIME_DIR is unset; it goes
# when the interpreter exits.
import atexit as _atexit

_atexit.register(_remove_runtime_dir)
from ._rutgrid import Simulation as _NativeSimulation
from ._rutgrid import drawbar as _drawbar
from ._rutgrid import plate as _plate
from ._rutgrid import sweep_collect, sweep_plan, sweep_run, sweep_status

__all__ = [
    "RutgridError",
    "Scene",
    "Field",
    "Simulation",
    "State",
    "Table",
    "Terrain",
    "adapters",
    "drawbar",
    "field_names",
    "load_state",
    "plate",
    "soils",
    "sweep",
    "sweep_collect",
    "sweep_plan",
    "sweep_run",
    "sweep_status",
    "__version__",
]


# Columns renamed when the grid's pull became the drawbar pull (kept in sync with
# RENAMED_COLUMNS in src/output/compare.rs): a lookup by an old name says the new one.
_RENAMED = {
    "drawbar_grid_N": "drawbar_pull_N",
    "drawbar_estimated_N": "drawbar_pull_estimate_N",
}


class Table(dict):
    """Columns of a run (name -> float64 numpy array), in the order of the CSV header."""

    def __missing__(self, key):
        if key in _RENAMED:
            raise KeyError(f"{key} is now {_RENAMED[key]} (the grid's pull is the drawbar pull)")
        raise KeyError(key)

    def to_pandas(self):
        """The table as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame({k: np.asarray(v) for k, v in self.items()})

    @property
    def rows(self) -> int:
        """Number of rows."""
        return len(next(iter(self.values()))) if self else 0


class Field(np.ndarray):
    """A grid field: a 2-D float32 array (row 0 at the region's -y edge, ``[iy, ix]``) that
    knows where its cells are.

    ``x`` and ``y`` are the cell-centre coordinates [m] of its columns and rows,
    ``cell_m`` the spacing, ``extent`` the outer edges (x0, x1, y0, y1) [m] for
    ``imshow(f, extent=f.extent, origin="lower")``, ``name`` the field. Arrays derived
    from it with another shape (slices, reductions) drop the coordinates (``x`` is None).
    """

    def __new__(cls, values, x, y, cell_m: float, name: str):
        obj = np.asarray(values).view(cls)
        obj.x = np.asarray(x, dtype=np.float64)
        obj.y = np.asarray(y, dtype=np.float64)
        obj.cell_m = float(cell_m)
        obj.name = name
        return obj

    def __array_finalize__(self, obj):
        same = obj is not None and getattr(obj, "shape", None) == self.shape
        for k in ("x", "y", "cell_m", "name"):
            setattr(self, k, getattr(obj, k, None) if same else None)

    def __reduce__(self):
        # Pickle as a plain array plus the coordinates (Dask ships fields between workers).
        return (Field, (np.asarray(self), self.x, self.y, self.cell_m, self.name))

    @property
    def extent(self) -> tuple:
        """Outer edges (x0, x1, y0, y1) [m] of the cells held."""
        if self.x is None or len(self.x) == 0 or len(self.y) == 0:
            raise ValueError("this array has lost its coordinates (derived with another shape)")
        h = 0.5 * self.cell_m
        return (self.x[0] - h, self.x[-1] + h, self.y[0] - h, self.y[-1] + h)

    def to_xarray(self):
        """The field as an ``xarray.DataArray`` with ``y``/``x`` coordinates (needs xarray)."""
        import xarray as xr

        return xr.DataArray(np.asarray(self), coords={"y": self.y, "x": self.x}, dims=("y", "x"), name=self.name)


def _with_phase(cols: dict) -> "Table":
    """A vehicle's table with ``phase`` after ``t_s``: ``"settle"`` for the rows before
    t = 0 (the weight ramped in, drive off), ``"run"`` from t = 0 on."""
    out = Table()
    for k, v in cols.items():
        out[k] = v
        if k == "t_s":
            out["phase"] = np.where(np.asarray(v) < 0.0, "settle", "run")
    return out


def _scene(scene) -> Scene:
    if isinstance(scene, Scene):
        return scene
    return Scene.load(str(scene))


class Simulation:
    """A vehicle run of ``scene`` (a :class:`Scene` or a path) on ``adapter``.

    ``adapter``: ``"auto"`` (a hardware GPU, else the software Vulkan adapter), ``"gpu"``,
    ``"software"`` (Mesa lavapipe) or ``"cpu"`` (the CPU twins of the kernels; no Vulkan
    needed). The kernels run with the GIL released; Ctrl-C raises ``KeyboardInterrupt``
    between steps and leaves the simulation usable.
    """

    def __init__(self, scene, adapter: str = "auto"):
        self.scene = _scene(scene)
        self._sim = _NativeSimulation(self.scene, adapter)

    # -- stepping ---------------------------------------------------------------------
    def step(self, n: int = 1) -> int:
        """Advance up to ``n`` steps (of ``dt_s``); returns the steps taken."""
        if n < 0:
            raise ValueError("n must be >= 0")
        return self._sim.step(int(n))

    def run(self, progress: bool = True, chunk: int = 200) -> Table:
        """Run to the end; returns every output row so far as a :class:`Table`.

        ``progress`` draws a bar on stderr. A run that stops early (a track left the
        terrain, divergence) ends with :attr:`status` saying why.
        """
        last = -1
        while not self._sim.finished:
            if self._sim.step(chunk) == 0:
                break
            if progress:
                pct = int(100 * self._sim.progress)
                if pct != last:
                    bar = "#" * (pct // 4)
                    sys.stderr.write(f"\r{self.scene.name} [{bar:<25}] {pct:3d}%")
                    sys.stderr.flush()
                    last = pct
        if progress and last >= 0:
            sys.stderr.write("\n")
        return self.timeseries()

    def timeseries(self) -> Table:
        """The output rows so far (every ``output.every_s``) as a :class:`Table`: the
        columns of timeseries.csv, and ``phase`` (``"settle"`` before t = 0, ``"run"``
        after) beside ``t_s``."""
        return _with_phase(self._sim.timeseries())

    def write_csv(self, path) -> None:
        """Write the rows so far exactly as ``rutgrid run`` writes timeseries.csv."""
        self._sim.write_csv(str(path))

    # -- control in the loop ----------------------------------------------------------
    def set_drive(self, left_dps: Optional[float] = None, right_dps: Optional[float] = None) -> None:
        """Sprocket speed of the left and/or right side [deg/s] from the next step on,
        replacing the scene's schedule for that side (``None``: leave it)."""
        self._sim.set_drive(left_dps, right_dps)

    def clear_drive(self) -> None:
        """Both sides back on the scene's drive schedule."""
        self._sim.clear_drive()

    # -- state ------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Time of the last step [s]; negative while settling."""
        return self._sim.t

    @property
    def dt_s(self) -> float:
        """Time step [s]."""
        return self._sim.dt_s

    @property
    def finished(self) -> bool:
        """Whether the run is over."""
        return self._sim.finished

    @property
    def status(self) -> str:
        """``"ok"``, or why the run stopped early."""
        return self._sim.status

    @property
    def progress(self) -> float:
        """Fraction of the run done, 0..1."""
        return self._sim.progress

    @property
    def path(self):
        """The path the driver follows, an (n, 2) array of points [m]; ``None`` without
        ``[vehicle.path]``. Replace the driver by calling ``set_drive`` every step."""
        return self._sim.path

    @property
    def mission(self) -> Optional[dict]:
        """How the mission ended: ``status`` ("completed", "stalled", "incomplete"),
        ``x_m``, ``y_m``, ``t_s``, ``progress_m``, ``path_length_m``, ``least_time_s`` (the
        path's time on tracks that do not slip); ``None`` while it runs or without a path."""
        return self._sim.mission

    def lanes(self) -> Optional[Table]:
        """Per lane (a waypoint path's legs are its lanes), from the rows so far, the table
        ``rutgrid run`` writes as lanes.csv: ``lane``, ``rows``, mean ``body_sinkage_m`` and
        each track's ``<track>.slip``, the same over the lane's middle (``mid.*``), then
        ``duration_s``, ``distance_m``, ``mean_speed_mps``, ``energy_kWh``,
        ``cross_track_rms_m``, ``cross_track_max_m``; ``None`` without ``[vehicle.path]``.
        A turn in place is no part of the lane it ends (docs/guide.md, "Missions")."""
        cols = self._sim.lanes()
        return None if cols is None else Table(cols)

    def field_report(self) -> dict:
        """The field as it stands, as ``rutgrid run`` writes field.json for a mission:
        ``disturbed_area_m2`` (cells some track passed over), ``rut_m3``, ``berm_m3``,
        ``deepest_rut_m``, ``stored_tiles`` and ``depth_histogram`` (a list of
        ``{from_m, to_m, cells, area_m2}``, ``to_m`` ``None`` for the deepest bin). Reads every
        stored tile back once."""
        return json.loads(self._sim.field_report_json())

    @property
    def header(self) -> list:
        """Column names of the time series."""
        return self._sim.header

    @property
    def tracks(self) -> list:
        """Track names in scene order."""
        return self._sim.tracks

    @property
    def track_specs(self) -> list:
        """Each track's fixed data: name, side, length_m, width_m, grouser_h_m,
        sprocket_radius_m, mount_m (body frame) [m]."""
        return self._sim.track_specs

    @property
    def state(self) -> Optional[dict]:
        """The state after the last step: every column by name (pose ``x_m``, ``yaw_deg``,
        velocities ``vx_mps``, forces ``*_N``, slips, sinkages ``*_m``) and ``tracks``, per
        track its columns without the prefix. ``None`` before the first step."""
        return self._sim.state

    @property
    def adapter(self) -> str:
        """The adapter running the kernels."""
        return self._sim.adapter

    @property
    def backend(self) -> str:
        """The backend (``"Vulkan"``, ... or ``"rust"`` for the CPU twins)."""
        return self._sim.backend

    @property
    def extent(self) -> tuple:
        """Terrain extent (x0, x1, y0, y1) [m], for ``imshow(extent=...)``."""
        return self._sim.extent

    # -- the grid ---------------------------------------------------------------------
    def field(self, name: str, region: Optional[Sequence[float]] = None) -> Field:
        """Grid field ``name`` (see :func:`field_names`) over ``region`` (x0, x1, y0, y1)
        [m] as a :class:`Field` (a 2-D float32 array with its cell centres ``x``, ``y``
        and ``extent``), row 0 at the -y edge. The region is half-open: the cells whose
        centres lie in [x0, x1) x [y0, y1), so 10 m at 4 cm is 250 columns. Only that
        region is read back."""
        return self._sim.field(name, None if region is None else tuple(region))

    def render_png(self, path, map: str = "depth", size=None, range=None, region=None) -> None:
        """Write a rut map PNG (as ``rut.png``): ``map`` depth|pressure|shear|passes|
        slip_sinkage, ``size`` (w, h) px, ``range`` (lo, hi), ``region`` (x0, x1, y0, y1) m."""
        self._sim.render_png(
            str(path),
            map,
            None if size is None else tuple(size),
            None if range is None else tuple(range),
            None if region is None else tuple(region),
        )

    def save_state(self, path) -> None:
        """Save the grid state (read it back with :func:`load_state`)."""
        self._sim.save_state(str(path))

    def __repr__(self) -> str:
        return f"Simulation({self.scene.name!r}, t={self.t:.3f} s, adapter={self.adapter!r})"


def soils() -> Dict[str, dict]:
    """The soil library for ``scene.set("soil.preset", NAME)``: name -> ``{"source", "note",
    "soil"}``, ``soil`` being the preset's [soil] table as a dict (SI units)."""
    import json

    return {name: {"source": src, "note": note, "soil": json.loads(table)} for name, src, note, table in _soils()}


def plate(scene, adapter: str = "auto") -> Table:
    """The bevameter plate of the scene's ``[plate]`` (as ``rutgrid plate``): plate.csv's
    columns as a :class:`Table`."""
    return Table(_plate(_scene(scene), adapter))


def drawbar(
    scene, slips: Iterable[float], passes: int = 1, adapter: str = "auto", track: Optional[str] = None
) -> Table:
    """The thrust-slip rig of the scene's ``[rig]`` at each slip (as ``rutgrid drawbar``):
    drawbar.csv's columns as a :class:`Table`. Without ``[rig]`` the rig is built from the
    vehicle's track ``track`` (default the first driven one), as ``--track`` builds it."""
    return Table(_drawbar(_scene(scene), [float(s) for s in slips], int(passes), adapter, track))


def _sweep_point(dir: str, index: int, adapter: Optional[str]) -> tuple:
    """Run one sweep point (what a Dask worker executes); never raises: a failure is
    recorded in the point and returned as ``(index, "failed: ...")``."""
    try:
        return index, sweep_run(dir, index, adapter)
    except RutgridError as e:
        return index, f"failed: {e}"


def sweep(plan, client=None, out=None, sets: Sequence[str] = (), adapter: Optional[str] = None,
          force: bool = False):
    """Run a sweep and return its results as a pandas DataFrame (``results.csv``).

    ``plan`` is a sweep folder (planned by ``rutgrid sweep plan``) or a sweep file, which is
    planned into ``out`` first (``sets`` applied to every point). With a
    ``dask.distributed.Client`` each point is one task on the cluster (the workers need
    ``rutgrid`` and the sweep folder on a shared path); without one the points run here,
    one after the other. Points already done are skipped, so a rerun finishes a sweep.
    The shards and outputs are the same as ``rutgrid sweep run`` writes. ``adapter``
    None: a planned folder runs on the adapter it was planned with; a file is planned
    with ``"auto"``. ``force``: a file planned into an ``out`` that holds another plan
    replaces it (its points and results are deleted); without it that is refused.
    """
    import os

    import pandas as pd

    plan = os.fspath(plan)
    if os.path.isfile(plan):
        if out is None:
            raise ValueError("sweep(file, out=DIR): a sweep file needs a folder to plan into")
        sweep_plan(plan, os.fspath(out), list(sets), adapter or "auto", force=force)
        folder = os.path.abspath(os.fspath(out))
    else:
        folder = os.path.abspath(plan)
    n = len(sweep_status(folder))
    if client is not None:
        futures = client.map(_sweep_point, [folder] * n, list(range(n)), [adapter] * n, pure=False)
        outcome = client.gather(futures)
    else:
        outcome = [_sweep_point(folder, i, adapter) for i in range(n)]
    failed = [f"{i}: {s}" for i, s in outcome if s.startswith("failed")]
    sweep_collect(folder)
    df = pd.read_csv(os.path.join(folder, "results.csv"))
    df.attrs["failed"] = failed
    df.attrs["folder"] = folder
    return df
