//! `run --animate FILE.gif|FILE.mp4`: frames of the rut map rendered on the device as the
//! run goes (only each frame's image comes back), the tracks' footprints drawn at their
//! pose and the time stamped on every frame, streamed into an animated GIF (the `image`
//! crate) or, when `ffmpeg` is on PATH, an H.264 MP4; the file appears complete, by a
//! rename, when the run ends.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::frame_plan::{frame_steps, least_interval_s};
pub use super::frame_plan::{Plan, MAX_FRAMES};
use super::gif_stream::GifStream;
use super::picture::{compose_picture, picture_size, register_font};
use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::GridSpec;
use crate::params::steps_in;
use crate::render::{rgb, MapRequest, RenderParams};
use crate::sim::Simulation;

/// A frame is at most this many pixels along its longer side.
pub const MAX_FRAME_SIDE: u32 = 960;
/// Frames are shown for this long each [ms] (10 frames per second).
pub const FRAME_MS: u32 = 100;

/// Where the frames go: an animated GIF on one palette ([`GifStream`]), or an MP4 through `ffmpeg`
/// (H.264), fed raw RGBA frames on its standard input while a thread drains its standard
/// error (read only at the end, a full stderr pipe blocked ffmpeg and with it our writes).
enum Sink {
    Gif(Box<GifStream<BufWriter<std::fs::File>>>),
    Mp4(
        std::process::Child,
        Option<std::thread::JoinHandle<Vec<u8>>>,
    ),
}

/// The last this many bytes of ffmpeg's stderr are kept for the error message.
const STDERR_KEEP: usize = 64 * 1024;

/// Read `r` to its end on a thread, keeping its last [`STDERR_KEEP`] bytes.
fn drain(mut r: impl std::io::Read + Send + 'static) -> std::thread::JoinHandle<Vec<u8>> {
    std::thread::spawn(move || {
        let mut kept = Vec::new();
        let mut buf = [0u8; 8192];
        while let Ok(n) = r.read(&mut buf) {
            if n == 0 {
                break;
            }
            kept.extend_from_slice(&buf[..n]);
            if kept.len() > 2 * STDERR_KEEP {
                kept.drain(..kept.len() - STDERR_KEEP);
            }
        }
        if kept.len() > STDERR_KEEP {
            kept.drain(..kept.len() - STDERR_KEEP);
        }
        kept
    })
}

/// An animation being written.
pub struct Animation {
    path: PathBuf,
    tmp: PathBuf,
    every_steps: i64,
    req: MapRequest,
    encoder: Option<Sink>,
    frames: usize,
    /// Whether `--range` fixed the colours (else the animation pins and grows its own).
    range_given: bool,
    /// The frame's size: the map composed with its axes, colour bar and scale bar [px].
    out_size: (u32, u32),
    /// `--follow`: the window [x, y] (m) that follows the vehicle, frame by frame.
    follow: Option<[f32; 2]>,
    /// `--animate-view oblique`: each frame is the oblique 3-D view of the region.
    view: Option<crate::view::ViewRequest>,
    /// The step of the first frame left out for want of room (a mission's run, whose
    /// interval was taken as given, [`Plan::open_ended`]), if any.
    cut_at_step: Option<i64>,
}

/// The size of an oblique animation frame [px] (16:9 at the frame limit).
pub const OBLIQUE_FRAME: (u32, u32) = (MAX_FRAME_SIDE, 540);

/// The window `--follow` keeps around a vehicle of `tracks` [m]: three of its lengths along
/// x and three of its widths along y (the terrain clips it).
pub fn follow_window(tracks: &[crate::params::TrackParams]) -> [f32; 2] {
    let (mut lx, mut ly) = (0.0f32, 0.0f32);
    for t in tracks {
        lx = lx.max(t.mount_m[0].abs() + 0.5 * t.length_m);
        ly = ly.max(t.mount_m[1].abs() + 0.5 * t.width_m);
    }
    [6.0 * lx.max(0.1), 6.0 * ly.max(0.1)]
}

/// The region of `window` [m] centred on (x, y), moved (not shrunk) to lie on grid `g`
/// where it fits, clipped to it where it does not.
pub fn follow_region(window: [f32; 2], x: f32, y: f32, g: &GridSpec) -> [f32; 4] {
    let span = |c: f32, w: f32, lo: f32, n: u32| {
        let hi = lo + n as f32 * g.cell_m;
        if w >= hi - lo {
            return (lo, hi);
        }
        let a = (c - 0.5 * w).clamp(lo, hi - w);
        (a, a + w)
    };
    let (x0, x1) = span(x, window[0], g.x0, g.nx);
    let (y0, y1) = span(y, window[1], g.y0, g.ny);
    [x0, x1, y0, y1]
}

/// Whether a program called `name` is on PATH.
fn on_path(name: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|p| {
        std::env::split_paths(&p).any(|d| {
            let f = d.join(name);
            f.is_file()
                && std::fs::metadata(&f)
                    .map(|m| {
                        use std::os::unix::fs::PermissionsExt;
                        m.permissions().mode() & 0o111 != 0
                    })
                    .unwrap_or(false)
        })
    })
}

/// The frame size for `req` on `g`: the map's own size (`--size`), else the region's
/// aspect with its longer side [`MAX_FRAME_SIDE`] pixels.
pub fn frame_size(req: &MapRequest, g: &GridSpec) -> (u32, u32) {
    if let Some(s) = req.size {
        return s;
    }
    // The longer side at MAX_FRAME_SIDE: small regions are scaled up (a pixel per cell
    // would leave a 4 cm grid's run a thumbnail), large ones pooled down.
    let (_, _, nx, ny) = req.cell_region(g);
    let k = nx.max(ny) as f64 / MAX_FRAME_SIDE as f64;
    (
        ((nx as f64 / k).round() as u32).clamp(1, MAX_FRAME_SIDE),
        ((ny as f64 / k).round() as u32).clamp(1, MAX_FRAME_SIDE),
    )
}

impl Animation {
    /// Frames every `every_s` of simulated time (default: the run in at most
    /// [`MAX_FRAMES`] frames, at least 0.1 s apart) of a run of `run_s` in steps of `dt_s`.
    /// The animation of the vehicle run `p` (`run --animate`): over its `sim.duration_s`
    /// at its `sim.dt_s`, following its vehicle ([`follow_window`], from its start) when
    /// `follow`, oblique frames with `view`.
    pub fn for_run(
        path: &Path,
        every_s: Option<f32>,
        p: &crate::params::Params,
        req: MapRequest,
        follow: bool,
        view: Option<crate::view::ViewRequest>,
    ) -> Result<Self, Error> {
        let follow = match (follow, &p.vehicle) {
            (true, Some(v)) => Some((follow_window(&v.tracks), v.start_m)),
            _ => None,
        };
        Self::new(path, every_s, Plan::of(p), req, &p.grid, follow, view)
    }

    /// With `follow`, each frame shows that window [m] around the vehicle (`--follow`).
    pub fn new(
        path: &Path,
        every_s: Option<f32>,
        plan: Plan,
        req: MapRequest,
        g: &GridSpec,
        follow: Option<([f32; 2], [f32; 2])>,
        view: Option<crate::view::ViewRequest>,
    ) -> Result<Self, Error> {
        let view = view.map(|v| crate::view::ViewRequest {
            size: OBLIQUE_FRAME,
            ..v
        });
        // Following: the frame size is the window's (placed at the start, so clipped as
        // every later frame is), the region moves with the vehicle.
        let req = match follow {
            Some((window, [x, y])) => MapRequest {
                region: Some(follow_region(window, x, y, g)),
                ..req
            },
            None => req,
        };
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let mp4 = ext.eq_ignore_ascii_case("mp4");
        if !ext.eq_ignore_ascii_case("gif") && !mp4 {
            return Err(Error::Argument(format!(
                "--animate {}: allowed a .gif or .mp4 file",
                path.display()
            )));
        }
        if mp4 && !on_path("ffmpeg") {
            return Err(Error::Argument(format!(
                "--animate {}: an MP4 needs ffmpeg on PATH (apt-get install ffmpeg), or write a .gif",
                path.display()
            )));
        }
        let every_steps = frame_steps(every_s, &plan)?;
        // An oblique animation looks at a fixed region (the whole terrain unless a region
        // or --follow says otherwise), not at wherever the tracks have been so far.
        let req = if view.is_some() && req.region.is_none() {
            MapRequest {
                region: Some([
                    g.x0,
                    g.x0 + g.nx as f32 * g.cell_m,
                    g.y0,
                    g.y0 + g.ny as f32 * g.cell_m,
                ]),
                ..req
            }
        } else {
            req
        };
        let size = if view.is_some() {
            OBLIQUE_FRAME
        } else {
            frame_size(&req, g)
        };
        if size.0.max(size.1) > MAX_FRAME_SIDE {
            return Err(Error::Argument(format!(
                "--size {}x{} for --animate: at most {MAX_FRAME_SIDE} px a side",
                size.0, size.1
            )));
        }
        req.check_on(g)?;
        let out_size = picture_size(size.0, size.1, view.is_none());
        // Unique, so two runs animating into one file never write the same temp file.
        let tmp = crate::output::temp_beside(path);
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(|e| Error::Io {
                path: d.to_path_buf(),
                source: e,
            })?;
        }
        let encoder = if mp4 {
            // H.264 needs even sides: pad by a pixel where a side is odd.
            let mut child = std::process::Command::new("ffmpeg")
                .args([
                    "-y",
                    "-loglevel",
                    "error",
                    "-f",
                    "rawvideo",
                    "-pix_fmt",
                    "rgba",
                ])
                .args(["-s", &format!("{}x{}", out_size.0, out_size.1)])
                .args(["-framerate", &(1000 / FRAME_MS).to_string(), "-i", "-"])
                .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264"])
                .args(["-pix_fmt", "yuv420p", "-f", "mp4"])
                .arg(&tmp)
                .stdin(std::process::Stdio::piped())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .map_err(|e| {
                    Error::Argument(format!(
                        "--animate {}: cannot start ffmpeg: {e}",
                        path.display()
                    ))
                })?;
            let err = child.stderr.take().map(drain);
            Sink::Mp4(child, err)
        } else {
            let file = std::fs::File::create(&tmp).map_err(|e| Error::Io {
                path: tmp.clone(),
                source: e,
            })?;
            let stream = GifStream::new(BufWriter::new(file), out_size.0, out_size.1, FRAME_MS)
                .map_err(|e| Error::Argument(format!("{}: {e}", path.display())))?;
            Sink::Gif(Box::new(stream))
        };
        Ok(Animation {
            path: path.to_path_buf(),
            tmp,
            every_steps,
            req: MapRequest {
                size: Some(size),
                ..req
            },
            encoder: Some(encoder),
            frames: 0,
            range_given: req.range.is_some(),
            out_size,
            follow: follow.map(|f| f.0),
            view,
            cut_at_step: None,
        })
    }

    /// Raise the pinned colour range to hold `field_max` (a round value at or above it);
    /// whether it changed. A `--range` given stays as it is.
    fn grow_range(&mut self, field_max: f32) -> bool {
        if self.range_given || !(field_max.is_finite() && field_max > 0.0) {
            return false;
        }
        if self.req.range.is_some_and(|(_, hi)| field_max <= hi) {
            return false;
        }
        self.req.range = Some((0.0, round_up(field_max)));
        true
    }

    /// Whether step `k` (0 at t = 0) is due a frame: on the interval, and while there is
    /// room for one (an open-ended run's frames stop at [`MAX_FRAMES`]; the first left out
    /// is remembered).
    pub fn due(&mut self, k: i64) -> bool {
        let on = k >= 0 && k % self.every_steps == 0;
        if on && self.frames >= MAX_FRAMES {
            self.cut_at_step.get_or_insert(k);
            return false;
        }
        on
    }

    /// What to tell the user when an open-ended run outran its frames (`None` when every
    /// due frame was drawn): where the animation stops, how long the run of `ran_s` in
    /// steps of `dt_s` went on, and the least interval that would have held it.
    pub fn cut_note(&self, ran_s: f64, dt_s: f32) -> Option<String> {
        let k = self.cut_at_step?;
        Some(format!(
            "--animate {}: the animation stops at its {MAX_FRAMES} frames, before t = {:.1} s, and the mission ran to t = {ran_s:.1} s; --animate-every {:.3} would hold the whole run",
            self.path.display(),
            k as f64 * dt_s as f64,
            least_interval_s(steps_in(ran_s as f32, dt_s).max(0), dt_s)
        ))
    }

    /// Render, draw and encode one frame of `sim` at time `t` with the footprints `fps`.
    pub fn frame(&mut self, sim: &mut Simulation, t: f64, fps: &[Footprint]) -> Result<(), Error> {
        let g = *sim.grid().spec();
        if let (Some(w), Some(v)) = (self.follow, sim.vehicle_run()) {
            let p = v.vehicle.pos;
            self.req.region = Some(follow_region(w, p.x, p.y, &g));
        }
        // The map (or view) with the footprints and the time drawn on it, then composed as
        // rut.png is: axes in metres and a scale bar for a map, the colour bar for both.
        // Without a --range the colours keep one scale from frame to frame: 0 to a round
        // value at or above the deepest so far, raised (and the frame drawn again) only
        // when the field outgrows it. A range taken afresh from each frame's maximum
        // recoloured every rut whenever it moved, which reads badly and costs the GIF a
        // whole new picture.
        let mut again = true;
        let (map, scale, caption) = loop {
            let (map, scale, caption) = match &self.view {
                // The view draws the footprints' boxes itself; only the time is stamped.
                Some(v) => {
                    let img = sim.view(&self.req, v, fps)?;
                    let pixels: Vec<u32> = img
                        .rgba
                        .chunks_exact(4)
                        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                        .collect();
                    let p = RenderParams {
                        out_w: img.width,
                        out_h: img.height,
                        ..self.req.params(&g)
                    };
                    let rgba = decorate(&pixels, &p, &g, t, &[])?;
                    let map = crate::render::RenderedMap {
                        width: img.width,
                        height: img.height,
                        pixels: packed(&rgba),
                        vmin: img.vmin,
                        vmax: img.vmax,
                        berm_max: img.berm_max,
                        field_max: img.field_max,
                    };
                    (map, None, Some("oblique view"))
                }
                None => {
                    let map = sim.render(&self.req)?;
                    let p = self.req.params(&g);
                    let rgba = decorate(&map.pixels, &p, &g, t, fps)?;
                    let scale = super::maps::map_scale(&g, &self.req, map.width);
                    (
                        crate::render::RenderedMap {
                            pixels: packed(&rgba),
                            ..map
                        },
                        Some(scale),
                        None,
                    )
                }
            };
            if again && self.grow_range(map.field_max) {
                again = false;
                continue;
            }
            break (map, scale, caption);
        };
        let (w, h, rgb) = compose_picture(&map, self.req.field, scale, caption)?;
        if (w, h) != self.out_size {
            return Err(Error::Argument("animation: frame size mismatch".into()));
        }
        let rgba: Vec<u8> = rgb
            .chunks_exact(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect();
        let bad = |e: String| Error::Argument(format!("{}: {e}", self.path.display()));
        match self.encoder.as_mut().expect("encoder open until finish") {
            Sink::Gif(enc) => enc.frame(&rgba).map_err(bad)?,
            Sink::Mp4(child, _) => {
                use std::io::Write;
                let stdin = child
                    .stdin
                    .as_mut()
                    .ok_or_else(|| bad("ffmpeg closed its input".into()))?;
                stdin
                    .write_all(&rgba)
                    .map_err(|e| bad(format!("ffmpeg stopped reading frames: {e}")))?;
            }
        }
        self.frames += 1;
        Ok(())
    }

    /// Close the file and move it into place; returns the frame count and size.
    pub fn finish(mut self) -> Result<(usize, (u32, u32)), Error> {
        match self.encoder.take() {
            Some(Sink::Gif(stream)) => {
                use std::io::Write;
                let bad = |e: String| Error::Argument(format!("{}: {e}", self.path.display()));
                stream
                    .finish()
                    .map_err(bad)?
                    .flush()
                    .map_err(|e| bad(e.to_string()))?;
            }
            Some(Sink::Mp4(mut child, err)) => {
                drop(child.stdin.take());
                let status = child.wait().map_err(|e| Error::Io {
                    path: self.path.clone(),
                    source: e,
                })?;
                let stderr = err.and_then(|h| h.join().ok()).unwrap_or_default();
                if !status.success() {
                    let why = String::from_utf8_lossy(&stderr);
                    return Err(Error::Argument(format!(
                        "--animate {}: ffmpeg failed: {}",
                        self.path.display(),
                        why.split_whitespace().collect::<Vec<_>>().join(" ")
                    )));
                }
            }
            None => {}
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::Io {
            path: self.path.clone(),
            source: e,
        })?;
        Ok((self.frames, self.out_size))
    }
}

impl Drop for Animation {
    /// A run that fails or is interrupted before `finish` leaves no temp file behind.
    fn drop(&mut self) {
        if let Some(Sink::Mp4(mut child, err)) = self.encoder.take() {
            drop(child.stdin.take());
            let _ = child.kill();
            let _ = child.wait();
            if let Some(h) = err {
                let _ = h.join();
            }
        }
        let _ = std::fs::remove_file(&self.tmp);
    }
}

/// The least of 1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6, 8 times a power of ten that is at least
/// `v` (> 0).
pub fn round_up(v: f32) -> f32 {
    let p = 10f32.powf(v.log10().floor());
    [1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|x| *x >= v * (1.0 - 1e-6))
        .unwrap_or(10.0 * p)
}

/// RGBA bytes as the renderer's packed pixels (`u32::from_le_bytes([r, g, b, a])`).
fn packed(rgba: &[u8]) -> Vec<u32> {
    rgba.chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// World (x, y) to frame pixel (x right, y down from the +y edge).
pub fn world_to_pixel(p: &RenderParams, g: &GridSpec, x: f32, y: f32) -> (f32, f32) {
    let h = g.cell_m;
    let fx = (x - (g.x0 + p.ix0 as f32 * h)) / (p.px_x * h);
    let fy = p.out_h as f32 - (y - (g.y0 + p.iy0 as f32 * h)) / (p.px_y * h);
    (fx, fy)
}

/// The map's pixels with the footprints outlined (white) and the time stamp, as RGBA.
fn decorate(
    pixels: &[u32],
    p: &RenderParams,
    g: &GridSpec,
    t: f64,
    fps: &[Footprint],
) -> Result<Vec<u8>, Error> {
    register_font();
    let (w, h) = (p.out_w, p.out_h);
    let mut buf: Vec<u8> = pixels.iter().flat_map(|&c| rgb(c)).collect();
    {
        let err = |e: String| Error::Draw {
            path: "(animation frame)".into(),
            reason: e,
        };
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        for f in fps {
            let (c, s) = (f.cos_yaw, f.sin_yaw);
            let (a, b) = (f.half_len * f.cos_pitch.abs(), f.half_width);
            let corners: Vec<(i32, i32)> = [(a, b), (-a, b), (-a, -b), (a, -b), (a, b)]
                .iter()
                .map(|&(u, v)| {
                    let (x, y) = (f.cx + u * c - v * s, f.cy + u * s + v * c);
                    let (px, py) = world_to_pixel(p, g, x, y);
                    (px.round() as i32, py.round() as i32)
                })
                .collect();
            root.draw(&PathElement::new(corners, WHITE.stroke_width(2)))
                .map_err(|e| err(e.to_string()))?;
        }
        let label = format!("t = {t:.1} s");
        let box_w = (12 + 9 * label.len() as i32).min(w as i32);
        root.draw(&Rectangle::new(
            [(0, 0), (box_w, 24.min(h as i32))],
            BLACK.mix(0.6).filled(),
        ))
        .map_err(|e| err(e.to_string()))?;
        root.draw(&Text::new(
            label,
            (6, 4),
            ("sans-serif", 16).into_font().color(&WHITE),
        ))
        .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(buf
        .chunks_exact(3)
        .flat_map(|c| [c[0], c[1], c[2], 255])
        .collect())
}

#[cfg(test)]
mod tests {
    use super::round_up;

    /// The pinned range rises in round steps: never below the value, at most a third above
    /// it (the widest gaps, 1.5 to 2 and 3 to 4).
    #[test]
    fn the_pinned_range_rounds_up_to_a_round_value() {
        let near = |a: f32, b: f32| (a - b).abs() <= 1e-6 * b;
        for (v, want) in [
            (0.268, 0.3),
            (0.3, 0.3),
            (0.0123, 0.0125),
            (7.0, 8.0),
            (81.0, 100.0),
        ] {
            assert!(near(round_up(v), want), "{v} -> {}", round_up(v));
        }
        for k in 1..2000 {
            let v = k as f32 * 0.00737;
            let r = round_up(v);
            assert!(
                r >= v * (1.0 - 1e-6) && r <= 4.0 / 3.0 * v * (1.0 + 1e-5),
                "{v} -> {r}"
            );
        }
    }
}
