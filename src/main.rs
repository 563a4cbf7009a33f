//! The `rutgrid` command line: clap and dispatch. Everything else is library work.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};

use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::output::{self, runs::Frames};
use rutgrid::render::{Field, MapRequest};
use rutgrid::{Params, Simulation};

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
    /// Which adapter runs the kernels (cpu: the CPU twins, no Vulkan needed).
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
    /// top: the map seen from above; oblique: a lit 3-D view of the surface (render: the
    /// output is the view; run: view.png beside rut.png). Needs a Vulkan adapter.
    #[arg(long, value_enum, default_value = "top")]
    view: ViewKind,
    /// Oblique camera AZ:EL:DIST: azimuth from +x toward +y and elevation [deg], distance
    /// from the region's centre [m] (empty: the whole region in view).
    #[arg(long, value_name = "AZ:EL:DIST", allow_hyphen_values = true)]
    camera: Option<String>,
    /// Vertical exaggeration (oblique view; hill-shading of the top view), (0, 100].
    #[arg(long, value_name = "E")]
    exaggeration: Option<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum ViewKind {
    Top,
    Oblique,
}

impl MapArgs {
    fn request(&self) -> Result<MapRequest> {
        let mut r = MapRequest::from_args(
            self.map,
            if self.view == ViewKind::Oblique {
                None
            } else {
                self.size.as_deref()
            },
            self.range.as_deref(),
            self.region.as_deref(),
        )?;
        if let Some(e) = self.exaggeration {
            if !(e.is_finite() && e > 0.0 && e <= 100.0) {
                anyhow::bail!("--exaggeration {e}: allowed (0, 100]");
            }
            r.exaggeration = e;
        }
        Ok(r)
    }

    /// The oblique view asked for, if any (`--size` is then the view's image size).
    fn view_request(&self) -> Result<Option<rutgrid::view::ViewRequest>> {
        if self.view != ViewKind::Oblique {
            if self.camera.is_some() {
                anyhow::bail!("--camera needs --view oblique");
            }
            return Ok(None);
        }
        let mut v = rutgrid::view::ViewRequest::default();
        if let Some(c) = &self.camera {
            v.camera = rutgrid::view::Camera::parse(c).map_err(anyhow::Error::msg)?;
        }
        if let Some(s) = &self.size {
            let r = MapRequest::from_args(self.map, Some(s), None, None)?;
            v.size = r.size.unwrap_or(v.size);
        }
        Ok(Some(v))
    }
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
        /// Also write section.csv and section.png: the surface across the ruts at world x [m].
        #[arg(long, value_name = "X")]
        section: Option<f32>,
        /// Also write an animation of the run (GIF; the map options apply; at most 300
        /// frames of at most 960 px a side).
        #[arg(long, value_name = "FILE.gif")]
        animate: Option<PathBuf>,
        /// Seconds of simulated time between animation frames (default: the run in at most
        /// 300 frames, at least 0.1 s apart).
        #[arg(long, value_name = "SECONDS", requires = "animate")]
        animate_every: Option<f32>,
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
        /// Output directory (plate.csv, plate.png, summary.json, rut.png).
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
    /// Check the physics against closed forms and the sources; writes DIR/validation.md and
    /// exits non-zero if a row fails.
    Validate {
        /// Coarse grids and one slip per shear law (about a minute on 2 cores).
        #[arg(long)]
        quick: bool,
        /// Output directory (validation.md).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// Two drawbar results as whole vehicles: drawbar pull vs slip on one chart
    /// (compare.png, compare.csv) and which pulls more, by how much.
    Compare {
        /// A `drawbar` output folder and its vehicle's number of identical tracks, DIR:N.
        a: String,
        /// The other, DIR:N.
        b: String,
        /// Output directory (compare.csv, compare.png).
        #[arg(long)]
        out: PathBuf,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Parameter sweeps as shards for GNU parallel, Slurm, Kubernetes or Dask: plan, run
    /// one point, status, collect.
    Sweep {
        #[command(subcommand)]
        cmd: SweepCmd,
    },
    /// List the adapters and say which one would be used.
    Adapters {
        #[command(flatten)]
        common: Common,
    },
}

#[derive(Subcommand)]
enum SweepCmd {
    /// Expand SWEEP.toml into DIR: manifest.jsonl (one point per line, every point's scene
    /// validated), slurm.sbatch, k8s-job.yaml, parallel.sh.
    Plan {
        /// Sweep file (TOML; see sweeps/README.md).
        file: PathBuf,
        /// Sweep folder.
        #[arg(long)]
        out: PathBuf,
        /// At most this many points at once in the launchers.
        #[arg(long, default_value_t = 8)]
        max_parallel: usize,
        /// The rutgrid the launchers call (default: this executable).
        #[arg(long)]
        exe: Option<String>,
        /// Kubernetes container image holding rutgrid.
        #[arg(long, default_value = "rutgrid:latest")]
        image: String,
        /// Kubernetes PersistentVolumeClaim holding the sweep folder.
        #[arg(long, default_value = "rutgrid-sweeps")]
        pvc: String,
        /// Slurm time limit per point.
        #[arg(long, default_value = "01:00:00")]
        time: String,
        /// CPUs per point (Slurm, Kubernetes).
        #[arg(long, default_value_t = 2)]
        cpus: u32,
        #[command(flatten)]
        common: Common,
    },
    /// Run one point (index from --index, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX), or
    /// with --all every point not done; finished points are skipped.
    Run {
        /// Sweep folder.
        dir: PathBuf,
        /// The point.
        #[arg(long)]
        index: Option<usize>,
        /// Every point not done yet, one after the other.
        #[arg(long, conflicts_with = "index")]
        all: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Done / failed / missing points, with the failures' reasons.
    Status {
        /// Sweep folder.
        dir: PathBuf,
    },
    /// results.csv and results.parquet: the overrides and every summary mean (run) or
    /// table row (drawbar, plate) per point; with --metric, results.png.
    Collect {
        /// Sweep folder.
        dir: PathBuf,
        /// Plot this result column.
        #[arg(long)]
        metric: Option<String>,
        /// Over this column (default: the first axis, or slip for drawbar sweeps).
        #[arg(long)]
        x: Option<String>,
        /// One line per value of this column.
        #[arg(long)]
        by: Option<String>,
    },
}

fn sweep_index(index: Option<usize>) -> Result<usize> {
    if let Some(i) = index {
        return Ok(i);
    }
    for var in ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"] {
        if let Ok(v) = std::env::var(var) {
            return v
                .trim()
                .parse()
                .with_context(|| format!("{var}={v:?} is not a point index"));
        }
    }
    anyhow::bail!(
        "sweep run: no point index; pass --index I or --all, or run under a Slurm array (SLURM_ARRAY_TASK_ID) or a Kubernetes Indexed Job (JOB_COMPLETION_INDEX)"
    )
}

fn sweep(cmd: &SweepCmd) -> Result<()> {
    use rutgrid::sweep;
    match cmd {
        SweepCmd::Plan {
            file,
            out,
            max_parallel,
            exe,
            image,
            pvc,
            time,
            cpus,
            common: c,
        } => {
            let mut o = sweep::LauncherOptions {
                adapter: format!("{:?}", c.adapter).to_lowercase(),
                max_parallel: *max_parallel,
                image: image.clone(),
                pvc: pvc.clone(),
                time: time.clone(),
                cpus: *cpus,
                ..Default::default()
            };
            if let Some(e) = exe {
                o.exe = e.clone();
            }
            let planned = sweep::plan(file, &c.sets, out, &o)?;
            if !c.quiet {
                say!(
                    "sweep plan: {} points in {}; run them with\n  {}\n  sbatch {}/slurm.sbatch\n  kubectl apply -f {}/k8s-job.yaml",
                    planned.points.len(),
                    planned.dir.display(),
                    planned.parallel,
                    planned.dir.display(),
                    planned.dir.display()
                );
            }
        }
        SweepCmd::Run {
            dir,
            index,
            all,
            common: c,
        } => {
            let indices: Vec<usize> = if *all {
                (0..sweep::read_manifest(dir)?.len()).collect()
            } else {
                vec![sweep_index(*index)?]
            };
            let mut failed = Vec::new();
            for i in indices {
                match sweep::run_point(dir, i, c.adapter) {
                    Ok(ran) => {
                        if !c.quiet {
                            say!(
                                "point {i}: {}",
                                if ran { "done" } else { "already done, skipped" }
                            );
                        }
                    }
                    Err(e) if *all => {
                        failed.push(format!("{i}: {}", rutgrid::error::one_line(&e)));
                    }
                    Err(e) => return Err(anyhow::Error::new(e).context(format!("sweep point {i}"))),
                }
            }
            if !failed.is_empty() {
                anyhow::bail!(
                    "sweep run --all: {} points failed ({})",
                    failed.len(),
                    failed.join("; ")
                );
            }
        }
        SweepCmd::Status { dir } => {
            for l in sweep::status(dir)?.lines() {
                say!("{l}");
            }
        }
        SweepCmd::Collect { dir, metric, x, by } => {
            let r = sweep::collect(
                dir,
                &sweep::CollectOptions {
                    metric: metric.clone(),
                    x: x.clone(),
                    by: by.clone(),
                },
            )?;
            say!(
                "sweep collect: {} rows from {} points ({} not done) → {}/results.csv, results.parquet{}",
                r.rows.len(),
                sweep::read_manifest(dir)?.len() - r.skipped.len(),
                r.skipped.len(),
                dir.display(),
                if metric.is_some() { ", results.png" } else { "" }
            );
        }
    }
    Ok(())
}

fn run(cmd: &Cmd) -> Result<()> {
    match cmd {
        Cmd::Run {
            scene,
            out,
            map,
            png_every,
            save_state,
            export,
            section,
            animate,
            animate_every,
            common: c,
        } => {
            let req = map.request()?;
            let frames = Frames::new(*png_every, out, req)?;
            let p = Params::load(scene, &c.sets)?;
            // Before the run, not after it: a map that cannot be drawn is refused at once.
            req.check_on(&p.grid)?;
            let animation = match animate {
                Some(path) => Some(output::animation::Animation::new(
                    path,
                    *animate_every,
                    p.clock.duration_s,
                    p.clock.dt_s,
                    req,
                    &p.grid,
                )?),
                None => None,
            };
            let mut sim = Simulation::vehicle(p, adapter::open_kernels(c.adapter)?)?;
            let view = map.view_request()?;
            let opts = output::runs::RunOutputs {
                view,
                animation,
                map: req,
                frames,
                save_state: save_state.clone(),
                export: *export,
                progress: !c.quiet,
                section: *section,
            };
            let done = output::runs::vehicle(&mut sim, out, opts)?;
            if !c.quiet {
                say!("{}", done.message);
            }
        }
        Cmd::Render {
            state,
            out,
            map,
            common: c,
        } => {
            let req = map.request()?;
            let view = map.view_request()?;
            let st = output::state::load_state(state)?;
            match &view {
                Some(v) => output::state::write_state_view(
                    &st,
                    adapter::open_kernels(c.adapter)?,
                    &req,
                    v,
                    out,
                )?,
                None => {
                    let img =
                        output::state::render_state(&st, adapter::open_kernels(c.adapter)?, &req)?;
                    output::maps::write_map(&st.spec, &req, &img, out)?;
                }
            }
            if !c.quiet {
                let (nx, ny) = (st.spec.nx, st.spec.ny);
                say!("render: {} ({nx}×{ny} cells) → {}", st.scene, out.display());
            }
        }
        Cmd::Plate {
            scene,
            out,
            common: c,
        } => {
            let p = Params::load(scene, &c.sets)?;
            let mut sim = Simulation::plate(p, adapter::open_kernels(c.adapter)?)?;
            let done = output::runs::plate(&mut sim, out)?;
            if !c.quiet {
                say!("{}", done.message);
            }
        }
        Cmd::Drawbar {
            scene,
            slip,
            passes,
            out,
            common: c,
        } => {
            let slips = rutgrid::sim::parse_slips(slip).map_err(anyhow::Error::msg)?;
            let p = Params::load(scene, &c.sets)?;
            let kernels = adapter::open_kernels(c.adapter)?;
            let mut sim = Simulation::drawbar(p, kernels, slips, *passes)?;
            let quiet = c.quiet;
            let done = output::runs::drawbar(&mut sim, out, |line| {
                if !quiet {
                    say!("{line}");
                }
            })?;
            if !c.quiet {
                say!("{}", done.message);
            }
        }
        Cmd::Validate {
            quick,
            out,
            common: c,
        } => {
            if !c.sets.is_empty() {
                anyhow::bail!(
                    "validate: --set is not accepted; every check sets its own scene keys"
                );
            }
            let choice = c.adapter;
            let mut kernels = || adapter::open_kernels(choice);
            let rep = rutgrid::validation::run(*quick, &mut kernels)?;
            let path = out.join("validation.md");
            rep.write(out)?;
            let failed = rep.rows.iter().filter(|r| !r.pass()).count();
            if failed > 0 {
                anyhow::bail!(
                    "validate: {failed} of {} rows failed; see {}",
                    rep.rows.len(),
                    path.display()
                );
            }
            if !c.quiet {
                say!(
                    "validate: {} rows pass on {} → {}",
                    rep.rows.len(),
                    rep.adapter,
                    path.display()
                );
            }
        }
        Cmd::Compare { a, b, out, quiet } => {
            let (sa, sb) = (
                output::compare::read_side(a)?,
                output::compare::read_side(b)?,
            );
            let verdict = output::compare::compare(&sa, &sb, out)?;
            if !quiet {
                say!("{verdict}; wrote {}", out.join("compare.png").display());
            }
        }
        Cmd::Sweep { cmd } => sweep(cmd)?,
        Cmd::Adapters { common: c } => {
            let all = adapter::list();
            if all.is_empty() {
                say!("no adapters found (install a Vulkan driver: apt-get install mesa-vulkan-drivers; or run the CPU twins with --adapter cpu)");
            }
            for a in &all {
                let kind = if a.software { "software" } else { "gpu" };
                let (name, t, b) = (&a.info.name, a.info.device_type, a.info.backend);
                say!(
                    "{name:<40} {:<14} {:<8} {kind}",
                    format!("{t:?}"),
                    format!("{b:?}")
                );
            }
            say!("{:<40} {:<14} {:<8} cpu", "CPU twin", "Cpu", "rust");
            if c.adapter == AdapterChoice::Cpu {
                say!("would use (Cpu): CPU twin (rust)");
            } else {
                let chosen = adapter::open(c.adapter).context("selecting an adapter")?;
                let (a, i) = (c.adapter, &chosen.info);
                say!("would use ({a:?}): {} ({:?})", i.name, i.backend);
            }
        }
    }
    Ok(())
}

fn main() {
    adapter::quiet_mesa();
    let cli = Cli::parse();
    if let Err(e) = run(&cli.cmd) {
        let e: &(dyn std::error::Error + 'static) = e.as_ref();
        eprintln!("error: {}", rutgrid::error::one_line(e));
        std::process::exit(1);
    }
}
