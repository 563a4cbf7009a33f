//! Sparse tiles: only tiles a footprint can reach are stored, so a kilometre of terrain
//! costs memory in proportion to the rut.

mod common;

use common::*;
use glam::Vec3;
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::GridSpec;

#[test]
fn a_kilometre_of_terrain_stores_only_the_pressed_tiles() {
    // 1 km × 4 m at 2 cm: 10 M cells, 440 MB if stored densely.
    let spec = GridSpec {
        nx: 50_000,
        ny: 200,
        cell_m: 0.02,
        x0: 0.0,
        y0: -2.0,
    };
    let mut grid = flat_grid(spec, xia_soil(), gpu_kernels());
    let shape = FootprintShape::plate(1.41, 0.55);
    for x in [10.0f32, 500.0, 990.0] {
        let fp = Footprint::new(
            &shape,
            &FootprintPose {
                center: Vec3::new(x, 0.0, -0.2),
                ..Default::default()
            },
        );
        let w = grid.step(&[fp], 1e-3).unwrap();
        assert!(w[0].force.z > 0.0);
    }
    let dense = spec.storage_len() as u64 * std::mem::size_of::<rutgrid::grid::Cell>() as u64;
    eprintln!(
        "stored {} tiles, {} bytes (dense: {dense} bytes)",
        grid.stored_tiles(),
        grid.cell_bytes()
    );
    assert!(
        grid.cell_bytes() * 500 < dense,
        "stored {} of {dense} bytes",
        grid.cell_bytes()
    );
    // The pressed cells are there, the rest reads back virgin.
    let cells = grid.cells().unwrap();
    let at = |x: f32| {
        cells[spec.index(
            spec.cell_at(x, 0.0).unwrap().0,
            spec.cell_at(x, 0.0).unwrap().1,
        )]
    };
    // Left behind: rebounded by rs·z1; still under the plate: at its bottom.
    assert!(
        (at(500.0).depth() - 0.18).abs() < 1e-4 && at(500.0).passes() == 1,
        "{:?}",
        at(500.0)
    );
    assert!((at(990.0).depth() - 0.2).abs() < 1e-4, "{:?}", at(990.0));
    assert_eq!(at(250.0).depth(), 0.0);
    assert_eq!(at(250.0).passes(), 0);
}

/// A grid that holds fewer tiles on the device than the run touches moves the oldest to host
/// memory and back: a plate pressed along a strip, then back at the start, leaves the same
/// cells as on a grid that keeps everything, on the GPU path and on the CPU twin.
#[test]
fn tiles_moved_off_the_device_come_back_unchanged() {
    let spec = GridSpec {
        nx: 2_000,
        ny: 100,
        cell_m: 0.02,
        x0: 0.0,
        y0: -1.0,
    };
    let shape = FootprintShape::plate(1.0, 0.5);
    let fp = |x: f32, z: f32| {
        Footprint::new(
            &shape,
            &FootprintPose {
                center: Vec3::new(x, 0.0, z),
                velocity: Vec3::new(0.2, 0.0, 0.0),
                ..Default::default()
            },
        )
    };
    let mut out = Vec::new();
    let mut maps = Vec::new();
    for (limit, kernels) in [
        (None, cpu_kernels()),
        (Some(40), cpu_kernels()),
        (Some(40), gpu_kernels()),
    ] {
        let mut grid = flat_grid(spec, xia_soil(), kernels);
        if let Some(n) = limit {
            grid.set_resident_limit(n);
        }
        let mut forces = Vec::new();
        for k in 0..30 {
            let x = 1.0 + 1.2 * k as f32;
            forces.push(grid.step(&[fp(x, -0.1)], 1e-3).unwrap()[0].force.z);
        }
        // Back over the first prints, deeper: the reload sees the stored history.
        for x in [1.0f32, 2.2, 3.4] {
            forces.push(grid.step(&[fp(x, -0.12)], 1e-3).unwrap()[0].force.z);
        }
        if let Some(n) = limit {
            assert!(
                grid.resident_tiles() <= n,
                "{} resident",
                grid.resident_tiles()
            );
            assert!(grid.host_cell_bytes() > 0, "nothing moved to host memory");
        }
        let stored = grid.stored_tiles();
        // A map of everything, including the tiles in host memory.
        let map = grid
            .render(&rutgrid::render::MapRequest {
                size: Some((400, 20)),
                range: Some((0.0, 0.15)),
                ..Default::default()
            })
            .unwrap();
        maps.push(map.pixels);
        out.push((forces, grid.cells().unwrap(), stored));
    }
    assert_eq!(out[0].2, out[1].2, "the same tiles are stored");
    assert_eq!(
        out[0].0, out[1].0,
        "CPU twin: forces unchanged by the limit"
    );
    assert!(
        out[0].1 == out[1].1,
        "CPU twin: cells unchanged by the limit"
    );
    assert_eq!(maps[0], maps[1], "the map shows the tiles in host memory");
    assert_eq!(maps[0], maps[2], "GPU path: the same map");
    for (g, c) in out[2].0.iter().zip(&out[0].0) {
        assert!((g - c).abs() <= 1e-5 * c.abs().max(1.0), "{g} vs {c}");
    }
}

/// A step reaching more tiles than the device holds at once is refused, naming what this
/// step needs: its tiles (here a 1 × 0.5 m plate at 2 cm with its two-cell margin, x 1.46…
/// 2.54 m and y −0.29…0.29 m, spans 4 × 3 tiles of 0.32 m) against a limit of 8. The count
/// was the shortfall alone once (4 tiles: "needs 49 152 bytes, more than … 98 304").
#[test]
fn a_step_larger_than_the_resident_limit_names_its_own_tiles() {
    let spec = GridSpec {
        nx: 200,
        ny: 100,
        cell_m: 0.02,
        x0: 0.0,
        y0: -1.0,
    };
    let plate = Footprint::new(
        &FootprintShape::plate(1.0, 0.5),
        &FootprintPose {
            center: Vec3::new(2.0, 0.0, -0.05),
            ..Default::default()
        },
    );
    let mut grid = flat_grid(spec, xia_soil(), cpu_kernels());
    grid.set_resident_limit(8);
    match grid.step(&[plate], 1e-3) {
        Err(rutgrid::error::Error::GridTooLarge {
            cells,
            bytes,
            limit,
        }) => {
            assert_eq!(cells, 12 * 256);
            assert!(bytes > limit, "{bytes} bytes against {limit}");
            assert_eq!(limit, 8 * 256 * 48);
        }
        other => panic!("{:?}", other.map(|w| w.len())),
    }
}
