//! Whose words a refusal uses for the option or command it names: the command line's
//! (`--size 0x0`, `rutgrid plate`) or the Python module's (`size=(0, 0)`, `rutgrid.plate`).
//!
//! One process speaks one face: the CLI's unless the Python module, when it is imported,
//! sets its own ([`set`]); the wheel's `rutgrid` console command (the module's `cli`) sets
//! the CLI's back for the command's run. Why a process-wide setting and not an argument:
//! the same library checks (a map's region, a sweep's folder, a rig's track) refuse for
//! both faces, deep under calls that know nothing of who asked, and a message is composed
//! where it is refused. The C library and the FMU speak the CLI's words, but for one
//! thing: what they refuse is nearly all scene keys, which read the same in every face,
//! while a missing adapter's remedy names how each caller asks for the CPU twins
//! ([`cpu_remedy`]: the C call's adapter string "cpu", the FMU's `RUTGRID_FMU_ADAPTER`).

use std::sync::atomic::{AtomicU8, Ordering};

/// Who the library's messages speak to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// The `rutgrid` command line (the default): flags such as `--size WxH`.
    Cli,
    /// The `rutgrid` Python module: keyword arguments such as `size=(w, h)`.
    Python,
    /// The C library (`rutgrid_terrain_new` and the rest): the CLI's words, but for the
    /// adapter, which is the call's string argument.
    C,
    /// The FMU (librutgrid's FMI 2.0 entry points): the CLI's words, but for the adapter,
    /// which is the `RUTGRID_FMU_ADAPTER` variable of the host's environment.
    Fmu,
}

static FACE: AtomicU8 = AtomicU8::new(0);

/// The face stored as `v` in [`FACE`].
fn stored(v: u8) -> Face {
    [Face::Python, Face::C, Face::Fmu]
        .into_iter()
        .find(|f| *f as u8 == v)
        .unwrap_or(Face::Cli)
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
        Face::Cli | Face::C | Face::Fmu => cli,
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
        Face::Cli | Face::C | Face::Fmu => format!("--{flag} {value}"),
        Face::Python if quoted => format!("{}={value:?}", flag.replace('-', "_")),
        Face::Python => format!("{}={value}", flag.replace('-', "_")),
    }
}

/// How this process's caller runs the kernels' CPU twins, as a remedy for a missing
/// adapter: `pass --adapter cpu`, `pass adapter="cpu"`, the C call's adapter string, or the
/// FMU's environment variable.
pub fn cpu_remedy() -> String {
    cpu_remedy_for(get())
}

/// [`cpu_remedy`] for `face`.
pub fn cpu_remedy_for(face: Face) -> String {
    match face {
        Face::Cli | Face::Python => format!("pass {}", opt_for(face, "adapter", "cpu", true)),
        Face::C => "pass \"cpu\" as the adapter".into(),
        Face::Fmu => "set RUTGRID_FMU_ADAPTER=cpu in the host's environment".into(),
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
        assert_eq!(cpu_remedy_for(Face::Cli), "pass --adapter cpu");
        assert_eq!(cpu_remedy_for(Face::Python), "pass adapter=\"cpu\"");
        assert_eq!(cpu_remedy_for(Face::C), "pass \"cpu\" as the adapter");
        assert_eq!(
            cpu_remedy_for(Face::Fmu),
            "set RUTGRID_FMU_ADAPTER=cpu in the host's environment"
        );
        // The C library and the FMU speak the CLI's words elsewhere.
        assert_eq!(opt_for(Face::C, "passes", "0", false), "--passes 0");
        assert_eq!(command_for(Face::Fmu, "plate"), "`rutgrid plate`");
        for f in [Face::Cli, Face::Python, Face::C, Face::Fmu] {
            assert_eq!(stored(f as u8), f);
        }
        // A command Python has no call for keeps the CLI's name.
        assert_eq!(command_for(Face::Python, "validate"), "`rutgrid validate`");
        // Tests run in threads of one process; the face stays the CLI's here.
        assert_eq!(get(), Face::Cli);
    }
}
