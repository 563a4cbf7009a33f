"""Missions from Python (docs/guide.md, "Missions"): the path the driver follows, the
mission's end, and a Python controller in place of the driver through ``set_drive``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import rutgrid
from conftest import ADAPTER, ROOT, SMALL, XIA, cli_sets, run_cli

CARRIER = ROOT / "tests" / "scenes" / "firm_carrier_path.toml"


def test_the_driver_s_path_and_the_mission_end_are_read_from_python():
    s = rutgrid.Scene.load(CARRIER)
    s.update({"sim.duration_s": 40.0})
    sim = rutgrid.Simulation(s, adapter=ADAPTER)
    path = sim.path
    assert path.shape == (2, 2)
    np.testing.assert_allclose(path, [[0.0, 0.0], [16.0, 0.0]])
    assert sim.mission is None
    ts = sim.run(progress=False)
    m = sim.mission
    assert m["status"] == "completed" and abs(m["x_m"] - 16.0) < 0.2
    # 16 m at 0.5 m/s, ramped at 0.1 m/s²: 36 s without slip; the crawler takes a little longer.
    assert abs(m["least_time_s"] - 36.0) < 1e-4 and m["least_time_s"] < m["t_s"]
    assert abs(ts["path.cross_track_m"][-1]) < 0.05


def test_a_python_controller_replaces_the_driver():
    # Hold the line y = 1 m (the start) by a proportional heading controller of our own:
    # the scene's driver would steer to y = 0.
    s = rutgrid.Scene.load(CARRIER)
    s.update({"sim.duration_s": 12.0})
    # The 12 s cannot hold the path's 36 s (16 m at 0.5 m/s): said as the CLI says it.
    assert any("sim.duration_s = 12 s is shorter than vehicle.path takes without slip, 36.0 s"
               in w for w in s.warnings)
    with pytest.warns(UserWarning, match="the mission will end incomplete"):
        sim = rutgrid.Simulation(s, adapter=ADAPTER)
    r = sim.track_specs[0]["sprocket_radius_m"]
    v = 0.4 / r * 180.0 / math.pi
    while not sim.finished:
        st = sim.state
        if st is not None and st["t_s"] >= 0.0:
            err = (1.0 - st["y_m"]) * 2.0 - math.radians(st["yaw_deg"]) * 3.0
            d = max(-0.5, min(0.5, err))
            sim.set_drive(v * (1.0 - d), v * (1.0 + d))
        sim.step(20)
    ts = sim.timeseries()
    late = ts["t_s"] > 8.0
    assert np.all(np.abs(ts["y_m"][late] - 1.0) < 0.1)
    # The driver's cross-track error is still measured: about 1 m left of its path.
    assert np.all(np.abs(ts["path.cross_track_m"][late] - 1.0) < 0.1)


def test_a_state_with_several_soils_keeps_its_soil_map(tmp_path):
    # A patch of a second soil across the carrier's start: the saved state's soil field,
    # virgin cells included, is the run's own.
    s = rutgrid.Scene.load(CARRIER)
    s.update({
        "sim.duration_s": 2.0,
        "vehicle.start_m": [0.0, 0.0],
        "soils": [{"kc": 6.9e3, "kphi": 752e3, "n": 0.66, "c_pa": 3700.0, "phi_deg": 29.8}],
        "soil_map": {"polygons": [{"soil": 1, "points": [[1.0, -8.0], [9.0, -8.0], [9.0, 0.3],
                                                         [1.0, 0.3]]}]},
    })
    with pytest.warns(UserWarning, match="shorter than vehicle.path takes without slip"):
        sim = rutgrid.Simulation(s, adapter=ADAPTER)
    sim.run(progress=False)
    sim.save_state(tmp_path / "s.state")
    st = rutgrid.load_state(tmp_path / "s.state")
    soil = st.field("soil")
    np.testing.assert_array_equal(soil, sim.field("soil"))
    assert set(np.unique(soil).tolist()) == {0.0, 1.0}
    np.testing.assert_array_equal(st.field("depth"), sim.field("depth"))


def test_lanes_and_the_field_report_equal_the_cli_s_files(cli, tmp_path):
    # Two 4 m lanes of the field crawler at 8 cm: sim.lanes() is lanes.csv, column by
    # column, and sim.field_report() is field.json.
    scene = ROOT / "scenes" / "nodule_field_lanes.toml"
    sets = {
        "terrain.cell_m": 0.08,
        "terrain.size_m": [12.0, 10.0],
        "vehicle.path.lanes.length_m": 4.0,
        "vehicle.path.lanes.count": 2,
        "sim.duration_s": 60.0,
    }
    s = rutgrid.Scene.load(scene)
    s.update(sets)
    sim = rutgrid.Simulation(s, adapter=ADAPTER)
    sim.run(progress=False)
    assert sim.mission["status"] == "completed"
    run_cli(cli, "run", str(scene), "--out", str(tmp_path / "m"), "--quiet",
            "--adapter", ADAPTER, *cli_sets(sets))
    lanes = sim.lanes()
    header = (tmp_path / "m" / "lanes.csv").read_text().splitlines()[0].split(",")
    ref = np.loadtxt(tmp_path / "m" / "lanes.csv", delimiter=",", skiprows=1, ndmin=2)
    assert list(lanes.keys()) == header and lanes.rows == 2
    for i, name in enumerate(header):
        np.testing.assert_array_equal(lanes[name], ref[:, i], err_msg=name)
    assert sim.field_report() == json.loads((tmp_path / "m" / "field.json").read_text())
    # Without a path there are no lanes; the field report is the grid's all the same.
    plain = rutgrid.Scene.load(XIA)
    plain.update(SMALL)
    other = rutgrid.Simulation(plain, adapter=ADAPTER)
    other.step(10)
    assert other.lanes() is None
    assert other.field_report()["depth_histogram"][0]["from_m"] == 0.0
