//! include/rutgrid.h is what cbindgen makes of src/lib.rs: a change to the C API that is not
//! in the checked-in header fails here. `RUTGRID_BLESS=1 cargo test -p rutgrid-capi --release
//! --test header` writes it anew.

use std::path::Path;

const FMI2: [&str; 13] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2SetReal",
    "fmi2DoStep",
];

fn made() -> String {
    let dir = env!("CARGO_MANIFEST_DIR");
    let config = cbindgen::Config {
        language: cbindgen::Language::C,
        include_guard: Some("RUTGRID_H".into()),
        header: Some(
            "/* librutgrid: rutgrid's terrain for C. Made by cbindgen from capi/src/lib.rs\n * (capi/tests/header.rs checks it); do not edit. */"
                .into(),
        ),
        documentation: true,
        cpp_compat: true,
        // The FMI functions (src/fmi2.rs) are the FMU's, declared by the FMI standard's own
        // headers, not rutgrid's API.
        export: cbindgen::ExportConfig {
            exclude: FMI2.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        },
        ..Default::default()
    };
    let bindings = cbindgen::Builder::new()
        .with_src(Path::new(dir).join("src/lib.rs"))
        .with_config(config)
        .generate()
        .expect("cbindgen reads src/lib.rs");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("a header is text")
}

#[test]
fn the_header_is_what_cbindgen_makes_of_the_source() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/rutgrid.h");
    let made = made();
    if std::env::var_os("RUTGRID_BLESS").is_some() {
        std::fs::write(&path, &made).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == made,
        "capi/include/rutgrid.h is not what cbindgen makes of capi/src/lib.rs; run RUTGRID_BLESS=1 cargo test -p rutgrid-capi --release --test header"
    );
    for f in [
        "rutgrid_last_error",
        "rutgrid_terrain_new",
        "rutgrid_terrain_free",
        "rutgrid_terrain_add_track",
        "rutgrid_terrain_set_state",
        "rutgrid_terrain_step",
        "rutgrid_terrain_evaluate",
        "rutgrid_terrain_set_belt",
        "rutgrid_terrain_belt_rows",
    ] {
        assert!(made.contains(f), "the header lacks {f}");
    }
    assert!(
        !made.contains("fmi2"),
        "the FMI functions are not rutgrid's API"
    );
}
