"""`rutgrid run --export vtk --export ply` opened by the readers people use: VTK's own XML
readers (what ParaView runs) for grid.vti, path.vtp and belts.vtp, meshio for surface.ply; the values
equal the .npy export and the time series."""

from __future__ import annotations

import json

import meshio
import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLPolyDataReader

from conftest import ADAPTER, SMALL, XIA, cli_sets, run_cli


def test_vtk_and_ply_exports_open_in_their_readers(cli, tmp_path):
    out = tmp_path / "ex"
    run_cli(cli, "run", str(XIA), "--out", str(out), "--quiet", "--adapter", ADAPTER,
            "--export", "--export", "vtk", "--export", "ply", *cli_sets(SMALL))
    depth = np.load(out / "depth.npy")
    surface = np.load(out / "surface.npy")
    side = json.loads((out / "depth.json").read_text())
    assert side["placement"].startswith("cell centres")
    ny, nx = depth.shape
    h = side["cell_m"]
    x0, y0 = side["origin_m"]

    r = vtkXMLImageDataReader()
    r.SetFileName(str(out / "grid.vti"))
    r.Update()
    im = r.GetOutput()
    assert im.GetDimensions() == (nx + 1, ny + 1, 1)
    assert np.allclose(im.GetOrigin()[:2], (x0, y0)) and np.allclose(im.GetSpacing()[:2], (h, h))
    cd = im.GetCellData()
    names = {cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())}
    assert {"surface_m", "depth_m", "berm_m", "pressure_pa", "shear_pa", "passes",
            "shear_displacement_m", "slip_sinkage_m"} <= names
    # VTK's cell order is x fastest from the origin: the .npy's row-major order from -y.
    np.testing.assert_array_equal(vtk_to_numpy(cd.GetArray("depth_m")), depth.ravel())
    np.testing.assert_array_equal(vtk_to_numpy(cd.GetArray("surface_m")), surface.ravel())
    passes = vtk_to_numpy(cd.GetArray("passes"))
    assert passes.max() >= 2 and depth.max() > 0.05

    m = meshio.read(out / "surface.ply")
    assert m.points.shape == (nx * ny, 3)
    tri = m.cells_dict["triangle"]
    assert tri.shape == (2 * (nx - 1) * (ny - 1), 3) and tri.max() == nx * ny - 1
    # Vertex k is the centre of cell k (row-major from -y) at its surface height.
    np.testing.assert_allclose(m.points[:, 2], surface.ravel(), atol=1e-6)
    np.testing.assert_allclose(m.points[nx + 1, :2], (x0 + 1.5 * h, y0 + 1.5 * h), atol=1e-5)
    # Colour by depth: the deepest cell is the far (yellow) end of viridis.
    k = int(np.argmax(depth.ravel()))
    rgb = {c: np.asarray(m.point_data[c]).astype(np.uint8) for c in ("red", "green", "blue")}  # meshio hands uchar back as int8
    assert rgb["red"][k] > 200 and rgb["green"][k] > 200 and rgb["blue"][k] < 100
    flat = int(np.argmin(np.abs(depth.ravel())))
    assert rgb["blue"][flat] > 60 and rgb["red"][flat] < 100  # viridis' dark purple at depth 0
    # The depth itself rides along as a float vertex property.
    np.testing.assert_array_equal(np.asarray(m.point_data["depth"]), depth.ravel())

    p = vtkXMLPolyDataReader()
    p.SetFileName(str(out / "path.vtp"))
    p.Update()
    path = p.GetOutput()
    ts = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert path.GetNumberOfPoints() == len(ts) and path.GetNumberOfLines() == 1
    pts = vtk_to_numpy(path.GetPoints().GetData())
    np.testing.assert_allclose(pts[:, 0], ts[:, header.index("x_m")])
    np.testing.assert_allclose(vtk_to_numpy(path.GetPointData().GetArray("t_s")), ts[:, 0])
    col = lambda name: ts[:, header.index(name)]
    pd_ = path.GetPointData()
    np.testing.assert_allclose(vtk_to_numpy(pd_.GetArray("speed_mps")), np.hypot(col("vx_mps"), col("vy_mps")))
    slips = np.mean([ts[:, i] for i, h in enumerate(header) if h.endswith(".slip")], axis=0)
    np.testing.assert_allclose(vtk_to_numpy(pd_.GetArray("slip")), slips, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(vtk_to_numpy(pd_.GetArray("sinkage_m")), col("body.sinkage_m"))
    np.testing.assert_allclose(vtk_to_numpy(pd_.GetArray("drawbar_pull_N")), col("drawbar_pull_N"))


def test_a_track_systems_outline_opens_in_vtks_reader(cli, tmp_path):
    """belts.vtp (issue 41): VTK's reader finds per track the lower run, its three road
    wheels, the two end wheels and the top run as lines and the carrier roller as a vertex;
    the lower run carries the pressure, and each road wheel's rim reaches down to the run
    it holds."""
    out = tmp_path / "belts"
    scene = XIA.parent / "xia2023_four_track_road_wheels.toml"
    run_cli(cli, "run", str(scene), "--out", str(out), "--quiet", "--adapter", ADAPTER,
            "--export", "vtk", *cli_sets(SMALL))
    p = vtkXMLPolyDataReader()
    p.SetFileName(str(out / "belts.vtp"))
    p.Update()
    poly = p.GetOutput()
    assert poly.GetNumberOfVerts() == 4 and poly.GetNumberOfLines() == 4 * 7
    pts = vtk_to_numpy(poly.GetPoints().GetData())
    pd_ = poly.GetPointData()
    part, track, kpa = (vtk_to_numpy(pd_.GetArray(n)) for n in ("part", "track", "pressure_kPa"))
    assert set(np.unique(part)) == {0.0, 1.0, 2.0, 3.0, 4.0}
    assert kpa[part == 0].max() > 1.0 and not kpa[part != 0].any()
    for k in range(4):
        run = pts[(part == 0) & (track == k)]
        wheels = pts[(part == 1) & (track == k)].reshape(3, -1, 3)
        top = pts[(part == 3) & (track == k)]
        assert top[:, 2].min() > run[:, 2].max()
        for rim in wheels:
            # The run's node nearest the axle (in the horizontal) lies at the rim's bottom.
            axle = rim.mean(axis=0)
            node = run[np.argmin(np.hypot(*(run[:, :2] - axle[:2]).T))]
            assert abs(node[2] - rim[:, 2].min()) < 0.02, (k, node, rim[:, 2].min())
