//! The soil library and the override rule (docs/guide.md, "Soils by name"): each preset
//! cites its source and resolves, the seed soils equal their scenes key for key, Wong's
//! rows carry his Table 2.3 values in SI, a preset set from the command line replaces the
//! whole soil, single keys override, and `--unset` drops a key.

use rutgrid::scene::presets;
use rutgrid::Params;
use std::path::{Path, PathBuf};

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

fn load(name: &str, sets: &[&str]) -> Result<Params, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Params::load(&scene(name), &sets).map_err(|e| rutgrid::error::one_line(&e))
}

fn soil_table(name: &str) -> toml::Table {
    let text = std::fs::read_to_string(scene(name)).unwrap();
    let t: toml::Table = text.parse().unwrap();
    t["soil"].as_table().unwrap().clone()
}

#[test]
fn every_preset_cites_its_source_and_resolves_on_a_rig() {
    let all = presets::all();
    assert!(all.len() >= 27, "{} presets", all.len());
    for p in &all {
        assert!(!p.source.is_empty() && !p.note.is_empty(), "{}", p.name);
        assert!(
            p.source.contains("Table") || p.source.contains("scenes/"),
            "{}: {}",
            p.name,
            p.source
        );
        // Each preset passes every range and consistency check of a real scene.
        let set = format!("soil.preset={}", p.name);
        load("lete_sand_track.toml", &[&set]).unwrap_or_else(|e| panic!("{}: {e}", p.name));
    }
}

#[test]
fn seed_soils_equal_their_scenes() {
    for (preset, scene_file) in [
        ("xia2023_seafloor_clay", "xia2023_four_track.toml"),
        ("wang2017_bentonite", "wang2017_trencher_ssp.toml"),
        ("baek2020_silty_sand_dr40", "baek2020_model_track_dr40.toml"),
        ("baek2020_silty_sand_dr60", "baek2020_model_track_dr60.toml"),
        ("baek2020_silty_sand_dr80", "baek2020_model_track_dr80.toml"),
        ("rahman_sepang_peat", "rahman_peat_carrier.toml"),
    ] {
        let p = presets::get(preset).unwrap();
        assert_eq!(
            p.soil,
            soil_table(scene_file),
            "{preset} drifted from {scene_file}"
        );
        // And the scene run on its own preset resolves to the same soil.
        let a = load(scene_file, &[]).unwrap();
        let b = load(scene_file, &[&format!("soil.preset={preset}")]).unwrap();
        assert_eq!(a.soil(), b.soil(), "{preset}");
    }
}

#[test]
fn wongs_rows_are_his_table_in_si() {
    // Wong, Theory of Ground Vehicles, 4th ed., Table 2.3: n, kc [kN/m^(n+1)],
    // kφ [kN/m^(n+2)], c [kPa], φ [deg], as printed.
    let rows: [(&str, f64, f64, f64, f64, f64); 8] = [
        ("lete_sand", 0.79, 102.0, 5301.0, 1.3, 31.1),
        ("upland_sandy_loam", 1.10, 74.6, 2080.0, 3.3, 33.7),
        ("rubicon_sandy_loam", 0.66, 6.9, 752.0, 3.7, 29.8),
        ("north_gower_clayey_loam", 0.73, 41.6, 2471.0, 6.1, 26.6),
        ("grenville_loam", 1.01, 0.06, 5880.0, 3.1, 29.8),
        ("clayey_soil_thailand_38", 0.5, 13.19, 692.15, 4.14, 13.0),
        ("snow_us", 1.6, 4.37, 196.72, 1.03, 19.7),
        ("dry_sand_lll", 1.1, 0.99, 1528.43, 1.04, 28.0),
    ];
    for (name, n, kc, kphi, c, phi) in rows {
        let p = presets::get(name).unwrap_or_else(|| panic!("no preset {name}"));
        assert!(p.source.contains("Table 2.3"), "{name}: {}", p.source);
        let f = |k: &str| p.soil[k].as_float().unwrap_or_else(|| panic!("{name}.{k}"));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert!(close(f("n"), n), "{name} n");
        assert!(close(f("kc"), kc * 1e3), "{name} kc {}", f("kc"));
        assert!(close(f("kphi"), kphi * 1e3), "{name} kphi");
        assert!(close(f("c_pa"), c * 1e3), "{name} c");
        assert!(close(f("phi_deg"), phi), "{name} phi");
        // What the resolved soil holds (f32 on the device).
        let r = load("lete_sand_track.toml", &[&format!("soil.preset={name}")]).unwrap();
        assert_eq!(r.soil().n, n as f32, "{name}");
        assert_eq!(r.soil().kphi, (kphi * 1e3) as f32, "{name}");
    }
}

#[test]
fn a_preset_from_the_command_line_replaces_the_whole_soil() {
    let xia = load("xia2023_four_track.toml", &[]).unwrap();
    let lete = load(
        "xia2023_four_track.toml",
        &["soil.c_pa=900", "soil.preset=lete_sand"],
    )
    .unwrap();
    let bare_lete = load("lete_sand_track.toml", &["soil.preset=lete_sand"]).unwrap();
    // Xia's rutted reload moduli, bearing factors and Wong shear are gone ...
    assert_ne!(lete.soil().reload_law, xia.soil().reload_law);
    assert_eq!(lete.soil().reload_law, bare_lete.soil().reload_law);
    assert_eq!(lete.soil().shear_model, bare_lete.soil().shear_model);
    assert_eq!(lete.estimators.nc, bare_lete.estimators.nc);
    assert_ne!(lete.estimators.nc, xia.estimators.nc);
    // ... LETE's values hold, and the --set written before the preset still lands on it.
    assert_eq!(lete.soil().kphi, 5301e3);
    assert_eq!(lete.soil().c, 900.0);
}

#[test]
fn keys_beside_a_preset_override_it_and_unset_drops_a_key() {
    let with = load(
        "lete_sand_track.toml",
        &["soil.preset=grenville_loam", "soil.phi_deg=25.0"],
    )
    .unwrap();
    assert_eq!(with.soil().tan_phi, 25.0f32.to_radians().tan());
    assert_eq!(with.soil().kphi, 5880e3);
    // Xia gives Nc = 7.77; unset, Nc follows from φ = 6° (Prandtl).
    let xia = load("xia2023_four_track.toml", &[]).unwrap();
    let unset = load("xia2023_four_track.toml", &["~soil.nc"]).unwrap();
    assert!((xia.estimators.nc - 7.77).abs() < 1e-6);
    let phi = 6.0f64.to_radians();
    let prandtl = ((std::f64::consts::PI * phi.tan()).exp()
        * (std::f64::consts::FRAC_PI_4 + phi / 2.0).tan().powi(2)
        - 1.0)
        / phi.tan();
    assert!(
        (unset.estimators.nc - prandtl).abs() < 1e-3 * prandtl,
        "Nc {} vs Prandtl {prandtl}",
        unset.estimators.nc
    );
    // Unsetting what the scene does not set, or an unknown preset, is refused by name.
    let e = load("xia2023_four_track.toml", &["~soil.nope"]).unwrap_err();
    assert!(
        e.contains("unset soil.nope: the scene does not set it; [soil] sets: ")
            && e.contains("c_pa"),
        "{e}"
    );
    let e = load("xia2023_four_track.toml", &["soil.preset=peat_moss"]).unwrap_err();
    assert!(e.contains("soil.preset") && e.contains("lete_sand"), "{e}");
}
