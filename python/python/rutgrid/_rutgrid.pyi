"""Type stubs of the native module (kept in sync with python/src/lib.rs)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike]
_Region = Tuple[float, float, float, float]

__version__: str

class RutgridError(Exception):
    """A scene, input or run error; the message is the CLI's one-line error."""

class Scene:
    @staticmethod
    def load(path: _Path) -> "Scene":
        """Read a scene file (TOML)."""
    @staticmethod
    def from_toml(text: str, path: Optional[_Path] = None) -> "Scene":
        """A scene from TOML text; ``path`` names it in errors."""
    def set(self, key: str, value: Any) -> None:
        """Override one key path (as ``--set KEY=VALUE``) with a bool, number, string, list
        or tuple, a dict (a table), or a numpy scalar or array, each taken as the Python type it is (a str is
        a string, never read as TOML: "true" stays text); the key must be a key path
        (names joined by '.', optionally indexed [i]: no '='). Key and type checked at once,
        ranges when the scene is used or checked."""
    def get(self, key: str) -> Any:
        """The value at a dotted key path (``"soil.kphi"``, ``"vehicle.tracks[0].length_m"``)
        as the file and the overrides set it; None when neither sets it (its default applies).
        A key path no scene holds (a misspelt name) raises RutgridError, as ``set`` would."""
    def update(self, values: Dict[str, Union[bool, int, float, str, list, tuple]]) -> None:
        """Several overrides at once."""
    def check(self) -> None:
        """Resolve the scene as a run would; raises RutgridError."""
    @property
    def warnings(self) -> List[str]:
        """What runs but looks wrong (an angle under 1°, a nearly rigid preset soil, a
        mission whose sim.duration_s cannot hold its path), one line each;
        Simulation(scene) issues each as a UserWarning."""
    @property
    def overrides(self) -> List[str]: ...
    @property
    def path(self) -> str: ...
    @property
    def name(self) -> str: ...
    def to_toml(self) -> str:
        """The scene with its overrides as TOML text that gives the same scene from any
        folder (as ``scene.resolved.toml``): its name written out, presets expanded, the
        heightmap and soil-map image absolute; comments are not kept."""

class Simulation:
    def __init__(self, scene: Scene, adapter: str = "auto") -> None: ...
    def step(self, n: int = 1) -> int:
        """Advance up to ``n`` steps; returns the steps taken (GIL released)."""
    @property
    def finished(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def t(self) -> float:
        """Time of the last step [s] (negative while settling)."""
    @property
    def settle_s(self) -> float: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def progress(self) -> float: ...
    @property
    def path(self) -> Optional[Any]:
        """The driver's path, an (n, 2) float64 array [m], or None."""
    @property
    def mission(self) -> Optional[Dict[str, Any]]:
        """How the mission ended, or None."""
    @property
    def header(self) -> List[str]: ...
    @property
    def tracks(self) -> List[str]: ...
    @property
    def track_specs(self) -> List[Dict[str, object]]:
        """name, side, length_m, width_m, grouser_h_m, sprocket_radius_m, mount_m."""
    @property
    def state(self) -> Optional[Dict[str, object]]: ...
    def timeseries(self) -> Dict[str, npt.NDArray[np.float64]]: ...
    def write_csv(self, path: _Path) -> None: ...
    def lanes(self) -> Optional[Dict[str, npt.NDArray[np.float64]]]:
        """lanes.csv's columns from the rows so far, or None without a path."""
    def field_report_json(self) -> str:
        """field.json's content as JSON text."""
    def set_drive(self, left_dps: Optional[float] = None, right_dps: Optional[float] = None) -> None:
        """Sprocket speeds [deg/s] per side from the next step on."""
    def clear_drive(self) -> None: ...
    def field(self, name: str, region: Optional[_Region] = None) -> npt.NDArray[np.float32]:
        """Grid field over the half-open region [x0, x1) x [y0, y1) [m] as a ``rutgrid.Field``
        (an ndarray subclass with cell centres ``x``, ``y`` and ``extent``), row 0 at -y.
        A region must have x1 > x0 and y1 > y0 and overlap the terrain (refused as the CLI's
        --region is, never swapped)."""
    @property
    def extent(self) -> Tuple[float, float, float, float]: ...
    def render_png(
        self,
        path: _Path,
        map: str = "depth",
        size: Optional[Tuple[int, int]] = None,
        range: Optional[Tuple[float, float]] = None,
        region: Optional[_Region] = None,
    ) -> None: ...
    def save_state(self, path: _Path) -> None: ...
    @property
    def adapter(self) -> str: ...
    @property
    def backend(self) -> str: ...

class State:
    def field(self, name: str, region: Optional[_Region] = None) -> npt.NDArray[np.float32]: ...
    @property
    def extent(self) -> Tuple[float, float, float, float]: ...
    def render_png(
        self,
        path: _Path,
        map: str = "depth",
        size: Optional[Tuple[int, int]] = None,
        range: Optional[Tuple[float, float]] = None,
        region: Optional[_Region] = None,
        adapter: str = "auto",
    ) -> None: ...

class Terrain:
    """A scene's terrain and soils with contact bodies a Python model moves."""
    def __init__(self, scene: Scene, adapter: str = "auto") -> None: ...
    def add_track(
        self,
        length_m: float,
        width_m: float,
        r_front_m: float = 0.0,
        r_rear_m: float = 0.0,
        grouser_h_m: float = 0.0,
    ) -> int: ...
    def add_scene_tracks(self) -> List[int]:
        """The scene's [vehicle] tracks as its own run builds them; their ids."""
    def set_state(
        self,
        id: int,
        center_m: Sequence[float],
        yaw: float = 0.0,
        pitch: float = 0.0,
        roll: float = 0.0,
        velocity_mps: Sequence[float] = (0.0, 0.0, 0.0),
        omega_rps: Sequence[float] = (0.0, 0.0, 0.0),
        belt_mps: float = 0.0,
        slip: float = 0.0,
    ) -> None: ...
    def evaluate(self, dt_s: float) -> Dict[str, npt.NDArray[np.float64]]:
        """Every body's wrench, the soil unchanged (force_N, moment_Nm (n, 3); normal_N,
        thrust_N, R_grid_N, area_m2, sinkage_front_m, sinkage_rear_m, slip)."""
    def step(self, dt_s: float) -> Dict[str, npt.NDArray[np.float64]]:
        """Step the soil (GIL released); the wrenches as evaluate gives them."""
    def field(self, name: str, region: Optional[_Region] = None) -> npt.NDArray[np.float32]: ...
    def set_belt(self, id: int, heights_m: Sequence[float]) -> None: ...
    def belt_rows(self, id: int) -> Optional[npt.NDArray[np.float64]]: ...
    def save_state(self, path: _Path) -> None: ...
    @property
    def n_bodies(self) -> int: ...

def load_state(path: _Path) -> State: ...
def plate(scene: Scene, adapter: str = "auto") -> Dict[str, npt.NDArray[np.float64]]: ...
def drawbar(
    scene: Scene,
    slips: List[float],
    passes: int = 1,
    adapter: str = "auto",
    track: Optional[str] = None,
) -> Dict[str, npt.NDArray[np.float64]]:
    """The rig of the scene's [rig], or without one of the vehicle's track `track`
    (default the first driven one)."""
def adapters() -> List[Tuple[str, str, bool]]: ...
def field_names() -> List[str]: ...
def sweep_plan(
    file: _Path,
    out: _Path,
    sets: List[str] = ...,
    adapter: str = "auto",
    max_parallel: Optional[int] = None,
    force: bool = False,
) -> int:
    """Plan the sweep file into `out`; the number of points. `force`: replace another plan
    already in `out` (its points and results are deleted); the same plan again keeps them."""
def sweep_run(dir: _Path, index: int, adapter: Optional[str] = None) -> str: ...
def sweep_status(dir: _Path) -> List[Tuple[int, str]]: ...
def sweep_collect(dir: _Path, per_lane: bool = False) -> int: ...
