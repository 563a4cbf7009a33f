//! The `rutgrid` command line: parse, pick the adapter, call the library, print one-line errors.

use std::path::{Path, PathBuf};
use std::time::Instant;

use std::io::Write;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::output::{write_atomic, Table};
use rutgrid::picture::Panel;
use rutgrid::plate::{run_plate, PlateRig};
use rutgrid::render::{Field, MapRequest};
use rutgrid::scene::{self, Scene};
use rutgrid::SoilGrid;

/// Print a line to stdout, ignoring a closed pipe (`rutgrid ... | head` must not panic).
macro_rules! say {
    ($($t:tt)*) => {{
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

#[derive(Parser)]
#[command(
    name = "rutgrid",
    version,
    about = "Terramechanics of tracked vehicles on soft ground (GPU soil grid)"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args, Clone)]
struct Common {
    /// Override a scene key: KEY.PATH=VALUE (VALUE is read as TOML). Repeatable.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE", global = true)]
    sets: Vec<String>,
    /// Which adapter runs the kernels.
    #[arg(long, value_enum, default_value = "auto", global = true)]
    adapter: AdapterChoice,
    /// Print nothing but errors.
    #[arg(long, global = true)]
    quiet: bool,
}

#[derive(Args, Clone)]
struct MapArgs {
    /// Field shown in rut maps.
    #[arg(long, value_enum, default_value = "depth")]
    map: Field,
    /// Map size WIDTHxHEIGHT in pixels (default: one pixel per cell, at most 4096 a side).
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
    /// Colour range LO:HI in the field's SI unit (default: 0 to the field's maximum).
    #[arg(long, value_name = "LO:HI")]
    range: Option<String>,
    /// Render only the world rectangle X0:X1:Y0:Y1 [m] (a close-up).
    #[arg(long, value_name = "X0:X1:Y0:Y1")]
    region: Option<String>,
}

impl MapArgs {
    fn request(&self) -> Result<MapRequest> {
        let size = match &self.size {
            None => None,
            Some(s) => {
                let (w, h) = s
                    .split_once(['x', 'X'])
                    .and_then(|(w, h)| {
                        Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?))
                    })
                    .filter(|&(w, h)| (1..=16384).contains(&w) && (1..=16384).contains(&h))
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--size {s}: expected WIDTHxHEIGHT, each 1…16384 (e.g. 2000x400)"
                        )
                    })?;
                Some((w, h))
            }
        };
        let range = match &self.range {
            None => None,
            Some(r) => {
                let (a, b) = r
                    .split_once(':')
                    .and_then(|(a, b)| {
                        Some((a.trim().parse::<f32>().ok()?, b.trim().parse::<f32>().ok()?))
                    })
                    .filter(|&(a, b)| a.is_finite() && b.is_finite() && b > a)
                    .ok_or_else(|| {
                        anyhow::anyhow!("--range {r}: expected LO:HI with HI > LO (e.g. 0:0.3)")
                    })?;
                Some((a, b))
            }
        };
        let region = match &self.region {
            None => None,
            Some(r) => {
                let v: Vec<f32> = r.split(':').filter_map(|x| x.trim().parse().ok()).collect();
                if v.len() != 4 || v.iter().any(|x| !x.is_finite()) || v[1] <= v[0] || v[3] <= v[2]
                {
                    bail!("--region {r}: expected X0:X1:Y0:Y1 in metres with X1 > X0 and Y1 > Y0");
                }
                Some([v[0], v[1], v[2], v[3]])
            }
        };
        Ok(MapRequest {
            field: self.map,
            size,
            range,
            region,
            ..Default::default()
        })
    }
}

/// Render `grid` per `req` and write the composed map PNG.
fn write_map(grid: &mut SoilGrid, req: &MapRequest, path: &Path) -> Result<()> {
    let map = grid.render(req)?;
    let (_, _, nx, _) = req.cell_region(grid.spec());
    let mpp = nx as f64 * grid.spec().cell_m as f64 / map.width as f64;
    rutgrid::picture::write_map_png(path, &map, req.field, mpp)?;
    Ok(())
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a vehicle scene: timeseries.csv, summary.json, rut.png, timeseries.png.
    Run {
        /// Scene file (TOML) with a [vehicle] table.
        scene: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        map: MapArgs,
        /// Also write numbered map frames every SECONDS of simulated time into DIR/frames/.
        #[arg(long, value_name = "SECONDS")]
        png_every: Option<f32>,
        /// Save the final grid state to FILE (re-render it with `rutgrid render`).
        #[arg(long, value_name = "FILE")]
        save_state: Option<PathBuf>,
        /// Also export the final surface and rut depth (.npy float32, 16-bit PNG + JSON sidecar).
        #[arg(long)]
        export: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Re-render a saved grid state (from `run --save-state`).
    Render {
        /// State file.
        state: PathBuf,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        map: MapArgs,
        #[command(flatten)]
        common: Common,
    },
    /// Virtual bevameter: press a rigid plate through the scene's target pressures.
    Plate {
        /// Scene file (TOML) with a [plate] table.
        scene: PathBuf,
        /// Output directory (plate.csv, summary.json, rut.png).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// Thrust–slip rig: one rigid track at fixed slips over fresh soil, to steady state.
    Drawbar {
        /// Scene file (TOML) with a [rig] table.
        scene: PathBuf,
        /// Slips FROM:TO:STEP (e.g. 0.02:0.5:0.02); each in [-0.95, 0.99].
        #[arg(long, value_name = "FROM:TO:STEP")]
        slip: String,
        /// Passes over the same rut at each slip; the last pass is reported (2: residual shear).
        #[arg(long, default_value_t = 1)]
        passes: u32,
        /// Output directory (drawbar.csv, drawbar.png, summary.json).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// List the adapters and say which one would be used.
    Adapters {
        #[command(flatten)]
        common: Common,
    },
}

/// Mesa's software driver complains on stderr when XDG_RUNTIME_DIR is unset (as in CI);
/// give it a private directory so the CLI's output stays clean.
fn quiet_mesa() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join(format!("rutgrid-xdg-{}", std::process::id()));
        if std::fs::create_dir_all(&dir).is_ok() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

fn open_grid(scene: &Scene, choice: AdapterChoice) -> Result<SoilGrid> {
    let ctx = adapter::open(choice)?;
    Ok(SoilGrid::for_scene(scene, Box::new(ctx.kernels()?))?)
}

fn summary_base(
    scene: &Scene,
    grid: &SoilGrid,
    status: &str,
    sim_time: f64,
    wall: f64,
) -> serde_json::Value {
    let g = grid.spec();
    serde_json::json!({
        "scene": scene.scene,
        "status": status,
        "adapter": grid.backend_info(),
        "grid": { "nx": g.nx, "ny": g.ny, "cell_m": rutgrid::output::decimal(g.cell_m) },
        "steps": grid.steps(),
        "sim_time_s": sim_time,
        "wall_time_s": wall,
    })
}

fn write_json(path: &Path, v: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v)? + "\n";
    write_atomic(path, text.as_bytes())?;
    Ok(())
}

fn cmd_run(
    scene_path: &Path,
    out: &Path,
    map: &MapArgs,
    png_every: Option<f32>,
    save_state: Option<&Path>,
    export: bool,
    c: &Common,
) -> Result<()> {
    let req = map.request()?;
    if let Some(f) = png_every {
        if !(f.is_finite() && f > 0.0) {
            bail!("--png-every {f}: allowed > 0 seconds");
        }
    }
    let scene = scene::load(scene_path, &c.sets)?;
    if scene.vehicle.is_none() {
        bail!(
            "{}: vehicle: missing; `rutgrid run` needs a [vehicle] table",
            scene_path.display()
        );
    }
    let mut grid = open_grid(&scene, c.adapter)?;
    let bar = if c.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent}% ({elapsed} / ~{duration})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(scene.scene.clone().unwrap_or_default());
        b
    };
    let wall = Instant::now();
    let frames = out.join("frames");
    let mut frame_no = 0usize;
    let res = rutgrid::sim::run_vehicle_with_frames(
        &mut grid,
        &scene,
        |f| bar.set_position((f * 1000.0) as u64),
        png_every,
        |grid, _t| {
            let path = frames.join(format!("frame_{frame_no:05}.png"));
            frame_no += 1;
            write_map(grid, &req, &path).map_err(|e| rutgrid::Error::Physics(format!("{e:#}")))
        },
    )?;
    bar.finish_and_clear();
    let wall = wall.elapsed().as_secs_f64();
    let mut table = Table::new(&res.header);
    for r in &res.rows {
        table.row(r);
    }
    table.save(&out.join("timeseries.csv"))?;
    write_map(&mut grid, &req, &out.join("rut.png"))?;
    rutgrid::picture::write_plot_png(
        &out.join("timeseries.png"),
        1400,
        1600,
        &timeseries_panels(&res),
    )?;
    if export {
        rutgrid::export::export_surfaces(&mut grid, out)?;
    }
    if let Some(p) = save_state {
        rutgrid::export::save_state(&mut grid, scene.scene.as_deref().unwrap_or(""), p)?;
    }
    let mut summary = summary_base(&scene, &grid, &res.status, res.sim_time_s, wall);
    summary["stored_tiles"] = serde_json::json!(grid.stored_tiles());
    summary["cell_bytes"] = serde_json::json!(grid.cell_bytes());
    summary["steps"] = serde_json::json!(res.steps);
    summary["real_time_factor"] =
        serde_json::json!((res.sim_time_s + scene.sim.settle_s as f64) / wall.max(1e-9));
    summary["report_window_s"] =
        serde_json::json!(scene.report.window_s.map(rutgrid::output::decimal));
    let stats = rutgrid::sim::window_stats(&res, scene.report.window_s);
    for key in ["mean", "min", "max"] {
        summary[key] = stats[key].clone();
    }
    write_json(&out.join("summary.json"), &summary)?;
    if res.status != "ok" {
        bail!(
            "{}: {} (outputs written to {})",
            scene_path.display(),
            res.status,
            out.display()
        );
    }
    if !c.quiet {
        let m = &stats["mean"];
        say!(
            "run: {} steps, {:.1} s simulated in {:.1} s on {}; over {:?} s: vx {:.3} m/s, body sinkage {:.3} m; wrote {}",
            res.steps,
            res.sim_time_s,
            wall,
            grid.backend_info().name,
            scene.report.window_s,
            m["vx_mps"].as_f64().unwrap_or(f64::NAN),
            m["body.sinkage_m"].as_f64().unwrap_or(f64::NAN),
            out.display()
        );
    }
    Ok(())
}

fn series(res: &rutgrid::sim::RunResult, col: &str) -> Vec<(f64, f64)> {
    let c = res.header.iter().position(|h| h == col);
    match c {
        Some(c) => res.rows.iter().map(|r| (r[0], r[c])).collect(),
        None => Vec::new(),
    }
}

fn timeseries_panels(res: &rutgrid::sim::RunResult) -> Vec<Panel> {
    let tracks: Vec<String> = res
        .vehicle
        .spec
        .tracks
        .iter()
        .map(|t| t.name.clone())
        .collect();
    let panel = |title: &str, y: &str, cols: Vec<(String, String)>| Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series: cols
            .into_iter()
            .map(|(name, col)| (name, series(res, &col)))
            .collect(),
    };
    let per = |suffix: &str| {
        tracks
            .iter()
            .map(|t| (t.to_string(), format!("{t}.{suffix}")))
            .collect::<Vec<_>>()
    };
    let mut sink = Vec::new();
    for t in &tracks {
        sink.push((format!("{t} front"), format!("{t}.sinkage_front_m")));
        sink.push((format!("{t} rear"), format!("{t}.sinkage_rear_m")));
    }
    let mut pitch = vec![("body".to_string(), "body.pitch_deg".to_string())];
    pitch.extend(per("pitch_deg"));
    let mut res_cols = vec![
        ("internal".to_string(), "R_internal_N".to_string()),
        ("water".to_string(), "R_water_N".to_string()),
        ("drawbar".to_string(), "drawbar_N".to_string()),
    ];
    for t in &tracks {
        res_cols.push((format!("{t} compaction"), format!("{t}.R_compaction_N")));
        res_cols.push((format!("{t} bulldozing"), format!("{t}.R_bulldozing_N")));
    }
    vec![
        panel("velocity", "vx [m/s]", vec![("vx".into(), "vx_mps".into())]),
        panel("slip", "slip [-]", per("slip")),
        panel("sinkage (front / rear ends)", "sinkage [m]", sink),
        panel("pitch", "pitch [deg]", pitch),
        panel("resistances and drawbar pull", "force [N]", res_cols),
    ]
}

fn cmd_render(state: &Path, out: &Path, map: &MapArgs, c: &Common) -> Result<()> {
    let req = map.request()?;
    let st = rutgrid::export::load_state(state)?;
    let ctx = adapter::open(c.adapter)?;
    let mut grid = SoilGrid::new(
        st.spec,
        rutgrid::soil::SoilGpu::default(),
        &st.surface,
        Box::new(ctx.kernels()?),
    )?;
    grid.load_tiles(&st.table, &st.cells)?;
    write_map(&mut grid, &req, out)?;
    if !c.quiet {
        say!(
            "render: {} ({}×{} cells) → {}",
            st.scene,
            st.spec.nx,
            st.spec.ny,
            out.display()
        );
    }
    Ok(())
}

fn cmd_plate(scene_path: &Path, out: &Path, c: &Common) -> Result<()> {
    let scene = scene::load(scene_path, &c.sets)?;
    let Some(spec) = scene.plate.clone() else {
        bail!(
            "{}: plate: missing; `rutgrid plate` needs a [plate] table",
            scene_path.display()
        );
    };
    let mut grid = open_grid(&scene, c.adapter)?;
    let surface = scene.initial_surface()?;
    let surface_z = surface.height(spec.center_m[0], spec.center_m[1], grid.spec());
    let wall = Instant::now();
    let run = run_plate(
        &mut grid,
        &spec,
        PlateRig {
            dt_s: scene.sim.dt_s,
            max_time_s: scene.sim.duration_s,
            surface_z,
        },
    )?;
    let wall = wall.elapsed().as_secs_f64();
    let mut table = Table::new(&["t_s", "sinkage_m", "pressure_pa"]);
    for r in &run.rows {
        table.row(&[r.t_s, r.sinkage_m, r.pressure_pa]);
    }
    table.save(&out.join("plate.csv"))?;
    write_map(&mut grid, &MapRequest::default(), &out.join("rut.png"))?;
    let pts: Vec<(f64, f64)> = run
        .rows
        .iter()
        .map(|r| (r.sinkage_m, r.pressure_pa / 1000.0))
        .collect();
    rutgrid::picture::write_plot_png(
        &out.join("plate.png"),
        1000,
        700,
        &[Panel {
            title: "virtual bevameter".into(),
            x_label: "sinkage [m]".into(),
            y_label: "pressure [kPa]".into(),
            series: vec![("plate".into(), pts)],
        }],
    )?;
    let mut summary = summary_base(
        &scene,
        &grid,
        "ok",
        run.rows.last().map_or(0.0, |r| r.t_s),
        wall,
    );
    summary["phases"] = serde_json::json!(run
        .phases
        .iter()
        .map(|p| serde_json::json!({"target_pa": p.target_pa, "sinkage_m": p.sinkage_m, "pressure_pa": p.pressure_pa}))
        .collect::<Vec<_>>());
    write_json(&out.join("summary.json"), &summary)?;
    if !c.quiet {
        let ends: Vec<String> = run
            .phases
            .iter()
            .map(|p| format!("{:.0} Pa @ {:.4} m", p.target_pa, p.sinkage_m))
            .collect();
        say!(
            "plate: {} rows on {} ({}); {}; wrote {}",
            run.rows.len(),
            grid.backend_info().name,
            grid.backend_info().backend,
            ends.join(", "),
            out.join("plate.csv").display()
        );
    }
    Ok(())
}

/// Parse FROM:TO:STEP into the list of slips (inclusive of TO within round-off).
fn parse_slips(arg: &str) -> Result<Vec<f32>> {
    let parts: Vec<&str> = arg.split(':').collect();
    let bad = || {
        anyhow::anyhow!("--slip {arg}: expected FROM:TO:STEP with -0.95 <= FROM <= TO <= 0.99 and STEP > 0 (e.g. 0.02:0.5:0.02)")
    };
    let nums: Vec<f64> = match parts.len() {
        1 => vec![parts[0].trim().parse().map_err(|_| bad())?; 2]
            .into_iter()
            .chain([1.0])
            .collect(),
        3 => parts
            .iter()
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?,
        _ => return Err(bad()),
    };
    let (from, to, step) = (nums[0], nums[1], nums[2]);
    if !(from.is_finite() && to.is_finite() && step.is_finite())
        || step <= 0.0
        || from > to
        || from < -0.95
        || to > 0.99
    {
        return Err(bad());
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    if n > 10_000 {
        return Err(bad());
    }
    Ok((0..=n)
        .map(|k| ((from + k as f64 * step) * 1e9).round() as f32 / 1e9)
        .collect())
}

fn cmd_drawbar(scene_path: &Path, slip: &str, passes: u32, out: &Path, c: &Common) -> Result<()> {
    use rutgrid::drawbar::{closed_form_thrust, placement, run_passes};
    let slips = parse_slips(slip)?;
    if passes == 0 {
        bail!("--passes 0: allowed 1 or more");
    }
    let scene = scene::load(scene_path, &c.sets)?;
    let Some(rig) = scene.rig.clone() else {
        bail!(
            "{}: rig: missing; `rutgrid drawbar` needs a [rig] table",
            scene_path.display()
        );
    };
    let mut grid = open_grid(&scene, c.adapter)?;
    let surface = scene.initial_surface()?;
    let rig_at = placement(grid.spec(), &rig, &surface)
        .map_err(|e| anyhow::anyhow!("{}: {e}", scene_path.display()))?;
    let soil = grid.soil().to_owned();
    // The rig has no velocity coefficient (no V0 in a rig scene).
    let est = rutgrid::resistance::Resistances::new(&scene, 0.5, false)?;
    let residual = passes > 1 && soil.residual_on_sheared == 1;
    let header = [
        "slip",
        "thrust_N",
        "normal_N",
        "R_compaction_N",
        "R_bulldozing_N",
        "drawbar_N",
        "sinkage_front_m",
        "sinkage_rear_m",
        "thrust_front_N",
        "thrust_rear_N",
        "R_grid_N",
        "thrust_closed_form_N",
        "thrust_rel_error",
    ];
    let mut table = Table::new(&header);
    let mut rows: Vec<[f64; 13]> = Vec::new();
    let wall = Instant::now();
    let b = rig.width_m as f64;
    for &i in &slips {
        grid.reset(&surface)?;
        let pt = run_passes(&mut grid, &rig, rig_at, i, passes)?;
        let z_rear = pt.sinkage_rear_m;
        // Rutted values on later passes over the same rut.
        let (rc, rb) = est.track(&rutgrid::resistance::TrackLoad {
            rutted: passes > 1,
            width_m: b,
            length_m: rig.length_m as f64,
            grouser_h_m: rig.grouser_h_m as f64,
            sinkage_front_m: pt.sinkage_front_m,
            sinkage_rear_m: z_rear,
            slip: i as f64,
            vx_mps: 0.0,
            load_n: rig.load_n as f64,
        });
        let cf = closed_form_thrust(&rig, &soil, i as f64, residual);
        let err = if cf.abs() > 0.0 {
            (pt.thrust_n - cf) / cf.abs()
        } else {
            0.0
        };
        let row = [
            rutgrid::output::decimal(i),
            pt.thrust_n,
            pt.normal_n,
            rc,
            rb,
            pt.thrust_n - rc - rb,
            pt.sinkage_front_m,
            pt.sinkage_rear_m,
            pt.thrust_front_n,
            pt.thrust_rear_n,
            -pt.pressure_along_n,
            cf,
            err,
        ];
        table.row(&row);
        rows.push(row);
        if !c.quiet {
            say!("slip {i:>6.3}: thrust {:>10.1} N (closed form {cf:>10.1} N, {:+.2} %), sinkage {:.4} m", pt.thrust_n, err * 100.0, z_rear);
        }
    }
    table.save(&out.join("drawbar.csv"))?;
    let names = [
        "thrust (grid)",
        "thrust (closed form)",
        "R_compaction",
        "R_bulldozing",
        "drawbar",
    ];
    let cols = [1usize, 11, 3, 4, 5];
    let panel = Panel {
        title: format!(
            "{}: thrust, resistances and drawbar pull vs slip",
            scene.scene.as_deref().unwrap_or("")
        ),
        x_label: "slip [-]".into(),
        y_label: "force [N]".into(),
        series: names
            .iter()
            .zip(cols)
            .map(|(n, c)| (n.to_string(), rows.iter().map(|r| (r[0], r[c])).collect()))
            .collect(),
    };
    rutgrid::picture::write_plot_png(&out.join("drawbar.png"), 1200, 800, &[panel])?;
    let mut summary = summary_base(&scene, &grid, "ok", 0.0, wall.elapsed().as_secs_f64());
    summary["slips"] = serde_json::json!(slips.len());
    summary["passes"] = serde_json::json!(passes);
    write_json(&out.join("summary.json"), &summary)?;
    if !c.quiet {
        say!("wrote {}", out.join("drawbar.csv").display());
    }
    Ok(())
}

fn cmd_adapters(c: &Common) -> Result<()> {
    let all = adapter::list();
    if all.is_empty() {
        say!("no adapters found (install a Vulkan driver: apt-get install mesa-vulkan-drivers)");
    }
    for a in &all {
        say!(
            "{:<40} {:<14} {:<8} {}",
            a.info.name,
            format!("{:?}", a.info.device_type),
            format!("{:?}", a.info.backend),
            if a.software { "software" } else { "gpu" }
        );
    }
    let chosen = adapter::open(c.adapter).context("selecting an adapter")?;
    say!(
        "would use ({:?}): {} ({:?})",
        c.adapter,
        chosen.info.name,
        chosen.info.backend
    );
    Ok(())
}

fn main() {
    quiet_mesa();
    let cli = Cli::parse();
    let result = match &cli.cmd {
        Cmd::Run {
            scene,
            out,
            map,
            png_every,
            save_state,
            export,
            common,
        } => cmd_run(
            scene,
            out,
            map,
            *png_every,
            save_state.as_deref(),
            *export,
            common,
        ),
        Cmd::Render {
            state,
            out,
            map,
            common,
        } => cmd_render(state, out, map, common),
        Cmd::Plate { scene, out, common } => cmd_plate(scene, out, common),
        Cmd::Drawbar {
            scene,
            slip,
            passes,
            out,
            common,
        } => cmd_drawbar(scene, slip, *passes, out, common),
        Cmd::Adapters { common } => cmd_adapters(common),
    };
    if let Err(e) = result {
        eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
        std::process::exit(1);
    }
}
