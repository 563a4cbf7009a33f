"""Bad input raises RutgridError with the CLI's one-line message; nothing crashes the
interpreter (a crash would take pytest down with it and fail the run)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import rutgrid
from conftest import ADAPTER, XIA, run_cli


def cli_error(cli, *args) -> str:
    p = run_cli(cli, *args, check=False)
    assert p.returncode != 0
    line = p.stderr.strip()
    assert line.startswith("error: ") and "\n" not in line, p.stderr
    return line[len("error: "):]


@pytest.mark.parametrize(
    "key,value,cli_value",
    [
        ("soil.nope", 1, "1"),
        ("terrain.cell_m", "abc", "abc"),
        ("vehicle.tracks[9].length_m", 1.0, "1.0"),
        ("soil.shear.model", "mohr", "mohr"),
    ],
)
def test_a_bad_key_or_type_raises_the_cli_message_at_set(cli, key, value, cli_value):
    s = rutgrid.Scene.load(XIA)
    with pytest.raises(rutgrid.RutgridError) as e:
        s.set(key, value)
    # The CLI's message, in Python's words: an override is `set KEY=VALUE`, not `--set`.
    want = cli_error(cli, "run", str(XIA), "--out", "/tmp/never", "--set", f"{key}={cli_value}")
    assert str(e.value) == want.replace("--set ", "set ", 1)
    assert s.overrides == []  # unchanged
    s.check()


@pytest.mark.parametrize(
    "key,value,cli_value",
    [
        ("terrain.cell_m", -1.0, "-1.0"),
        ("soil.n", 7.0, "7.0"),
        ("sim.duration_s", 2.0, "2.0"),  # the report window [5, 44] no longer fits
        ("vehicle.start_m", [500.0, 0.0], "[500.0, 0.0]"),
    ],
)
def test_a_bad_range_raises_the_cli_message_when_used(cli, key, value, cli_value):
    s = rutgrid.Scene.load(XIA)
    s.set(key, value)
    want = cli_error(cli, "run", str(XIA), "--out", "/tmp/never", "--set", f"{key}={cli_value}")
    with pytest.raises(rutgrid.RutgridError) as e:
        s.check()
    assert str(e.value) == want
    with pytest.raises(rutgrid.RutgridError) as e:
        rutgrid.Simulation(s, adapter="cpu")
    assert str(e.value) == want


def test_files_that_are_not_scenes(cli, tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(rutgrid.RutgridError) as e:
        rutgrid.Scene.load(missing)
    assert str(e.value) == cli_error(cli, "run", str(missing), "--out", str(tmp_path / "o"))
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"[terrain\x00\xff")
    with pytest.raises(rutgrid.RutgridError) as e:
        rutgrid.Scene.load(bad)
    assert str(e.value) == cli_error(cli, "run", str(bad), "--out", str(tmp_path / "o"))
    with pytest.raises(rutgrid.RutgridError, match="not a rutgrid state"):
        rutgrid.load_state(bad)
    with pytest.raises(rutgrid.RutgridError):
        rutgrid.Scene.from_toml("scene = 'x'\n[vehicle]\nmass_kg = 'heavy'\n")


def test_bad_arguments_raise_and_leave_the_simulation_usable(small_scene):
    with pytest.raises(rutgrid.RutgridError, match="allowed auto, gpu, software, cpu"):
        rutgrid.Simulation(small_scene, adapter="quantum")
    for v in [float("nan"), float("inf"), {"a": 1}, object(), None]:
        with pytest.raises(rutgrid.RutgridError):
            small_scene.set("terrain.cell_m", v)
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    sim.step(3)
    with pytest.raises(rutgrid.RutgridError, match="unknown field"):
        sim.field("temperature")
    with pytest.raises(rutgrid.RutgridError, match="outside the terrain"):
        sim.field("depth", region=(500.0, 501.0, 0.0, 1.0))
    for region in [(float("nan"), 1.0, 0.0, 1.0), (1.0, 1.0, 1.0)]:
        with pytest.raises((rutgrid.RutgridError, TypeError, ValueError)):
            sim.field("depth", region=region)
    with pytest.raises(rutgrid.RutgridError, match="allowed"):
        sim.set_drive(left_dps=1e9)
    with pytest.raises(rutgrid.RutgridError, match="allowed"):
        sim.set_drive(right_dps=float("nan"))
    with pytest.raises(rutgrid.RutgridError, match="map"):
        sim.render_png("/tmp/x.png", map="colourful")
    with pytest.raises(rutgrid.RutgridError):
        sim.render_png("/tmp/x.png", size=(0, 10))
    with pytest.raises(rutgrid.RutgridError):
        sim.save_state(XIA / "s.state")  # under a file, not a folder
    with pytest.raises(rutgrid.RutgridError, match="at least one slip"):
        rutgrid.drawbar(XIA.parent / "lete_sand_track.toml", [])
    with pytest.raises(rutgrid.RutgridError):
        rutgrid.drawbar(XIA.parent / "lete_sand_track.toml", [3.0])
    with pytest.raises(rutgrid.RutgridError):
        rutgrid.plate(XIA)  # no [plate] table
    # Still the same run after every refusal.
    assert sim.step(2) == 2 and sim.status == "ok"
    assert np.isfinite(sim.field("depth")).all()


def test_a_str_is_taken_as_a_string_and_a_key_path_holds_no_equals():
    """Issue 39, class 9: a Python str is text, never TOML read again, and a key holding
    '=' (which would be split there) is refused naming it."""
    s = rutgrid.Scene.load(XIA)
    for text in ["true", "1.5", "[1, 2]", 'say "hi"\n\\ \x1b[31m', "a = 1"]:
        s.set("description", text)
        assert s.get("description") == text
    s.set("soil.shear.model", "wong")  # a str where the key takes a name
    assert s.get("soil.shear.model") == "wong"
    s.update({"description": "false"})
    assert s.get("description") == "false"
    s.check()
    before = s.overrides
    for key in ["soil.c_pa=5", "soil..c_pa", "", "soil.c pa", "tracks[x].length_m"]:
        with pytest.raises(rutgrid.RutgridError) as e:
            s.set(key, 3.0)
        assert "not a key path" in str(e.value) and repr(key) in str(e.value).replace('"', "'")
        with pytest.raises(rutgrid.RutgridError, match="not a key path"):
            s.update({key: 3.0})
        with pytest.raises(rutgrid.RutgridError, match="not a key path"):
            s.unset(key)
    assert s.overrides == before


def test_an_integer_past_64_bits_is_refused_as_such():
    """TOML's integers are 64-bit: a larger Python int is refused naming it, not read back
    as a string ("invalid type: string"), and the scene stays as it was."""
    s = rutgrid.Scene.load(XIA)
    before = s.overrides
    for key in ["soil.n", "sim.duration_s"]:
        with pytest.raises(rutgrid.RutgridError, match=r"10{30}: an integer past TOML's 64-bit"):
            s.set(key, 10**30)
    with pytest.raises(rutgrid.RutgridError, match="64-bit"):
        s.update({"soil.layers": [{"top_m": -(2**64)}]})
    assert s.overrides == before
    s.set("terrain.size_m", [2**62, 3])  # in range: on to the scene's own check
    with pytest.raises(rutgrid.RutgridError, match="terrain.size_m"):
        s.check()


def test_a_reversed_region_is_refused_as_the_cli_refuses_it(cli, small_scene, tmp_path):
    """Issue 39, class 10: field() on a reversed region is refused where the CLI refuses
    --region (the same check), in Python's words, and swaps nothing."""
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    sim.step(1)
    ok = sim.field("depth", region=(0.0, 1.0, -0.5, 0.5))
    assert ok.shape[0] > 0 and ok.shape[1] > 0
    for region in [(1.0, 0.0, -0.5, 0.5), (0.0, 1.0, 0.5, -0.5), (0.0, 0.0, -0.5, 0.5)]:
        want = r"^region=\(.*\): expected \(x0, x1, y0, y1\) in metres, finite, with x1 > x0 and y1 > y0$"
        with pytest.raises(rutgrid.RutgridError, match=want):
            sim.field("depth", region=region)
        with pytest.raises(rutgrid.RutgridError, match=want):
            sim.render_png(str(tmp_path / "x.png"), region=region)
    x0, x1, y0, y1 = (1.0, 0.0, -0.5, 0.5)
    msg = cli_error(cli, "run", str(XIA), "--out", str(tmp_path / "o"),
                    "--region", f"{x0}:{x1}:{y0}:{y1}")
    assert "--region" in msg and "X1 > X0" in msg


def test_refusals_name_keyword_arguments_not_flags(cli, small_scene, tmp_path, monkeypatch):
    """A refusal of a call's argument names the keyword and its value as Python writes them
    (size=(0, 0)), not the CLI's flag (--size 0x0), which the same check names on the
    command line; where a refusal suggests another argument, it is one the call takes."""
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    sim.step(1)
    png = str(tmp_path / "x.png")
    rig = XIA.parent / "lete_sand_track.toml"
    cases = [
        (lambda: sim.render_png(png, size=(0, 0)), r"^size=\(0, 0\): expected \(width, height\) in pixels"),
        (lambda: sim.render_png(png, range=(1.0, 0.0)), r"^range=\(1, 0\): expected \(lo, hi\), finite, with hi > lo"),
        (lambda: sim.render_png(png, region=(100.0, 101.0, 0.0, 1.0)), r"^region=\(100, 101, 0, 1\) lies outside the terrain"),
        (lambda: rutgrid.drawbar(rig, [0.1], passes=0, adapter="cpu"), r"^passes=0: allowed 1 or more$"),
        (lambda: rutgrid.drawbar(small_scene, [0.1], track="nope", adapter="cpu"), r'^track="nope": .* has no such track; allowed front_left'),
        (lambda: rutgrid.drawbar(rig, [0.1], track="x", adapter="cpu"), r'^track="x": .* has a \[rig\]; track builds .*or leave track unset\)$'),
        (lambda: rutgrid.plate(XIA, adapter="cpu"), r"plate: missing; `rutgrid.plate` needs a \[plate\] table$"),
        (lambda: rutgrid.Simulation(rig, adapter="cpu"), r"vehicle: missing; `rutgrid.Simulation` needs a \[vehicle\] table$"),
    ]
    # A pixel of a 1 x 1 map of a 2 cm grid would pool more cells than a kernel loop visits.
    fine = rutgrid.Scene.load(XIA)
    fine.set("terrain.cell_m", 0.02)
    fine_sim = rutgrid.Simulation(fine, adapter=ADAPTER)
    cases.append((lambda: fine_sim.render_png(png, size=(1, 1)),
                  r"^size=\(1, 1\): a pixel would pool .* use at least \(\d+, \d+\) px$"))
    for call, want in cases:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a refused scene says no warnings first
            with pytest.raises(rutgrid.RutgridError, match=want) as e:
                call()
        assert "--" not in str(e.value), str(e.value)
    # No adapter to open: the remedy is the argument, not the flag.
    monkeypatch.setenv("WGPU_ADAPTER_NAME", "no adapter is named this")
    with pytest.raises(rutgrid.RutgridError, match=r'; install a Vulkan driver .* or pass adapter="cpu" to run the CPU twins$'):
        rutgrid.Simulation(small_scene, adapter="auto")
    monkeypatch.delenv("WGPU_ADAPTER_NAME")
    # The CLI, the same checks: its flags.
    assert cli_error(cli, "drawbar", str(rig), "--slip", "0.1:0.1:0.1", "--passes", "0",
                     "--out", str(tmp_path / "d")) == "--passes 0: allowed 1 or more"


def test_units_are_caught_before_the_run(small_scene):
    """A unit mistake is refused as the CLI refuses it; an angle in radians is a warning,
    a UserWarning when the simulation is built (issue 38, item 4)."""
    s = small_scene
    assert s.warnings == []
    light = rutgrid.Scene.load(s.path)
    light.set("vehicle.mass_kg", 7.0)
    with pytest.raises(rutgrid.RutgridError, match="under 1 µm"):
        light.check()
    s.set("soil.phi_deg", 0.105)
    assert len(s.warnings) == 1 and "radians?" in s.warnings[0]
    with pytest.warns(UserWarning, match="soil.phi_deg = 0.105"):
        rutgrid.Simulation(s, adapter="cpu")


def test_get_refuses_a_key_path_no_scene_holds():
    """A misspelt key path is refused by get as set refuses it (it read None, as a key left
    to its default does); a key the scene leaves unset still gives None."""
    s = rutgrid.Scene.load(XIA)
    for key, field in [("soil.kphy", "kphy"), ("vehicle.tracks[0].lenght_m", "lenght_m"), ("nope", "nope")]:
        with pytest.raises(rutgrid.RutgridError, match=f"unknown field `{field}`"):
            s.get(key)
    assert s.get("vehicle.track_system.road_wheel_radius_m") is None
    assert s.get("vehicle.tracks[9].width_m") is None
    assert s.get("vehicle.tracks[0].length_m") == 1.41
