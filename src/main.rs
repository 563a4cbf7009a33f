//! The `rutgrid` command line: dispatch of the clap types in `cli.rs`. Everything else is
//! library work. The Python wheel compiles this same file into its extension module for
//! its `rutgrid` console entry (python/src/lib.rs), so both faces run one command line.

// A path, not a plain `mod cli;`: the wheel includes this file from python/src/.
#[path = "cli.rs"]
mod cli;

use std::io::Write;

use anyhow::Result;
use clap::Parser;

use rutgrid::adapter;
use rutgrid::output::{self, runs::Frames};
use rutgrid::{Params, Simulation};

use cli::{Cli, Cmd, SweepCmd};

/// Print a line to stdout, ignoring a closed pipe (`rutgrid ... | head` must not panic).
macro_rules! say {
    ($($t:tt)*) => {{
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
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
            force,
            common: c,
        } => {
            let mut o = sweep::LauncherOptions {
                adapter: format!("{:?}", c.adapter).to_lowercase(),
                max_parallel: max_parallel.unwrap_or_else(sweep::LauncherOptions::cores),
                image: image.clone(),
                pvc: pvc.clone(),
                time: time.clone(),
                cpus: *cpus,
                force: *force,
                ..Default::default()
            };
            if let Some(e) = exe {
                o.exe = e.clone();
            }
            let planned = sweep::plan(file, &c.overrides(), out, &o)?;
            if !c.quiet {
                say!("{}", planned.instructions());
            }
        }
        SweepCmd::Run {
            dir,
            index,
            all,
            adapter,
            quiet,
        } => {
            let indices: Vec<usize> = if *all {
                (0..sweep::read_manifest(dir)?.len()).collect()
            } else {
                vec![sweep::point_index(*index)?]
            };
            sweep::run_points(dir, &indices, *adapter, *all, |i, ran| {
                if !quiet {
                    match ran {
                        Ok(()) => say!("point {i}: done"),
                        Err(why) => say!("point {i}: skipped ({why})"),
                    }
                }
            })?;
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
            say!("{}", r.summary(dir, metric.is_some())?);
        }
    }
    Ok(())
}

/// Read a scene and say its warnings (units that look wrong), one `warning:` line each on
/// stderr, quiet or not: they are about the inputs, not the progress.
fn load(scene: &std::path::Path, sets: &[String]) -> Result<Params> {
    let p = Params::load(scene, sets)?;
    for w in &p.warnings {
        eprintln!("warning: {}: {w}", scene.display());
    }
    Ok(p)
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
            follow,
            animate_view,
            allow_stall,
            common: c,
        } => {
            output::check_out_dir("--out", out)?;
            if *animate_view == cli::ViewKind::Oblique && c.adapter == adapter::AdapterChoice::Cpu {
                anyhow::bail!("--animate-view oblique needs a Vulkan adapter (a GPU or the software one); --adapter cpu has no raster pipeline");
            }
            if let Some(a) = animate {
                if a.is_dir() {
                    anyhow::bail!(
                        "--animate {}: is a folder; allowed a GIF file path",
                        a.display()
                    );
                }
                output::check_out_dir(
                    "--animate",
                    a.parent().unwrap_or(std::path::Path::new(".")),
                )?;
            }
            let req = map.request()?;
            let frames = Frames::new(*png_every, out, req)?;
            let p = load(scene, &c.overrides())?;
            // Before the run, not after it: a map that cannot be drawn is refused at once.
            req.check_on(&p.grid)?;
            let animation = match animate {
                Some(path) => Some(output::animation::Animation::for_run(
                    path,
                    *animate_every,
                    &p,
                    req,
                    *follow,
                    (*animate_view == cli::ViewKind::Oblique)
                        .then(|| map.view_request_for_animation())
                        .transpose()?,
                )?),
                None => None,
            };
            Simulation::check_vehicle(&p)?;
            output::runs::check_exports(&p.grid, export)?;
            let mut sim = Simulation::vehicle(p, adapter::open_kernels(c.adapter)?)?;
            let view = map.view_request_with(*animate_view == cli::ViewKind::Oblique)?;
            let opts = output::runs::RunOutputs {
                view,
                animation,
                map: req,
                frames,
                save_state: save_state.clone(),
                export: export.clone(),
                progress: !c.quiet,
                section: *section,
                allow_stall: *allow_stall,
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
            if out.is_dir() {
                anyhow::bail!(
                    "--out {}: is a folder; allowed a PNG file path",
                    out.display()
                );
            }
            output::check_out_dir("--out", out.parent().unwrap_or(std::path::Path::new(".")))?;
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
            output::check_out_dir("--out", out)?;
            let p = load(scene, &c.overrides())?;
            Simulation::check_plate(&p)?;
            let mut sim = Simulation::plate(p, adapter::open_kernels(c.adapter)?)?;
            let done = output::runs::plate(&mut sim, out)?;
            if !c.quiet {
                say!("{}", done.message);
            }
        }
        Cmd::Drawbar {
            scene,
            slip,
            track,
            passes,
            out,
            common: c,
        } => {
            output::check_out_dir("--out", out)?;
            let slips = rutgrid::sim::parse_slips(slip).map_err(anyhow::Error::msg)?;
            let p = load(scene, &c.overrides())?;
            let p = rutgrid::sim::rig_of_vehicle::with_rig(p, track.as_deref())?;
            let r = p.rig.as_ref().expect("with_rig sets it");
            if let (Some(name), false) = (&r.from_track, c.quiet) {
                say!(
                    "rig: track {name} of the vehicle: {} × {} m, load {:.0} N, grousers {} m, leading end radius {} m, belt {:.3} m/s",
                    r.length_m, r.width_m, r.load_n, r.grouser_h_m, r.wheel_radius_m, r.belt_speed_mps
                );
            }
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
            if !c.overrides().is_empty() {
                anyhow::bail!(
                    "validate: --set is not accepted (nor --unset); every check sets its own scene keys"
                );
            }
            output::check_out_dir("--out", out)?;
            let choice = c.adapter;
            let mut kernels = || adapter::open_kernels(choice);
            let rep = rutgrid::validation::run(*quick, &mut kernels)?;
            rep.write(out)?;
            let verdict = rep.verdict(&out.join("validation.md"))?;
            if !c.quiet {
                say!("{verdict}");
            }
        }
        Cmd::Compare {
            a,
            b,
            out,
            metric,
            quiet,
        } => {
            output::check_out_dir("--out", out)?;
            let (sa, sb) = (
                output::compare::read_side(a, *metric)?,
                output::compare::read_side(b, *metric)?,
            );
            let verdict = output::compare::compare(&sa, &sb, *metric, out)?;
            if !quiet {
                say!("{verdict}; wrote {}", out.join("compare.png").display());
            }
        }
        Cmd::Sweep { cmd } => sweep(cmd)?,
        Cmd::Soils { name } => say!("{}", rutgrid::scene::presets::listing(name.as_deref())?),
        Cmd::Adapters { common: c } => {
            for l in adapter::report(c.adapter)?.lines() {
                say!("{l}");
            }
        }
    }
    Ok(())
}

/// Run the command line `args` (program name first) and return the exit code. `exe` is
/// the program the sweep launchers call (`None`: this executable).
pub fn main_with(args: Vec<std::ffi::OsString>, exe: Option<String>) -> i32 {
    let mut cli = Cli::parse_from(args);
    if let (
        Cmd::Sweep {
            cmd: SweepCmd::Plan { exe: e, .. },
        },
        Some(x),
    ) = (&mut cli.cmd, exe)
    {
        e.get_or_insert(x);
    }
    let xdg = adapter::quiet_mesa();
    // The first SIGINT/SIGTERM stops the run between steps so every clean-up runs (temp
    // files, the runtime dir); a second one ends the process at once.
    let _ = ctrlc::set_handler(|| {
        if rutgrid::sim::interrupted() {
            std::process::exit(130);
        }
        rutgrid::sim::request_interrupt();
    });
    // A memory budget set to nonsense is refused, not ignored.
    let checked = match rutgrid::budget::env_problem() {
        Some(p) => Err(anyhow::anyhow!(p)),
        None => run(&cli.cmd),
    };
    let code = match checked {
        Ok(()) => 0,
        Err(e) => {
            let interrupted = matches!(
                e.downcast_ref::<rutgrid::error::Error>(),
                Some(rutgrid::error::Error::Interrupted)
            );
            let e: &(dyn std::error::Error + 'static) = e.as_ref();
            eprintln!("error: {}", rutgrid::error::one_line(e));
            if interrupted {
                130
            } else {
                1
            }
        }
    };
    adapter::remove_quiet_dir(xdg);
    code
}

#[allow(dead_code)] // the wheel calls main_with
fn main() {
    std::process::exit(main_with(std::env::args_os().collect(), None));
}
