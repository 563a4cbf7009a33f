//! Shared test helpers. GPU-path tests open the software adapter (or any adapter named by
//! RUTGRID_TEST_ADAPTER=auto|gpu|software) and *fail* when none exists: CI must have lavapipe.
#![allow(dead_code)]

use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::cpu::CpuKernels;
use rutgrid::grid::{GridSpec, InitialSurface};
use rutgrid::soil::SoilGpu;
use rutgrid::{Kernels, Params, SoilGrid};

/// The adapter the GPU-path tests use.
pub fn choice() -> AdapterChoice {
    match std::env::var("RUTGRID_TEST_ADAPTER").as_deref() {
        Ok("gpu") => AdapterChoice::Gpu,
        Ok("auto") => AdapterChoice::Auto,
        _ => AdapterChoice::Software,
    }
}

/// GPU kernels on the test adapter; panics (fails the test) when there is none.
pub fn gpu_kernels() -> Box<dyn Kernels> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let ctx =
        adapter::open(choice()).unwrap_or_else(|e| panic!("GPU-path test needs an adapter: {e}"));
    Box::new(ctx.kernels().expect("kernels compile"))
}

/// GPU kernels on the test adapter with the reduction on the device (reduce.wgsl), which a
/// CPU adapter would otherwise leave to the host (`GpuKernels::set_host_reduce`).
pub fn gpu_kernels_device_reduce() -> Box<dyn Kernels> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let ctx =
        adapter::open(choice()).unwrap_or_else(|e| panic!("GPU-path test needs an adapter: {e}"));
    let mut k = ctx.kernels().expect("kernels compile");
    k.set_host_reduce(false);
    Box::new(k)
}

/// CPU twin kernels.
pub fn cpu_kernels() -> Box<dyn Kernels> {
    Box::new(CpuKernels::default())
}

/// A flat grid on the given kernels.
pub fn flat_grid(spec: GridSpec, soil: SoilGpu, kernels: Box<dyn Kernels>) -> SoilGrid {
    let soils = rutgrid::soil::single_soil(soil);
    SoilGrid::new(
        spec,
        soils,
        None,
        &InitialSurface::Flat { height: 0.0 },
        kernels,
    )
    .expect("grid")
}

/// A scene from scenes/ with `--set`-style overrides, resolved.
pub fn scene_with(name: &str, sets: &[&str]) -> Params {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Params::load(&path, &sets).expect("scene")
}

/// The scene's grid on the GPU kernels of the test adapter.
pub fn gpu_grid(p: &Params) -> SoilGrid {
    let (soils, map) = (p.soil_table(), p.soil_map.clone());
    SoilGrid::new(p.grid, soils, map, &p.surface, gpu_kernels()).expect("grid")
}

/// The Xia et al. 2023 seafloor soil (docs/physics.md, "Reference cases and their inputs"), linear reload, Wong hump shear.
pub fn xia_soil() -> SoilGpu {
    *scene_with("xia2023_plate.toml", &[]).soil()
}

/// Tiny deterministic PRNG (xorshift), so failures reproduce.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in [lo, hi).
    pub fn f(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
    }
    pub fn pick(&mut self, n: u32) -> u32 {
        (self.next() % n as u64) as u32
    }
}

/// A CSV file's header and rows, as the text written (to check what a command wrote).
pub fn csv_text(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).expect("csv");
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

/// The four Xia tracks (1.41 × 0.55 m, 1.6 m apart, 0.4 m front/rear gap) shifted by `dx`
/// along x, their centres at height `z`, pitched by `pitch` [rad], at 20 % slip.
pub fn xia_tracks(dx: f32, z: f32, pitch: f32) -> Vec<rutgrid::footprint::Footprint> {
    let shape = rutgrid::footprint::FootprintShape {
        length: 1.41,
        width: 0.55,
        r_front: 0.175,
        r_rear: 0.226,
        grouser_h: 0.045,
        side_shear: true,
        grousers: None,
        trapezoid: None,
    };
    [(0.905, 0.8), (0.905, -0.8), (-0.905, 0.8), (-0.905, -0.8)]
        .iter()
        .map(|&(x, y)| {
            rutgrid::footprint::Footprint::new(
                &shape,
                &rutgrid::footprint::FootprintPose {
                    center: glam::Vec3::new(x + dx, y, z),
                    pitch,
                    velocity: glam::Vec3::new(0.4, 0.0, 0.0),
                    v_belt: 0.5,
                    slip: 0.2,
                    ..Default::default()
                },
            )
        })
        .collect()
}

/// The footprints `fps` 3 cm further along x and 5 mm deeper: the second, moved step that
/// exercises the pass logic on committed state.
pub fn moved(fps: &[rutgrid::footprint::Footprint]) -> Vec<rutgrid::footprint::Footprint> {
    fps.iter()
        .map(|f| rutgrid::footprint::Footprint {
            cx: f.cx + 0.03,
            cz: f.cz - 0.005,
            ..*f
        })
        .collect()
}

/// tests/scenes/two_soils_plate.toml with its soil-map polygon replaced by
/// `[soil_map] image = "map.png"` (the image itself is the caller's, beside the scene).
pub fn two_soils_plate_with_image_map() -> String {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/two_soils_plate.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let cut = text.find("[[soil_map.polygons]]").unwrap();
    let end = text[cut..].find("[sim]").unwrap() + cut;
    format!(
        "{}[soil_map]\nimage = \"map.png\"\n\n{}",
        &text[..cut],
        &text[end..]
    )
}
