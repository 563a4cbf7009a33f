use glam::Vec3;
use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{GridSpec, InitialSurface};
use rutgrid::soil::SoilGpu;
use rutgrid::SoilGrid;
use std::time::Instant;
fn main() {
    let ctx = adapter::open(AdapterChoice::Auto).unwrap();
    let spec = GridSpec { nx: 450, ny: 240, cell_m: 0.01, x0: -2.25, y0: -1.2 };
    let soil = SoilGpu { kc: 810.0, kphi: 38800.0, n: 0.48, rs: 0.1, k_jh: 0.025, mat_thickness_m: 1e30, ..Default::default() };
    let mut g = SoilGrid::new(spec, soil, &InitialSurface::Flat { height: 0.0 }, Box::new(ctx.kernels().unwrap())).unwrap();
    let shape = FootprintShape { length: 1.41, width: 0.55, r_front: 0.0, r_rear: 0.0, grouser_h: 0.0, side_shear: false };
    let fps = vec![Footprint::new(&shape, &FootprintPose { center: Vec3::new(0.0, 0.0, -0.2), ..Default::default() })];
    g.set_footprints(&fps).unwrap();
    for i in 0..4 { let t = Instant::now(); g.evaluate().unwrap(); println!("eval {i}: {:.3} ms", t.elapsed().as_secs_f64()*1e3); }
    for i in 0..3 { let t = Instant::now(); g.commit().unwrap(); g.evaluate().unwrap(); println!("commit+eval {i}: {:.3} ms", t.elapsed().as_secs_f64()*1e3); }
    for i in 0..3 { let t = Instant::now(); g.step().unwrap(); println!("step {i}: {:.3} ms", t.elapsed().as_secs_f64()*1e3); }
    let t = Instant::now(); let c = g.cells().unwrap(); println!("readback {} cells {:.3} ms", c.len(), t.elapsed().as_secs_f64()*1e3);
}
