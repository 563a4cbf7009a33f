"""What a newcomer reaches for in the first hour: fields that know their coordinates, half-open
regions, a phase column, sweeps that keep the plan's adapter, soils by name, --unset, and
the ``rutgrid`` console entry the wheel installs."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import rutgrid
from conftest import ADAPTER, ROOT, XIA


@pytest.fixture(scope="module")
def ran(request):
    s = rutgrid.Scene.load(XIA)
    s.update({"terrain.cell_m": 0.04, "sim.settle_s": 1.0, "sim.duration_s": 1.0,
              "report.window_s": [0.0, 1.0]})
    sim = rutgrid.Simulation(s, adapter=ADAPTER)
    ts = sim.run(progress=False)
    return sim, ts


def test_a_region_is_half_open_and_the_field_knows_its_cells(ran):
    sim, _ = ran
    x0, x1, y0, y1 = sim.extent
    # 2 m by 1.2 m at 4 cm from the terrain's corner: 50 columns and 30 rows, not 51 and 31.
    f = sim.field("depth", region=(x0, x0 + 2.0, y0, y0 + 1.2))
    assert f.shape == (30, 50)
    assert isinstance(f, rutgrid.Field) and isinstance(f, np.ndarray)
    np.testing.assert_allclose(f.x, x0 + 0.02 + 0.04 * np.arange(50), rtol=0, atol=1e-9)
    np.testing.assert_allclose(f.y, y0 + 0.02 + 0.04 * np.arange(30), rtol=0, atol=1e-9)
    np.testing.assert_allclose(f.extent, (x0, x0 + 2.0, y0, y0 + 1.2), atol=1e-9)
    assert f.cell_m == 0.04 and f.name == "depth"
    # Two abutting regions tile the grid without a shared column.
    a = sim.field("depth", region=(x0, x0 + 1.0, y0, y0 + 1.2))
    b = sim.field("depth", region=(x0 + 1.0, x0 + 2.0, y0, y0 + 1.2))
    np.testing.assert_array_equal(np.hstack([a, b]), f)
    assert b.x[0] == pytest.approx(x0 + 1.02)
    # The whole terrain: its extent is the terrain's.
    whole = sim.field("depth")
    np.testing.assert_allclose(whole.extent, sim.extent, atol=1e-9)
    # Arrays derived with another shape drop the coordinates rather than keep wrong ones.
    assert f[:, :10].x is None


def test_tables_say_which_rows_are_settling(ran):
    _, ts = ran
    t = ts["t_s"]
    assert list(ts)[:2] == ["t_s", "phase"]
    assert set(ts["phase"][t < 0]) == {"settle"} and set(ts["phase"][t >= 0]) == {"run"}
    # Exact decimals: the rows are on the 0.1 s grid, so filters and joins work on t_s.
    assert 0.5 in set(t) and -0.5 in set(t)
    df = ts.to_pandas()
    assert (df[df.phase == "run"].t_s >= 0).all()


def test_sweep_run_keeps_the_plans_adapter(tmp_path):
    n = rutgrid.sweep_plan(str(ROOT / "sweeps" / "small_xia_speed.toml"), str(tmp_path / "s"), [], "cpu")
    assert n == 6
    assert rutgrid.sweep_run(str(tmp_path / "s"), 0) == "done"
    s = json.loads((tmp_path / "s" / "points" / "000000" / "summary.json").read_text())
    assert s["adapter"]["backend"] == "rust", s["adapter"]


def test_soils_by_name_and_unset():
    lib = rutgrid.soils()
    for name in ["lete_sand", "upland_sandy_loam", "rubicon_sandy_loam", "north_gower_clayey_loam",
                 "grenville_loam", "clayey_soil_thailand_38", "snow_us", "xia2023_seafloor_clay"]:
        assert name in lib, name
        assert lib[name]["source"], name
    assert lib["lete_sand"]["soil"]["kphi"] == 5301000.0
    s = rutgrid.Scene.load(XIA)
    assert s.get("soil.kcr") == 2450.0
    # A preset replaces the scene's whole soil: no rutted moduli, no Wong hump.
    s.set("soil.preset", "lete_sand")
    assert s.get("soil.kc") == 102000.0 and s.get("soil.kcr") is None
    assert s.get("soil.shear.model") == "jh"
    s.set("soil.c_pa", np.float32(900.0))
    assert s.get("soil.c_pa") == 900.0 and s.get("soil.kphi") == 5301000.0
    s.check()
    # --unset: the key goes, its default applies; a key the scene lacks is refused.
    x = rutgrid.Scene.load(XIA)
    x.unset("soil.nc")
    assert x.get("soil.nc") is None
    with pytest.raises(rutgrid.RutgridError, match=r"unset soil.nope: the scene does not set it; \[soil\] sets: "):
        x.unset("soil.nope")
    with pytest.raises(rutgrid.RutgridError, match=r"soil.preset.*\(`rutgrid.soils\(\)` lists them\)"):
        rutgrid.Scene.load(XIA).set("soil.preset", "no_such_soil")


def test_the_wheel_puts_rutgrid_on_path(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "rutgrid")
    assert os.access(exe, os.X_OK), "the wheel's console entry is missing"
    p = subprocess.run([exe, "soils", "lete_sand"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "kphi = 5301000.0" in p.stdout
    # The same command line as the binary: bad input is one line and a non-zero exit.
    bad = subprocess.run([exe, "run", "no/such.toml", "--out", str(tmp_path)], capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "no/such.toml" in bad.stderr
    # It speaks in flags, though it runs inside a Python process (whose calls name keywords).
    bad = subprocess.run([exe, "drawbar", str(ROOT / "scenes" / "lete_sand_track.toml"), "--slip",
                          "0.1:0.1:0.1", "--passes", "0", "--out", str(tmp_path / "d")],
                         capture_output=True, text=True, timeout=120)
    assert bad.stderr == "error: --passes 0: allowed 1 or more\n", bad.stderr
    # A sweep planned from the console entry calls the console entry, not python.
    p = subprocess.run([exe, "sweep", "plan", str(ROOT / "sweeps" / "small_xia_speed.toml"), "--out",
                        str(tmp_path / "s"), "--quiet"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    launcher = (tmp_path / "s" / "parallel.sh").read_text()
    assert exe in launcher and "python" not in launcher.split("RUTGRID=")[1].split("\n")[0]
