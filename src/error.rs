//! Library errors: each variant says what failed. The CLI prints them on one line.

use std::path::PathBuf;

/// Everything the library can fail with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No adapter could be opened (the message says what was looked for and how to get one).
    #[error("{0}")]
    NoAdapter(String),
    /// The device reported an error (validation, out of memory, device lost, a failed map).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Too many footprints for one grid dispatch.
    #[error("{n} footprints, at most {max} are supported")]
    TooManyFootprints {
        /// Requested.
        n: usize,
        /// Limit.
        max: usize,
    },
    /// More tiles than a tile entry can address.
    #[error("grid of {tiles} tiles exceeds the {max} tiles a tile entry can address; use a coarser terrain.cell_m or a smaller terrain.size_m")]
    TooManyTiles {
        /// Tiles of the grid.
        tiles: u64,
        /// Limit.
        max: u64,
    },
    /// The footprints reach more tiles in one step than a dispatch reduces.
    #[error("the footprints reach {tiles} tiles in one step, at most {max} are reduced per step; use a coarser terrain.cell_m")]
    TooManyActiveTiles {
        /// Tiles reached.
        tiles: usize,
        /// Limit.
        max: usize,
    },
    /// [`Error::TooManyActiveTiles`] in a scene's run: with the scene file, its cell size
    /// and about how coarse a cell the adapter would take.
    #[error("{path}: terrain.cell_m = {cell_m} is out of range for this adapter: the footprints reach {tiles} tiles in one step, at most {max} are reduced per step; allowed about {coarser} m or coarser")]
    SceneStepTooLarge {
        /// The scene file.
        path: PathBuf,
        /// The scene's cell size [m].
        cell_m: f32,
        /// Tiles reached.
        tiles: usize,
        /// The adapter's limit.
        max: usize,
        /// The cell size [m] at which the same footprints would reach about `max` tiles
        /// (tiles scale with the inverse square of the cell size), rounded up.
        coarser: f32,
    },
    /// The stored cells do not fit the device's buffer limits.
    #[error("grid of {cells} stored cells needs {bytes} bytes, more than this adapter's storage-buffer limit of {limit} bytes; use a coarser terrain.cell_m or a smaller terrain")]
    GridTooLarge {
        /// Cells (padded to whole tiles).
        cells: usize,
        /// Bytes needed.
        bytes: u64,
        /// Adapter limit.
        limit: u64,
    },
    /// A rut map of an unsupported size was requested.
    #[error("map size {width}×{height} px; allowed 1…{max} per side")]
    MapSize {
        /// Requested width [px].
        width: u32,
        /// Requested height [px].
        height: u32,
        /// Largest side [px].
        max: u32,
    },
    /// A cell array of the wrong length was uploaded.
    #[error("cell state has {got} cells, the grid needs {need}")]
    CellCount {
        /// Cells given.
        got: usize,
        /// Cells the grid stores.
        need: usize,
    },
    /// A saved state does not match the grid it is loaded into.
    #[error("saved state does not match the grid: {0}")]
    StateMismatch(String),
    /// A file is not a state `rutgrid run --save-state` wrote.
    #[error("{path}: not a rutgrid state: {reason}")]
    BadState {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The scene lacks the table a command drives.
    #[error(
        "{path}: {table}: missing; {} needs a [{table}] table",
        crate::face::command(command)
    )]
    MissingBody {
        /// The scene file.
        path: PathBuf,
        /// The table (`vehicle`, `plate`, `rig`).
        table: &'static str,
        /// The subcommand.
        command: &'static str,
    },
    /// The drawbar rig found no pose at which the soil carries its load.
    #[error("rig: no equilibrium for load {load_n} N at x = {x_m:.3} m: {miss} (best try: soil force {force_n:.1} N, pitch moment {moment_nm:.1} N·m, centre {sinkage_m:.4} m below the surface, pitch {pitch_deg:.1}°)")]
    NoEquilibrium {
        /// Which residual stayed above its tolerance, and by how much.
        miss: String,
        /// The load [N].
        load_n: f32,
        /// Track centre [m].
        x_m: f32,
        /// Vertical soil force reached [N].
        force_n: f32,
        /// Pitch moment left [N·m].
        moment_nm: f32,
        /// Depth of the track centre below the original surface at the last try [m].
        sinkage_m: f32,
        /// Track pitch at the last try [deg] (nose up > 0).
        pitch_deg: f32,
    },
    /// The bevameter ran out of simulated time before reaching a target pressure.
    #[error("plate did not reach {target_pa} Pa within sim.duration_s = {duration_s} s (at {sinkage_m:.4} m sinkage, {pressure_pa:.1} Pa); raise sim.duration_s or plate.rate_mps")]
    PlateTarget {
        /// The target [Pa].
        target_pa: f64,
        /// sim.duration_s [s].
        duration_s: f32,
        /// Sinkage reached [m].
        sinkage_m: f32,
        /// Pressure reached [Pa].
        pressure_pa: f64,
    },
    /// A run stopped physically (diverged, left the terrain); its outputs were written.
    #[error("{path}: {status} (outputs written to {out})")]
    Stopped {
        /// The scene file.
        path: PathBuf,
        /// Why it stopped.
        status: String,
        /// Where the outputs are.
        out: PathBuf,
        /// What the run found to warn of on the way (an animation cut at its frame limit),
        /// as [`crate::output::runs::Done::warnings`]; not part of the one-line message.
        warnings: Vec<String>,
    },
    /// A command-line value outside its allowed range.
    #[error("{0}")]
    Argument(String),
    /// An input that would need more memory than the budget.
    #[error("{0}")]
    OverBudget(#[from] crate::budget::OverBudget),
    /// Stopped by SIGINT or SIGTERM between two steps.
    #[error("interrupted (SIGINT or SIGTERM); this command's outputs were not written")]
    Interrupted,
    /// A scene problem.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// A heightmap problem.
    #[error("{0}")]
    Surface(#[from] crate::grid::SurfaceError),
    /// Output could not be written (or an input file read).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A picture could not be drawn or encoded.
    #[error("{path}: cannot draw: {reason}")]
    Draw {
        /// The file.
        path: PathBuf,
        /// plotters' or the encoder's message.
        reason: String,
    },
}

/// The exit code of a command that failed with `e`: 130 when it was interrupted (as a
/// shell reports SIGINT), else 1.
pub fn exit_code(e: &(dyn std::error::Error + 'static)) -> i32 {
    match e.downcast_ref::<Error>() {
        Some(Error::Interrupted) => 130,
        _ => 1,
    }
}

/// `e` and its causes on one line, each cause added only where the text before it does not
/// already quote it (the library's errors carry their source's text): the message the CLI
/// prints after `error: ` and the one Python's exceptions carry.
pub fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !msg.contains(&text) {
            msg = format!("{msg}: {text}");
        }
        cause = c.source();
    }
    msg.replace('\n', " ")
}

/// A scene that cannot be used, always naming the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: cannot read scene: {reason}")]
    Read {
        /// The file.
        path: PathBuf,
        /// OS message.
        reason: String,
    },
    /// Not valid TOML.
    #[error("{path}: malformed TOML: {reason}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Parser message (one line).
        reason: String,
    },
    /// Wrong type, unknown key or missing key.
    #[error("{path}: {key}: {reason}")]
    Schema {
        /// The file.
        path: PathBuf,
        /// Dotted key path.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error("{path}: {key} = {value} is out of range; allowed {range}")]
    Range {
        /// The file.
        path: PathBuf,
        /// Dotted key path.
        key: String,
        /// The value given.
        value: String,
        /// The allowed range, e.g. "(0, 2]".
        range: String,
    },
    /// A malformed override (`--set`, Python's `Scene.set` and `sets=` entries).
    #[error("{} {arg}: {reason}", crate::face::pick("--set", "set"))]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
    /// An unset (`--unset`, Python's `Scene.unset`) of a key the scene does not set.
    #[error("unset {key}: {reason}")]
    Unset {
        /// The key as given.
        key: String,
        /// What is wrong.
        reason: String,
    },
}
