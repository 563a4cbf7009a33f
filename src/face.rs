//! Whose words a refusal uses for the option or command it names: the command line's
//! (`--size 0x0`, `rutgrid plate`) or the Python module's (`size=(0, 0)`, `rutgrid.plate`).
//!
//! One process speaks one face: the CLI's unless the Python module, when it is imported,
//! sets its own ([`set`]); the wheel's `rutgrid` console command (the module's `cli`) sets
//! the CLI's back for the command's run. Why a process-wide setting and not an argument:
//! the same library checks (a map's region, a sweep's folder, a rig's track) refuse for
//! both faces, deep under calls that know nothing of who asked, and a message is composed
//! where it is refused. The C library and the FMU speak the CLI's: what they refuse is
//! nearly all scene keys, which read the same in every face (the one exception, a missing
//! adapter's remedy, says `--adapter cpu` for the C call's adapter string "cpu").

use std::sync::atomic::{AtomicU8, Ordering};

/// Who the library's messages speak to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// The `rutgrid` command line (the default): flags such as `--size WxH`.
    Cli,
    /// The `rutgrid` Python module: keyword arguments such as `size=(w, h)`.
    Python,
}

static FACE: AtomicU8 = AtomicU8::new(0);

/// The face stored as `v` in [`FACE`].
fn stored(v: u8) -> Face {
    if v == Face::Python as u8 {
        Face::Python
    } else {
        Face::Cli
    }
}

/// Speak `face` from now on; returns the face spoken before.
pub fn set(face: Face) -> Face {
    stored(FACE.swap(face as u8, Ordering::Relaxed))
}

/// The face this process speaks.
pub fn get() -> Face {
    stored(FACE.load(Ordering::Relaxed))
}

/// `cli` or `python`, whichever `face` speaks.
pub fn pick_for<T>(face: Face, cli: T, python: T) -> T {
    match face {
        Face::Cli => cli,
        Face::Python => python,
    }
}

/// `cli` or `python`, whichever this process speaks ([`get`]).
pub fn pick<T>(cli: T, python: T) -> T {
    pick_for(get(), cli, python)
}

/// An option with a number as the caller gave it: `--passes 0` (the CLI's flag) or
/// `passes=0` (Python's keyword: the flag with `_` for `-`).
pub fn opt(flag: &str, value: impl std::fmt::Display) -> String {
    opt_for(get(), flag, &value.to_string(), false)
}

/// An option with a text as the caller gave it: `--track nope` or `track="nope"`.
pub fn opt_str(flag: &str, value: &str) -> String {
    opt_for(get(), flag, value, true)
}

/// [`opt`] (`quoted` false) or [`opt_str`] for `face`.
pub fn opt_for(face: Face, flag: &str, value: &str, quoted: bool) -> String {
    match face {
        Face::Cli => format!("--{flag} {value}"),
        Face::Python if quoted => format!("{}={value:?}", flag.replace('-', "_")),
        Face::Python => format!("{}={value}", flag.replace('-', "_")),
    }
}

/// A command as the caller calls it (`run`, `plate`, `drawbar`, `sweep plan`, …): the
/// CLI's subcommand, or the Python call that does the same.
pub fn command(cli: &str) -> String {
    command_for(get(), cli)
}

/// [`command`] for `face`.
pub fn command_for(face: Face, cli: &str) -> String {
    let python = match cli {
        "run" => "rutgrid.Simulation",
        "plate" => "rutgrid.plate",
        "drawbar" => "rutgrid.drawbar",
        "sweep plan" => "rutgrid.sweep_plan",
        "sweep run" => "rutgrid.sweep_run",
        _ => "",
    };
    if face == Face::Python && !python.is_empty() {
        format!("`{python}`")
    } else {
        format!("`rutgrid {cli}`")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_face_has_its_words() {
        assert_eq!(
            pick_for(Face::Cli, "--size 0x0", "size=(0, 0)"),
            "--size 0x0"
        );
        assert_eq!(
            pick_for(Face::Python, "--size 0x0", "size=(0, 0)"),
            "size=(0, 0)"
        );
        assert_eq!(
            opt_for(Face::Cli, "max-parallel", "0", false),
            "--max-parallel 0"
        );
        assert_eq!(
            opt_for(Face::Python, "max-parallel", "0", false),
            "max_parallel=0"
        );
        assert_eq!(opt_for(Face::Cli, "track", "a b", true), "--track a b");
        assert_eq!(opt_for(Face::Python, "track", "a b", true), "track=\"a b\"");
        assert_eq!(command_for(Face::Cli, "plate"), "`rutgrid plate`");
        assert_eq!(command_for(Face::Python, "plate"), "`rutgrid.plate`");
        assert_eq!(
            command_for(Face::Python, "sweep run"),
            "`rutgrid.sweep_run`"
        );
        // A command Python has no call for keeps the CLI's name.
        assert_eq!(command_for(Face::Python, "validate"), "`rutgrid validate`");
        // Tests run in threads of one process; the face stays the CLI's here.
        assert_eq!(get(), Face::Cli);
    }
}
