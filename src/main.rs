//! The `rutgrid` command line: parse, pick the adapter, call the library, print one-line errors.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::output::{write_atomic, Table};
use rutgrid::plate::{run_plate, PlateRig};
use rutgrid::scene::{self, Scene};
use rutgrid::SoilGrid;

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

#[derive(Subcommand)]
enum Cmd {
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
    let kernels = ctx.kernels()?;
    let grid = SoilGrid::new(
        scene.grid_spec(),
        scene.soil_gpu()?,
        &scene.initial_surface()?,
        Box::new(kernels),
    )?;
    Ok(grid)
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
    let cells = grid.cells()?;
    rutgrid::output::write_depth_png(grid.spec(), &cells, &out.join("rut.png"))?;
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
        println!(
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

fn cmd_adapters(c: &Common) -> Result<()> {
    let all = adapter::list();
    if all.is_empty() {
        println!(
            "no adapters found (install a Vulkan driver: apt-get install mesa-vulkan-drivers)"
        );
    }
    for a in &all {
        println!(
            "{:<40} {:<14} {:<8} {}",
            a.info.name,
            format!("{:?}", a.info.device_type),
            format!("{:?}", a.info.backend),
            if a.software { "software" } else { "gpu" }
        );
    }
    let chosen = adapter::open(c.adapter).context("selecting an adapter")?;
    println!(
        "would use ({:?}): {} ({:?})",
        c.adapter, chosen.info.name, chosen.info.backend
    );
    Ok(())
}

fn main() {
    quiet_mesa();
    let cli = Cli::parse();
    let result = match &cli.cmd {
        Cmd::Plate { scene, out, common } => cmd_plate(scene, out, common),
        Cmd::Adapters { common } => cmd_adapters(common),
    };
    if let Err(e) = result {
        eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
        std::process::exit(1);
    }
}
