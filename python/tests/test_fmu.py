"""`rutgrid fmu`: the FMI 2.0 co-simulation FMU of a scene's terrain with its vehicle's
tracks as bodies. fmpy validates it, and fmpy's simulate_fmu with a prescribed motion (the
front-left track pressed 5 cm into the soil, then driven with its belt at 0.5 m/s over the
ground at 0.4 m/s) gives the forces the same motion gives through rutgrid.Terrain (1e-6)."""

from __future__ import annotations

import subprocess

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import rutgrid

from conftest import ADAPTER, XIA, png16, run_cli

CELL = 0.04
H = 0.01
STEPS = 30
# Where each track stands: the front-left one in the soil, the others lifted clear.
STAND = {
    "front_left": (1.1055, 0.8, -0.05),
    "front_right": (1.1055, -0.8, 1.0),
    "rear_left": (-1.1055, 0.8, 1.0),
    "rear_right": (-1.1055, -0.8, 1.0),
}


def motion(t):
    """Inputs at time t: pressed and standing for 0.1 s, then driven at 20 % slip."""
    driven = t >= 0.1 - 1e-9
    return {"vx": 0.4 if driven else 0.0, "belt": 0.5 if driven else 0.0}


@pytest.fixture(scope="module")
def fmu(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("fmu") / "xia.fmu"
    run_cli(cli, "fmu", str(XIA), "--set", f"terrain.cell_m={CELL}", "--out", str(out), "--quiet")
    return out


def test_fmpy_validates_the_fmu(fmu):
    assert validate_fmu(str(fmu)) == []
    md = fmpy.read_model_description(str(fmu))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert len(inputs) == 4 * 13 and len(outputs) == 4 * 13
    assert "front_left.belt" in inputs and "rear_right.Fz" in outputs


def test_the_fmu_gives_the_python_apis_forces(fmu, monkeypatch):
    monkeypatch.setenv("RUTGRID_FMU_ADAPTER", ADAPTER)
    md = fmpy.read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    t = np.round(np.arange(STEPS + 1) * H, 10)
    sig = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    sig["time"] = t
    for body, (x, y, z) in STAND.items():
        sig[f"{body}.x"], sig[f"{body}.y"], sig[f"{body}.z"] = x, y, z
    for k, tk in enumerate(t):
        m = motion(tk)
        sig["front_left.vx"][k], sig["front_left.belt"][k] = m["vx"], m["belt"]
    wanted = [
        "front_left.Fx",
        "front_left.Fz",
        "front_left.thrust",
        "front_left.My",
        "front_left.sinkage_rear",
        "front_left.slip",
    ]
    r = fmpy.simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=STEPS * H,
        step_size=H,
        output_interval=H,
        input=sig,
        output=wanted,
    )

    s = rutgrid.Scene.load(str(XIA))
    s.set("terrain.cell_m", CELL)
    terrain = rutgrid.Terrain(s, adapter=ADAPTER)
    ids = dict(zip(STAND, terrain.add_scene_tracks()))
    api = []
    for k in range(STEPS):
        m = motion(t[k])
        for body, (x, y, z) in STAND.items():
            moving = body == "front_left"
            terrain.set_state(
                ids[body],
                (x, y, z),
                velocity_mps=(m["vx"] if moving else 0.0, 0.0, 0.0),
                belt_mps=m["belt"] if moving else 0.0,
            )
        w = terrain.step(H)
        i = ids["front_left"]
        api.append(
            (
                w["force_N"][i, 0],
                w["force_N"][i, 2],
                w["thrust_N"][i],
                w["moment_Nm"][i, 1],
                w["sinkage_rear_m"][i],
                w["slip"][i],
            )
        )
    api = np.array(api)
    got = np.column_stack([r[n] for n in wanted])[-STEPS:]
    assert got[-1, 2] > 100.0, "the driven track pulls"
    assert got[-1, 5] == pytest.approx(0.2, rel=1e-5), "belt 0.5 m/s over ground 0.4 m/s"
    assert got[-1, 4] == pytest.approx(0.05, abs=1e-6), "the run's rear end 5 cm down, level"
    scale = np.abs(api).max(axis=0)
    np.testing.assert_allclose(got, api, rtol=1e-6, atol=1e-6 * scale.max())


def test_an_fmu_of_a_road_wheel_scene_says_its_tracks_are_rigid(cli, tmp_path):
    """The FMU carries no belt profile (docs/guide.md): `rutgrid fmu` on a scene with
    `[vehicle.track_system]` says so in one warning on stderr, --quiet or not; on a rigid
    scene it says nothing."""
    wheels = XIA.parent / "xia2023_four_track_road_wheels.toml"
    p = run_cli(cli, "fmu", str(wheels), "--set", f"terrain.cell_m={CELL}",
                "--out", str(tmp_path / "w.fmu"), "--quiet")
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: vehicle.track_system: not in the FMU"), p.stderr
    assert "rigid lower runs" in lines[0] and p.stdout == ""
    p = run_cli(cli, "fmu", str(XIA), "--set", f"terrain.cell_m={CELL}", "--out", str(tmp_path / "r.fmu"))
    assert p.stderr == "" and p.stdout.startswith("fmu: xia2023_four_track (4 bodies)")


def test_a_refused_step_tells_the_hosts_logger_why(fmu, monkeypatch):
    """A step the terrain refuses (a track turned past vertical) fails with fmi2Error, and
    the host's logger hears the one-line reason, naming the track as its variables do."""
    monkeypatch.setenv("RUTGRID_FMU_ADAPTER", ADAPTER)
    md = fmpy.read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    t = np.array([0.0, H])
    sig = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    sig["time"] = t
    for body, (x, y, z) in STAND.items():
        sig[f"{body}.x"], sig[f"{body}.y"], sig[f"{body}.z"] = x, y, z
    sig["front_left.pitch"] = 1.6
    heard = []

    def logger(env, instance, status, category, message):
        heard.append((status, category.decode(), message.decode()))

    with pytest.raises(Exception, match="fmi2DoStep"):
        fmpy.simulate_fmu(
            str(fmu), start_time=0.0, stop_time=H, step_size=H, input=sig, logger=logger
        )
    assert (3, "logError", "track front_left: body 0: pitch = 1.6 rad; allowed (−π/2, π/2)") in heard, heard


def test_an_fmu_without_its_adapter_names_the_hosts_variable(fmu, monkeypatch):
    """An FMU whose adapter cannot be had fails to instantiate, and the host's logger hears
    the remedy in the FMU's own terms (RUTGRID_FMU_ADAPTER), not the command line's flag."""
    heard = []

    def logger(env, instance, status, category, message):
        heard.append(message.decode())

    monkeypatch.setenv("WGPU_ADAPTER_NAME", "no adapter is called this")
    for value, want in (
        ("software", "or set RUTGRID_FMU_ADAPTER=cpu in the host's environment to run the CPU twins"),
        ("bogus", 'RUTGRID_FMU_ADAPTER: adapter "bogus": allowed auto, gpu, software, cpu'),
    ):
        monkeypatch.setenv("RUTGRID_FMU_ADAPTER", value)
        heard.clear()
        with pytest.raises(Exception):
            fmpy.simulate_fmu(str(fmu), start_time=0.0, stop_time=H, step_size=H, logger=logger)
        assert any(want in m for m in heard), heard
        assert not any("--adapter" in m for m in heard), heard


def test_a_library_that_is_not_librutgrid_is_refused(cli, tmp_path):
    """`--library` must name librutgrid: a file that is no ELF library with the FMU's entry
    points is refused in one line (packed, it failed in the host's loader), and no FMU is
    written."""
    out = tmp_path / "x.fmu"
    for lib in ("/etc/passwd", "/bin/ls"):
        p = run_cli(cli, "fmu", str(XIA), "--out", str(out), "--library", lib, check=False)
        assert p.returncode != 0 and p.stderr.count("\n") == 1, p.stderr
        assert p.stderr.startswith(f"error: --library {lib}: not librutgrid (no ELF library with fmi2Instantiate in it)"), p.stderr
        assert not out.exists()


def test_a_host_stepping_before_it_sets_any_input(fmu, monkeypatch):
    """fmpy with no input signal: every track stands at its inputs' start values, all at
    the origin, stacked (the contact kernel's general pipeline alone, which crashed
    lavapipe there, src/gpu/mod.rs). The steps run, and the stack at the surface carries
    nothing."""
    monkeypatch.setenv("RUTGRID_FMU_ADAPTER", ADAPTER)
    r = fmpy.simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=3 * H,
        step_size=H,
        output_interval=H,
        output=["front_left.Fz", "rear_right.Fz"],
    )
    assert len(r) >= 3
    assert np.all(r["front_left.Fz"] == 0.0) and np.all(r["rear_right.Fz"] == 0.0)


def test_an_fmu_carries_its_heightmap(cli, tmp_path, monkeypatch):
    """A scene's heightmap travels inside its FMU (resources/heightmap.png): the FMU of a
    scene named by its bare file name, beside its heightmap, steps after the original image
    is gone, and its pressed track carries what rutgrid.Terrain gives on the original."""
    monkeypatch.setenv("RUTGRID_FMU_ADAPTER", ADAPTER)
    png16(tmp_path / "hm.png", [[(x * 1500 + y * 700) % 65536 for x in range(40)] for y in range(8)])
    text = XIA.read_text().replace(
        "origin_m = [-3.5, -1.6]",
        'origin_m = [-3.5, -1.6]\nsurface = "heightmap"\nheightmap = "hm.png"\nheightmap_scale_m = 0.05',
    )
    assert "heightmap = " in text
    (tmp_path / "hm.toml").write_text(text)
    out = tmp_path / "hm.fmu"
    p = subprocess.run([str(cli), "fmu", "hm.toml", "--set", f"terrain.cell_m={CELL}", "--out", str(out),
                        "--quiet"], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = rutgrid.Scene.load(str(tmp_path / "hm.toml"))
    s.set("terrain.cell_m", CELL)
    terrain = rutgrid.Terrain(s, adapter=ADAPTER)
    ids = dict(zip(STAND, terrain.add_scene_tracks()))
    for body, (x, y, z) in STAND.items():
        terrain.set_state(ids[body], (x, y, z))
    for _ in range(3):
        w = terrain.step(H)
    api_fz = w["force_N"][ids["front_left"], 2]
    assert api_fz > 100.0, "the front-left track is pressed into the soil"
    (tmp_path / "hm.png").unlink()
    md = fmpy.read_model_description(str(out))
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    t = np.round(np.arange(4) * H, 10)
    sig = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    sig["time"] = t
    for body, (x, y, z) in STAND.items():
        sig[f"{body}.x"], sig[f"{body}.y"], sig[f"{body}.z"] = x, y, z
    r = fmpy.simulate_fmu(str(out), start_time=0.0, stop_time=3 * H, step_size=H, output_interval=H,
                          input=sig, output=["front_left.Fz"])
    assert r["front_left.Fz"][-1] == pytest.approx(api_fz, rel=1e-6)
