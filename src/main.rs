//! The `rutgrid` command line: dispatch of the clap types in `cli.rs`. Everything else is
//! library work. The Python wheel compiles this same file into its extension module for
//! its `rutgrid` console entry (python/src/lib.rs), so both faces run one command line.

// A path, not a plain `mod cli;`: the wheel includes this file from python/src/.
#[path = "cli.rs"]
mod cli;

use anyhow::Result;
use clap::Parser;
use std::{io::Write, path::Path};

use rutgrid::output::{self, animation::Animation, runs::Frames};
use rutgrid::{adapter, sim::rig_of_vehicle as rig, Params, Simulation};
type Checked = std::result::Result<(), rutgrid::Error>;
use cli::{Cli, Cmd, SweepCmd};

/// Print a line to stdout, ignoring a closed pipe (`rutgrid ... | head` must not panic);
/// `say!(quiet; ...)` prints nothing under `--quiet`.
macro_rules! say {
    ($quiet:expr; $($t:tt)*) => {{
        if !$quiet {
            let _ = writeln!(std::io::stdout(), $($t)*);
        }
    }};
    ($($t:tt)*) => {{
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

fn sweep(cmd: &SweepCmd) -> Result<()> {
    use rutgrid::sweep;
    match cmd {
        SweepCmd::Plan {
            file, out, common, ..
        } => {
            let o = cmd.launcher_options().expect("a plan has launcher options");
            let planned = sweep::plan(file, &common.overrides(), out, &o)?;
            say!(common.quiet; "{}", planned.instructions());
        }
        SweepCmd::Run {
            dir,
            index,
            all,
            adapter,
            quiet,
        } => {
            let indices = sweep::point_indices(dir, *index, *all)?;
            sweep::run_points(dir, &indices, *adapter, *all, |i, ran| match (quiet, ran) {
                (true, _) => {}
                (false, Ok(())) => say!("point {i}: done"),
                (false, Err(why)) => say!("point {i}: skipped ({why})"),
            })?;
        }
        SweepCmd::Status { dir } => say!("{}", sweep::status(dir)?.lines().join("\n")),
        SweepCmd::Collect { dir, metric, .. } => {
            let o = cmd.collect_options().expect("collect has its options");
            let summary = sweep::collect(dir, &o)?.summary(dir, metric.is_some())?;
            say!("{summary}");
        }
    }
    Ok(())
}

/// Read a scene, pass it through the command's `check` (the table it drives), then say its
/// warnings on stderr, quiet or not (inputs, not progress), none before a refusal of it.
fn load(scene: &Path, sets: &[String], check: impl FnOnce(&Params) -> Checked) -> Result<Params> {
    let p = Params::load(scene, sets)?;
    check(&p)?;
    (p.warnings.iter()).for_each(|w| eprintln!("warning: {}: {w}", scene.display()));
    Ok(p)
}

/// `rutgrid run`: the scene's vehicle with every output it asks for.
fn run_vehicle(a: &cli::RunArgs) -> Result<()> {
    output::check_out_dir("--out", &a.out)?;
    let oblique = a.animate_view == cli::ViewKind::Oblique;
    if oblique {
        a.common.adapter.check_raster("--animate-view oblique")?;
    }
    if let Some(gif) = &a.animate {
        output::check_out_file("--animate", gif, "a GIF file path")?;
    }
    let req = a.map.request()?;
    let frames = Frames::new(a.png_every, &a.out, req)?;
    let p = load(&a.scene, &a.common.overrides(), Simulation::check_vehicle)?;
    // Before the run, not after it: a map that cannot be drawn is refused at once.
    req.check_on(&p.grid)?;
    let anim_view = (oblique && a.animate.is_some())
        .then(|| a.map.view_request_for_animation())
        .transpose()?;
    let animation = a
        .animate
        .as_deref()
        .map(|gif| Animation::for_run(gif, a.animate_every, &p, req, a.follow, anim_view))
        .transpose()?;
    output::runs::check_exports(&p.grid, &a.export)?;
    let mut sim = Simulation::vehicle(p, adapter::open_kernels(a.common.adapter)?)?;
    let opts = output::runs::RunOutputs {
        view: a.map.view_request_with(oblique)?,
        animation,
        map: req,
        frames,
        save_state: a.save_state.clone(),
        export: a.export.clone(),
        progress: !a.common.quiet,
        section: a.section,
        allow_stall: a.allow_stall,
    };
    // A run that stops still says what it warned of, before its error.
    let done = output::runs::vehicle(&mut sim, &a.out, opts);
    (output::runs::warnings_of(&done).iter()).for_each(|w| eprintln!("warning: {w}"));
    let done = done?;
    say!(a.common.quiet; "{}", done.message);
    Ok(())
}

fn run(cmd: &Cmd) -> Result<()> {
    match cmd {
        Cmd::Run(a) => run_vehicle(a)?,
        Cmd::Render {
            state,
            out,
            map,
            common: c,
        } => {
            output::check_out_file("--out", out, "a PNG file path")?;
            let (req, view) = (map.request()?, map.view_request()?);
            let st = output::state::load_state(state)?;
            let kernels = adapter::open_kernels(c.adapter)?;
            output::state::render_state_to(&st, kernels, &req, view.as_ref(), out)?;
            let (nx, ny) = (st.spec.nx, st.spec.ny);
            say!(c.quiet; "render: {} ({nx}×{ny} cells) → {}", st.scene, out.display());
        }
        Cmd::Plate {
            scene,
            out,
            common: c,
        } => {
            output::check_out_dir("--out", out)?;
            let p = load(scene, &c.overrides(), Simulation::check_plate)?;
            let mut sim = Simulation::plate(p, adapter::open_kernels(c.adapter)?)?;
            let done = output::runs::plate(&mut sim, out)?;
            say!(c.quiet; "{}", done.message);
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
            rutgrid::sim::check_passes(*passes)?;
            let p = load(scene, &c.overrides(), |p| rig::check(p, track.as_deref()))?;
            let p = rig::with_rig(p, track.as_deref())?;
            let line = p.rig.as_ref().and_then(|r| r.from_track_line());
            if let Some(line) = line {
                say!(c.quiet; "{line}");
            }
            let kernels = adapter::open_kernels(c.adapter)?;
            let mut sim = Simulation::drawbar(p, kernels, slips, *passes)?;
            let done = output::runs::drawbar(&mut sim, out, |line| say!(c.quiet; "{line}"))?;
            say!(c.quiet; "{}", done.message);
        }
        Cmd::Validate {
            quick,
            out,
            common: c,
        } => {
            rutgrid::validation::refuse_overrides(&c.overrides())?;
            output::check_out_dir("--out", out)?;
            let choice = c.adapter;
            let mut kernels = || adapter::open_kernels(choice);
            let rep = rutgrid::validation::run(*quick, &mut kernels)?;
            rep.write(out)?;
            let verdict = rep.verdict(&out.join("validation.md"))?;
            say!(c.quiet; "{verdict}");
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
            say!(quiet; "{verdict}; wrote {}", out.join("compare.png").display());
        }
        Cmd::Fmu {
            scene,
            out,
            library,
            common: c,
        } => {
            output::check_out_file("--out", out, "an .fmu file path")?;
            let p = load(scene, &c.overrides(), rutgrid::fmu::check)?;
            let n = rutgrid::fmu::write(&p, &rutgrid::fmu::library(library.as_deref())?, out)?;
            eprint!("{}", rutgrid::fmu::warnings(&p));
            say!(c.quiet; "fmu: {} ({n} bodies) → {}", p.name, out.display());
        }
        Cmd::Sweep { cmd } => sweep(cmd)?,
        Cmd::Soils { name } => say!("{}", rutgrid::scene::presets::listing(name.as_deref())?),
        Cmd::Adapters { adapter } => say!("{}", adapter::report(*adapter)?.trim_end()),
    }
    Ok(())
}

/// Run the command line `args` (program name first) and return the exit code. `exe` is
/// the program the sweep launchers call (`None`: this executable).
pub fn main_with(args: Vec<std::ffi::OsString>, exe: Option<String>) -> i32 {
    let mut cli = Cli::parse_from(args);
    cli.default_exe(exe);
    let xdg = adapter::prepare_mesa();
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
            let e: &(dyn std::error::Error + 'static) = e.as_ref();
            eprintln!("error: {}", rutgrid::error::one_line(e));
            rutgrid::error::exit_code(e)
        }
    };
    adapter::remove_quiet_dir(xdg);
    code
}

#[allow(dead_code)] // the wheel calls main_with
fn main() {
    std::process::exit(main_with(std::env::args_os().collect(), None));
}
