"""rutgrid.sweep on a Dask LocalCluster with 2 workers: the same shards and outputs as
`rutgrid sweep run`, one row per point, equal to the sweep run in this process."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import rutgrid
from conftest import ADAPTER, ROOT

SWEEP = ROOT / "sweeps" / "small_xia_speed.toml"


def test_dask_local_cluster_runs_the_sweep(tmp_path):
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        df = rutgrid.sweep(SWEEP, client=client, out=tmp_path / "dask", adapter=ADAPTER)
    assert len(df) == 6 and df.attrs["failed"] == []
    assert list(df.columns[:4]) == ["index", "scene", "vehicle.drive.left", "soil.c_pa"]
    # Every point ran on a worker into its own shard, complete.
    status = rutgrid.sweep_status(tmp_path / "dask")
    assert status == [(i, "done") for i in range(6)]
    for i in range(6):
        s = json.loads((tmp_path / "dask" / "points" / f"{i:06}" / "status.json").read_text())
        assert s["status"] == "done" and s["exit"] == 0
    # The same sweep here, one point after the other: the same table.
    local = rutgrid.sweep(SWEEP, out=tmp_path / "local", adapter=ADAPTER)
    pd.testing.assert_frame_equal(df, local)
    for i in range(6):
        a = (tmp_path / "dask" / "points" / f"{i:06}" / "timeseries.csv").read_bytes()
        b = (tmp_path / "local" / "points" / f"{i:06}" / "timeseries.csv").read_bytes()
        assert a == b, i
    # A rerun skips every point and collects the same results.
    again = rutgrid.sweep(tmp_path / "dask", adapter=ADAPTER)
    pd.testing.assert_frame_equal(again, df)
    # results.parquet holds the table results.csv holds.
    pq = pd.read_parquet(tmp_path / "dask" / "results.parquet")
    assert list(pq.columns) == list(df.columns)
    assert pq["index"].dtype == np.int64
    np.testing.assert_array_equal(pq["mean.vx_mps"].to_numpy(), df["mean.vx_mps"].to_numpy())


def test_sweep_errors_are_rutgrid_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'scene = "{ROOT / "scenes/xia2023_four_track.toml"}"\ncommand = "run"\n'
                   '[[axis]]\nkey = "soil.n"\nvalues = [0.5, 9.0]\n')
    with pytest.raises(rutgrid.RutgridError, match="sweep point 1"):
        rutgrid.sweep(bad, out=tmp_path / "o")
    with pytest.raises(ValueError):
        rutgrid.sweep(bad)
    with pytest.raises(rutgrid.RutgridError):
        rutgrid.sweep_status(tmp_path / "nothing-here")
    # Negative numbers are refused in one line, not as OverflowError.
    with pytest.raises(rutgrid.RutgridError, match="^sweep point -1: a point index is 0 or more$"):
        rutgrid.sweep_run(tmp_path / "nothing-here", -1)
    for k in [-2, 0, 100001]:
        with pytest.raises(rutgrid.RutgridError, match=f"^max_parallel={k}: allowed 1 to 100000$"):
            rutgrid.sweep_plan(SWEEP, tmp_path / "p", max_parallel=k)
    assert not (tmp_path / "p" / "manifest.jsonl").exists()
    # In Python's words: the index, and the argument that replaces another plan.
    assert rutgrid.sweep_plan(SWEEP, tmp_path / "p") == 6
    with pytest.raises(rutgrid.RutgridError, match=r"^index=6: the sweep in .* has points 0 … 5$"):
        rutgrid.sweep_run(tmp_path / "p", 6)
    with pytest.raises(rutgrid.RutgridError, match=r'^out=".*": the folder holds another plan \(6 points\); '
                       r"plan into a new folder, or pass force=True to clear it$"):
        rutgrid.sweep_plan(SWEEP, tmp_path / "p", sets=["soil.n=1.1"])
    assert rutgrid.sweep_plan(SWEEP, tmp_path / "p", sets=["soil.n=1.1"], force=True) == 6
    assert "soil.n=1.1" in (tmp_path / "p" / "manifest.jsonl").read_text()
    with pytest.raises(rutgrid.RutgridError, match=r'^set bad: expected KEY.PATH=VALUE$'):
        rutgrid.sweep_plan(SWEEP, tmp_path / "q", sets=["bad"])


def test_a_mission_sweep_collects_a_row_per_lane(tmp_path):
    f = tmp_path / "lanes.toml"
    f.write_text(
        f'name = "lanes"\nscene = "{ROOT / "scenes" / "nodule_field_lanes.toml"}"\ncommand = "run"\n'
        'set = ["terrain.cell_m=0.08", "terrain.size_m=[12.0, 10.0]", '
        '"vehicle.path.lanes.length_m=4.0", "vehicle.path.lanes.count=2", "sim.duration_s=60.0"]\n'
        '[[axis]]\nkey = "vehicle.path.lanes.spacing_m"\nvalues = [2.6]\n'
    )
    out = tmp_path / "s"
    rutgrid.sweep_plan(f, out, adapter=ADAPTER)
    rutgrid.sweep_run(out, 0)
    assert rutgrid.sweep_collect(out) == 1
    assert rutgrid.sweep_collect(out, per_lane=True) == 2
    df = pd.read_csv(out / "results.csv")
    lanes = pd.read_csv(out / "points" / "000000" / "lanes.csv")
    assert list(df["lane"]) == [1, 2]
    np.testing.assert_array_equal(df["mid.left.slip"], lanes["mid.left.slip"])
