//! The oblique 3-D view: a camera (azimuth, elevation, distance) looking at the centre of
//! a region of the grid, the mesh the device pools from the cells (max-pooling of the
//! field as `rut.png`, so no rut disappears), lit and coloured by the map's field, with
//! the tracks' footprints as boxes; only the image comes back. The raster pipeline is
//! `shaders/view.wgsl` on the GPU path.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

use crate::footprint::Footprint;
use crate::grid::{GridSpec, InitialSurface};
use crate::render::{MapRequest, RenderParams};

/// Largest mesh side (vertices); larger regions are pooled down to it.
pub const MAX_MESH_SIDE: u32 = 1024;
/// Default image size [px].
pub const DEFAULT_VIEW_SIZE: (u32, u32) = (2000, 1200);
/// Vertical field of view [deg].
pub const FOV_Y_DEG: f32 = 30.0;

/// Uniforms of `view.wgsl` (kept in sync with `struct ViewParams` there).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ViewParams {
    /// Clip from world (column-major).
    pub view_proj: [[f32; 4]; 4],
    /// Unit vector toward the light; w unused.
    pub light: [f32; 4],
    /// Mesh vertices along x.
    pub mw: u32,
    /// Mesh vertices along y.
    pub mh: u32,
    /// World x of vertex column 0 [m].
    pub x0: f32,
    /// World y of vertex row 0 (the +y edge) [m].
    pub y_top: f32,
    /// Vertex spacing along x [m].
    pub dx: f32,
    /// Vertex spacing along y [m].
    pub dy: f32,
    /// Vertical exaggeration.
    pub exag: f32,
    /// Field at the colormap's low end.
    pub vmin: f32,
    /// Field at its high end (≤ vmin: the field's maximum).
    pub vmax: f32,
    /// Field code.
    pub field: u32,
    /// Light without direction, 0…1.
    pub ambient: f32,
    /// Padding.
    pub pad0: f32,
}

/// Where the camera is: `az` from +x toward +y, `el` above the horizon, `dist` from the
/// region's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Azimuth of the camera seen from the target [deg].
    pub az_deg: f32,
    /// Elevation [deg], (0, 90].
    pub el_deg: f32,
    /// Distance [m]; `None`: far enough to see the whole region.
    pub dist_m: Option<f32>,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            az_deg: -115.0,
            el_deg: 30.0,
            dist_m: None,
        }
    }
}

impl Camera {
    /// Parse `AZ:EL:DIST` (DIST may be empty: automatic).
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("--camera {s}: expected AZ:EL:DIST in degrees and metres, EL in (0, 90], DIST > 0 or empty (e.g. -115:30:20)")
        };
        let p: Vec<&str> = s.split(':').collect();
        if p.len() != 3 {
            return Err(bad());
        }
        let az: f32 = p[0].trim().parse().map_err(|_| bad())?;
        let el: f32 = p[1].trim().parse().map_err(|_| bad())?;
        let dist = if p[2].trim().is_empty() {
            None
        } else {
            Some(p[2].trim().parse::<f32>().map_err(|_| bad())?)
        };
        let dist_ok = dist.is_none_or(|d| d.is_finite() && d > 0.0 && d < 1e5);
        if !(az.is_finite() && el > 0.0 && el <= 90.0 && dist_ok) {
            return Err(bad());
        }
        Ok(Camera {
            az_deg: az,
            el_deg: el,
            dist_m: dist,
        })
    }

    /// The unit vector from the target to the camera, and the camera's up vector (the
    /// world's +z, or straight down the azimuth turned a quarter back when looking down).
    fn axes(&self) -> (Vec3, Vec3) {
        let (az, el) = (self.az_deg.to_radians(), self.el_deg.to_radians());
        let back = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        let up = if self.el_deg > 89.0 {
            Vec3::new(-az.cos(), -az.sin(), 0.0)
        } else {
            Vec3::Z
        };
        (back, up)
    }

    /// The distance at which the region (half extents `half` [m] along x and y around the
    /// target, level) just fills the frame of `aspect` (width over height), with 5 % to
    /// spare: for each corner, the distance that puts it inside both the horizontal and the
    /// vertical field of view, the nearest corners counted nearer. A bounding sphere fitted
    /// to the vertical field alone left an elongated strip small in a wide frame.
    pub fn fit_distance(&self, half: [f32; 2], aspect: f32) -> f32 {
        let (back, up) = self.axes();
        let fwd = -back;
        let right = fwd.cross(up).normalize();
        let cam_up = right.cross(fwd);
        let tv = (0.5 * FOV_Y_DEG.to_radians()).tan() / 1.05;
        let th = tv * aspect;
        let mut d: f32 = 0.0;
        for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let q = Vec3::new(sx * half[0], sy * half[1], 0.0);
            let need = (q.dot(right).abs() / th).max(q.dot(cam_up).abs() / tv) + q.dot(back);
            d = d.max(need);
        }
        d.max(1e-3)
    }

    /// The camera's position for `target` at its distance (given, or [`Self::fit_distance`]
    /// for a region of half extents `half` in a frame of `aspect`).
    pub fn eye(&self, target: Vec3, half: [f32; 2], aspect: f32) -> Vec3 {
        let d = self
            .dist_m
            .unwrap_or_else(|| self.fit_distance(half, aspect));
        target + d * self.axes().0
    }

    /// Clip from world: perspective (depth 0…1) times look-at, for a region of half
    /// extents `half` [m] around `target`.
    pub fn view_proj(&self, target: Vec3, half: [f32; 2], aspect: f32) -> Mat4 {
        let eye = self.eye(target, half, aspect);
        let d = (eye - target).length();
        let radius = (half[0] * half[0] + half[1] * half[1]).sqrt();
        let proj = Mat4::perspective_rh(
            FOV_Y_DEG.to_radians(),
            aspect,
            d * 0.01,
            d * 10.0 + radius * 4.0,
        );
        proj * Mat4::look_at_rh(eye, target, self.axes().1)
    }
}

/// The mesh for `req` on `g`: pooled pixels (one vertex each) and the view's uniforms
/// without the camera (the caller sets `view_proj`).
pub fn mesh(req: &MapRequest, g: &GridSpec) -> (RenderParams, ViewParams) {
    let (_, _, nx, ny) = req.cell_region(g);
    let k = (nx.max(ny) as f32 / MAX_MESH_SIDE as f32).max(1.0);
    let mw = ((nx as f32 / k).round() as u32).clamp(2, MAX_MESH_SIDE);
    let mh = ((ny as f32 / k).round() as u32).clamp(2, MAX_MESH_SIDE);
    let pool = MapRequest {
        size: Some((mw, mh)),
        ..*req
    }
    .params(g);
    let h = g.cell_m;
    let (dx, dy) = (pool.px_x * h, pool.px_y * h);
    let x0 = g.x0 + pool.ix0 as f32 * h + 0.5 * dx;
    let y_top = g.y0 + (pool.iy0 + pool.ny) as f32 * h - 0.5 * dy;
    let v = ViewParams {
        mw,
        mh,
        x0,
        y_top,
        dx,
        dy,
        exag: req.exaggeration,
        vmin: pool.vmin,
        vmax: pool.vmax,
        field: pool.field,
        light: [0.0, 0.0, 1.0, 0.0],
        ambient: 0.35,
        ..Default::default()
    };
    (pool, v)
}

/// The region's centre at height `z` (the drawn surface there) and half extents [m].
pub fn target(v: &ViewParams, z: f32) -> (Vec3, [f32; 2]) {
    let (w, h) = ((v.mw - 1) as f32 * v.dx, (v.mh - 1) as f32 * v.dy);
    (
        Vec3::new(v.x0 + 0.5 * w, v.y_top - 0.5 * h, z),
        [0.5 * w, 0.5 * h],
    )
}

/// The original surface's height under each mesh vertex (row-major from the +y edge, as
/// the mesh), or zeros for a view relative to it.
pub fn base_heights(
    v: &ViewParams,
    g: &GridSpec,
    surface: &InitialSurface,
    relative: bool,
) -> Vec<f32> {
    let n = (v.mw * v.mh) as usize;
    if relative {
        return vec![0.0; n];
    }
    let mut out = Vec::with_capacity(n);
    for j in 0..v.mh {
        for i in 0..v.mw {
            let (x, y) = (v.x0 + i as f32 * v.dx, v.y_top - j as f32 * v.dy);
            out.push(surface.height(x, y, g));
        }
    }
    out
}

/// The light: from the camera's side, high (so ruts and berms cast their relief).
pub fn light_from(cam: &Camera) -> [f32; 4] {
    let az = (cam.az_deg + 40.0).to_radians();
    let el = 55f32.to_radians();
    let l = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()).normalize();
    [l.x, l.y, l.z, 0.0]
}

/// Box edges (pairs of points, z before exaggeration) around each footprint: its contact
/// rectangle at the track bottom and a box `height` above it.
pub fn footprint_boxes(fps: &[Footprint], height: f32) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    for f in fps {
        let (c, s) = (f.cos_yaw, f.sin_yaw);
        let a = f.half_len * f.cos_pitch.abs();
        let b = f.half_width;
        let dz = f.half_len * f.sin_pitch;
        let pts: Vec<[f32; 3]> = [(a, b, -dz), (-a, b, dz), (-a, -b, dz), (a, -b, -dz)]
            .iter()
            .map(|&(u, v, z)| [f.cx + u * c - v * s, f.cy + u * s + v * c, f.cz + z])
            .collect();
        for k in 0..4 {
            let (p, q) = (pts[k], pts[(k + 1) % 4]);
            let up = |x: [f32; 3]| [x[0], x[1], x[2] + height];
            out.extend([p, q, up(p), up(q), p, up(p)]);
        }
    }
    out
}

/// A rendered view: RGBA8 pixels row by row from the top.
#[derive(Clone, Debug)]
pub struct ViewImage {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// RGBA8, 4 bytes a pixel.
    pub rgba: Vec<u8>,
    /// Field value at the colormap's low end.
    pub vmin: f32,
    /// At its high end.
    pub vmax: f32,
    /// Tallest berm in the region [m] (0: none).
    pub berm_max: f32,
    /// The field's largest value in the region, whatever the colour range.
    pub field_max: f32,
}

/// What to draw: camera, image size, light (default: high, from the camera's side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewRequest {
    /// The camera.
    pub camera: Camera,
    /// Image size [px].
    pub size: (u32, u32),
    /// Unit vector toward the light; `None`: [`light_from`] the camera.
    pub light: Option<[f32; 3]>,
    /// Height of the footprint boxes [m].
    pub box_height_m: f32,
    /// Draw heights relative to the original surface (a flat plate with the ruts and
    /// berms on it), not the true surface (heightmap, slope, ruts and berms).
    pub relative: bool,
}

/// A view option given on the command line that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ViewArgError(pub String);

impl ViewRequest {
    /// The view the CLI's options ask for: none unless `oblique`; `camera` "AZ:EL:DIST",
    /// `size` "WxH" (the image; `field` only checks it). A camera without `oblique` is an
    /// error.
    pub fn from_args(
        oblique: bool,
        field: crate::render::Field,
        camera: Option<&str>,
        size: Option<&str>,
        relative: bool,
    ) -> Result<Option<Self>, ViewArgError> {
        if !oblique {
            if camera.is_some() {
                return Err(ViewArgError("--camera needs --view oblique".into()));
            }
            if relative {
                return Err(ViewArgError("--relative needs --view oblique".into()));
            }
            return Ok(None);
        }
        let mut v = ViewRequest {
            relative,
            ..Default::default()
        };
        if let Some(c) = camera {
            v.camera = Camera::parse(c).map_err(ViewArgError)?;
        }
        if let Some(s) = size {
            let r = MapRequest::from_args(field, Some(s), None, None)
                .map_err(|e| ViewArgError(e.to_string()))?;
            v.size = r.size.unwrap_or(v.size);
        }
        Ok(Some(v))
    }
}

impl Default for ViewRequest {
    fn default() -> Self {
        ViewRequest {
            camera: Camera::default(),
            size: DEFAULT_VIEW_SIZE,
            light: None,
            box_height_m: 0.3,
            relative: false,
        }
    }
}

/// Background of the view (sky), RGBA 0…1.
pub const BACKGROUND: [f64; 4] = [0.93, 0.94, 0.96, 1.0];

/// The line above a view: scene, field, exaggeration and camera.
pub fn caption(scene: &str, req: &MapRequest, v: &ViewRequest) -> String {
    let (title, _) = req.field.label();
    let c = v.camera;
    let dist = c
        .dist_m
        .map(|d| format!(", {d} m away"))
        .unwrap_or_default();
    format!(
        "{scene}: {title}, vertical exaggeration ×{}, camera azimuth {}° elevation {}°{dist}",
        req.exaggeration, c.az_deg, c.el_deg
    )
}

/// Frame the view of `req`'s region for `view`: without a region, the box of the stored
/// tiles (`stored`, lowest and highest tile column and row: where the tracks went) and a
/// metre around it; the mesh's pooling, the camera aimed at its centre with the light,
/// and the boxes around `fps`. Heights are the true surface's (the original surface under
/// each vertex plus the pooled deformation, which alone is exaggerated), or relative to
/// the original surface with `view.relative`; the boxes are placed the same way. Returns
/// the pooling, the view's uniforms, the boxes' lines and the base height per vertex.
pub fn frame(
    req: &MapRequest,
    view: &ViewRequest,
    g: &GridSpec,
    surface: &InitialSurface,
    stored: Option<((u32, u32), (u32, u32))>,
    fps: &[Footprint],
) -> (RenderParams, ViewParams, Vec<[f32; 3]>, Vec<f32>) {
    let mut req = *req;
    if req.region.is_none() {
        if let Some((lo, hi)) = stored {
            let t = crate::grid::TILE as f32 * g.cell_m;
            let (gx1, gy1) = (g.x0 + g.nx as f32 * g.cell_m, g.y0 + g.ny as f32 * g.cell_m);
            req.region = Some([
                (g.x0 + lo.0 as f32 * t - 1.0).max(g.x0),
                (g.x0 + (hi.0 + 1) as f32 * t + 1.0).min(gx1),
                (g.y0 + lo.1 as f32 * t - 1.0).max(g.y0),
                (g.y0 + (hi.1 + 1) as f32 * t + 1.0).min(gy1),
            ]);
        }
    }
    let (w, h) = view.size;
    let (pool, mut v) = mesh(&req, g);
    let base = base_heights(&v, g, surface, view.relative);
    let (cx, cy) = (
        v.x0 + 0.5 * (v.mw - 1) as f32 * v.dx,
        v.y_top - 0.5 * (v.mh - 1) as f32 * v.dy,
    );
    let z_centre = if view.relative {
        0.0
    } else {
        surface.height(cx, cy, g)
    };
    let (target, half) = target(&v, z_centre);
    v.view_proj = view
        .camera
        .view_proj(target, half, w as f32 / h as f32)
        .to_cols_array_2d();
    v.light = match view.light {
        Some([x, y, z]) => {
            let n = (x * x + y * y + z * z).sqrt().max(1e-12);
            [x / n, y / n, z / n, 0.0]
        }
        None => light_from(&view.camera),
    };
    // Box corners: their height above the original surface is exaggerated like the ruts.
    let lines = footprint_boxes(fps, view.box_height_m)
        .into_iter()
        .map(|[x, y, z]| {
            let b = surface.height(x, y, g);
            let rel = (z - b) * v.exag;
            [x, y, if view.relative { rel } else { b + rel }]
        })
        .collect();
    (pool, v, lines, base)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The automatic distance fits a region to the frame (issue 38, item 6). At every
    /// camera tried, the region's four corners all land inside the frame. At least one of
    /// them reaches 90 % of the way to its edge, so the region fills it.
    #[test]
    fn the_automatic_distance_fills_the_frame_with_the_region() {
        let aspect = 16.0 / 9.0;
        for half in [[14.5f32, 1.6], [1.6, 14.5], [5.0, 5.0], [50.0, 0.4]] {
            for (az, el) in [
                (-115.0f32, 30.0f32),
                (0.0, 45.0),
                (90.0, 20.0),
                (30.0, 90.0),
            ] {
                let cam = Camera {
                    az_deg: az,
                    el_deg: el,
                    dist_m: None,
                };
                let m = cam.view_proj(Vec3::ZERO, half, aspect);
                let mut reach: f32 = 0.0;
                for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                    let p = m * glam::Vec4::new(sx * half[0], sy * half[1], 0.0, 1.0);
                    let (x, y) = (p.x / p.w, p.y / p.w);
                    assert!(
                        x.abs() <= 1.0 && y.abs() <= 1.0,
                        "{half:?} {az} {el}: ({x}, {y})"
                    );
                    reach = reach.max(x.abs()).max(y.abs());
                }
                assert!(reach >= 0.9, "{half:?} {az} {el}: reaches {reach}");
            }
        }
    }
}
