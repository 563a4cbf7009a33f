"""Scene values from numpy: scalars of any width and arrays where a key takes a list, each
as the CLI's --set would take the number (a float32 keeps its shortest decimal)."""

from __future__ import annotations

import numpy as np
import pytest

import rutgrid

from conftest import XIA


def overrides_after(key, value):
    s = rutgrid.Scene.load(str(XIA))
    s.set(key, value)
    return s.overrides


@pytest.mark.parametrize(
    "value, text",
    [
        (np.float64(0.04), "0.04"),
        (np.float32(0.04), "0.04"),
        (np.float16(0.5), "0.5"),
        (0.04, "0.04"),
    ],
)
def test_numpy_floats_are_numbers(value, text):
    assert overrides_after("terrain.cell_m", value) == [f"terrain.cell_m={text}"]


@pytest.mark.parametrize("value", [np.int64(3), np.int32(3), np.uint8(3), 3])
def test_numpy_ints_are_integers(value):
    assert overrides_after("soil.flow_iterations", value) == ["soil.flow_iterations=3"]


def test_numpy_arrays_are_lists():
    assert overrides_after("report.window_s", np.array([1.0, 6.0])) == [
        "report.window_s=[1.0, 6.0]"
    ]
    assert overrides_after("report.window_s", np.array([1.0, 6.0], dtype=np.float32)) == [
        "report.window_s=[1.0, 6.0]"
    ]
    assert overrides_after("report.window_s", (np.float32(0.1), 2)) == [
        "report.window_s=[0.1, 2]"
    ]


def test_a_numpy_scene_runs_like_a_python_one():
    a = rutgrid.Scene.load(str(XIA))
    b = rutgrid.Scene.load(str(XIA))
    for s, cell in ((a, 0.08), (b, np.float32(0.08))):
        s.set("terrain.cell_m", cell)
        s.set("sim.settle_s", np.float64(0.5))
        s.set("sim.duration_s", 0.5)
        s.set("report.window_s", np.array([0.0, 0.5]))
    assert a.to_toml() == b.to_toml()


def test_non_finite_numpy_values_are_refused():
    s = rutgrid.Scene.load(str(XIA))
    with pytest.raises(rutgrid.RutgridError, match="finite"):
        s.set("terrain.cell_m", np.float32("nan"))
    with pytest.raises(rutgrid.RutgridError, match="finite"):
        s.set("terrain.cell_m", np.float64("inf"))


def test_get_reads_the_file_and_the_overrides():
    s = rutgrid.Scene.load(str(XIA))
    assert s.get("soil.n") == pytest.approx(0.48)
    assert s.get("vehicle.tracks[0].name") == "front_left"
    s.set("soil.n", np.float32(0.5))
    assert s.get("soil.n") == 0.5
    s.set("report.window_s", np.array([1.0, 6.0]))
    assert s.get("report.window_s") == [1.0, 6.0]
    assert s.get("soil.flow_band_m") is None  # unset: its default applies
