"""A run through Python gives the CLI's numbers: the same rows stepped from Python write a
byte-identical timeseries.csv, the arrays equal the CSV's values, and the fields equal the
CLI's exported .npy files."""

from __future__ import annotations

import json

import numpy as np
import pytest

import rutgrid
from conftest import ADAPTER, SMALL, XIA, cli_sets, png16, run_cli


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory, cli):
    out = tmp_path_factory.mktemp("cli_run")
    run_cli(cli, "run", str(XIA), "--out", str(out), "--export", "--quiet",
            "--adapter", ADAPTER, *cli_sets(SMALL))
    return out


def test_stepped_from_python_gives_a_byte_identical_csv(cli_run, small_scene, tmp_path):
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    # Odd chunks, so the rows do not line up with the calls.
    while not sim.finished:
        sim.step(7)
    assert sim.status == "ok"
    sim.write_csv(tmp_path / "timeseries.csv")
    assert (tmp_path / "timeseries.csv").read_bytes() == (cli_run / "timeseries.csv").read_bytes()


def test_run_arrays_equal_the_cli_csv(cli_run, small_scene):
    ts = rutgrid.Simulation(small_scene, adapter=ADAPTER).run(progress=False)
    header = (cli_run / "timeseries.csv").read_text().splitlines()[0].split(",")
    data = np.loadtxt(cli_run / "timeseries.csv", delimiter=",", skiprows=1)
    # The table adds `phase` beside t_s; every other column is the CSV's.
    assert list(ts.keys()) == header[:1] + ["phase"] + header[1:]
    for i, name in enumerate(header):
        # The CSV holds the shortest round-trip text of each f64: parsing it is exact.
        np.testing.assert_array_equal(ts[name], data[:, i], err_msg=name)
    df = ts.to_pandas()
    assert df.shape == (data.shape[0], data.shape[1] + 1)
    assert [c for c in df.columns if c != "phase"] == header


def test_fields_equal_the_exported_npy(cli_run, small_scene):
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    sim.run(progress=False)
    meta = json.loads((cli_run / "depth.json").read_text())
    for name in ["depth", "surface"]:
        f = sim.field(name)
        ref = np.load(cli_run / f"{name}.npy")
        assert f.dtype == np.float32 and f.ndim == 2
        assert f.shape == (meta["ny"], meta["nx"]) == ref.shape
        np.testing.assert_array_equal(f, ref, err_msg=name)
    depth = sim.field("depth")
    # Units: metres, positive down; the ruts are as deep as the tracks' reported sinkage.
    st = sim.state
    sink = max(st["tracks"][t]["sinkage_rear_m"] for t in sim.tracks)
    assert 0.2 < depth.max() < 0.5
    assert abs(depth.max() - sink) < 0.05, (depth.max(), sink)
    np.testing.assert_allclose(sim.field("surface") + depth, 0.0, atol=1e-6)


def test_a_region_reads_the_same_cells(small_scene):
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    sim.run(progress=False)
    full = sim.field("depth")
    x0, x1, y0, y1 = sim.extent
    h = 0.04
    # Half-open: the cells whose centres lie in [x0, x1) x [y0, y1) (corners kept off
    # cell centres).
    r = (-0.99, 1.01, 0.41, 1.21)
    part = sim.field("depth", region=r)
    first = lambda v, o: int(np.ceil((v - o) / h - 0.5))  # noqa: E731
    i0, j0 = first(r[0], x0), first(r[2], y0)
    i1, j1 = first(r[1], x0), first(r[3], y0)
    assert part.shape == (j1 - j0, i1 - i0)
    assert part.x[0] >= r[0] and part.x[-1] < r[1] and part.y[0] >= r[2] and part.y[-1] < r[3]
    np.testing.assert_array_equal(part, full[j0:j0 + part.shape[0], i0:i0 + part.shape[1]])
    assert part.max() > 0.2  # the left ruts are in it
    for name in rutgrid.field_names():
        a = sim.field(name, region=r)
        assert a.shape == part.shape and np.isfinite(a).all(), name
    passes = sim.field("passes")
    assert passes.max() >= 2  # the rear tracks ran in the front tracks' ruts
    assert set(np.unique(passes)) <= set(range(0, 16))


def test_state_file_round_trip(small_scene, tmp_path, cli):
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    sim.run(progress=False)
    sim.save_state(tmp_path / "s.state")
    st = rutgrid.load_state(tmp_path / "s.state")
    np.testing.assert_array_equal(st.field("depth"), sim.field("depth"))
    assert st.extent == sim.extent
    st.render_png(tmp_path / "a.png", size=(400, 60), adapter=ADAPTER)
    run_cli(cli, "render", str(tmp_path / "s.state"), "--out", str(tmp_path / "b.png"),
            "--size", "400x60", "--adapter", ADAPTER)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    sim.render_png(tmp_path / "c.png", size=(400, 60))
    assert (tmp_path / "c.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_plate_and_drawbar_tables_equal_the_cli(cli, tmp_path):
    plate_scene = XIA.parent / "xia2023_plate.toml"
    sets = {"terrain.cell_m": 0.04}
    s = rutgrid.Scene.load(plate_scene)
    s.update(sets)
    t = rutgrid.plate(s, adapter=ADAPTER)
    run_cli(cli, "plate", str(plate_scene), "--out", str(tmp_path / "p"), "--quiet",
            "--adapter", ADAPTER, *cli_sets(sets))
    ref = np.loadtxt(tmp_path / "p" / "plate.csv", delimiter=",", skiprows=1, ndmin=2)
    header = (tmp_path / "p" / "plate.csv").read_text().splitlines()[0].split(",")
    assert list(t.keys()) == header
    for i, name in enumerate(header):
        np.testing.assert_array_equal(t[name], ref[:, i], err_msg=name)

    lete = XIA.parent / "lete_sand_track.toml"
    sets = {"terrain.cell_m": 0.05}
    s = rutgrid.Scene.load(lete)
    s.update(sets)
    t = rutgrid.drawbar(s, [0.1, 0.3], adapter=ADAPTER)
    run_cli(cli, "drawbar", str(lete), "--slip", "0.1:0.3:0.2", "--out", str(tmp_path / "d"),
            "--quiet", "--adapter", ADAPTER, *cli_sets(sets))
    ref = np.loadtxt(tmp_path / "d" / "drawbar.csv", delimiter=",", skiprows=1, ndmin=2)
    header = (tmp_path / "d" / "drawbar.csv").read_text().splitlines()[0].split(",")
    assert list(t.keys()) == header and t.rows == 2
    for i, name in enumerate(header):
        np.testing.assert_array_equal(t[name], ref[:, i], err_msg=name)


def test_the_cpu_twins_agree_with_the_kernels(small_scene):
    a = rutgrid.Simulation(small_scene, adapter="cpu")
    b = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    assert (a.adapter, a.backend) == ("CPU twin", "rust")
    a.step(300)
    b.step(300)
    sa, sb = a.state, b.state
    assert sa["t_s"] == sb["t_s"]
    for t in a.tracks:
        za, zb = sa["tracks"][t]["sinkage_rear_m"], sb["tracks"][t]["sinkage_rear_m"]
        assert abs(za - zb) <= 1e-3 * abs(zb) + 1e-6, (t, za, zb)


def test_the_rig_from_a_vehicle_track_equals_the_cli(cli, tmp_path):
    """Without [rig], drawbar builds the rig from the named vehicle track, as
    ``rutgrid drawbar --track`` does; an old column name says its new one."""
    sets = {"terrain.cell_m": 0.05}
    s = rutgrid.Scene.load(XIA)
    s.update(sets)
    t = rutgrid.drawbar(s, [0.2], adapter=ADAPTER, track="rear_left")
    run_cli(cli, "drawbar", str(XIA), "--slip", "0.2:0.2:0.1", "--track", "rear_left",
            "--out", str(tmp_path / "d"), "--quiet", "--adapter", ADAPTER, *cli_sets(sets))
    ref = np.loadtxt(tmp_path / "d" / "drawbar.csv", delimiter=",", skiprows=1, ndmin=2)
    header = (tmp_path / "d" / "drawbar.csv").read_text().splitlines()[0].split(",")
    for i, name in enumerate(header):
        np.testing.assert_array_equal(t[name], ref[:, i], err_msg=name)
    assert t["drawbar_pull_N"][0] == t["thrust_N"][0] - t["R_grid_N"][0]
    with pytest.raises(KeyError, match="drawbar_grid_N is now drawbar_pull_N"):
        t["drawbar_grid_N"]
    with pytest.raises(rutgrid.RutgridError, match="no such track"):
        rutgrid.drawbar(s, [0.2], adapter=ADAPTER, track="nope")


def test_a_scenes_text_gives_the_same_scene_from_another_folder(tmp_path):
    """Scene.to_toml() is the scene, not the file's words: written into another folder (or
    read back with no path at all), it keeps the scene's name, its overrides and its
    heightmap, which the file names relative to its own folder."""
    src = tmp_path / "a"
    src.mkdir()
    png16(src / "hm.png", [[(x * 1500 + y * 700) % 65536 for x in range(40)] for y in range(8)])
    text = XIA.read_text().replace('scene = "xia2023_four_track"\n', "").replace(
        "origin_m = [-3.5, -1.6]",
        'origin_m = [-3.5, -1.6]\nsurface = "heightmap"\nheightmap = "hm.png"\nheightmap_scale_m = 0.05',
    )
    assert "heightmap = " in text and "\nscene = " not in text
    (src / "hill.toml").write_text(text)
    s = rutgrid.Scene.load(str(src / "hill.toml"))
    s.set("terrain.cell_m", 0.08)
    want = rutgrid.Terrain(s, adapter="cpu").field("surface")
    assert np.ptp(want) > 0.01, "the heightmap shapes the surface"
    (tmp_path / "b").mkdir()
    copy = tmp_path / "b" / "copy.toml"
    copy.write_text(s.to_toml())
    for again in (rutgrid.Scene.load(str(copy)), rutgrid.Scene.from_toml(s.to_toml())):
        assert again.name == "hill"
        assert again.get("terrain.cell_m") == 0.08
        np.testing.assert_array_equal(rutgrid.Terrain(again, adapter="cpu").field("surface"), want)

