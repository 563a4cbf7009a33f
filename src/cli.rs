//! The command line's clap types, and their conversion into the library's requests (map,
//! view, adapter choice); `main.rs` dispatches them.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};

use rutgrid::adapter::AdapterChoice;
use rutgrid::render::{Field, MapRequest};
use rutgrid::view::ViewRequest;

#[derive(Parser)]
#[command(
    name = "rutgrid",
    version,
    about = "Terramechanics of tracked vehicles on soft ground (GPU soil grid)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub cmd: Cmd,
}

/// The flags that change the scene a command reads.
#[derive(Args, Clone)]
pub struct SceneArgs {
    /// Override a scene key: KEY.PATH=VALUE (VALUE is read as TOML). Repeatable.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE", global = true)]
    pub sets: Vec<String>,
    /// Remove a key the scene sets, so its default applies (after every --set). Repeatable.
    #[arg(long = "unset", value_name = "KEY.PATH", global = true)]
    pub unsets: Vec<String>,
}

impl SceneArgs {
    /// The scene overrides: every `--set`, then every `--unset` as `~KEY`.
    pub fn overrides(&self) -> Vec<String> {
        let unsets = self
            .unsets
            .iter()
            .map(|k| format!("{}{k}", rutgrid::scene::UNSET));
        self.sets.iter().cloned().chain(unsets).collect()
    }
}

/// The flags of a command that reads a scene and runs kernels.
#[derive(Args, Clone)]
pub struct Common {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Which adapter runs the kernels (cpu: the CPU twins, no Vulkan needed).
    #[arg(long, value_enum, default_value = "auto", global = true)]
    pub adapter: AdapterChoice,
    /// Print nothing but errors.
    #[arg(long, global = true)]
    pub quiet: bool,
}

/// The flags of `fmu`, which reads a scene and runs nothing: no `--adapter` (the FMU opens
/// its adapter when a host instantiates it, from `RUTGRID_FMU_ADAPTER`).
#[derive(Args, Clone)]
pub struct Packing {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// The flags of `render`, which reads no scene: no `--set` or `--unset`, which would change
/// nothing there.
#[derive(Args, Clone)]
pub struct Device {
    /// Which adapter runs the kernels (cpu: the CPU twins, no Vulkan needed).
    #[arg(long, value_enum, default_value = "auto")]
    pub adapter: AdapterChoice,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

impl Packing {
    /// The scene overrides, as [`SceneArgs::overrides`].
    pub fn overrides(&self) -> Vec<String> {
        self.scene.overrides()
    }
}

impl Common {
    /// The scene overrides, as [`SceneArgs::overrides`].
    pub fn overrides(&self) -> Vec<String> {
        self.scene.overrides()
    }
}

#[derive(Args, Clone)]
pub struct MapArgs {
    /// Field shown in rut maps.
    #[arg(long, value_enum, default_value = "depth")]
    map: Field,
    /// Map size WIDTHxHEIGHT in pixels (default: one pixel per cell, at most 4096 a side).
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
    /// Colour range LO:HI in the field's SI unit (default: 0 to the field's maximum).
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    range: Option<String>,
    /// Render only the world rectangle X0:X1:Y0:Y1 [m] (a close-up).
    #[arg(long, value_name = "X0:X1:Y0:Y1", allow_hyphen_values = true)]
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
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    exaggeration: Option<f32>,
    /// Oblique view: heights relative to the original surface (a flat plate with the ruts
    /// and berms on it) instead of the true surface (heightmap, slope, ruts, berms).
    #[arg(long)]
    relative: bool,
    /// Write maps as the bare image: no axes, colour bar or scale bar (a texture).
    #[arg(long)]
    bare: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewKind {
    Top,
    Oblique,
}

impl MapArgs {
    /// The map asked for (`--size` is the view's image size under `--view oblique`).
    pub fn request(&self) -> Result<MapRequest> {
        let size = (self.view == ViewKind::Top)
            .then_some(self.size.as_deref())
            .flatten();
        let r = MapRequest::from_args(
            self.map,
            size,
            self.range.as_deref(),
            self.region.as_deref(),
        )?;
        let mut r = r.with_exaggeration(self.exaggeration)?;
        r.bare = self.bare;
        Ok(r)
    }

    /// The oblique view for animation frames: the camera, exaggeration and `--relative`
    /// given (`--view` itself need not be oblique).
    pub fn view_request_for_animation(&self) -> Result<ViewRequest> {
        let v =
            ViewRequest::from_args(true, self.map, self.camera.as_deref(), None, self.relative)?;
        Ok(v.unwrap_or_default())
    }

    /// The oblique view asked for, if any.
    pub fn view_request(&self) -> Result<Option<ViewRequest>> {
        self.view_request_with(false)
    }

    /// [`MapArgs::view_request`]; `animated`: the oblique animation takes the camera
    /// options, so they are no error without `--view oblique`.
    pub fn view_request_with(&self, animated: bool) -> Result<Option<ViewRequest>> {
        if animated && self.view != ViewKind::Oblique {
            return Ok(None);
        }
        Ok(ViewRequest::from_args(
            self.view == ViewKind::Oblique,
            self.map,
            self.camera.as_deref(),
            self.size.as_deref(),
            self.relative,
        )?)
    }
}

#[derive(Subcommand)]
pub enum Cmd {
    /// Run a vehicle scene: timeseries.csv, summary.json, rut.png, timeseries.png.
    Run(RunArgs),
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
        common: Device,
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
        /// Scene file (TOML) with a [rig] table, or a [vehicle] to build the rig from.
        scene: PathBuf,
        /// Slips FROM:TO:STEP (e.g. 0.02:0.5:0.02); each in [-0.95, 0.99].
        #[arg(long, value_name = "FROM:TO:STEP", allow_hyphen_values = true)]
        slip: String,
        /// Without [rig]: the vehicle track the rig is built from (its geometry, grousers and
        /// share of the weight); default the first driven track.
        #[arg(long, value_name = "NAME")]
        track: Option<String>,
        /// Passes over the same rut at each slip; the last pass is reported (2: residual shear).
        #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = whole::<u32>)]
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
        /// Coarse grids and one slip per shear law (about half a minute on 2 cores with lavapipe).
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
        /// Which drawbar pull: `pull` (drawbar_pull_N, thrust − the grid's own resistance:
        /// the drawbar pull) or `estimate` (drawbar_pull_estimate_N, thrust − the classical
        /// estimators' resistances, the papers' form).
        #[arg(long, default_value = "pull", value_parser = rutgrid::output::compare::Metric::parse)]
        metric: rutgrid::output::compare::Metric,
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
    /// Write an FMI 2.0 co-simulation FMU of the scene's terrain, its vehicle's tracks as
    /// bodies: each body's pose, velocities and belt speed in, its wrench and diagnostics
    /// out (docs/guide.md, "The terrain as a contact partner").
    Fmu {
        /// Scene file (its [terrain], soils and [vehicle] tracks).
        scene: PathBuf,
        /// The .fmu file to write.
        #[arg(long)]
        out: PathBuf,
        /// librutgrid.so to pack as the FMU's binary (default: beside this executable;
        /// `cargo build --release -p rutgrid-capi` makes it).
        #[arg(long)]
        library: Option<PathBuf>,
        #[command(flatten)]
        common: Packing,
    },
    /// List the adapters and say which one would be used.
    Adapters {
        /// The choice to explain (which adapter it would open).
        #[arg(long, value_enum, default_value = "auto")]
        adapter: AdapterChoice,
    },
    /// List the soil library (`soil.preset = "NAME"`): each soil's name and source; with a
    /// NAME, that soil's keys as a [soil] table to paste into a scene.
    Soils {
        /// Show this soil's keys.
        name: Option<String>,
    },
}

/// `rutgrid run`'s arguments.
#[derive(Args)]
pub struct RunArgs {
    /// Scene file (TOML) with a [vehicle] table.
    pub scene: PathBuf,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub map: MapArgs,
    /// Also write numbered map frames every SECONDS of simulated time into DIR/frames/.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub png_every: Option<f32>,
    /// Save the final grid state to FILE (re-render it with `rutgrid render`).
    #[arg(long, value_name = "FILE")]
    pub save_state: Option<PathBuf>,
    /// Also export the final grid: npy (surface and depth as .npy float32 and 16-bit
    /// PNG + JSON sidecar; the default for a bare --export), vtk (grid.vti with every
    /// per-cell field and path.vtp, for ParaView), ply (surface.ply, the deformed
    /// surface coloured by depth, for Blender). Repeatable.
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "npy", action = clap::ArgAction::Append, value_name = "FORMAT")]
    pub export: Vec<rutgrid::output::viewers::ExportKind>,
    /// Also write section.csv and section.png: the surface across the ruts at world x [m].
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub section: Option<f32>,
    /// Also write an animation of the run (GIF; the map options apply; at most 300
    /// frames of at most 960 px a side).
    #[arg(long, value_name = "FILE.gif")]
    pub animate: Option<PathBuf>,
    /// Seconds of simulated time between animation frames (default: the run in at most
    /// 300 frames, at least 0.1 s apart; a mission's over twice its path's least time).
    #[arg(
        long,
        value_name = "SECONDS",
        requires = "animate",
        allow_negative_numbers = true
    )]
    pub animate_every: Option<f32>,
    /// Animation frames follow the vehicle: a window of three vehicle lengths by three
    /// widths around it (clipped to the terrain), instead of the whole region.
    #[arg(long, requires = "animate")]
    pub follow: bool,
    /// Animation frames: top (the rut map) or oblique (the lit 3-D view, 960 × 540 px,
    /// with --camera and --exaggeration; needs a Vulkan adapter).
    #[arg(long, value_enum, default_value = "top", requires = "animate")]
    pub animate_view: ViewKind,
    /// Exit 0 when the vehicle stalls (summary status "stalled": mean track slip above
    /// 0.9, or standing still while driven, over the last second); without it a stall
    /// exits non-zero after writing every output.
    #[arg(long)]
    pub allow_stall: bool,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Subcommand)]
pub enum SweepCmd {
    /// Expand SWEEP.toml into DIR: manifest.jsonl (one point per line, every point's scene
    /// validated), slurm.sbatch, k8s-job.yaml, parallel.sh.
    Plan {
        /// Sweep file (TOML; see sweeps/README.md).
        file: PathBuf,
        /// Sweep folder.
        #[arg(long)]
        out: PathBuf,
        /// At most this many points at once in the launchers (default: the cores of the
        /// machine planning, what GNU parallel's line runs here).
        #[arg(long, allow_negative_numbers = true, value_parser = whole::<usize>)]
        max_parallel: Option<usize>,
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
        #[arg(long, default_value_t = 2, allow_negative_numbers = true, value_parser = whole::<u32>)]
        cpus: u32,
        /// Replace another plan in the folder (deletes its points and results).
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Run one point (index from --index, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX), or
    /// with --all every point not done; finished points are skipped.
    Run {
        /// Sweep folder.
        dir: PathBuf,
        /// The point.
        #[arg(long, allow_negative_numbers = true, value_parser = whole::<usize>)]
        index: Option<usize>,
        /// Every point not done yet, one after the other.
        #[arg(long, conflicts_with = "index")]
        all: bool,
        /// Which adapter runs the points (default: the one `plan --adapter` named).
        #[arg(long, value_enum)]
        adapter: Option<AdapterChoice>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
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
        /// Over this column (default: the first axis of numbers, or slip for drawbar sweeps);
        /// with --metric.
        #[arg(long, requires = "metric")]
        x: Option<String>,
        /// One line per value of this column; `A,B`: one panel per value of A (small
        /// multiples, at most 12), one line per value of B; with --metric.
        #[arg(long, value_name = "COLUMN[,COLUMN]", requires = "metric")]
        by: Option<String>,
        /// One row per lane of each mission point (lanes.csv's columns, `lane` first)
        /// instead of one per point.
        #[arg(long)]
        per_lane: bool,
    },
}

impl Cli {
    /// The program `sweep plan`'s launchers call, when the command line names none.
    pub fn default_exe(&mut self, exe: Option<String>) {
        if let (
            Cmd::Sweep {
                cmd: SweepCmd::Plan { exe: e, .. },
            },
            Some(x),
        ) = (&mut self.cmd, exe)
        {
            e.get_or_insert(x);
        }
    }
}

impl SweepCmd {
    /// `sweep collect`'s options (`None` for the other sweep commands).
    pub fn collect_options(&self) -> Option<rutgrid::sweep::CollectOptions> {
        let SweepCmd::Collect {
            metric,
            x,
            by,
            per_lane,
            ..
        } = self
        else {
            return None;
        };
        Some(rutgrid::sweep::CollectOptions {
            metric: metric.clone(),
            x: x.clone(),
            by: by.clone(),
            per_lane: *per_lane,
        })
    }

    /// `sweep plan`'s launcher options (`None` for the other sweep commands).
    pub fn launcher_options(&self) -> Option<rutgrid::sweep::LauncherOptions> {
        let SweepCmd::Plan {
            max_parallel,
            exe,
            image,
            pvc,
            time,
            cpus,
            force,
            common: c,
            ..
        } = self
        else {
            return None;
        };
        use rutgrid::sweep::LauncherOptions;
        let mut o = LauncherOptions {
            adapter: format!("{:?}", c.adapter).to_lowercase(),
            max_parallel: max_parallel.unwrap_or_else(LauncherOptions::cores),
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
        Some(o)
    }
}

/// A count or an index as clap reads it: a whole number, 0 or more. A leading minus reaches
/// it (`allow_negative_numbers`), so `--index -1` is named as a bad value, not taken for a
/// flag; the library says each one's own range.
fn whole<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.parse()
        .map_err(|_| "expected a whole number, 0 or more".to_string())
}
