//! Scene → [`Params`]: every default filled from [`defaults`], every model's required keys
//! checked, the soil turned into the kernels' record, every value range-checked
//! ([`super::validate`]), and the heightmap read once.

use std::path::Path;

use super::drive::{resolve_motor, resolve_path};
use super::validate::{self, Check};
use super::{
    Bulldozing, BulldozingEstimator, BulldozingFailure, PressureModel, ReloadLaw, Scene,
    SceneError, ShearModel, Side, SlipSinkage, SoilSpec, SurfaceKind, VehicleSpec,
};
use crate::error::Error;
use crate::grid::soil_map::SoilMap;
use crate::grid::{GridSpec, InitialSurface};
use crate::params::{
    defaults, ClockParams, EstimatorSoil, Params, PlateParams, RigParams, TrackParams,
    VehicleParams,
};
use crate::soil::{self, estimators, SoilGpu};

fn box_inertia(m: f32, b: [f32; 3]) -> [f32; 3] {
    let [x, y, z] = b;
    [
        m * (y * y + z * z) / 12.0,
        m * (x * x + z * z) / 12.0,
        m * (x * x + y * y) / 12.0,
    ]
}

impl Params {
    /// Read a scene file with `--set` overrides and resolve it.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, Error> {
        Self::from_scene(&super::load(path, sets)?)
    }

    /// Resolve a parsed scene: defaults, required keys, the heightmap, ranges.
    pub fn from_scene(s: &Scene) -> Result<Self, Error> {
        let path = &s.source;
        let c = Check { path };
        let t = &s.terrain;
        validate::check_grid_sizes(&c, t)?;
        let nx = (t.size_m[0] / t.cell_m).round().max(1.0) as u32;
        let ny = (t.size_m[1] / t.cell_m).round().max(1.0) as u32;
        let [x0, y0] = t
            .origin_m
            .unwrap_or([-0.5 * nx as f32 * t.cell_m, -0.5 * ny as f32 * t.cell_m]);
        let grid = GridSpec {
            nx,
            ny,
            cell_m: t.cell_m,
            x0,
            y0,
        };
        let (soil, estimators) = resolve_soil(&s.soil, &c, t.cell_m)?;
        let mut soils = vec![soil];
        for (k, extra) in s.soils.iter().enumerate() {
            if extra.preset.is_some() {
                return Err(schema(
                    &c,
                    &format!("soils[{k}].preset"),
                    "is not read here; give the soil's keys".into(),
                )
                .into());
            }
            let (mut g, _) =
                resolve_soil(extra, &c, t.cell_m).map_err(|e| rename_soil_key(e, k))?;
            // Soil flow is the scene's: [soil]'s settings hold for every soil.
            g.flow_fraction = soil.flow_fraction;
            g.tan_repose = soil.tan_repose;
            g.flow_band_m = soil.flow_band_m;
            g.flow_iterations = soil.flow_iterations;
            g.bulldozing = soil.bulldozing;
            soils.push(g);
        }
        if soils.len() > crate::soil::MAX_SOILS {
            return Err(schema(
                &c,
                "soils",
                format!(
                    "has {} entries; at most {}",
                    s.soils.len(),
                    crate::soil::MAX_SOILS - 1
                ),
            )
            .into());
        }
        let soil_map = resolve_soil_map(s, &c, &grid, soils.len())?;
        let vehicle = s
            .vehicle
            .as_ref()
            .map(|v| resolve_vehicle(v, &c))
            .transpose()?;
        let (sim, window_s) = s.clock_tables().map_err(|table| {
            let why = format!(
                "missing; a scene with a [vehicle], [plate] or [rig] needs a [{table}] table"
            );
            schema(&c, table, why)
        })?;
        let p = Params {
            name: s.scene.clone().unwrap_or_default(),
            source: s.source.clone(),
            grid,
            surface: InitialSurface::Flat { height: 0.0 },
            estimators,
            clock: ClockParams {
                dt_s: sim.dt_s.unwrap_or(defaults::DT_S),
                duration_s: sim.duration_s,
                settle_s: sim.settle_s,
                start: sim.start,
                output_every_s: s.output.every_s.unwrap_or(defaults::OUTPUT_EVERY_S),
            },
            report_window_s: window_s,
            vehicle,
            plate: s.plate.as_ref().map(|p| PlateParams {
                length_m: p.length_m,
                width_m: p.width_m,
                rate_mps: p.rate_mps.unwrap_or(defaults::PLATE_RATE_MPS),
                targets_pa: p.targets_pa.clone(),
                yaw_deg: p.yaw_deg,
                center_m: p.center_m,
            }),
            soils,
            soil_map,
            rig: s.rig.as_ref().map(|r| RigParams {
                length_m: r.length_m,
                width_m: r.width_m,
                load_n: r.load_n,
                belt_speed_mps: r.belt_speed_mps.unwrap_or(defaults::RIG_BELT_SPEED_MPS),
                grouser_h_m: r.grouser_h_m,
                side_shear: r.side_shear,
                wheel_radius_m: r.wheel_radius_m,
                pitch_free: r.pitch_free.unwrap_or(defaults::RIG_PITCH_FREE),
                settle_lengths: r.settle_lengths.unwrap_or(defaults::RIG_SETTLE_LENGTHS),
                measure_lengths: r.measure_lengths.unwrap_or(defaults::RIG_MEASURE_LENGTHS),
                from_track: None,
                belt: None,
            }),
            provenance: crate::params::Provenance {
                overrides: s.overrides.clone(),
                soil_preset: s.soil.preset.clone(),
                resolved_toml: s.resolved.clone(),
            },
            warnings: Vec::new(),
        };
        validate::check(&p, s)?;
        let mut warnings = super::units::check(&p, s, &c)?;
        warnings.extend(super::flat_ends::warnings(&p));
        warnings.extend(super::drive::mission_duration_warning(&p));
        // The heightmap is read last, once, after every value is known to be sane.
        let surface = match t.surface {
            SurfaceKind::Flat => InitialSurface::Flat { height: t.height_m },
            SurfaceKind::Plane => InitialSurface::Plane {
                height: t.height_m,
                tan_x: t.slope_x_deg.to_radians().tan(),
                tan_y: t.slope_y_deg.to_radians().tan(),
            },
            SurfaceKind::Heightmap => {
                let rel = t.heightmap.clone().unwrap_or_default();
                let file = s.source.parent().map(|d| d.join(&rel)).unwrap_or(rel);
                InitialSurface::heightmap(
                    &file,
                    t.heightmap_scale_m.unwrap_or(defaults::HEIGHTMAP_SCALE_M),
                    t.height_m,
                )?
            }
        };
        // The window the run reports over, once checked: clipped to the run's duration.
        let [w0, w1] = p.report_window_s;
        let report_window_s = [w0, w1.min(p.clock.duration_s)];
        Ok(Params {
            surface,
            report_window_s,
            warnings,
            ..p
        })
    }
}

fn resolve_vehicle(v: &VehicleSpec, c: &Check) -> Result<VehicleParams, SceneError> {
    let n = v.tracks.len() as f32;
    let g = v.gravity_mps2.unwrap_or(defaults::GRAVITY_MPS2);
    let tracks = v
        .tracks
        .iter()
        .map(|t| TrackParams {
            name: t.name.clone(),
            mount_m: t.mount_m,
            hinge_height_m: t
                .hinge_height_m
                .unwrap_or(0.5 * (t.sprocket_radius_m + t.idler_radius_m)),
            length_m: t.length_m,
            width_m: t.width_m,
            grouser_h_m: t.grouser_h_m,
            grouser_t_m: t.grouser_t_m,
            sprocket_radius_m: t.sprocket_radius_m,
            idler_radius_m: t.idler_radius_m,
            trapezoid_end_m: t.trapezoid_end_m,
            trapezoid_rise_m: t.trapezoid_rise_m,
            sprocket: t.sprocket,
            plate_pitch_m: t.plate_pitch_m,
            plate_count: t.plate_count,
            hinge: t.hinge,
            limit_deg: t.limit_deg.unwrap_or(defaults::LIMIT_DEG),
            stop_stiffness_nm_rad: t
                .stop_stiffness_nm_rad
                .unwrap_or(defaults::STOP_STIFFNESS_NM_RAD),
            stop_damping_nms_rad: t
                .stop_damping_nms_rad
                .unwrap_or(defaults::STOP_DAMPING_NMS_RAD),
            hinge_damping_nms_rad: t
                .hinge_damping_nms_rad
                .unwrap_or(defaults::HINGE_DAMPING_NMS_RAD),
            pitch_inertia_kgm2: t.pitch_inertia_kgm2.unwrap_or_else(|| {
                let span = t.length_m + t.sprocket_radius_m + t.idler_radius_m;
                v.mass_kg / n * span * span / 12.0
            }),
            side_shear: t.side_shear,
            side: t.side.unwrap_or(if t.mount_m[1] >= 0.0 {
                Side::Left
            } else {
                Side::Right
            }),
        })
        .collect();
    let drive = v.drive.as_ref();
    match (drive, &v.path) {
        (None, None) => {
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: "vehicle.drive".into(),
                reason: "missing; a vehicle needs drive schedules or a [vehicle.path]".into(),
            })
        }
        (Some(_), Some(_)) => return Err(SceneError::Schema {
            path: c.path.to_path_buf(),
            key: "vehicle.drive".into(),
            reason:
                "and vehicle.path both given; the path's driver sets the sprocket speeds, give one"
                    .into(),
        }),
        _ => {}
    }
    let path = v.path.as_ref().map(|p| resolve_path(p, v, c)).transpose()?;
    let motor = v.motor.as_ref().map(|m| resolve_motor(m, v));
    let track_system = super::drive::resolve_track_system(v, c)?;
    let inertia_kgm2 = match (v.inertia_kgm2, v.inertia_box_m) {
        (Some(i), _) => i,
        (None, Some(b)) => box_inertia(v.mass_kg, b),
        // Checked by validate::check (names the key); a unit box keeps this total.
        (None, None) => box_inertia(v.mass_kg, [1.0; 3]),
    };
    Ok(VehicleParams {
        footprint: v.footprint,
        grousers: v.grousers,
        mass_kg: v.mass_kg,
        inertia_kgm2,
        gravity_mps2: g,
        weight_n: v
            .weight_n
            .unwrap_or(v.mass_kg * g - v.buoyancy_volume_m3 * v.water_density_kg_m3 * g),
        weight_given: v.weight_n.is_some(),
        buoyancy_volume_m3: v.buoyancy_volume_m3,
        buoyancy_center_m: v.buoyancy_center_m,
        water_density_kg_m3: v.water_density_kg_m3,
        frontal_area_m2: v.frontal_area_m2,
        drag_cd: v.drag_cd,
        current_mps: v.current_mps,
        internal_resistance: v.internal_resistance,
        ci: v.ci.unwrap_or(defaults::CI),
        v0_mps: v.v0_mps.unwrap_or(defaults::V0_MPS),
        velocity_coefficient: v.velocity_coefficient,
        cg_height_m: v.cg_height_m,
        start_m: v.start_m,
        start_yaw_deg: v.start_yaw_deg,
        tracks,
        drive_left: drive.map(|d| d.left.clone()).unwrap_or_default(),
        drive_right: drive
            .map(|d| d.right.clone().unwrap_or_else(|| d.left.clone()))
            .unwrap_or_default(),
        loads: v.loads.clone(),
        path,
        motor,
        track_system,
    })
}

fn schema(c: &Check, key: &str, reason: String) -> SceneError {
    SceneError::Schema {
        path: c.path.to_path_buf(),
        key: key.into(),
        reason,
    }
}

/// A `[[soils]]` entry's errors name it: `soil.kc` → `soils[k].kc`.
fn rename_soil_key(e: SceneError, k: usize) -> SceneError {
    let fix = |key: String| match key.strip_prefix("soil.") {
        Some(rest) => format!("soils[{k}].{rest}"),
        None if key == "soil" => format!("soils[{k}]"),
        None => key,
    };
    match e {
        SceneError::Schema { path, key, reason } => SceneError::Schema {
            path,
            key: fix(key),
            reason,
        },
        SceneError::Range {
            path,
            key,
            value,
            range,
        } => SceneError::Range {
            path,
            key: fix(key),
            value,
            range,
        },
        other => other,
    }
}

/// `[soil_map]`: the image read (8-bit, values < the number of soils) or the polygons drawn.
fn resolve_soil_map(
    s: &Scene,
    c: &Check,
    grid: &GridSpec,
    n_soils: usize,
) -> Result<Option<SoilMap>, Error> {
    let Some(m) = &s.soil_map else {
        if n_soils > 1 {
            return Err(schema(c, "soil_map", "missing; required with [[soils]]".into()).into());
        }
        return Ok(None);
    };
    let map = match (&m.image, m.polygons.is_empty()) {
        (Some(rel), true) => {
            let file = s
                .source
                .parent()
                .map(|d| d.join(rel))
                .unwrap_or(rel.clone());
            // The header first: its colour type and size are checked, the size against the
            // memory budget, before a pixel is decoded.
            let bad = |e: String| schema(c, "soil_map.image", format!("{}: {e}", file.display()));
            let mut reader = image::ImageReader::open(&file)
                .map_err(|e| bad(e.to_string()))?
                .with_guessed_format()
                .map_err(|e| bad(e.to_string()))?;
            reader.no_limits();
            let decoder = reader.into_decoder().map_err(|e| bad(e.to_string()))?;
            let (w, h) = image::ImageDecoder::dimensions(&decoder);
            let color = image::ImageDecoder::color_type(&decoder);
            if color != image::ColorType::L8 {
                return Err(bad(format!(
                    "an 8-bit grayscale PNG is needed (this one is {color:?})"
                ))
                .into());
            }
            // The decoded pixels and the map's copy of them, a byte each.
            crate::budget::check(
                &format!("soil_map.image of {w} × {h} px"),
                w as f64 * h as f64 * 2.0,
            )
            .map_err(|e| bad(e.to_string()))?;
            let img = image::DynamicImage::from_decoder(decoder).map_err(|e| bad(e.to_string()))?;
            let g = img.to_luma8();
            SoilMap {
                width: g.width(),
                height: g.height(),
                ids: g.into_raw(),
                origin_m: [grid.x0, grid.y0],
                size_m: [grid.nx as f32 * grid.cell_m, grid.ny as f32 * grid.cell_m],
            }
        }
        (None, false) => {
            let mut polys = Vec::new();
            for (k, p) in m.polygons.iter().enumerate() {
                if p.soil == 0 || p.soil as usize >= n_soils {
                    return Err(SceneError::Range {
                        path: c.path.to_path_buf(),
                        key: format!("soil_map.polygons[{k}].soil"),
                        value: p.soil.to_string(),
                        range: format!("1 … {} (the [[soils]] entries)", n_soils - 1),
                    }
                    .into());
                }
                if p.points.len() < 3 || p.points.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(schema(
                        c,
                        &format!("soil_map.polygons[{k}].points"),
                        "needs at least 3 finite corners".into(),
                    )
                    .into());
                }
                polys.push((p.soil as u8, p.points.clone()));
            }
            SoilMap::from_polygons(grid, &polys)
        }
        _ => {
            return Err(schema(
                c,
                "soil_map",
                "needs exactly one of image and polygons".into(),
            )
            .into())
        }
    };
    if let Some(&v) = map.ids_used().iter().find(|&&v| v as usize >= n_soils) {
        return Err(schema(
            c,
            "soil_map.image",
            format!(
                "has pixel value {v}; the scene has {n_soils} soils (0 … {})",
                n_soils - 1
            ),
        )
        .into());
    }
    Ok(Some(map))
}

/// The kernels' soil record and the estimators' inputs from `[soil]`, with the keys each
/// model requires.
fn resolve_soil(
    s: &SoilSpec,
    c: &Check,
    cell_m: f32,
) -> Result<(SoilGpu, EstimatorSoil), SceneError> {
    let sh = &s.shear;
    let mut g = SoilGpu {
        rs: s.rs.unwrap_or(defaults::RS),
        c: s.c_pa,
        mat_thickness_m: s.mat_thickness_m.unwrap_or(defaults::MAT_THICKNESS_M),
        residual_on_sheared: sh
            .residual_on_sheared
            .unwrap_or(defaults::RESIDUAL_ON_SHEARED) as u32,
        sheared_after_m: sh.sheared_after_m.unwrap_or(defaults::SHEARED_AFTER_M),
        k_jh: sh.k_m.unwrap_or(defaults::K_JH_M),
        ..Default::default()
    };
    g.tan_phi = s.phi_deg.to_radians().tan();
    let phir = match (s.phi_r_deg, s.ip_percent) {
        (Some(v), _) => v,
        (None, Some(ip)) => {
            validate::check_phi_r_source(c, ip)?;
            soil::closed_form::phi_r_from_ip_deg(ip as f64) as f32
        }
        (None, None) => s.phi_deg,
    };
    g.tan_phir = phir.to_radians().tan();
    match s.pressure_model {
        PressureModel::Bekker => {
            let why = "when soil.pressure_model = \"bekker\"";
            g.pressure_model = soil::PRESSURE_BEKKER;
            g.kc = c.required("soil.kc", s.kc, why)?;
            g.kphi = c.required("soil.kphi", s.kphi, why)?;
            g.n = c.required("soil.n", s.n, why)?;
        }
        PressureModel::Peat => {
            let why = "when soil.pressure_model = \"peat\"";
            g.pressure_model = soil::PRESSURE_PEAT;
            g.kp = c.required("soil.kp", s.kp, why)?;
            g.mm = c.required("soil.mm", s.mm, why)?;
            // The mat law is linear plus quadratic in z; n only enters the rutted reload.
            g.n = 1.0;
        }
    }
    if s.reload_law == ReloadLaw::Rutted {
        let why = "when soil.reload_law = \"rutted\"";
        g.reload_law = soil::RELOAD_RUTTED;
        g.kcr = c.required("soil.kcr", s.kcr, why)?;
        g.kphir = c.required("soil.kphir", s.kphir, why)?;
    }
    match sh.model {
        ShearModel::Jh => g.shear_model = soil::SHEAR_JH,
        ShearModel::Wong => {
            g.shear_model = soil::SHEAR_WONG;
            g.kr = sh.kr.unwrap_or(defaults::WONG_KR);
            g.kw = sh.kw_m.unwrap_or(defaults::WONG_KW_M);
        }
        ShearModel::Ssp => {
            let why = "when soil.shear.model = \"ssp\"";
            g.shear_model = soil::SHEAR_SSP;
            g.k_omega = c.required("soil.shear.k_omega_m", sh.k_omega_m, why)?;
            g.cpm = c.required("soil.shear.cpm", sh.cpm, why)?;
            g.cpr = c.required("soil.shear.cpr", sh.cpr, why)?;
            g.kpm = c.required("soil.shear.kpm", sh.kpm, why)?;
            g.kpr = c.required("soil.shear.kpr", sh.kpr, why)?;
            g.ssp_res_ratio = c.required("soil.shear.tau_res_ratio", sh.tau_res_ratio, why)?;
        }
    }
    g.slip_sinkage = match s.slip_sinkage {
        SlipSinkage::None => soil::SLIP_NONE,
        SlipSinkage::Reece => soil::SLIP_REECE,
        SlipSinkage::Baek => soil::SLIP_BAEK,
    };
    let phi = (s.phi_deg as f64).to_radians();
    let phi_r = (g.tan_phir as f64).atan();
    let (nc0, ng0) = estimators::bearing_factors(phi);
    let (ncr0, ngr0) = estimators::bearing_factors(phi_r);
    let rs_n = (g.rs as f64).powf(g.n as f64);
    let est = EstimatorSoil {
        bekker: s.pressure_model == PressureModel::Bekker,
        gamma_n_m3: s.gamma_n_m3 as f64,
        phi,
        phi_r,
        nc: s.nc.map_or(nc0, f64::from),
        ngamma: s.ngamma.map_or(ng0, f64::from),
        ncr: s.ncr.map_or(ncr0, f64::from),
        ngammar: s.ngammar.map_or(ngr0, f64::from),
        kcr: s.kcr.map_or(g.kc as f64 / rs_n, f64::from),
        kphir: s.kphir.map_or(g.kphi as f64 / rs_n, f64::from),
        wong_bulldozing: s.bulldozing_estimator == BulldozingEstimator::Wong,
        segments: s.estimator_segments,
    };
    // The grid's passive earth pressure (docs/physics.md, Bulldozing): 0.67·c·Kc and γs·Kγ for virgin soil
    // and for soil loaded in an earlier pass (φr, Ncr, Nγr, cohesion kept, as Xia's Rb,r).
    g.bulldozing = match s.bulldozing {
        Bulldozing::None => soil::BULLDOZING_NONE,
        Bulldozing::Passive => soil::BULLDOZING_PASSIVE,
    };
    let gamma = s.gamma_n_m3 as f64;
    let coefficients = |phi: f64, nc: f64, ng: f64| -> (f64, f64, f64) {
        match s.bulldozing_failure {
            BulldozingFailure::General => {
                let (kc, kg) = estimators::passive_coefficients(phi, nc, ng);
                (s.c_pa as f64, kc, kg)
            }
            BulldozingFailure::Local => {
                let phi_l = (2.0 / 3.0 * phi.tan()).atan();
                let (ncl, ngl) = estimators::bearing_factors(phi_l);
                let (kc, kg) = estimators::passive_coefficients(phi_l, ncl, ngl);
                (2.0 / 3.0 * s.c_pa as f64, kc, kg)
            }
        }
    };
    let (cv, kc, kg) = coefficients(phi, est.nc, est.ngamma);
    g.passive_c = (0.67 * cv * kc) as f32;
    g.passive_g = (gamma * kg) as f32;
    let (cr, kcr, kgr) = coefficients(phi_r, est.ncr, est.ngammar);
    g.passive_cr = (0.67 * cr * kcr) as f32;
    g.passive_gr = (gamma * kgr) as f32;
    g.flow_fraction = s.flow_fraction;
    g.tan_repose = s
        .repose_deg
        .unwrap_or(defaults::REPOSE_DEG)
        .to_radians()
        .tan();
    g.flow_band_m = s.flow_band_m.unwrap_or(defaults::FLOW_BAND_CELLS * cell_m);
    g.flow_iterations = s.flow_iterations.unwrap_or(defaults::FLOW_ITERATIONS);
    g.c_per_m = s.c_gradient_pa_m;
    if s.layers.len() > soil::MAX_LAYERS {
        return Err(schema(
            c,
            "soil.layers",
            format!(
                "has {} layers; at most {}",
                s.layers.len(),
                soil::MAX_LAYERS
            ),
        ));
    }
    if !s.layers.is_empty() && g.pressure_model != soil::PRESSURE_BEKKER {
        return Err(schema(
            c,
            "soil.layers",
            "need soil.pressure_model = \"bekker\"".into(),
        ));
    }
    let mut above = soil::LayerGpu {
        top_m: 0.0,
        kc: g.kc,
        kphi: g.kphi,
        n: g.n,
        c: g.c,
        tan_phi: g.tan_phi,
        k_m: match g.shear_model {
            soil::SHEAR_WONG => g.kw,
            soil::SHEAR_SSP => g.k_omega,
            _ => g.k_jh,
        },
        c_per_m: g.c_per_m,
    };
    for (k, l) in s.layers.iter().enumerate() {
        // c at the layer's top, if not given: the layer above's, grown to here.
        let c_top = above.c + above.c_per_m * (l.top_m - above.top_m);
        let layer = soil::LayerGpu {
            top_m: l.top_m,
            kc: l.kc.unwrap_or(above.kc),
            kphi: l.kphi.unwrap_or(above.kphi),
            n: l.n.unwrap_or(above.n),
            c: l.c_pa.unwrap_or(c_top),
            tan_phi: l
                .phi_deg
                .map(|d| d.to_radians().tan())
                .unwrap_or(above.tan_phi),
            k_m: l.k_m.unwrap_or(above.k_m),
            c_per_m: l.c_gradient_pa_m.unwrap_or(above.c_per_m),
        };
        validate::check_layer(c, k, above.top_m, &layer)?;
        g.layers[k] = layer;
        above = layer;
    }
    g.n_layers = s.layers.len() as u32;
    validate::check_soil(c, &g, s)?;
    // The shear state's elastic branch, once the laws of every layer are known.
    let lim = soil::shear_state::elastic_limit_m(&g);
    g.elastic_m = sh
        .elastic_m
        .unwrap_or(soil::shear_state::ELASTIC_SHARE * lim);
    g.damping_s = sh.damping_s.unwrap_or(soil::shear_state::DAMPING_S);
    validate::check_shear_state(c, &g, lim)?;
    // Last, the gate every soil record passes, a saved state's too: whatever the keys'
    // checks above let through that the kernels cannot run (a value finite in f64 but not
    // in f32, a derived one out of range) is refused here.
    g.check_record()
        .map_err(|e| schema(c, "soil", format!("the resolved soil record: {e}")))?;
    Ok((g, est))
}
