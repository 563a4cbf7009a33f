"""Hold the tracks' slip at a target by setting the sprocket speed from Python each step.

A traction controller in the loop: from t = --engage-s on, every step sets each side's
sprocket speed to what would give the target slip at the measured track speed (feed
forward, omega = v / (r * (1 - i*))) plus an integral correction on the measured slip of
that side's tracks. The Xia vehicle then speeds up until its water drag and soil
resistance balance the thrust at that slip.

    python examples/python/slip_controller.py --target 0.05 --cell 0.04 --duration 8

Prints the mean and the range of the controlled slip over the last --hold-s seconds and
exits non-zero when the mean misses the target by more than --band.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import rutgrid

ROOT = Path(__file__).resolve().parents[2]


def control(sim: rutgrid.Simulation, target: float, engage_s: float, gain: float = 4.0):
    """Run `sim` to the end under the controller; returns (t, slip per side) samples."""
    specs = sim.track_specs
    sides = {"left": [s for s in specs if s["side"] == "left"],
             "right": [s for s in specs if s["side"] == "right"]}
    trim = {"left": 0.0, "right": 0.0}
    samples = []
    while not sim.finished:
        sim.step(1)
        st = sim.state
        if st is None or st["t_s"] < engage_s:
            continue
        cmd = {}
        slips = {}
        for side, tracks in sides.items():
            if not tracks:
                continue
            # The side's measured slip and the belt speed its tracks have now.
            i = sum(st["tracks"][t["name"]]["slip"] for t in tracks) / len(tracks)
            slips[side] = i
            trim[side] += gain * (target - i) * sim.dt_s
            r = tracks[0]["sprocket_radius_m"]
            v = max(st["vx_mps"], 0.0)
            omega = v / (r * (1.0 - target)) * (1.0 + trim[side])
            cmd[side] = math.degrees(max(omega, 0.05 / r))
        sim.set_drive(left_dps=cmd.get("left"), right_dps=cmd.get("right"))
        samples.append((st["t_s"], slips))
    return samples


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "scenes/xia2023_four_track.toml"))
    ap.add_argument("--target", type=float, default=0.05, help="slip to hold [-]")
    ap.add_argument("--band", type=float, default=0.005, help="allowed |mean - target| [-]")
    ap.add_argument("--cell", type=float, default=0.04, help="terrain.cell_m [m]")
    ap.add_argument("--duration", type=float, default=8.0, help="sim.duration_s [s]")
    ap.add_argument("--engage-s", type=float, default=2.0, help="controller on from [s]")
    ap.add_argument("--hold-s", type=float, default=3.0, help="judged over the last [s]")
    ap.add_argument("--adapter", default="auto")
    a = ap.parse_args(argv)

    scene = rutgrid.Scene.load(a.scene)
    scene.update({
        "terrain.cell_m": a.cell,
        "sim.duration_s": a.duration,
        "report.window_s": [0.0, a.duration],
    })
    sim = rutgrid.Simulation(scene, adapter=a.adapter)
    samples = control(sim, a.target, a.engage_s)
    if sim.status != "ok":
        print(f"run stopped: {sim.status}", file=sys.stderr)
        return 2
    late = [s for t, s in samples if t >= a.duration - a.hold_s]
    vals = [v for s in late for v in s.values()]
    mean = sum(vals) / len(vals)
    print(
        f"slip held at {mean:.4f} (target {a.target}, band ±{a.band}) over the last "
        f"{a.hold_s} s: min {min(vals):.4f}, max {max(vals):.4f}; "
        f"vx {sim.state['vx_mps']:.3f} m/s"
    )
    return 0 if abs(mean - a.target) <= a.band else 1


if __name__ == "__main__":
    sys.exit(main())
