"""A drawbar sweep from Python: pull vs slip for the two Janarthanan configurations.

    python examples/python/drawbar_sweep.py --cell 0.04 --slips 0.05,0.1,0.2,0.3,0.5

Each scene's rig is one track at its share of the weight; the whole vehicle's pull is the
track's times the number of tracks. Writes OUT/drawbar_sweep.png and prints both tables.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rutgrid  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CASES = [("two tracks", "scenes/janarthanan2024_two_track.toml", 2),
         ("four tracks", "scenes/janarthanan2024_four_track.toml", 4)]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cell", type=float, default=0.02, help="terrain.cell_m [m]")
    ap.add_argument("--slips", default="0.05,0.1,0.2,0.3,0.4,0.5")
    ap.add_argument("--adapter", default="auto")
    ap.add_argument("--out", default="out/py_drawbar")
    a = ap.parse_args(argv)
    slips = [float(s) for s in a.slips.split(",")]
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 5))
    for label, path, count in CASES:
        scene = rutgrid.Scene.load(ROOT / path)
        scene.set("terrain.cell_m", a.cell)
        t = rutgrid.drawbar(scene, slips, adapter=a.adapter)
        ax.plot(t["slip"], count * t["drawbar_pull_N"] / 1000, "o-", label=f"{label} (x{count})")
        print(label)
        print(t.to_pandas()[["slip", "thrust_N", "drawbar_pull_N", "drawbar_pull_estimate_N", "sinkage_rear_m"]].to_string(index=False))
    ax.set_xlabel("slip [-]")
    ax.set_ylabel("vehicle drawbar pull [kN]")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "drawbar_sweep.png", dpi=120)
    print(f"wrote {out / 'drawbar_sweep.png'}")


if __name__ == "__main__":
    main()
