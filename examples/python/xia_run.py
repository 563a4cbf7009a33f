"""Run the Xia et al. 2023 four-track vehicle, plot sinkage and slip, show the rut field.

    python examples/python/xia_run.py --cell 0.04 --duration 10 --out out/py_xia

Writes OUT/sinkage_slip.png (matplotlib) and OUT/rut_field.png (imshow of the depth field),
and prints the summary of the time series as a pandas table when pandas is installed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rutgrid  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "scenes/xia2023_four_track.toml"))
    ap.add_argument("--cell", type=float, default=0.02, help="terrain.cell_m [m]")
    ap.add_argument("--duration", type=float, default=45.0, help="sim.duration_s [s]")
    ap.add_argument("--adapter", default="auto")
    ap.add_argument("--out", default="out/py_xia")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)

    scene = rutgrid.Scene.load(a.scene)
    scene.update({"terrain.cell_m": a.cell, "sim.duration_s": a.duration})
    if a.duration < 44.0:
        scene.set("report.window_s", [0.0, a.duration])
    sim = rutgrid.Simulation(scene, adapter=a.adapter)
    ts = sim.run(progress=True)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for name in sim.tracks:
        ax1.plot(ts["t_s"], 100 * ts[f"{name}.sinkage_rear_m"], label=name)
        ax2.plot(ts["t_s"], ts[f"{name}.slip"], label=name)
    ax1.set_ylabel("rear sinkage [cm]")
    ax2.set_ylabel("slip [-]")
    ax2.set_xlabel("t [s] (negative: settling)")
    ax1.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(out / "sinkage_slip.png", dpi=120)

    depth = sim.field("depth")
    fig, ax = plt.subplots(figsize=(12, 3))
    im = ax.imshow(100 * depth, origin="lower", extent=sim.extent, aspect="equal", cmap="viridis")
    fig.colorbar(im, ax=ax, label="rut depth [cm]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(out / "rut_field.png", dpi=120)
    print(f"{sim!r}: {ts.rows} rows, max rut depth {100 * depth.max():.1f} cm; wrote {out}")
    try:
        print(ts.to_pandas()[["t_s", "vx_mps", "front_left.slip", "rear_left.slip"]].describe())
    except ImportError:
        pass


if __name__ == "__main__":
    main()
