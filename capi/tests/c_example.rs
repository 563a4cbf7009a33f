//! examples/c/plate_and_track.c compiled with `cc` against include/rutgrid.h and
//! librutgrid.so, and run on the CPU twins and on the test adapter: the plate's static
//! sinkage agrees with Bekker's closed form to 0.1 % (the example's own exit code), a track
//! at 20 % slip pulls forward, its belt profile raised off the soil unloads the raised rows
//! (`rutgrid_terrain_set_belt`, `_belt_rows`), a step with too little room for the wrenches
//! is refused before it changes the soil, a handle never given is refused with its
//! message, and a missing adapter's remedy names the call's adapter argument.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The cdylib, built here (a test build does not make it).
fn library_dir() -> PathBuf {
    let st = Command::new(env!("CARGO"))
        .args(["build", "--release", "-p", "rutgrid-capi"])
        .current_dir(root())
        .status()
        .expect("cargo runs");
    assert!(st.success(), "building librutgrid");
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or(root().join("target"), PathBuf::from);
    let dir = target.join("release");
    assert!(
        dir.join("librutgrid.so").exists(),
        "no librutgrid.so in {}",
        dir.display()
    );
    dir
}

#[test]
fn the_c_example_compiles_and_matches_bekker() {
    let lib = library_dir();
    let exe = std::env::temp_dir().join(format!("rutgrid-c-example-{}", std::process::id()));
    let st = Command::new("cc")
        .arg(root().join("examples/c/plate_and_track.c"))
        .arg("-I")
        .arg(root().join("capi/include"))
        .arg("-L")
        .arg(&lib)
        .args(["-lrutgrid", "-lm", "-Wall", "-Werror", "-o"])
        .arg(&exe)
        .status()
        .expect("cc runs");
    assert!(st.success(), "cc failed on the example");
    let adapter = std::env::var("RUTGRID_TEST_ADAPTER").unwrap_or_else(|_| "auto".into());
    for a in ["cpu", adapter.as_str()] {
        let out = Command::new(&exe)
            .arg(root().join("tests/scenes/terrain_only.toml"))
            .arg(a)
            .env("LD_LIBRARY_PATH", &lib)
            .output()
            .expect("the example runs");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{a}: {text}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(text.contains("plate: sinkage"), "{text}");
        assert!(text.contains("belt: rows carry"), "{text}");
        assert!(
            text.contains("refused: body 1: belt profile of 1 nodes; allowed 2 to 128"),
            "{text}"
        );
        assert!(
            text.contains("refused: out: room for 1 wrenches, the terrain has 2 bodies"),
            "{text}"
        );
        assert!(
            text.contains("refused: body 7 of 2: no such body"),
            "{text}"
        );
        // Mesa says nothing on the library's behalf.
        assert!(
            out.stderr.is_empty(),
            "{a}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // No adapter to be had: the remedy names the C call's argument, not the CLI's flag.
    let out = Command::new(&exe)
        .arg(root().join("tests/scenes/terrain_only.toml"))
        .arg("software")
        .env("LD_LIBRARY_PATH", &lib)
        .env("WGPU_ADAPTER_NAME", "no adapter is called this")
        .output()
        .expect("the example runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.starts_with("rutgrid_terrain_new: no software (CPU) adapter found")
            && err.contains("or pass \"cpu\" as the adapter to run the CPU twins")
            && !err.contains("--adapter"),
        "{err}"
    );
    let _ = std::fs::remove_file(&exe);
}
