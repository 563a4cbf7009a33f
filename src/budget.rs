//! The memory budget: every path that allocates in proportion to its input (the soil
//! grid's footprints, a plate, an export, a field read back, a heightmap, a state file)
//! computes what it would need first and is refused, with the number and the limit,
//! instead of aborting the process when the allocation fails (docs/guide.md, "Memory").
//!
//! The budget is `RUTGRID_MEMORY_GB` when set (a number of GiB > 0), else three quarters
//! of the machine's memory (`MemTotal` in /proc/meminfo), else 8 GiB; it is read once per
//! process.

/// An input refused for the memory it would need: the message names it, the need and the
/// budget (wrapped by [`crate::error::Error::OverBudget`]).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct OverBudget(pub String);

const GIB: f64 = (1u64 << 30) as f64;

/// The share of the machine's memory the budget takes when `RUTGRID_MEMORY_GB` is unset.
pub const DEFAULT_SHARE: f64 = 0.75;
/// The budget where the machine's memory cannot be read [bytes].
pub const FALLBACK_BYTES: u64 = 8 << 30;

/// The budget and where it came from, read once per process: the footprints' check runs
/// every step and must not read /proc/meminfo each time.
fn source() -> &'static (u64, String) {
    static SOURCE: std::sync::OnceLock<(u64, String)> = std::sync::OnceLock::new();
    SOURCE.get_or_init(read_source)
}

/// `RUTGRID_MEMORY_GB` as a budget [GiB]: `None` when unset, `Some(Err(why))` when set to
/// anything but a finite number of GiB from 1 MiB on.
fn env_gib() -> Option<Result<f64, String>> {
    let v = std::env::var_os("RUTGRID_MEMORY_GB")?;
    let text = v.to_string_lossy().into_owned();
    Some(match text.trim().parse::<f64>() {
        Ok(g) if g.is_finite() && g * GIB >= (1u64 << 20) as f64 => Ok(g),
        _ => Err(format!(
            "RUTGRID_MEMORY_GB = {text:?} is not a memory budget; allowed a number of GiB from \
             0.001 (1 MiB) on, e.g. 4 or 0.5; unset it for three quarters of this machine's memory"
        )),
    })
}

/// Why `RUTGRID_MEMORY_GB` cannot be used, if it is set and is not a budget: the command
/// line refuses to start with this line instead of ignoring the variable.
pub fn env_problem() -> Option<String> {
    env_gib().and_then(|r| r.err())
}

/// The budget from `RUTGRID_MEMORY_GB` or the machine's memory, with its reason.
fn read_source() -> (u64, String) {
    if let Some(Ok(g)) = env_gib() {
        return ((g * GIB) as u64, "RUTGRID_MEMORY_GB".into());
    }
    let total_kib = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|k| k.parse::<u64>().ok())
    });
    match total_kib {
        Some(k) => (
            (k as f64 * 1024.0 * DEFAULT_SHARE) as u64,
            format!(
                "{:.0} % of this machine's {:.1} GiB; set RUTGRID_MEMORY_GB to change it",
                DEFAULT_SHARE * 100.0,
                k as f64 * 1024.0 / GIB
            ),
        ),
        None => (
            FALLBACK_BYTES,
            "this machine's memory is unknown; set RUTGRID_MEMORY_GB to change it".into(),
        ),
    }
}

/// The budget [bytes].
pub fn bytes() -> u64 {
    source().0
}

/// Refuse `what` when it would need more than the budget: `need` bytes, computed by the
/// caller before allocating. The message names `what` (a flag, key or file), the need and
/// the limit.
pub fn check(what: &str, need: f64) -> Result<(), OverBudget> {
    let (budget, why) = source();
    let budget = *budget;
    if need.is_finite() && need <= budget as f64 {
        return Ok(());
    }
    Err(OverBudget(format!(
        "{what} would need {} of memory; the budget is {} ({why})",
        size(need),
        size(budget as f64)
    )))
}

/// A size in bytes for a message, in the largest unit that keeps it at least 1 (KiB, MiB,
/// GiB, TiB) with three significant digits, so a small need is not printed as "0.0 GiB".
pub fn size(bytes: f64) -> String {
    if !bytes.is_finite() {
        return format!("{bytes} bytes");
    }
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    let digits = if v >= 100.0 || u == 0 {
        0
    } else if v >= 10.0 {
        1
    } else {
        2
    };
    format!("{v:.digits$} {}", units[u])
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_message_names_need_and_limit() {
        let e = super::check("--export", 1e15).unwrap_err().to_string();
        assert!(e.starts_with("--export would need 909 TiB"), "{e}");
        assert!(e.contains("the budget is"), "{e}");
        assert!(super::check("x", 1.0).is_ok());
    }

    /// Sizes keep three digits in a unit that fits, so a small need never reads "0.0 GiB".
    #[test]
    fn sizes_are_written_in_a_unit_that_fits() {
        use super::size;
        assert_eq!(size(512.0), "512 bytes");
        assert_eq!(size(40.0 * 1024.0 * 1024.0), "40.0 MiB");
        assert_eq!(size(1.5 * 1024.0 * 1024.0 * 1024.0), "1.50 GiB");
        assert_eq!(size(123.4 * 1024.0), "123 KiB");
    }
}
