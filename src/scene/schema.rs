//! The scene schema. Units are in the key names' suffixes; defaults are in `scenes/README.md`
//! and in the `default_*` functions here.

use std::path::PathBuf;

use serde::Deserialize;

fn default_rs() -> f32 {
    0.1
}
fn default_dt() -> f32 {
    1e-3
}
fn default_k() -> f32 {
    0.025
}
fn default_sheared_after() -> f32 {
    0.001
}
fn default_true() -> bool {
    true
}

/// A whole scene file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Scene name for reports (default: the file stem).
    #[serde(default)]
    pub scene: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// The ground grid.
    pub terrain: Terrain,
    /// Soil parameters.
    pub soil: SoilSpec,
    /// Time stepping.
    pub sim: Sim,
    /// Summary window.
    pub report: Report,
    /// Virtual bevameter (for `rutgrid plate`).
    #[serde(default)]
    pub plate: Option<PlateSpec>,
    /// Single-track thrust–slip rig (for `rutgrid drawbar`).
    #[serde(default)]
    pub rig: Option<RigSpec>,
    /// The file the scene came from (set by the loader).
    #[serde(skip)]
    pub source: PathBuf,
}

/// Original surface shape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceKind {
    /// Flat at `height_m`.
    #[default]
    Flat,
    /// Inclined plane through `height_m` at the origin with `slope_x_deg`, `slope_y_deg`.
    Plane,
    /// 16-bit grayscale PNG `heightmap`, scaled by `heightmap_scale_m`.
    Heightmap,
}

/// `[terrain]`: the grid.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Terrain {
    /// Cell spacing h [m].
    pub cell_m: f32,
    /// Extent [x, y] [m].
    pub size_m: [f32; 2],
    /// World position of the grid's lower-left corner [x, y] [m] (default: centred on the origin).
    #[serde(default)]
    pub origin_m: Option<[f32; 2]>,
    /// Surface shape (default "flat").
    #[serde(default)]
    pub surface: SurfaceKind,
    /// Surface height at the origin [m] (default 0).
    #[serde(default)]
    pub height_m: f32,
    /// Plane slope along x [deg] (default 0; > 0 rises toward +x).
    #[serde(default)]
    pub slope_x_deg: f32,
    /// Plane slope along y [deg] (default 0).
    #[serde(default)]
    pub slope_y_deg: f32,
    /// Heightmap PNG, relative to the scene file.
    #[serde(default)]
    pub heightmap: Option<PathBuf>,
    /// Height of pixel value 65535 above `height_m` [m] (default 1).
    #[serde(default)]
    pub heightmap_scale_m: Option<f32>,
}

/// Virgin pressure–sinkage law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PressureModel {
    /// Bekker p = (kc/b + kφ)·zⁿ.
    #[default]
    Bekker,
    /// Wong's peat surface mat p = kp·z + (4·mm/D_h)·z².
    Peat,
}

/// Reload law for cells loaded in an earlier pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReloadLaw {
    /// p = p1 − k·(z1 − z), k = p1/(z1·rs).
    #[default]
    Linear,
    /// Bekker with kcr, kφr from the rebounded surface, capped at p1, virgin beyond z1.
    Rutted,
}

/// Shear stress–displacement model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShearModel {
    /// Janosi–Hanamoto.
    #[default]
    Jh,
    /// Wong's hump.
    Wong,
    /// SSP (Wang et al.).
    Ssp,
}

/// Slip-sinkage law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlipSinkage {
    /// None.
    #[default]
    None,
    /// Reece h_g·i/(1 − i).
    Reece,
    /// Baek's Weibull law on j.
    Baek,
}

/// `[soil]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilSpec {
    /// Virgin law (default "bekker").
    #[serde(default)]
    pub pressure_model: PressureModel,
    /// Bekker kc [N/m^(n+1)] (required for "bekker").
    #[serde(default)]
    pub kc: Option<f32>,
    /// Bekker kφ [N/m^(n+2)] (required for "bekker").
    #[serde(default)]
    pub kphi: Option<f32>,
    /// Bekker n [-] (required for "bekker").
    #[serde(default)]
    pub n: Option<f32>,
    /// Sinkage ratio rs [-] (default 0.1).
    #[serde(default = "default_rs")]
    pub rs: f32,
    /// Reload law (default "linear").
    #[serde(default)]
    pub reload_law: ReloadLaw,
    /// Rutted kc [N/m^(n+1)] (required for reload_law = "rutted").
    #[serde(default)]
    pub kcr: Option<f32>,
    /// Rutted kφ [N/m^(n+2)] (required for reload_law = "rutted").
    #[serde(default)]
    pub kphir: Option<f32>,
    /// Peat: underlying-peat stiffness kp [N/m³] (required for "peat").
    #[serde(default)]
    pub kp: Option<f32>,
    /// Peat: surface-mat stiffness mm [N/m³] (required for "peat").
    #[serde(default)]
    pub mm: Option<f32>,
    /// Peat: surface-mat thickness [m]; deeper is "bogged" (default: never).
    #[serde(default)]
    pub mat_thickness_m: Option<f32>,
    /// Cohesion c [Pa] (default 0).
    #[serde(default)]
    pub c_pa: f32,
    /// Internal friction angle φ [deg] (default 0).
    #[serde(default)]
    pub phi_deg: f32,
    /// Residual friction angle φr [deg] for sheared cells (default: from `ip_percent`, else φ).
    #[serde(default)]
    pub phi_r_deg: Option<f32>,
    /// Plasticity index Ip [%], used to estimate φr = 1988·Ip^(−1.36) when φr is not given.
    #[serde(default)]
    pub ip_percent: Option<f32>,
    /// Soil unit weight γs [N/m³] (estimators; default 0).
    #[serde(default)]
    pub gamma_n_m3: f32,
    /// Bearing-capacity factor Nc for the bulldozing estimator (default: from φ, Prandtl).
    #[serde(default)]
    pub nc: Option<f32>,
    /// Bearing-capacity factor Nγ for the bulldozing estimator (default: from φ, Vesić).
    #[serde(default)]
    pub ngamma: Option<f32>,
    /// Nc of rutted soil (default: from φr).
    #[serde(default)]
    pub ncr: Option<f32>,
    /// Nγ of rutted soil (default: from φr).
    #[serde(default)]
    pub ngammar: Option<f32>,
    /// Shear model parameters.
    #[serde(default)]
    pub shear: ShearSpec,
    /// Slip sinkage (default "none").
    #[serde(default)]
    pub slip_sinkage: SlipSinkage,
}

/// `[soil.shear]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearSpec {
    /// Model (default "jh").
    #[serde(default)]
    pub model: ShearModel,
    /// J-H (and residual) shear deformation modulus K [m] (default 0.025).
    #[serde(default = "default_k")]
    pub k_m: f32,
    /// Wong: Kr = τres/τmax [-] (default 0.42).
    #[serde(default)]
    pub kr: Option<f32>,
    /// Wong: Kw [m], the displacement where τ = τmax (default 0.037).
    #[serde(default)]
    pub kw_m: Option<f32>,
    /// SSP: Kω [m] (required for "ssp").
    #[serde(default)]
    pub k_omega_m: Option<f32>,
    /// SSP cpm (required for "ssp").
    #[serde(default)]
    pub cpm: Option<f32>,
    /// SSP cpr (required for "ssp").
    #[serde(default)]
    pub cpr: Option<f32>,
    /// SSP kpm (required for "ssp").
    #[serde(default)]
    pub kpm: Option<f32>,
    /// SSP kpr (required for "ssp").
    #[serde(default)]
    pub kpr: Option<f32>,
    /// SSP τres/τmax (required for "ssp").
    #[serde(default)]
    pub tau_res_ratio: Option<f32>,
    /// Cells sheared in an earlier pass use the residual J-H law (default true).
    #[serde(default = "default_true")]
    pub residual_on_sheared: bool,
    /// |j| [m] from which a cell counts as sheared for later passes (default 0.001).
    #[serde(default = "default_sheared_after")]
    pub sheared_after_m: f32,
}

impl Default for ShearSpec {
    fn default() -> Self {
        ShearSpec {
            model: ShearModel::Jh,
            k_m: default_k(),
            kr: None,
            kw_m: None,
            k_omega_m: None,
            cpm: None,
            cpr: None,
            kpm: None,
            kpr: None,
            tau_res_ratio: None,
            residual_on_sheared: true,
            sheared_after_m: default_sheared_after(),
        }
    }
}

/// `[sim]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sim {
    /// Time step [s] (default 0.001).
    #[serde(default = "default_dt")]
    pub dt_s: f32,
    /// Simulated time from t = 0 [s] (plate/drawbar: upper limit).
    pub duration_s: f32,
    /// Settle time before t = 0 [s] (default 0).
    #[serde(default)]
    pub settle_s: f32,
}

/// `[report]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Report {
    /// Summary window [t0, t1] [s].
    pub window_s: [f32; 2],
}

/// `[plate]`: virtual bevameter.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateSpec {
    /// Plate length along x [m].
    pub length_m: f32,
    /// Plate width along y [m].
    pub width_m: f32,
    /// Plate speed while loading or unloading [m/s] (default 0.02).
    #[serde(default)]
    pub rate_mps: Option<f32>,
    /// Successive target pressures [Pa]; each is approached from the previous state
    /// (down when higher, up when lower) and hit exactly. 0 = fully unloaded.
    pub targets_pa: Vec<f32>,
    /// Plate yaw [deg] (default 0).
    #[serde(default)]
    pub yaw_deg: f32,
    /// Plate centre [x, y] [m] (default [0, 0]).
    #[serde(default)]
    pub center_m: [f32; 2],
}

/// `[rig]`: one rigid track at fixed slip over fresh soil (`rutgrid drawbar`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// Contact length L [m].
    pub length_m: f32,
    /// Track width b [m].
    pub width_m: f32,
    /// Vertical load W [N].
    pub load_n: f32,
    /// Belt speed [m/s] (default 0.5).
    #[serde(default)]
    pub belt_speed_mps: Option<f32>,
    /// Grouser height [m] (default 0).
    #[serde(default)]
    pub grouser_h_m: f32,
    /// Shear over the bottom plus both grouser side faces (b + 2·h_g) (default false).
    #[serde(default)]
    pub side_shear: bool,
    /// Front/rear wheel radius [m] (default 0: flat plate with vertical ends).
    #[serde(default)]
    pub wheel_radius_m: f32,
    /// The track trims freely in pitch, carrying the load at its centre (default true);
    /// false holds it level.
    #[serde(default = "default_true")]
    pub pitch_free: bool,
    /// Travel before measuring, in track lengths (default 1.5).
    #[serde(default)]
    pub settle_lengths: Option<f32>,
    /// Travel over which the steady state is averaged, in track lengths (default 1).
    #[serde(default)]
    pub measure_lengths: Option<f32>,
}
