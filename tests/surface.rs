//! Initial surfaces: an inclined plane and a 16-bit PNG heightmap with a vertical scale.

mod common;

use common::*;

#[test]
fn plane_surface_rises_along_x() {
    let s = scene_with(
        "xia2023_plate.toml",
        &[
            "terrain.surface=plane",
            "terrain.slope_x_deg=10.0",
            "terrain.height_m=0.5",
        ],
    );
    let (g, surf) = (s.grid, s.surface.clone());
    let (ix, iy) = g.cell_at(0.5, 0.0).unwrap();
    let (x, y) = g.center(ix, iy);
    let cells = g.build_cells(&surf);
    let z0 = cells[g.index(ix, iy)].z0;
    assert!(
        (z0 - (0.5 + x * 10f32.to_radians().tan())).abs() < 1e-6,
        "z0 {z0} at ({x}, {y})"
    );
}

#[test]
fn heightmap_png_sets_the_original_surface() {
    // 4 × 2 px: values 0, 65535/3, 2·65535/3, 65535 along x; both rows equal.
    let dir = std::env::temp_dir().join(format!("rutgrid-hm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(4, 2);
    for (x, _, p) in img.enumerate_pixels_mut() {
        *p = image::Luma([(x * 21845) as u16]);
    }
    img.save(dir.join("hm.png")).unwrap();
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_plate.toml"),
    )
    .unwrap();
    let text = base.replace("size_m = [2.0, 1.0]", "size_m = [2.0, 1.0]\nsurface = \"heightmap\"\nheightmap = \"hm.png\"\nheightmap_scale_m = 0.3\nheight_m = -0.1");
    let path = dir.join("hm.toml");
    std::fs::write(&path, text).unwrap();
    let s = rutgrid::Params::load(&path, &[]).unwrap();
    let (g, surf) = (s.grid, s.surface.clone());
    // Pixel centres sit at x = -0.75, -0.25, 0.25, 0.75 (the image spans the 2 m grid).
    for (k, x) in [-0.75f32, -0.25, 0.25, 0.75].iter().enumerate() {
        let z = surf.height(*x, 0.0, &g);
        let want = -0.1 + 0.3 * (k as f32 * 21845.0) / 65535.0;
        assert!((z - want).abs() < 1e-5, "x = {x}: {z} vs {want}");
    }
    // A wrong format is one clear error.
    image::GrayImage::new(2, 2)
        .save(dir.join("hm.png"))
        .unwrap();
    let err = rutgrid::Params::load(&path, &[]).unwrap_err().to_string();
    assert!(err.contains("16-bit grayscale"), "{err}");
}
