"""rutgrid.Terrain: the soil as a contact partner for a Python integrator. A plate pressed
statically carries Bekker's force; a step writes the soil's history, an evaluation does not;
bad handles are refused with the library's one-line message."""

from __future__ import annotations

import numpy as np
import pytest

import rutgrid

from conftest import ADAPTER, ROOT

SCENE = ROOT / "tests" / "scenes" / "terrain_only.toml"


def bekker_force(z):
    """(kc/b + kphi)·z^n times the 0.40 × 0.20 m plate's area, on the scene's soil [N]."""
    return (810.0 / 0.20 + 3.88e4) * z**0.48 * 0.40 * 0.20


def plate_terrain():
    t = rutgrid.Terrain(rutgrid.Scene.load(str(SCENE)), adapter=ADAPTER)
    # Its edges on cell edges (1 cm cells from x = -1 m, y = -0.5 m): it covers whole cells.
    return t, t.add_track(0.40, 0.20)


def test_a_plate_carries_bekkers_force():
    t, i = plate_terrain()
    for z in (0.01, 0.03, 0.08):
        t.set_state(i, (0.0, 0.0, -z))
        w = t.evaluate(0.0)
        assert w["force_N"].shape == (1, 3)
        assert w["force_N"][0, 2] == pytest.approx(bekker_force(z), rel=1e-5)
        assert w["area_m2"][0] == pytest.approx(0.08, rel=1e-5)
        assert w["sinkage_front_m"][0] == pytest.approx(z, abs=1e-6)
        assert w["slip"][0] == 0.0


def test_a_step_writes_history_an_evaluation_does_not():
    t, i = plate_terrain()
    t.set_state(i, (0.0, 0.0, -0.06))
    t.evaluate(0.0)
    t.set_state(i, (0.0, 0.0, -0.03))
    fresh = t.evaluate(0.0)["force_N"][0, 2]
    assert fresh == pytest.approx(bekker_force(0.03), rel=1e-5)
    t.set_state(i, (0.0, 0.0, -0.06))
    t.step(0.0)
    t.set_state(i, (0.0, 0.0, -0.03))
    assert t.evaluate(0.0)["force_N"][0, 2] < 0.9 * fresh


def test_bad_handles_are_refused_in_one_line():
    t, _ = plate_terrain()
    with pytest.raises(rutgrid.RutgridError, match="^body 5 of 1: no such body$"):
        t.set_state(5, (0.0, 0.0, 0.0))
    for call in (lambda: t.belt_rows(5), lambda: t.set_belt(5, [])):
        with pytest.raises(rutgrid.RutgridError, match="^body 5 of 1: no such body$"):
            call()
    # A negative handle is refused the same way, not as an OverflowError.
    for call in (
        lambda: t.set_state(-1, (0.0, 0.0, 0.0)),
        lambda: t.belt_rows(-1),
        lambda: t.set_belt(-1, []),
    ):
        with pytest.raises(rutgrid.RutgridError, match="^body -1 of 1: no such body$"):
            call()
    assert t.n_bodies == 1
    arrays = t.evaluate(0.0)
    assert all(isinstance(v, np.ndarray) for v in arrays.values())


def test_numpy_in_and_a_saved_state(tmp_path):
    t, i = plate_terrain()
    t.set_state(i, np.array([0.0, 0.0, -0.03]), velocity_mps=np.zeros(3))
    assert t.step(0.0)["force_N"][0, 2] == pytest.approx(bekker_force(0.03), rel=1e-5)
    with pytest.raises(rutgrid.RutgridError, match="^center_m: 2 numbers; allowed 3$"):
        t.set_state(i, [0.0, 0.0])
    t.save_state(tmp_path / "plate.state")
    st = rutgrid.load_state(tmp_path / "plate.state")
    assert np.nanmax(np.asarray(st.field("depth"))) == pytest.approx(0.03, rel=1e-3)


def test_the_terrains_fields_read_back():
    t, i = plate_terrain()
    t.set_state(i, (0.0, 0.0, -0.03))
    t.step(0.0)
    depth = t.field("depth", (-0.3, 0.3, -0.2, 0.2))
    # Under the plate the soil is 3 cm down, less its rebound on lifting (none: still pressed).
    assert np.nanmax(np.asarray(depth)) == pytest.approx(0.03, rel=1e-3)


def test_a_belt_profile_moves_the_load_along_the_run():
    """A body given a belt profile (issue 41) presses with it: rows come back per node, they
    carry the straight run's load, and a belt sagging 1 cm below its line in the middle
    presses the middle rows harder than the ends."""
    t, i = plate_terrain()
    assert t.belt_rows(i) is None
    n = 21
    x = np.linspace(0.0, 1.0, n)
    t.set_belt(i, list(-0.01 * np.sin(np.pi * x)))
    t.set_state(i, [0.0, 0.0, -0.02])
    w = t.step(1e-3)
    rows = t.belt_rows(i)
    assert rows.shape == (n, 2)
    assert rows[:, 0].sum() == pytest.approx(w["normal_N"][0], rel=1e-3)
    # 3 cm deep in the middle, about 2 cm at the ends: (3/2)^0.48 = 1.21 on Bekker's curve.
    assert rows[n // 2, 0] > 1.15 * rows[1, 0]
    with pytest.raises(rutgrid.RutgridError, match="belt profile of 1 nodes"):
        t.set_belt(i, [0.0])


def test_values_no_run_can_take_are_refused_in_one_line():
    """The library checks what a caller passes (shapes, states, step lengths), so Python
    refuses what the C calls refuse, with the same words; the terrain stays as it was."""
    t, i = plate_terrain()
    for args in ((0.0, 0.2), (float("nan"), 0.2), (1e6, 0.2), (0.4, 0.2, -0.1), (0.4, 0.2, 0.0, 0.0, 100.0)):
        with pytest.raises(rutgrid.RutgridError, match=r"^track: length .*; allowed length and width \(0, 100\] m"):
            t.add_track(*args)
    assert t.n_bodies == 1
    with pytest.raises(rutgrid.RutgridError, match="^body 0: a state value is NaN; allowed finite values$"):
        t.set_state(i, (float("nan"), 0.0, 0.0))
    with pytest.raises(rutgrid.RutgridError, match=r"^body 0: pitch = 1.6 rad; allowed \(−π/2, π/2\)$"):
        t.set_state(i, (0.0, 0.0, 0.0), pitch=1.6)
    for dt in (-1.0, float("nan"), 2.0):
        for call in (t.step, t.evaluate):
            with pytest.raises(rutgrid.RutgridError, match=r"^dt_s = .*; allowed \[0, 1\] s$"):
                call(dt)
    t.set_state(i, (0.0, 0.0, -0.03))
    assert t.evaluate(0.0)["force_N"][0, 2] == pytest.approx(bekker_force(0.03), rel=1e-5)
