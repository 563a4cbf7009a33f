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
