//! Shaders validated without a GPU: every `.wgsl` in shaders/ parses and validates with naga
//! (soil.wgsl alone and prepended to each kernel), and every #[repr(C)] Pod struct matches
//! its WGSL twin in size and field offsets.

use std::mem::{offset_of, size_of};

use rutgrid::footprint::Footprint;
use rutgrid::gpu::shaders;
use rutgrid::grid::{Cell, Params};
use rutgrid::soil::SoilGpu;

fn validate(name: &str, src: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    module
}

#[test]
fn every_wgsl_file_parses_and_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let src = if stem == "soil" {
            text.clone()
        } else {
            shaders::compose(&text)
        };
        let module = validate(&stem, &src);
        if stem != "soil" {
            assert!(
                module.entry_points.iter().any(|e| e.name == stem),
                "{stem}.wgsl must have an entry point named {stem}"
            );
            assert!(
                shaders::KERNELS
                    .iter()
                    .any(|(k, body)| *k == stem && *body == text),
                "{stem}.wgsl is not embedded in gpu::shaders::KERNELS"
            );
        }
        seen += 1;
    }
    assert_eq!(
        seen,
        1 + shaders::KERNELS.len(),
        "every kernel file is listed and validated"
    );
}

/// (name, offset) of a WGSL struct's members, and its size.
fn wgsl_layout(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                return (
                    members
                        .iter()
                        .map(|m| (m.name.clone().unwrap(), m.offset))
                        .collect(),
                    *span,
                );
            }
        }
    }
    panic!("struct {name} not found in soil.wgsl");
}

macro_rules! layout {
    ($t:ty: $($f:ident),* $(,)?) => {
        (vec![$((stringify!($f).to_string(), offset_of!($t, $f) as u32)),*], size_of::<$t>() as u32)
    };
}

#[test]
fn pod_structs_match_their_wgsl_twins() {
    let module = validate("soil", shaders::SOIL);
    let cases = [
        (
            "Cell",
            layout!(Cell: z0, surf, z1, p1, jx, jy, jmax, ss, p, tau, flags),
        ),
        (
            "Params",
            layout!(Params: nx, ny, ntx, n_tiles, cell_m, dt_s, step, n_fp, x0, y0, fused, pad1),
        ),
        (
            "Soil",
            layout!(SoilGpu: pressure_model, reload_law, shear_model, slip_sinkage, kc, kphi, n, rs, kcr, kphir, kp, mm,
                c, tan_phi, tan_phir, k_jh, kr, kw, k_omega, ssp_res_ratio, cpm, cpr, kpm, kpr, sheared_after_m,
                mat_thickness_m, residual_on_sheared, pad0),
        ),
        (
            "Footprint",
            layout!(Footprint: cx, cy, cz, cos_yaw, sin_yaw, cos_pitch, sin_pitch, tan_roll, half_len, half_width,
                r_front, r_rear, bekker_b, hyd_diam, v_belt, slip, vx, vy, vz, wx, wy, wz, grouser_h,
                shear_width_factor, grouser_pitch, grouser_t, belt_phase, trap_len, trap_rise, pad0),
        ),
    ];
    for (name, (rust_fields, rust_size)) in cases {
        let (wgsl_fields, wgsl_size) = wgsl_layout(&module, name);
        assert_eq!(
            wgsl_size, rust_size,
            "{name}: size WGSL {wgsl_size} vs Rust {rust_size}"
        );
        assert_eq!(
            wgsl_fields, rust_fields,
            "{name}: field names/offsets differ"
        );
    }
    assert_eq!(size_of::<Cell>(), 44, "documented bytes per cell");
}

#[test]
fn wgsl_constants_match_rust() {
    let src = shaders::SOIL;
    let konst = |name: &str| -> String {
        let line = src
            .lines()
            .find(|l| l.starts_with(&format!("const {name}:")))
            .unwrap_or_else(|| panic!("const {name}"));
        line.split('=')
            .nth(1)
            .unwrap()
            .trim()
            .trim_end_matches(';')
            .trim_end_matches('u')
            .to_string()
    };
    assert_eq!(konst("MAX_FP"), rutgrid::MAX_FP.to_string());
    assert_eq!(konst("NCOMP"), rutgrid::NCOMP.to_string());
    assert_eq!(konst("TILE"), rutgrid::grid::TILE.to_string());
    assert_eq!(konst("MIN_NZ"), format!("{}", rutgrid::footprint::MIN_NZ));
    assert_eq!(
        konst("F_IN_CONTACT"),
        format!("0x{:X}", rutgrid::grid::F_IN_CONTACT)
    );
    assert_eq!(
        konst("F_SHEARED_PREV"),
        format!("0x{:X}", rutgrid::grid::F_SHEARED_PREV)
    );
    assert_eq!(
        konst("F_BOGGED"),
        format!("0x{:X}", rutgrid::grid::F_BOGGED)
    );
}
