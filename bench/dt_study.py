#!/usr/bin/env python3
"""How large may sim.dt_s be? Runs a scene at several time steps and compares every summary
mean with the smallest step's run.

    python3 bench/dt_study.py [--scene scenes/xia2023_four_track.toml] [--adapter cpu]
                              [--dt 0.001,0.002,0.004] [--set KEY=VALUE ...] [--out DIR]
                              [--compare-only]

A mean agrees when |m(dt) - m(ref)| <= 1 % (--tolerance) of max(|m(ref)|, floor): the floor keeps
quantities whose mean is near zero in a symmetric run (lateral offset, roll, yaw, the
grid's net drawbar) from being judged by their relative round-off. Floors, by unit:
forces 1 % of the vehicle's total mean normal load, torques that force times 0.1 m,
powers that force times 0.1 m/s, angles 1 degree, yaw rates 0.1 degree/s, speeds 1 mm/s,
lengths and sinkages 1 cm, slips 0.001, the tractive efficiency 0.05, times 1 s.
A run shows a limit cycle when a track's thrust, over the report window's output rows,
changes sign between rows where it exceeds 1 % of the total normal load, or varies from row
to row (RMS of the row-to-row change) by more than 10 % of its mean magnitude (floored at
that 1 %): the surge of a shear force that flips with the slip velocity showed as both.
A mission's runs (DIR/<dt>/lanes.csv) are compared lane by lane as well: each lane's
mid-lane slips (the whole-window means mix in the headland turns, where an inner track
creeping at a few cm/s has a slip far past 1), its mid-lane sinkage, and the row-to-row
thrust (RMS of the change over the mean) of every lane after the first, over its mid-lane
rows.
Writes DIR/dt_study.json and prints a table (Markdown). Needs the release binary
(cargo build --release).
"""
import csv
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def flat(d, pre=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat(v, pre + k + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[pre + k] = float(v)
    return out


def floor_of(key, load_n):
    leaf = key.rsplit(".", 1)[-1]
    if leaf.endswith("_N"):
        return 0.01 * load_n
    if leaf.endswith("_Nm"):
        return 0.001 * load_n
    if leaf.endswith("_deg"):
        return 1.0
    if leaf.endswith("_dps"):
        return 0.1
    if leaf.endswith("_mps"):
        return 1e-3
    if leaf.endswith("_W"):
        return 0.01 * load_n * 0.1
    if leaf == "tractive_efficiency":
        # The drawbar force's floor times the speed over the input power (about 0.08 for
        # the Xia vehicle): a near-zero drawbar makes a near-zero efficiency.
        return 0.05
    if leaf.endswith("_m"):
        return 1e-2
    if leaf == "slip":
        return 1e-3
    if leaf.endswith("_s"):
        return 1.0
    return 0.0


def thrust_jitter(path, window, load_n):
    """(largest RMS row-to-row thrust change over |mean| of any track, sign changes) over the
    report window's rows of DIR/timeseries.csv."""
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if window[0] <= float(r["t_s"]) <= window[1]]
    if len(rows) < 3:
        return 0.0, 0
    keys = [k for k in rows[0] if k.endswith(".thrust_N") and not k.startswith(("inner.", "outer."))]
    worst, flips = 0.0, 0
    for k in keys:
        v = [float(r[k]) for r in rows]
        d = [b - a for a, b in zip(v, v[1:])]
        rms = (sum(x * x for x in d) / len(d)) ** 0.5
        mean = abs(sum(v) / len(v))
        worst = max(worst, rms / max(mean, 0.01 * load_n))
        big = 0.01 * load_n
        flips += sum(1 for a, b in zip(v, v[1:]) if max(abs(a), abs(b)) > big and (a > 0) != (b > 0))
    return worst, flips


def lane_means(run_dir):
    """{lane: {quantity: mid-lane value}} from DIR/lanes.csv (None without one), with each
    later lane's row-to-row thrust over its mid-lane rows ("thrust_jitter.<side>")."""
    path = os.path.join(run_dir, "lanes.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        lanes = list(csv.DictReader(f))
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    out = {}
    for ln in lanes:
        k = int(ln["lane"])
        m = {q: float(v) for q, v in ln.items() if q.startswith("mid.") and q != "mid.rows"}
        on = [r for r in rows if float(r["path.lane"]) == k and float(r["t_s"]) > 0.0]
        if not on:
            continue
        # The lane's middle as lanes.csv takes it (src/output/mission.rs, LANE_MIDDLE_SHARE):
        # the rows in the middle 60 % of its distance along the path.
        s_m = [float(r["path.s_m"]) for r in on]
        margin = 0.2 * (max(s_m) - min(s_m))
        mid = [r for r, v in zip(on, s_m) if min(s_m) + margin <= v <= max(s_m) - margin]
        for side in [q[:-len(".thrust_N")] for q in (rows[0] if rows else {})
                     if q.endswith(".thrust_N") and not q.startswith(("inner.", "outer."))]:
            v = [float(r[side + ".thrust_N"]) for r in mid]
            if k > 1 and len(v) > 2:
                d = [b - a for a, b in zip(v, v[1:])]
                mean = abs(sum(v) / len(v))
                m["thrust_jitter." + side] = (sum(x * x for x in d) / len(d)) ** 0.5 / max(mean, 1e-9)
        out[k] = m
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes/xia2023_four_track.toml"))
    ap.add_argument("--adapter", default="cpu")
    ap.add_argument("--dt", default="0.001,0.002,0.004")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--out", default=os.path.join(ROOT, "target/dt_study"))
    ap.add_argument("--tolerance", type=float, default=0.01)
    ap.add_argument("--compare-only", action="store_true",
                    help="compare runs already in --out (DIR/<dt>/summary.json)")
    a = ap.parse_args()
    dts = [s.strip() for s in a.dt.split(",") if s.strip()]
    exe = os.path.join(ROOT, "target/release/rutgrid")
    walls = {}
    for dt in dts:
        out = os.path.join(a.out, dt)
        if a.compare_only:
            continue
        cmd = [exe, "run", a.scene, "--adapter", a.adapter, "--quiet", "--out", out,
               "--set", f"sim.dt_s={dt}"]
        for s in a.set:
            cmd += ["--set", s]
        t = time.time()
        r = subprocess.run(cmd, capture_output=True, text=True)
        walls[dt] = time.time() - t
        if r.returncode != 0:
            sys.exit(f"dt {dt}: {r.stderr.strip()}")
    runs = {dt: json.load(open(os.path.join(a.out, dt, "summary.json"))) for dt in dts}
    ref_dt = min(dts, key=float)
    ref = flat(runs[ref_dt]["mean"])
    load = sum(v for k, v in ref.items() if k.endswith(".normal_N"))
    rows = []
    for dt in dts:
        m = flat(runs[dt]["mean"])
        window = runs[dt].get("report_window_s", [0.0, 1e30])
        jitter, flips = thrust_jitter(os.path.join(a.out, dt, "timeseries.csv"), window, load)
        cycle = jitter > 0.10 or flips > 0
        worst = (0.0, "")
        for k, v in ref.items():
            if k not in m:
                continue
            err = abs(m[k] - v) / max(abs(v), floor_of(k, load), 1e-300)
            if err > worst[0]:
                worst = (err, k)
        rows.append({
            "dt_s": float(dt),
            "status": runs[dt].get("status"),
            "steps": runs[dt].get("steps"),
            "wall_s": walls.get(dt, runs[dt].get("wall_time_s")),
            "worst_error": worst[0],
            "worst_quantity": worst[1],
            "agrees": worst[0] <= a.tolerance and not cycle,
            "thrust_jitter": jitter,
            "thrust_sign_changes": flips,
            "limit_cycle": cycle,
        })
    safe = max((r["dt_s"] for r in rows if r["agrees"]), default=None)
    result = {"scene": os.path.basename(a.scene), "adapter": a.adapter, "reference_dt_s": float(ref_dt),
              "tolerance": a.tolerance, "sets": a.set, "runs": rows, "largest_agreeing_dt_s": safe}
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "dt_study.json"), "w") as f:
        json.dump(result, f, indent=2)
    print("| dt [s] | steps | wall [s] | worst error | quantity | thrust row-to-row | sign changes | within tolerance |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['dt_s']} | {r['steps']} | {r['wall_s']:.1f} | {100 * r['worst_error']:.3f} % "
              f"| {r['worst_quantity']} | {100 * r['thrust_jitter']:.1f} % | {r['thrust_sign_changes']} "
              f"| {'yes' if r['agrees'] else 'no'} |")
    print(f"largest dt within {100 * a.tolerance:.1f} %: {safe}")
    lanes = {dt: lane_means(os.path.join(a.out, dt)) for dt in dts}
    if lanes[ref_dt]:
        ref_l = lanes[ref_dt]
        print()
        print("| dt [s] | " + " | ".join(f"lane {k} {q[4:]}" for k in sorted(ref_l)
                                        for q in sorted(ref_l[k]) if q.startswith("mid."))
              + " | worst against the reference | later lanes' thrust row-to-row |")
        n = sum(1 for k in ref_l for q in ref_l[k] if q.startswith("mid.")) + 3
        print("|" + "---|" * n)
        lane_rows = []
        for dt in dts:
            l = lanes[dt] or {}
            cells, worst, jit = [], (0.0, ""), []
            for k in sorted(ref_l):
                for q in sorted(ref_l[k]):
                    v = l.get(k, {}).get(q)
                    if q.startswith("thrust_jitter."):
                        if v is not None:
                            jit.append(f"lane {k} {q.split('.', 1)[1]} {100 * v:.1f} %")
                        continue
                    cells.append("–" if v is None else f"{v:.5g}")
                    if v is not None:
                        r = ref_l[k][q]
                        e = abs(v - r) / max(abs(r), floor_of(q, 0.0), 1e-300)
                        if e > worst[0]:
                            worst = (e, f"lane {k} {q[4:]}")
            lane_rows.append({"dt_s": float(dt), "lanes": l, "worst_error": worst[0],
                              "worst_quantity": worst[1]})
            print(f"| {dt} | " + " | ".join(cells)
                  + f" | {100 * worst[0]:.2f} % ({worst[1]}) | {', '.join(jit)} |")
        result["lanes"] = lane_rows
        with open(os.path.join(a.out, "dt_study.json"), "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()
