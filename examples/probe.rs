use rutgrid::drawbar::{placement, run_passes};
use rutgrid::{adapter, SoilGrid};
fn main() {
    let sets: Vec<String> = std::env::args().skip(1).collect();
    let s =
        rutgrid::scene::load(std::path::Path::new("scenes/lete_sand_track.toml"), &sets).unwrap();
    let surface = s.initial_surface().unwrap();
    let ctx = adapter::open(adapter::AdapterChoice::Auto).unwrap();
    let mut grid = SoilGrid::new(
        s.grid_spec(),
        s.soil_gpu().unwrap(),
        &surface,
        Box::new(ctx.kernels().unwrap()),
    )
    .unwrap();
    let rig = s.rig.clone().unwrap();
    let at = placement(grid.spec(), &rig, &surface).unwrap();
    let pt = run_passes(&mut grid, &rig, at, 0.2, 1).unwrap();
    println!("{pt:?}");
    let g = *grid.spec();
    let cells = grid.cells().unwrap();
    let (_, iy) = g.cell_at(0.0, at.y).unwrap();
    let front =
        at.x_start + rig.length_m + rutgrid::drawbar::steps(&rig, g.cell_m) as f32 * 0.5 * g.cell_m;
    for ix in (0..g.nx).step_by(5) {
        let x = g.center(ix, iy).0;
        if x > front - rig.length_m - 0.3 && x < front + 0.1 {
            let c = cells[g.index(ix, iy)];
            println!(
                "xf {:7.3} ss {:.5} z1 {:.5} surf {:.5} j {:.4} p {:.0} passes {} flags {:x}",
                front - x,
                c.ss,
                c.z1,
                c.surf,
                (c.jx * c.jx + c.jy * c.jy).sqrt(),
                c.p,
                c.passes(),
                c.flags
            );
        }
    }
}
