//! Each command's whole output: run the simulation, then write its files (all atomic) in
//! a fixed order, and say in one line what was done.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::summary::{self, write_json};
use super::{export, maps, plots, state, Table};
use crate::error::Error;
use crate::grid::GridSpec;
use crate::render::MapRequest;
use crate::sim::{Body, Observer, Simulation};

/// What a command did, in one line for the terminal.
#[derive(Clone, Debug)]
pub struct Done {
    /// The line.
    pub message: String,
    /// summary.json as written.
    pub summary: serde_json::Value,
    /// What the user should know about the outputs (the CLI prints each as a `warning:`
    /// line, also with `--quiet`).
    pub warnings: Vec<String>,
}

/// The warnings of a command's outcome, done or stopped ([`Error::Stopped`] keeps them
/// beside its one-line message), for the CLI's `warning:` lines.
pub fn warnings_of(r: &Result<Done, Error>) -> &[String] {
    match r {
        Ok(d) => &d.warnings,
        Err(Error::Stopped { warnings, .. }) => warnings,
        Err(_) => &[],
    }
}

/// Numbered map frames written into `DIR/frames/` every `every_s` of simulated time.
#[derive(Clone, Debug)]
pub struct Frames {
    every_s: Option<f32>,
    dir: PathBuf,
    req: MapRequest,
}

impl Frames {
    /// Frames every `every_s` seconds (`None`: no frames) into `out/frames`.
    pub fn new(every_s: Option<f32>, out: &Path, req: MapRequest) -> Result<Self, Error> {
        if let Some(f) = every_s {
            if !(f.is_finite() && f > 0.0) {
                return Err(Error::Argument(format!(
                    "--png-every {f}: allowed > 0 seconds"
                )));
            }
        }
        Ok(Frames {
            every_s,
            dir: out.join("frames"),
            req,
        })
    }
}

/// Options of `rutgrid run`'s outputs.
pub struct RunOutputs {
    /// The rut map's request (`rut.png` and the frames).
    pub map: MapRequest,
    /// Frames while running.
    pub frames: Frames,
    /// Save the final grid state here.
    pub save_state: Option<PathBuf>,
    /// The exports to write at the end (`--export npy|vtk|ply`).
    pub export: Vec<super::viewers::ExportKind>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Also write `section.csv`/`section.png`: the surface across the ruts at this x [m].
    pub section: Option<f32>,
    /// Also write an animation of the run (`--animate`).
    pub animation: Option<super::animation::Animation>,
    /// Also write `view.png`, the oblique 3-D view (`--view oblique`).
    pub view: Option<crate::view::ViewRequest>,
    /// A stalled vehicle (status `"stalled"`) is a result, not a failure (`--allow-stall`).
    pub allow_stall: bool,
}

/// The index of column `name` in `header` (the vehicle's header always has it).
fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or(0)
}

struct RunObserver {
    rows: Vec<Vec<f64>>,
    bar: indicatif::ProgressBar,
    frames: Frames,
    frame_no: usize,
    animation: Option<super::animation::Animation>,
}

impl Observer for RunObserver {
    fn row(&mut self, row: &[f64]) -> Result<(), Error> {
        self.rows.push(row.to_vec());
        Ok(())
    }
    fn after_step(&mut self, sim: &mut Simulation) -> Result<(), Error> {
        if sim.clock().steps.is_multiple_of(500) {
            self.bar.set_position((sim.progress() * 1000.0) as u64);
        }
        if let (Some(a), Some(v)) = (self.animation.as_mut(), sim.vehicle_run()) {
            let k = v.step_index();
            if a.due(k) {
                let t = k as f64 * sim.dt_s() as f64;
                let fps = v.vehicle.footprints(t as f32);
                a.frame(sim, t, &fps)?;
            }
        }
        let (Some(f), Some(v)) = (self.frames.every_s, sim.vehicle_run()) else {
            return Ok(());
        };
        let every = crate::params::steps_in(f, sim.dt_s()).max(1);
        let k = v.step_index();
        if k >= 0 && k % every == 0 {
            let path = self
                .frames
                .dir
                .join(format!("frame_{:05}.png", self.frame_no));
            self.frame_no += 1;
            maps::write_sim_map(sim, &self.frames.req, &path)?;
        }
        Ok(())
    }
}

fn progress_bar(show: bool, name: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(1000);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {percent}% ({elapsed} / ~{duration})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b.set_message(name.to_string());
    b
}

/// Refuses the `--export` files a grid of `g` would need more memory for than the budget
/// allows (the CLI calls it before it opens an adapter, [`vehicle`] again before the run).
pub fn check_exports(g: &GridSpec, export: &[super::viewers::ExportKind]) -> Result<(), Error> {
    use super::viewers::{self, ExportKind};
    for k in export {
        match k {
            ExportKind::Npy => export::check_export(g)?,
            ExportKind::Vtk => crate::budget::check(
                &format!("--export vtk of {} × {} cells", g.nx, g.ny),
                export::export_bytes(g) + viewers::vti_bytes(g),
            )?,
            ExportKind::Ply => crate::budget::check(
                &format!("--export ply of {} × {} cells", g.nx, g.ny),
                export::export_bytes(g) + viewers::ply_bytes(g),
            )?,
        }
    }
    Ok(())
}

/// `rutgrid run`: drive the vehicle to the end, then write `timeseries.csv`, `rut.png`,
/// `timeseries.png`, the optional exports and state, and `summary.json` into `out`. A run
/// that stops physically still writes everything and then returns [`Error::Stopped`].
pub fn vehicle(sim: &mut Simulation, out: &Path, o: RunOutputs) -> Result<Done, Error> {
    // Checked before the run, not after it.
    check_exports(sim.grid().spec(), &o.export)?;
    if let Some(p) = &o.save_state {
        super::check_out_file("--save-state", p, "a state file path")?;
    }
    if let Some(x) = o.section {
        super::section::column_at(sim.grid().spec(), x)?;
    }
    let mut obs = RunObserver {
        rows: Vec::new(),
        bar: progress_bar(o.progress, &sim.params().name),
        frames: o.frames,
        frame_no: 0,
        animation: o.animation,
    };
    super::stale::clear_earlier_outputs(out, &super::stale::inputs(sim.params()))?;
    let wall = Instant::now();
    sim.run(&mut obs)?;
    obs.bar.finish_and_clear();
    let wall = wall.elapsed().as_secs_f64();
    let mut warnings = Vec::new();
    if let Some(a) = obs.animation.take() {
        warnings.extend(a.cut_note(sim.time_s(), sim.dt_s()));
        a.finish()?;
    }
    let (header, rows) = (sim.header(), obs.rows);
    let mut table = Table::new(&header);
    for r in &rows {
        table.row(r);
    }
    table.save(&out.join("timeseries.csv"))?;
    maps::write_sim_map(sim, &o.map, &out.join("rut.png"))?;
    if let Some(v) = &o.view {
        let fps = match sim.vehicle_run() {
            Some(r) => r.vehicle.footprints(sim.time_s() as f32),
            None => Vec::new(),
        };
        let img = sim.view(&o.map, v, &fps)?;
        let caption = crate::view::caption(&sim.params().name, &o.map, v);
        super::picture::write_view_png(&out.join("view.png"), &img, &o.map, &caption)?;
    }
    let tracks: Vec<String> = match sim.body() {
        Body::Vehicle(v) => v
            .vehicle
            .spec
            .tracks
            .iter()
            .map(|t| t.name.clone())
            .collect(),
        _ => Vec::new(),
    };
    plots::write_timeseries_png(
        &out.join("timeseries.png"),
        &header,
        &rows,
        &tracks,
        &plots::run_label(sim.params()),
    )?;
    if !o.export.is_empty() {
        use super::viewers::{self, ExportKind};
        let (spec, soil) = (*sim.grid().spec(), *sim.grid().soil());
        let cells = sim.cells()?;
        for k in &o.export {
            match k {
                ExportKind::Npy => export::export_fields(&spec, &cells, out)?,
                ExportKind::Vtk => {
                    viewers::write_vti(out, &spec, &soil, &cells)?;
                    let (ix, iy, iz) = (
                        col(&header, "x_m"),
                        col(&header, "y_m"),
                        col(&header, "z_m"),
                    );
                    let points: Vec<[f64; 3]> =
                        rows.iter().map(|r| [r[ix], r[iy], r[iz]]).collect();
                    let column = |name: &str| -> Vec<f64> {
                        let c = col(&header, name);
                        rows.iter().map(|r| r[c]).collect()
                    };
                    let (vx, vy) = (column("vx_mps"), column("vy_mps"));
                    let speed = vx.iter().zip(&vy).map(|(a, b)| a.hypot(*b)).collect();
                    // The tracks' mean slip at each point.
                    let slips: Vec<usize> = header
                        .iter()
                        .enumerate()
                        .filter(|(_, h)| h.ends_with(".slip"))
                        .map(|(i, _)| i)
                        .collect();
                    let slip = rows
                        .iter()
                        .map(|r| {
                            slips.iter().map(|&i| r[i]).sum::<f64>() / slips.len().max(1) as f64
                        })
                        .collect();
                    viewers::write_path_vtp(
                        out,
                        &points,
                        &[
                            ("t_s", column("t_s")),
                            ("speed_mps", speed),
                            ("slip", slip),
                            ("sinkage_m", column("body.sinkage_m")),
                            ("drawbar_pull_N", column("drawbar_pull_N")),
                        ],
                    )?;
                    if let Some(v) = sim.vehicle_run() {
                        let fps = v.vehicle.footprints(sim.time_s() as f32);
                        super::belts::write_vtp(v.belts(), &fps, out)?;
                    }
                }
                ExportKind::Ply => viewers::write_ply(out, &spec, &cells)?,
            }
        }
    }
    // The belts' profiles over the report window, by the output rows' times: the plot's
    // and summary.json's.
    let t_col = col(&header, "t_s");
    let t_s: Vec<f64> = rows.iter().map(|r| r[t_col]).collect();
    let window = sim.params().report_window_s.map(f64::from);
    let belt_window = sim
        .vehicle_run()
        .map(|v| super::belts::window_profiles(v.belts(), &t_s, window));
    if let (Some(v), Some(w)) = (sim.vehicle_run(), &belt_window) {
        super::belts::write(v.belts(), out, w)?;
    }
    if let Some(x) = o.section {
        super::section::write(sim, x, out)?;
    }
    if let Some(p) = &o.save_state {
        state::save_state(sim, p)?;
    }
    if sim.vehicle_run().is_some_and(|v| v.driver.is_some()) {
        super::mission::write(sim, &header, &rows, out)?;
    }
    let mut s = summary::vehicle(sim, &rows, wall);
    s["soil_volume"] = serde_json::json!(sim.soil_volume()?);
    if let (Some(v), Some(w)) = (sim.vehicle_run(), &belt_window) {
        if let Some(b) = super::belts::summary(v.belts(), w) {
            s["belts"] = b;
        }
    }
    // With the scene's warnings in the file, so a run that stops (an error, not `Done`)
    // keeps them too.
    if let Some(notes) = s["notes"].as_array_mut() {
        notes.extend(warnings.iter().map(|w| serde_json::json!(w)));
    }
    write_json(&out.join("summary.json"), &s)?;
    write_resolved(sim, out)?;
    let stall = sim.vehicle_run().and_then(|v| v.stall_reason());
    if sim.status() != "ok" && !(o.allow_stall && stall.is_some()) {
        let status = match stall {
            // A mission's reason already says "stalled at x, y, t".
            Some(why) if why.starts_with(crate::sim::vehicle::STALLED) => {
                format!("{why} (pass --allow-stall to accept a stall)")
            }
            Some(why) => format!("stalled: {why} (pass --allow-stall to accept a stall)"),
            None => sim.status().to_string(),
        };
        return Err(Error::Stopped {
            path: sim.params().source.clone(),
            status,
            out: out.to_path_buf(),
            warnings,
        });
    }
    let m = &s["mean"];
    // Rounded to the digits shown, and +0 so that a rounded −0.004 prints as 0.00.
    let cm = |v: f32| (v * 100.0).round() / 100.0 + 0.0;
    let mission = match sim.vehicle_run().and_then(|v| v.mission_end()) {
        Some(e) => format!(
            "mission {} at x = {:.2} m, y = {:.2} m, t = {:.1} s ({:.1} of {:.1} m; {:.1} s without slip); ",
            e.status,
            cm(e.at[0]),
            cm(e.at[1]),
            e.at[2],
            e.progress_m,
            e.length_m,
            e.least_time_s
        ),
        None => String::new(),
    };
    let message = format!(
        "run: {} steps, {:.1} s simulated in {:.1} s on {}; {mission}over {:?} s: speed {:.3} m/s, drawbar pull {:.0} N, body sinkage {:.3} m; wrote {}",
        sim.clock().steps,
        sim.time_s(),
        wall,
        sim.backend_info().name,
        sim.params().report_window_s,
        m["u_mps"].as_f64().unwrap_or(f64::NAN),
        m["drawbar_pull_N"].as_f64().unwrap_or(f64::NAN),
        m["body.sinkage_m"].as_f64().unwrap_or(f64::NAN),
        out.display()
    );
    Ok(Done {
        message,
        summary: s,
        warnings,
    })
}

/// `rutgrid plate`: press the plate through its targets, then write `plate.csv`, `rut.png`,
/// `plate.png` and `summary.json` into `out`.
pub fn plate(sim: &mut Simulation, out: &Path) -> Result<Done, Error> {
    super::stale::clear_earlier_outputs(out, &super::stale::inputs(sim.params()))?;
    let wall = Instant::now();
    let rows = sim.record()?;
    let wall = wall.elapsed().as_secs_f64();
    let mut table = Table::new(&sim.header());
    for r in &rows {
        table.row(r);
    }
    table.save(&out.join("plate.csv"))?;
    maps::write_sim_map(sim, &MapRequest::default(), &out.join("rut.png"))?;
    plots::write_plate_png(
        &out.join("plate.png"),
        &rows,
        &plots::run_label(sim.params()),
    )?;
    let mut s = summary::plate(sim, wall);
    s["soil_volume"] = serde_json::json!(sim.soil_volume()?);
    write_json(&out.join("summary.json"), &s)?;
    write_resolved(sim, out)?;
    let ends: Vec<String> = sim
        .plate_run()
        .map(|r| {
            r.phases
                .iter()
                .map(|p| format!("{:.0} Pa @ {:.4} m", p.target_pa, p.sinkage_m))
                .collect()
        })
        .unwrap_or_default();
    let info = sim.backend_info();
    let message = format!(
        "plate: {} rows on {} ({}); {}; wrote {}",
        rows.len(),
        info.name,
        info.backend,
        ends.join(", "),
        out.join("plate.csv").display()
    );
    Ok(Done {
        message,
        summary: s,
        warnings: Vec::new(),
    })
}

struct DrawbarObserver<F: FnMut(&str)> {
    rows: Vec<Vec<f64>>,
    line: F,
}

impl<F: FnMut(&str)> Observer for DrawbarObserver<F> {
    fn row(&mut self, r: &[f64]) -> Result<(), Error> {
        (self.line)(&format!(
            "slip {:>6.3}: drawbar pull {:>10.1} N, thrust {:>10.1} N (closed form {:>10.1} N, {:+.2} %), sinkage {:.4} m",
            r[0],
            r[19],
            r[1],
            r[11],
            r[12] * 100.0,
            r[7]
        ));
        self.rows.push(r.to_vec());
        Ok(())
    }
}

/// `rutgrid drawbar`: the rig at every slip, one `line` per slip as it finishes, then
/// `drawbar.csv`, `drawbar.png` and `summary.json` into `out`.
pub fn drawbar(sim: &mut Simulation, out: &Path, line: impl FnMut(&str)) -> Result<Done, Error> {
    let mut obs = DrawbarObserver {
        rows: Vec::new(),
        line,
    };
    super::stale::clear_earlier_outputs(out, &super::stale::inputs(sim.params()))?;
    let wall = Instant::now();
    sim.run(&mut obs)?;
    let mut table = Table::new(&sim.header());
    for r in &obs.rows {
        table.row(r);
    }
    table.save(&out.join("drawbar.csv"))?;
    plots::write_drawbar_png(
        &out.join("drawbar.png"),
        &plots::run_label(sim.params()),
        &obs.rows,
    )?;
    let mut s = summary::drawbar(sim, wall.elapsed().as_secs_f64());
    s["soil_volume"] = serde_json::json!(sim.soil_volume()?);
    write_json(&out.join("summary.json"), &s)?;
    write_resolved(sim, out)?;
    Ok(Done {
        message: format!("wrote {}", out.join("drawbar.csv").display()),
        summary: s,
        warnings: Vec::new(),
    })
}

/// `scene.resolved.toml`: the scene as this run resolved it (presets, `--set`, `--unset`),
/// which `rutgrid run` (or `plate`, `drawbar`) reads from any folder to repeat the run.
fn write_resolved(sim: &Simulation, out: &Path) -> Result<(), Error> {
    let p = sim.params();
    let text = format!(
        "# {} as rutgrid {} resolved it for this run (presets, --set and --unset applied);\n# run it again from here: rutgrid run|plate|drawbar {}\n{}",
        p.source.display(),
        env!("CARGO_PKG_VERSION"),
        summary::RESOLVED_SCENE,
        p.provenance.resolved_toml
    );
    super::write_atomic(&out.join(summary::RESOLVED_SCENE), text.as_bytes())
}
