"""Shared fixtures: the repository, the CLI binary the Python results are compared with,
and a small Xia scene (4 cm grid, 1 s settle, 1.5 s drive) that runs in a few seconds."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

import rutgrid

ROOT = Path(__file__).resolve().parents[2]
XIA = ROOT / "scenes" / "xia2023_four_track.toml"
# The same overrides for the CLI (--set) and for Python (Scene.set).
SMALL = {
    "terrain.cell_m": 0.04,
    "sim.settle_s": 1.0,
    "sim.duration_s": 1.5,
    "report.window_s": [0.0, 1.5],
}
# The adapter both sides use: the tests run where the CLI's tests run (lavapipe in CI).
ADAPTER = os.environ.get("RUTGRID_TEST_ADAPTER", "auto")


def cli_sets(sets: dict) -> list:
    out = []
    for k, v in sets.items():
        if isinstance(v, list):
            v = "[" + ", ".join(repr(x) for x in v) + "]"
        out += ["--set", f"{k}={v}"]
    return out


@pytest.fixture(scope="session")
def cli() -> Path:
    exe = Path(os.environ.get("RUTGRID_BIN", ROOT / "target" / "release" / "rutgrid"))
    if not exe.exists():
        pytest.fail(f"the rutgrid binary {exe} is missing: cargo build --release (or set RUTGRID_BIN)")
    return exe


def run_cli(cli: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run([str(cli), *args], capture_output=True, text=True, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError(f"rutgrid {' '.join(args)} failed: {p.stderr}")
    return p


@pytest.fixture
def small_scene() -> rutgrid.Scene:
    s = rutgrid.Scene.load(XIA)
    s.update(SMALL)
    return s


def png16(path, rows):
    """A 16-bit grayscale PNG of `rows` (lists of 0…65535), written by hand (no imaging
    library in the test environment)."""
    import struct
    import zlib

    h, w = len(rows), len(rows[0])
    raw = b"".join(b"\x00" + b"".join(struct.pack(">H", v) for v in r) for r in rows)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw))
                     + chunk(b"IEND", b""))
