//! Everything a run writes, in the library so every face (CLI, tests, Python) gets the same
//! files: time series and tables ([`Table`]), `summary.json` ([`summary`]), rut maps
//! ([`maps`]), plots ([`plots`], drawn by [`picture`]), exports ([`export`], [`viewers`]) and saved
//! states ([`state`]). Every file
//! is written to a temporary file beside the target and renamed into place, so a crash
//! never leaves half a file.

pub mod animation;
pub mod belts;
pub mod compare;
pub mod export;
pub mod fields;
pub mod frame_plan;
pub mod gif_stream;
pub mod line_plot;
pub mod maps;
pub mod mission;
pub mod picture;
pub mod plots;
pub mod runs;
pub mod section;
pub mod stale;
pub mod state;
pub mod summary;
pub mod viewers;

use std::io::Write;
use std::path::Path;

use crate::error::Error;

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A temp-file name beside `path` no other writer uses: `.NAME.PID-UNIQUE.tmp`, UNIQUE from
/// a per-process counter and the clock, so two processes (or two threads) writing the same
/// target never share one.
pub fn temp_beside(path: &Path) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos() as u64);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let unique = (nanos ^ (n << 32)).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 24;
    dir.join(format!(".{name}.{}-{unique:010x}.tmp", std::process::id()))
}

/// Write `bytes` to `path` atomically (a unique temp file beside it, then a rename); the
/// temp file is removed when any step fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let tmp = temp_beside(path);
    let written = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
        std::fs::rename(&tmp, path).map_err(io(path))
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// A file a command writes (`flag` names the option, `what` what it must be, e.g. "a PNG
/// file path"): refused in one line when it is a folder, or its folder cannot take it
/// ([`check_out_dir`]).
pub fn check_out_file(flag: &str, file: &Path, what: &str) -> Result<(), Error> {
    if file.is_dir() {
        return Err(Error::Argument(format!(
            "{flag} {}: is a folder; allowed {what}",
            file.display()
        )));
    }
    check_out_dir(flag, file.parent().unwrap_or(Path::new(".")))
}

/// Make sure `dir` can take a command's outputs before any work starts, without creating
/// it: refused in one line (`flag` names the option, e.g. `--out`) when it, or the nearest
/// folder above it that exists, is a file or cannot be written. Leaves nothing behind.
pub fn check_out_dir(flag: &str, dir: &Path) -> Result<(), Error> {
    let mut at = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    while !at.exists() {
        match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => at = p,
            _ => {
                at = Path::new(".");
                break;
            }
        }
    }
    if !at.is_dir() {
        return Err(Error::Argument(format!(
            "{flag} {}: {} is a file; allowed a folder (new or existing)",
            dir.display(),
            at.display()
        )));
    }
    let probe = temp_beside(&at.join("probe"));
    std::fs::write(&probe, b"").map_err(|e| {
        Error::Argument(format!(
            "{flag} {}: cannot write in {}: {e}",
            dir.display(),
            at.display()
        ))
    })?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// A CSV table built in memory and written atomically.
pub struct Table {
    writer: csv::Writer<Vec<u8>>,
}

impl Table {
    /// Start a table with a header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer
            .write_record(header.iter().map(|s| s.as_ref()))
            .expect("writing to memory cannot fail");
        Table { writer }
    }

    /// Append a row of numbers. Values are printed with Rust's shortest round-trip
    /// formatting, so equal bits give equal text (byte-identical reruns).
    pub fn row(&mut self, values: &[f64]) {
        self.writer
            .write_record(values.iter().map(|v| format!("{v}")))
            .expect("writing to memory cannot fail");
    }

    /// Write the table to `path` atomically.
    pub fn save(self, path: &Path) -> Result<(), Error> {
        let bytes = self.writer.into_inner().map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })?;
        write_atomic(path, &bytes)
    }
}

pub use crate::decimal::decimal;
