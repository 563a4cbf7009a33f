//! Library errors.

/// Everything the library can fail with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No adapter matched the request.
    #[error("{0}")]
    Adapter(#[from] crate::adapter::AdapterError),
    /// The GPU reported an error (validation, out of memory, device lost).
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
    /// The grid does not fit the device's buffer limits.
    #[error("grid of {cells} cells needs {bytes} bytes, more than this adapter's storage-buffer limit of {limit} bytes; use a coarser terrain.cell_m or a smaller terrain")]
    GridTooLarge {
        /// Cells (padded to whole tiles).
        cells: usize,
        /// Bytes needed.
        bytes: u64,
        /// Adapter limit.
        limit: u64,
    },
    /// A scene problem.
    #[error("{0}")]
    Scene(#[from] crate::scene::SceneError),
    /// A heightmap problem.
    #[error("{0}")]
    Surface(#[from] crate::grid::SurfaceError),
    /// Output could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The simulation failed physically (divergence, no equilibrium).
    #[error("{0}")]
    Physics(String),
}
