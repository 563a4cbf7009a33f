//! The kernel/twin contract, checked without a GPU:
//! - every `.wgsl` in shaders/ parses and validates with naga as it is composed at run time,
//!   and is registered (kernels with their entry points, fragments with their twins);
//! - every #[repr(C)] Pod struct matches its WGSL twin in size and field offsets;
//! - every constant of soil.wgsl equals its Rust twin of the same name, and none is missing;
//! - every WGSL function has a CPU twin of the same name in the registered twin file;
//! - every entry point's bindings (number, name, uniform/read/read-write) are exactly the
//!   explicit layout the GPU path creates for it.
//! - raster shaders (RASTERS: the oblique view) are validated and laid out the same way but
//!   have no CPU twin: a rasteriser's oracle is geometry (tests/view.rs), as the issue
//!   that asked for the view says.

use std::collections::BTreeMap;
use std::mem::{offset_of, size_of};
use std::path::Path;

use rutgrid::footprint::Footprint;
use rutgrid::gpu::bind::{Binding, Slot};
use rutgrid::gpu::shaders::{self, compose, FRAGMENTS, KERNELS, RASTERS};
use rutgrid::grid::{Cell, ContactGroups, DispatchParams};
use rutgrid::render::RenderParams;
use rutgrid::soil::SoilGpu;

fn validate(name: &str, src: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    (module, info)
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_wgsl_file_parses_validates_and_is_registered() {
    let mut seen = 0;
    for entry in std::fs::read_dir(root().join("shaders")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        seen += 1;
        if let Some((_, body, _)) = FRAGMENTS.iter().find(|(n, _, _)| *n == stem) {
            assert_eq!(*body, text, "{stem}.wgsl differs from its embedded copy");
            // soil.wgsl, pressure.wgsl, shear.wgsl and belt.wgsl call each other: validated
            // together.
            let src = if ["soil", "pressure", "shear", "belt"].contains(&stem.as_str()) {
                shaders::SOIL.to_string()
            } else {
                format!("{}\n{text}", shaders::SOIL)
            };
            validate(&stem, &src);
            continue;
        }
        if let Some(r) = RASTERS.iter().find(|r| r.name == stem) {
            assert_eq!(r.body, text, "{stem}.wgsl differs from its embedded copy");
            let (module, _) = validate(&stem, &shaders::compose_raster(&stem));
            for entry in r.entries {
                assert!(
                    module.entry_points.iter().any(|e| e.name == *entry),
                    "{stem}.wgsl lacks its registered entry point {entry}"
                );
            }
            continue;
        }
        let k = KERNELS.iter().find(|k| k.name == stem).unwrap_or_else(|| {
            panic!("{stem}.wgsl is registered in none of KERNELS, RASTERS, FRAGMENTS")
        });
        assert_eq!(k.body, text, "{stem}.wgsl differs from its embedded copy");
        let (module, _) = validate(&stem, &compose(k));
        for (entry, _) in k.entries {
            assert!(
                module.entry_points.iter().any(|e| e.name == *entry),
                "{stem}.wgsl lacks its registered entry point {entry}"
            );
        }
    }
    assert_eq!(
        seen,
        FRAGMENTS.len() + KERNELS.len() + RASTERS.len(),
        "every file is registered"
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
    panic!("struct {name} not found");
}

macro_rules! layout {
    ($t:ty: $($f:ident),* $(,)?) => {
        (vec![$((stringify!($f).to_string(), offset_of!($t, $f) as u32)),*], size_of::<$t>() as u32)
    };
}

#[test]
fn pod_structs_match_their_wgsl_twins() {
    let (soil, _) = validate("soil", shaders::SOIL);
    let (render, _) = validate("render", &compose(shaders::kernel("render")));
    let (view, _) = validate("view", &shaders::compose_raster("view"));
    let (contact, _) = validate("contact", &compose(shaders::kernel("contact")));
    let cases = [
        (
            &soil,
            "Cell",
            layout!(Cell: surf, p, sx, sy, j, ss, z1, p1, z0, z1s, zf, flags),
        ),
        (
            &soil,
            "DispatchParams",
            layout!(DispatchParams: nx, ny, ntx, n_tiles, cell_m, dt_s, step, n_fp, x0, y0, fused, pad1),
        ),
        (
            &soil,
            "Soil",
            layout!(SoilGpu: pressure_model, reload_law, shear_model, slip_sinkage, kc, kphi, n, rs, kcr, kphir, kp, mm,
                c, tan_phi, tan_phir, k_jh, kr, kw, k_omega, ssp_res_ratio, cpm, cpr, kpm, kpr, sheared_after_m,
                mat_thickness_m, residual_on_sheared, bulldozing, passive_c, passive_g, passive_cr, passive_gr,
                flow_fraction, tan_repose, flow_band_m, flow_iterations, c_per_m, n_layers, elastic_m, damping_s, layers),
        ),
        (
            &soil,
            "Layer",
            layout!(rutgrid::soil::LayerGpu: top_m, kc, kphi, n, c, tan_phi, k_m, c_per_m),
        ),
        (
            &soil,
            "Footprint",
            layout!(Footprint: cx, cy, cz, cos_yaw, sin_yaw, cos_pitch, sin_pitch, tan_roll, half_len, half_width,
                r_front, r_rear, bekker_b, hyd_diam, v_belt, slip, vx, vy, vz, wx, wy, wz, grouser_h,
                shear_width_factor, grouser_pitch, grouser_t, belt_phase, trap_len, trap_rise, passive_gain, deposit_m, belt),
        ),
        (&contact, "ContactGroups", layout!(ContactGroups: first)),
        (
            &render,
            "RenderParams",
            layout!(RenderParams: nx, ny, ntx, field, out_w, out_h, ix0, iy0, cell_m, px_x, px_y, vmin, vmax,
                exag, shade, pad2),
        ),
        (
            &view,
            "ViewParams",
            layout!(rutgrid::view::ViewParams: view_proj, light, mw, mh, x0, y_top, dx, dy, exag, vmin, vmax,
                field, ambient, pad0),
        ),
    ];
    for (module, name, (rust_fields, rust_size)) in cases {
        let (wgsl_fields, wgsl_size) = wgsl_layout(module, name);
        assert_eq!(
            wgsl_size, rust_size,
            "{name}: size WGSL {wgsl_size} vs Rust {rust_size}"
        );
        assert_eq!(
            wgsl_fields, rust_fields,
            "{name}: field names/offsets differ"
        );
    }
    assert_eq!(size_of::<Cell>(), 48, "documented bytes per cell");
}

/// Every named constant of a module with its literal value (as f64; u32 values are exact).
fn wgsl_constants(module: &naga::Module) -> BTreeMap<String, f64> {
    module
        .constants
        .iter()
        .filter_map(|(_, c)| {
            let v = match module.global_expressions[c.init] {
                naga::Expression::Literal(naga::Literal::U32(v)) => v as f64,
                naga::Expression::Literal(naga::Literal::I32(v)) => v as f64,
                naga::Expression::Literal(naga::Literal::F32(v)) => v as f64,
                ref e => panic!("constant {:?} is not a literal: {e:?}", c.name),
            };
            Some((c.name.clone()?, v))
        })
        .collect()
}

#[test]
fn wgsl_constants_match_their_rust_twins() {
    use rutgrid::grid::tiles::*;
    use rutgrid::grid::*;
    use rutgrid::render::*;
    use rutgrid::soil::*;
    use rutgrid::wrench::*;
    let (module, _) = validate("soil", shaders::SOIL);
    let wgsl = wgsl_constants(&module);
    let u = |v: u32| v as f64;
    let z = |v: usize| v as f64;
    let rust: BTreeMap<&str, f64> = [
        ("TILE", u(TILE)),
        ("TILE_CELLS", u(TILE_CELLS)),
        ("TILE_ID_MASK", u(TILE_ID_MASK)),
        ("TILE_MASK_SHIFT", u(TILE_MASK_SHIFT)),
        ("NO_SLOT", u(NO_SLOT)),
        ("MAX_GROUPS_X", u(MAX_GROUPS_X)),
        ("TEX_TILES_PER_ROW", u(TEX_TILES_PER_ROW)),
        ("REDUCE_BLOCK", u(rutgrid::grid::REDUCE_BLOCK)),
        ("MAX_FP", z(MAX_FP)),
        ("MAX_BELT_NODES", z(MAX_BELT_NODES)),
        ("BELT_ROW_SCALE", BELT_ROW_SCALE as f64),
        ("NCOMP", z(NCOMP)),
        ("W_FX", z(W_FX)),
        ("W_FY", z(W_FY)),
        ("W_FZ", z(W_FZ)),
        ("W_MX", z(W_MX)),
        ("W_MY", z(W_MY)),
        ("W_MZ", z(W_MZ)),
        ("W_NORMAL_FRONT", z(W_NORMAL_FRONT)),
        ("W_NORMAL_REAR", z(W_NORMAL_REAR)),
        ("W_THRUST_FRONT", z(W_THRUST_FRONT)),
        ("W_THRUST_REAR", z(W_THRUST_REAR)),
        ("W_AREA", z(W_AREA)),
        ("W_CELLS", z(W_CELLS)),
        ("W_PRESSURE_ALONG", z(W_PRESSURE_ALONG)),
        ("W_MAX_ZC", z(W_MAX_ZC)),
        ("W_BOGGED", z(W_BOGGED)),
        ("W_PRESSURE_FORCE", z(W_PRESSURE_FORCE)),
        ("W_RUT_AREA", z(W_RUT_AREA)),
        ("W_RUT_DROP", z(W_RUT_DROP)),
        ("W_RUT_Z1", z(W_RUT_Z1)),
        ("W_PASSIVE", z(W_PASSIVE)),
        ("W_DISPLACED", z(W_DISPLACED)),
        ("W_RING_AREA", z(W_RING_AREA)),
        ("W_SHEAR_DFDV_ALONG", z(W_SHEAR_DFDV_ALONG)),
        ("W_SHEAR_DFDV_ACROSS", z(W_SHEAR_DFDV_ACROSS)),
        ("BULLDOZING_NONE", u(BULLDOZING_NONE)),
        ("BULLDOZING_PASSIVE", u(BULLDOZING_PASSIVE)),
        ("PRESSURE_BEKKER", u(PRESSURE_BEKKER)),
        ("PRESSURE_PEAT", u(PRESSURE_PEAT)),
        ("RELOAD_LINEAR", u(RELOAD_LINEAR)),
        ("RELOAD_RUTTED", u(RELOAD_RUTTED)),
        ("SHEAR_JH", u(SHEAR_JH)),
        ("SHEAR_WONG", u(SHEAR_WONG)),
        ("SHEAR_SSP", u(SHEAR_SSP)),
        ("SLIP_NONE", u(SLIP_NONE)),
        ("SLIP_REECE", u(SLIP_REECE)),
        ("SLIP_BAEK", u(SLIP_BAEK)),
        ("FIELD_DEPTH", u(FIELD_DEPTH)),
        ("FIELD_PRESSURE", u(FIELD_PRESSURE)),
        ("FIELD_SHEAR", u(FIELD_SHEAR)),
        ("FIELD_PASSES", u(FIELD_PASSES)),
        ("FIELD_SLIP_SINKAGE", u(FIELD_SLIP_SINKAGE)),
        ("FIELD_SOIL", u(rutgrid::render::FIELD_SOIL)),
        ("MAX_SOILS", rutgrid::soil::MAX_SOILS as f64),
        ("MAX_LAYERS", rutgrid::soil::MAX_LAYERS as f64),
        ("SOIL_SHIFT", u(rutgrid::grid::SOIL_SHIFT)),
        ("SOIL_ID_MASK", u(rutgrid::grid::SOIL_ID_MASK)),
        ("PASS_MASK", u(PASS_MASK)),
        ("F_IN_CONTACT", u(F_IN_CONTACT)),
        ("F_SHEARED_PREV", u(F_SHEARED_PREV)),
        ("F_BOGGED", u(F_BOGGED)),
        ("MIN_NZ", rutgrid::cpu::soil::MIN_NZ as f64),
        ("BIG", rutgrid::cpu::soil::BIG as f64),
        (
            "PASSIVE_STRIP_CELLS",
            rutgrid::grid::PASSIVE_STRIP_CELLS as f64,
        ),
    ]
    .into_iter()
    .collect();
    for (name, v) in &wgsl {
        let r = rust
            .get(name.as_str())
            .unwrap_or_else(|| panic!("soil.wgsl constant {name} has no Rust twin in this table"));
        assert_eq!(v, r, "{name}: WGSL {v} vs Rust {r}");
    }
    for name in rust.keys() {
        assert!(
            wgsl.contains_key(*name),
            "Rust constant {name} is not in soil.wgsl"
        );
    }
    // The wrench slots are a permutation of 0..NCOMP.
    let mut slots: Vec<f64> = wgsl
        .iter()
        .filter(|(n, _)| n.starts_with("W_"))
        .map(|(_, v)| *v)
        .collect();
    slots.sort_by(f64::total_cmp);
    assert_eq!(slots, (0..NCOMP).map(|i| i as f64).collect::<Vec<_>>());
}

/// `fn NAME(` at the start of a line: the functions a WGSL file defines.
fn wgsl_functions(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("fn "))
        .map(|l| l.split('(').next().unwrap().trim().to_string())
        .collect()
}

#[test]
fn every_wgsl_function_has_a_cpu_twin_of_the_same_name() {
    let files = FRAGMENTS
        .iter()
        .map(|(n, body, twin)| (*n, *body, *twin))
        .chain(KERNELS.iter().map(|k| (k.name, k.body, k.twin)));
    let mut checked = 0;
    for (name, body, twin) in files {
        let rust = std::fs::read_to_string(root().join(twin))
            .unwrap_or_else(|e| panic!("{name}: twin file {twin}: {e}"));
        for f in wgsl_functions(body) {
            assert!(
                rust.contains(&format!("pub fn {f}(")) || rust.contains(&format!("pub fn {f}<")),
                "{name}.wgsl: fn {f} has no `pub fn {f}` twin in {twin}"
            );
            assert!(
                rust.contains(&format!("Twin of `{f}`"))
                    || rust.contains(&format!("Twin of the `{f}`")),
                "{twin}: the twin of {f} does not say so in its doc (\"Twin of `{f}`\")"
            );
            checked += 1;
        }
    }
    assert!(checked >= 15, "only {checked} functions found");
}

#[test]
fn entry_point_bindings_match_the_explicit_layouts() {
    for k in KERNELS {
        let (module, info) = validate(k.name, &compose(k));
        for (entry, layout) in k.entries {
            let (idx, _) = module
                .entry_points
                .iter()
                .enumerate()
                .find(|(_, e)| e.name == *entry)
                .unwrap();
            let ep = info.get_entry_point(idx);
            let mut used: Vec<Binding> = Vec::new();
            for (h, g) in module.global_variables.iter() {
                let Some(rb) = &g.binding else { continue };
                if ep[h].is_empty() {
                    continue;
                }
                assert_eq!(rb.group, 0, "{entry}: only group 0 is laid out");
                let slot = match g.space {
                    naga::AddressSpace::Uniform => Slot::Uniform,
                    naga::AddressSpace::Storage { access } => {
                        if access.contains(naga::StorageAccess::STORE) {
                            Slot::StorageReadWrite
                        } else {
                            Slot::StorageRead
                        }
                    }
                    // A sampled 2-D float texture is what Slot::Texture lays out.
                    naga::AddressSpace::Handle => {
                        let ty = &module.types[g.ty].inner;
                        assert!(
                            matches!(
                                ty,
                                naga::TypeInner::Image {
                                    dim: naga::ImageDimension::D2,
                                    arrayed: false,
                                    class: naga::ImageClass::Sampled {
                                        kind: naga::ScalarKind::Float,
                                        multi: false
                                    },
                                }
                            ),
                            "{entry}: binding {} is {ty:?}, not texture_2d<f32>",
                            rb.binding
                        );
                        Slot::Texture
                    }
                    ref s => panic!("{entry}: binding {} in {s:?}", rb.binding),
                };
                used.push(Binding {
                    binding: rb.binding,
                    name: Box::leak(g.name.clone().unwrap().into_boxed_str()),
                    slot,
                });
            }
            used.sort_by_key(|b| b.binding);
            let mut want = layout.to_vec();
            want.sort_by_key(|b| b.binding);
            assert_eq!(used, want, "{entry}: WGSL bindings vs gpu::bind layout");
        }
    }
    // A raster shader's entry points share one layout: together they use exactly it.
    for r in RASTERS {
        let (module, info) = validate(r.name, &shaders::compose_raster(r.name));
        let mut used: Vec<Binding> = Vec::new();
        for (idx, e) in module.entry_points.iter().enumerate() {
            assert!(
                r.entries.contains(&e.name.as_str()),
                "{}: unregistered entry {}",
                r.name,
                e.name
            );
            let ep = info.get_entry_point(idx);
            for (h, g) in module.global_variables.iter() {
                let Some(rb) = &g.binding else { continue };
                if ep[h].is_empty() || used.iter().any(|b| b.binding == rb.binding) {
                    continue;
                }
                let slot = match g.space {
                    naga::AddressSpace::Uniform => Slot::Uniform,
                    naga::AddressSpace::Storage { access }
                        if access.contains(naga::StorageAccess::STORE) =>
                    {
                        Slot::StorageReadWrite
                    }
                    naga::AddressSpace::Storage { .. } => Slot::StorageRead,
                    ref s => panic!("{}: binding {} in {s:?}", r.name, rb.binding),
                };
                used.push(Binding {
                    binding: rb.binding,
                    name: Box::leak(g.name.clone().unwrap().into_boxed_str()),
                    slot,
                });
            }
        }
        used.sort_by_key(|b| b.binding);
        let mut want = r.bindings.to_vec();
        want.sort_by_key(|b| b.binding);
        assert_eq!(used, want, "{}: WGSL bindings vs gpu::bind layout", r.name);
    }
}

/// Every pipeline `override` in the kernels is a switch the GPU path sets (and only those):
/// a switch the Rust side forgot would stay at its all-on default, one it sets that the
/// WGSL lacks would fail pipeline creation.
#[test]
fn override_switches_match_the_gpu_features() {
    use rutgrid::gpu::shaders::{compose, KERNELS};
    let mut in_wgsl = std::collections::BTreeSet::new();
    for k in KERNELS {
        let (module, _) = validate(k.name, &compose(k));
        for (_, o) in module.overrides.iter() {
            let name = o.name.clone().expect("overrides are named");
            assert!(
                matches!(
                    o.init.map(|e| &module.global_expressions[e]),
                    Some(naga::Expression::Literal(naga::Literal::Bool(_)))
                ),
                "override {name} in {}.wgsl is not a bool switch with a default",
                k.name
            );
            in_wgsl.insert(name);
        }
    }
    let set: std::collections::BTreeSet<String> = rutgrid::gpu::feature_switches()
        .into_iter()
        .map(String::from)
        .collect();
    assert_eq!(in_wgsl, set);
}
