//! CPU twin of `shaders/render.wgsl` (`pool` and `render`).

use glam::Vec3;

use super::soil::{cell_shear_stress, soil_id};
use crate::grid::tiles::NO_SLOT;
use crate::grid::{Cell, PASS_MASK, TILE, TILE_CELLS};
use crate::render::{
    RenderParams, RenderedMap, FIELD_DEPTH, FIELD_PASSES, FIELD_PRESSURE, FIELD_SHEAR,
    FIELD_SLIP_SINKAGE, FIELD_SOIL,
};
use crate::soil::SoilTable;

/// Twin of `field_value` in render.wgsl.
pub fn field_value(r: &RenderParams, soils: &SoilTable, c: &Cell) -> f32 {
    match r.field {
        FIELD_PRESSURE => c.p,
        FIELD_SHEAR => cell_shear_stress(&soils[soil_id(c) as usize], c),
        FIELD_SOIL => soil_id(c) as f32,
        FIELD_PASSES => (c.flags & PASS_MASK) as f32,
        FIELD_SLIP_SINKAGE => c.ss,
        _ => c.z0 - c.surf,
    }
}

/// Twin of `span` in render.wgsl.
pub fn span(i: u32, per: f32, n: u32) -> (u32, u32) {
    let a = ((i as f32 * per).floor() as u32).min(n - 1);
    let b = (((i + 1) as f32 * per).floor() as u32).clamp(a + 1, n);
    (a, b)
}

/// Twin of `pool`: per pixel (max of the field, −mean depth), and the field's maximum.
/// (Returns the per-pixel pair, the field's maximum and the tallest berm.)
pub fn pool(
    r: &RenderParams,
    table: &[u32],
    cells: &[Cell],
    soils: &SoilTable,
) -> (Vec<[f32; 2]>, f32, f32) {
    let mut out = vec![[0.0f32; 2]; (r.out_w * r.out_h) as usize];
    let mut top = 0.0f32;
    let mut berm = 0.0f32;
    for py in 0..r.out_h {
        for px in 0..r.out_w {
            let sx = span(px, r.px_x, r.nx);
            let sy = span(r.out_h - 1 - py, r.px_y, r.ny);
            let mut vmax = 0.0f32;
            let mut dsum = 0.0f32;
            for ry in sy.0..sy.1 {
                for rx in sx.0..sx.1 {
                    let (ix, iy) = (r.ix0 + rx, r.iy0 + ry);
                    let slot = table[((iy / TILE) * r.ntx + ix / TILE) as usize];
                    if slot != NO_SLOT {
                        let c =
                            &cells[(slot * TILE_CELLS + (iy % TILE) * TILE + ix % TILE) as usize];
                        vmax = vmax.max(field_value(r, soils, c));
                        dsum += c.z0 - c.surf;
                    }
                }
            }
            let n = ((sx.1 - sx.0) * (sy.1 - sy.0)) as f32;
            out[(py * r.out_w + px) as usize] = [vmax, -dsum / n];
            top = top.max(vmax.max(0.0));
            if r.field == FIELD_DEPTH && vmax <= 0.0 {
                berm = berm.max((-dsum / n).max(0.0));
            }
        }
    }
    (out, top, berm)
}

pub use crate::render::BERM_RGB;

/// Twin of `berm_rgb` in render.wgsl.
pub fn berm_rgb(low: Vec3, height: f32, top: f32) -> Vec3 {
    let t = if top > 0.0 {
        (height / top).clamp(0.0, 1.0)
    } else {
        1.0
    };
    low.lerp(Vec3::from(BERM_RGB), 0.35 + 0.65 * t)
}

/// Twin of `unpack_rgb` in render.wgsl.
pub fn unpack_rgb(v: u32) -> Vec3 {
    Vec3::new(
        (v & 255) as f32,
        (v >> 8 & 255) as f32,
        (v >> 16 & 255) as f32,
    )
}

/// Twin of `render`: colour-map and hill-shade the pooled field.
pub fn render(
    r: &RenderParams,
    pooled: &[[f32; 2]],
    top: f32,
    berm: f32,
    lut: &[u32],
) -> RenderedMap {
    let (w, h) = (r.out_w, r.out_h);
    let vmax = if r.vmax <= r.vmin { top } else { r.vmax };
    let mut pixels = vec![0u32; (w * h) as usize];
    let l = Vec3::new(-0.5, 0.5, std::f32::consts::FRAC_1_SQRT_2).normalize();
    for py in 0..h {
        for px in 0..w {
            let v = pooled[(py * w + px) as usize][0];
            let t = if vmax > r.vmin {
                ((v - r.vmin) / (vmax - r.vmin)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut rgb = unpack_rgb(lut[(t * 255.0).round() as usize]);
            let raised = pooled[(py * w + px) as usize][1];
            if r.field == FIELD_DEPTH && v <= 0.0 && raised > 0.0 {
                rgb = berm_rgb(unpack_rgb(lut[0]), raised, berm);
            }
            let stx = ((1.0 / r.px_x).ceil() as u32).max(1);
            let sty = ((1.0 / r.px_y).ceil() as u32).max(1);
            let xl = px - px.min(stx);
            let xr = (px + stx).min(w - 1);
            let yu = py - py.min(sty);
            let yd = (py + sty).min(h - 1);
            let dx = ((xr - xl) as f32).max(1.0) * r.px_x * r.cell_m;
            let dy = ((yd - yu) as f32).max(1.0) * r.px_y * r.cell_m;
            let dzdx = (pooled[(py * w + xr) as usize][1] - pooled[(py * w + xl) as usize][1]) / dx;
            let dzdy = (pooled[(yu * w + px) as usize][1] - pooled[(yd * w + px) as usize][1]) / dy;
            let n = Vec3::new(-r.exag * dzdx, -r.exag * dzdy, 1.0).normalize();
            let shade = (n.dot(l) / l.z).clamp(0.0, 1.5);
            let f = 1.0 + r.shade * (shade - 1.0);
            let c = (rgb * f).round().clamp(Vec3::ZERO, Vec3::splat(255.0));
            pixels[(py * w + px) as usize] =
                c.x as u32 | (c.y as u32) << 8 | (c.z as u32) << 16 | 255 << 24;
        }
    }
    RenderedMap {
        width: w,
        height: h,
        pixels,
        vmin: r.vmin,
        vmax,
        berm_max: berm,
        field_max: top,
    }
}
