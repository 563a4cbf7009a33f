//! `rutgrid validate`: the grid's physics against closed forms and the sources' numbers, one
//! row per check (quantity, reference with its SPEC section, rutgrid's value, error,
//! tolerance, pass/fail), written as `validation.md`.
//!
//! Every check runs the library as a user would: a shipped scene (embedded, so the binary
//! validates anywhere) with `--set`-style overrides, through [`Simulation`] on the kernels
//! the caller supplies. `quick` uses coarser grids and fewer slips (for CI); the full run is
//! what `docs/validation.md` records.

use std::path::Path;

mod baek;
mod bulldozing;

use crate::error::Error;
use crate::kernels::Kernels;
use crate::output::picture::Panel;
use crate::params::Params;
use crate::sim::{Body, Simulation};
use crate::soil::closed_form::{phi_r_from_ip_deg, static_sinkage};
use crate::soil::estimators;

const PLATE: (&str, &str) = (
    "scenes/xia2023_plate.toml",
    include_str!("../scenes/xia2023_plate.toml"),
);
const XIA: (&str, &str) = (
    "scenes/xia2023_four_track.toml",
    include_str!("../scenes/xia2023_four_track.toml"),
);
const LETE_PLATE: (&str, &str) = (
    "scenes/lete_sand_plate.toml",
    include_str!("../scenes/lete_sand_plate.toml"),
);
const LETE: (&str, &str) = (
    "scenes/lete_sand_track.toml",
    include_str!("../scenes/lete_sand_track.toml"),
);
const TWO_TRACK: (&str, &str) = (
    "scenes/janarthanan2024_two_track.toml",
    include_str!("../scenes/janarthanan2024_two_track.toml"),
);
const FOUR_TRACK: (&str, &str) = (
    "scenes/janarthanan2024_four_track.toml",
    include_str!("../scenes/janarthanan2024_four_track.toml"),
);
const TURNING: (&str, &str) = (
    "scenes/rahman_peat_carrier_turning.toml",
    include_str!("../scenes/rahman_peat_carrier_turning.toml"),
);

/// One row of the report.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    /// What is compared.
    pub quantity: String,
    /// The reference: closed form or source, with its SPEC section.
    pub reference: String,
    /// The reference value.
    pub expected: f64,
    /// rutgrid's value.
    pub value: f64,
    /// Unit of both.
    pub unit: &'static str,
    /// Allowed relative error.
    pub tolerance: f64,
    /// Why that tolerance.
    pub why: &'static str,
}

impl Row {
    /// |value − expected| / |expected|.
    pub fn error(&self) -> f64 {
        (self.value - self.expected).abs() / self.expected.abs().max(1e-300)
    }
    /// Whether the row is within its tolerance.
    pub fn pass(&self) -> bool {
        self.value.is_finite() && self.error() <= self.tolerance
    }
}

/// The whole report.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// The rows, in the order they ran.
    pub rows: Vec<Row>,
    /// The device that ran the kernels.
    pub adapter: String,
    /// Whether the quick (coarse) variant ran.
    pub quick: bool,
    /// The plots the checks used: (file name, panel).
    pub plots: Vec<(String, Panel)>,
}

impl Report {
    /// Whether every row passed.
    pub fn pass(&self) -> bool {
        self.rows.iter().all(Row::pass)
    }

    /// The report as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::from("# rutgrid validation\n\n");
        s += &format!(
            "`rutgrid validate{}` on {}. Each row: the quantity, its reference (closed form or \
             source, with the SPEC section), rutgrid's value, the relative error and the \
             allowed one (with the reason). {} of {} rows pass.\n\n",
            if self.quick { " --quick" } else { "" },
            self.adapter,
            self.rows.iter().filter(|r| r.pass()).count(),
            self.rows.len()
        );
        s += "| quantity | reference | expected | rutgrid | error | tolerance | result |\n";
        s += "|---|---|---|---|---|---|---|\n";
        for r in &self.rows {
            s += &format!(
                "| {} | {} | {} {} | {} {} | {:.2e} | {:.1e} ({}) | {} |\n",
                r.quantity,
                r.reference,
                sig(r.expected),
                r.unit,
                sig(r.value),
                r.unit,
                r.error(),
                r.tolerance,
                r.why,
                if r.pass() { "pass" } else { "**FAIL**" }
            );
        }
        if !self.plots.is_empty() {
            s += "\nPlots:\n\n";
            for (name, p) in &self.plots {
                s += &format!("- [{}]({name})\n", p.title);
            }
        }
        s
    }

    /// Write `validation.md` and the plots into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        for (name, p) in &self.plots {
            crate::output::picture::write_plot_png(
                &dir.join(name),
                1200,
                800,
                std::slice::from_ref(p),
            )?;
        }
        crate::output::write_atomic(&dir.join("validation.md"), self.markdown().as_bytes())
    }
}

fn sig(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.5e}")
    } else {
        format!("{v:.6}")
    }
}

fn scene(src: (&str, &str), sets: &[String]) -> Result<Params, Error> {
    let s = crate::scene::parse(src.1, Path::new(src.0), sets)?;
    Params::from_scene(&s)
}

fn sets(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The kernels each check runs on (a fresh set per simulation).
pub type KernelSource<'a> = &'a mut dyn FnMut() -> Result<Box<dyn Kernels>, Error>;

/// Run every check; `quick` on coarse grids.
pub fn run(quick: bool, kernels: KernelSource) -> Result<Report, Error> {
    let mut rep = Report {
        quick,
        ..Default::default()
    };
    let k = kernels()?;
    rep.adapter = k.describe().name;
    drop(k);
    let p = plate(
        PLATE,
        "Xia clay",
        ["0.02", "0.01"],
        quick,
        kernels,
        &mut rep.rows,
    )?;
    rep.plots.push(("plate_xia_clay.png".into(), p));
    let p = plate(
        LETE_PLATE,
        "LETE sand",
        ["0.01", "0.005"],
        quick,
        kernels,
        &mut rep.rows,
    )?;
    rep.plots.push(("plate_lete_sand.png".into(), p));
    peat_plate(quick, kernels, &mut rep.rows)?;
    vehicle(quick, kernels, &mut rep.rows)?;
    let p = thrust(quick, kernels, &mut rep.rows)?;
    rep.plots.push(("thrust_vs_slip.png".into(), p));
    passive_wall(quick, kernels, &mut rep.rows)?;
    bulldozing::passive_profile(quick, kernels, &mut rep.rows)?;
    flow_volume(quick, kernels, &mut rep.rows)?;
    bulldozing::bulldozing_drives(quick, kernels, &mut rep.rows)?;
    rut_estimators(quick, kernels, &mut rep.rows)?;
    let p = baek::baek(quick, kernels, &mut rep.rows)?;
    rep.plots.push(("baek_slip_sinkage.png".into(), p));
    two_vs_four(quick, kernels, &mut rep.rows)?;
    turn(quick, kernels, &mut rep.rows)?;
    rep.rows.push(Row {
        quantity: "residual friction angle φr from Ip = 88.2 % (Xia soil)".into(),
        reference: "Xia et al. 2023: φr = 4.46° (SPEC §4, φr = 1988·Ip^−1.36)".into(),
        expected: 4.46,
        value: phi_r_from_ip_deg(88.2),
        unit: "°",
        tolerance: 0.01,
        why: "Xia's fit φr = 1988·Ip^−1.36, its coefficients rounded, gives 4.49° for the 4.46° it lists",
    });
    Ok(rep)
}

/// A plate scene loaded, unloaded, reloaded and loaded on (targets p, 0, p, p2), on the
/// quick or full grid of `cells`.
fn plate(
    src: (&str, &str),
    soil: &str,
    cells: [&str; 2],
    quick: bool,
    kernels: KernelSource,
    rows: &mut Vec<Row>,
) -> Result<Panel, Error> {
    let cell = cells[!quick as usize];
    let mut s = sets(&[&format!("terrain.cell_m={cell}")]);
    if quick {
        // Coarse and fast; the bisection still hits each target exactly.
        s.push("plate.rate_mps=0.2".into());
    }
    let p = scene(src, &s)?;
    let (kc, kphi, n, rs) = (
        p.soil.kc as f64,
        p.soil.kphi as f64,
        p.soil.n as f64,
        p.soil.rs as f64,
    );
    let pl = p.plate.clone().expect("the plate scene has a plate");
    let b = pl.length_m.min(pl.width_m) as f64;
    let mut sim = Simulation::plate(p, kernels()?)?;
    let curve = sim.record()?;
    let Body::Plate(run) = sim.body() else {
        unreachable!("a plate simulation drives a plate")
    };
    let ph = &run.phases;
    let z_max = curve.iter().map(|r| r[1]).fold(0.0, f64::max);
    let panel = Panel {
        title: format!("{soil}: plate pressure vs sinkage ({cell} m grid) and Bekker's curve"),
        x_label: "sinkage [m]".into(),
        y_label: "pressure [Pa]".into(),
        series: vec![
            (
                "rutgrid: load, unload, reload".into(),
                curve.iter().map(|r| (r[1], r[2])).collect(),
            ),
            (
                "Bekker (kc/b + kphi) z^n".into(),
                (0..=100)
                    .map(|k| {
                        let z = z_max * k as f64 / 100.0;
                        (z, (kc / b + kphi) * z.powf(n))
                    })
                    .collect(),
            ),
        ],
        ..Default::default()
    };
    let z1 = ph[0].sinkage_m;
    let grid = "the grid's edge cells are weighted by coverage; measured ≤ 0.1 % at 2 cm";
    rows.push(Row {
        quantity: format!(
            "{soil}: plate sinkage at {:.2} kPa ({cell} m grid)",
            ph[0].target_pa / 1e3
        ),
        reference: "Bekker z = (p/(kc/b + kφ))^(1/n) (SPEC §3.1)".into(),
        expected: static_sinkage(kc, kphi, n, b, ph[0].target_pa),
        value: z1,
        unit: "m",
        tolerance: 0.01,
        why: grid,
    });
    rows.push(Row {
        quantity: format!("{soil}: plate unloaded, rebounded surface"),
        reference: "(1 − rs)·z1, linear unload/reload law (SPEC §3.3)".into(),
        expected: (1.0 - rs) * z1,
        value: ph[1].sinkage_m,
        unit: "m",
        tolerance: 1e-3,
        why: "bisection to the target within 1e-4 of the load",
    });
    rows.push(Row {
        quantity: format!("{soil}: plate reloaded to {:.2} kPa", ph[2].target_pa / 1e3),
        reference: "back to z1 at p1 (SPEC §3.3)".into(),
        expected: z1,
        value: ph[2].sinkage_m,
        unit: "m",
        tolerance: 1e-3,
        why: "bisection to the target within 1e-4 of the load",
    });
    rows.push(Row {
        quantity: format!(
            "{soil}: plate loaded on to {:.1} kPa",
            ph[3].target_pa / 1e3
        ),
        reference: "Bekker beyond z1: the virgin curve (SPEC §3.1, §3.3)".into(),
        expected: static_sinkage(kc, kphi, n, b, ph[3].target_pa),
        value: ph[3].sinkage_m,
        unit: "m",
        tolerance: 0.01,
        why: grid,
    });
    Ok(panel)
}

fn peat_plate(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    // Inputs chosen for a closed-form check (the stored Rahman source lost its peat table):
    // kp = 1.5e5 N/m³, mm = 3e4 N/m³ on the 1.41 × 0.55 m plate at 10 kPa.
    let (kp, mm, target) = (1.5e5, 3.0e4, 10_000.0);
    let p = scene(
        PLATE,
        &sets(&[
            if quick {
                "terrain.cell_m=0.02"
            } else {
                "terrain.cell_m=0.01"
            },
            "plate.rate_mps=0.2",
            "soil.pressure_model=peat",
            &format!("soil.kp={kp}"),
            &format!("soil.mm={mm}"),
            &format!("plate.targets_pa=[{target:.1}]"),
        ]),
    )?;
    let pl = p.plate.clone().expect("plate");
    let (l, b) = (pl.length_m as f64, pl.width_m as f64);
    let dh = 2.0 * l * b / (l + b);
    // p = kp·z + 4·mm·z²/D_h, solved for z.
    let a = 4.0 * mm / dh;
    let exact = (-kp + (kp * kp + 4.0 * a * target).sqrt()) / (2.0 * a);
    let mut sim = Simulation::plate(p, kernels()?)?;
    sim.record()?;
    let Body::Plate(run) = sim.body() else {
        unreachable!("a plate simulation drives a plate")
    };
    rows.push(Row {
        quantity: "peat plate sinkage at 10 kPa (kp 1.5e5, mm 3e4 N/m³)".into(),
        reference: "surface mat p = kp·z + 4·mm·z²/D_h, D_h = 2Lb/(L + b) (SPEC §3.2)".into(),
        expected: exact,
        value: run.phases[0].sinkage_m,
        unit: "m",
        tolerance: 0.01,
        why: "coverage-weighted edge cells",
    });
    Ok(())
}

fn vehicle(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let p = scene(
        XIA,
        &sets(&[
            if quick {
                "terrain.cell_m=0.04"
            } else {
                "terrain.cell_m=0.02"
            },
            "vehicle.footprint=flat",
            "vehicle.velocity_coefficient=false",
            "sim.dt_s=0.004",
            "sim.settle_s=3.0",
            "sim.duration_s=0.02",
            "report.window_s=[0.0, 0.02]",
        ]),
    )?;
    let v = p.vehicle.clone().expect("the Xia scene has a vehicle");
    let area: f64 = v
        .tracks
        .iter()
        .map(|t| t.length_m as f64 * t.width_m as f64)
        .sum();
    let (kc, kphi, n) = (p.soil.kc as f64, p.soil.kphi as f64, p.soil.n as f64);
    let b = v.tracks[0].width_m as f64;
    let pressure = v.weight_n as f64 / area;
    let mut sim = Simulation::vehicle(p.clone(), kernels()?)?;
    let rows_out = sim.record()?;
    let header = sim.header();
    let col = |name: &str| header.iter().position(|h| h == name);
    let row0 = rows_out
        .iter()
        .find(|r| r[0].abs() < 1e-9)
        .ok_or_else(|| Error::Argument("validate: the vehicle run has no row at t = 0".into()))?;
    let mut z = 0.0;
    let mut nz = 0.0;
    for t in &v.tracks {
        for end in ["sinkage_front_m", "sinkage_rear_m"] {
            if let Some(c) = col(&format!("{}.{end}", t.name)) {
                z += row0[c];
                nz += 1.0;
            }
        }
    }
    rows.push(Row {
        quantity: "Xia vehicle settled on flat footprints: mean sinkage".into(),
        reference: "Bekker at p = W/A (SPEC §3.1, §8: 28.7 cm)".into(),
        expected: static_sinkage(kc, kphi, n, b, pressure),
        value: z / nz,
        unit: "m",
        tolerance: 0.03,
        why: "settled by damped dynamics over 3 s; the hinges trim the tracks slightly",
    });
    // The compaction estimator on the grid's own sinkage, against §6 evaluated here.
    let t = &v.tracks[0];
    if let (Some(cz), Some(cr)) = (
        col(&format!("{}.sinkage_rear_m", t.name)),
        col(&format!("{}.R_compaction_N", t.name)),
    ) {
        let zr = row0[cz];
        let b = t.width_m as f64;
        let hand = b / (n + 1.0) * (kc / b + kphi) * zr.max(0.0).powf(n + 1.0);
        rows.push(Row {
            quantity: format!(
                "{}: compaction estimator on the grid's rear sinkage",
                t.name
            ),
            reference: "Rc = b/(n+1)·(kc/b + kφ)·z^(n+1) evaluated independently (SPEC §6)".into(),
            expected: hand,
            value: row0[cr],
            unit: "N",
            tolerance: 1e-3,
            why: "same inputs (Xia's velocity coefficient switched off for this check)",
        });
    }
    if let (Some(cz), Some(cb)) = (
        col(&format!("{}.sinkage_rear_m", t.name)),
        col(&format!("{}.R_bulldozing_N", t.name)),
    ) {
        let e = p.estimators;
        rows.push(Row {
            quantity: format!(
                "{}: bulldozing estimator on the grid's rear sinkage",
                t.name
            ),
            reference: "Rb = b·[0.67·c·zB·Kc + 0.5·zB²·γs·Kγ] evaluated independently (SPEC §6)"
                .into(),
            expected: estimators::bulldozing(
                b,
                p.soil.c as f64,
                e.phi,
                e.gamma_n_m3,
                e.nc,
                e.ngamma,
                row0[cz].max(0.0),
            ),
            value: row0[cb],
            unit: "N",
            tolerance: 1e-3,
            why: "same inputs (Xia's velocity coefficient switched off for this check)",
        });
    }
    Ok(())
}

fn thrust(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<Panel, Error> {
    let slips: Vec<f32> = if quick {
        vec![0.2]
    } else {
        vec![0.05, 0.2, 0.5]
    };
    let xia_soil = [
        "soil.kc=810.0",
        "soil.kphi=38800.0",
        "soil.n=0.48",
        "soil.c_pa=5000.0",
        "soil.phi_deg=6.0",
        "soil.phi_r_deg=4.46",
        "terrain.size_m=[5.4, 0.75]",
        "rig.length_m=1.41",
        "rig.width_m=0.55",
        "rig.load_n=17177.3",
        "soil.shear.k_m=0.025",
    ];
    let cell_lete = if quick {
        "terrain.cell_m=0.04"
    } else {
        "terrain.cell_m=0.02"
    };
    let cell_xia = if quick {
        "terrain.cell_m=0.0282"
    } else {
        "terrain.cell_m=0.0141"
    };
    let ssp = [
        "soil.shear.model=ssp",
        "soil.shear.k_omega_m=0.02",
        "soil.shear.cpm=0.5",
        "soil.shear.cpr=1.5",
        "soil.shear.kpm=3.16",
        "soil.shear.kpr=0.5",
        "soil.shear.tau_res_ratio=0.5",
    ];
    let with = |base: &[&str], extra: &[&str], cell: &str| {
        let mut v = sets(base);
        v.extend(sets(extra));
        v.push(cell.to_string());
        v
    };
    let cases: Vec<(&str, Vec<String>, u32)> = vec![
        ("J-H, LETE sand", with(&[], &[], cell_lete), 1),
        (
            "J-H, Xia clay",
            with(&xia_soil, &["soil.shear.model=jh"], cell_xia),
            1,
        ),
        (
            "Wong hump, Xia clay",
            with(
                &xia_soil,
                &[
                    "soil.shear.model=wong",
                    "soil.shear.kr=0.42",
                    "soil.shear.kw_m=0.037",
                ],
                cell_xia,
            ),
            1,
        ),
        ("SSP, LETE sand", with(&ssp, &[], cell_lete), 1),
        (
            "residual J-H, second pass, Xia clay",
            with(&xia_soil, &["soil.shear.model=wong"], cell_xia),
            2,
        ),
    ];
    let mut panel = Panel {
        title: "steady thrust vs slip: grid and the SPEC §4 closed forms".into(),
        x_label: "slip [-]".into(),
        y_label: "thrust [N]".into(),
        series: Vec::new(),
        ..Default::default()
    };
    for (label, s, passes) in cases {
        let p = scene(LETE, &s)?;
        let mut sim = Simulation::drawbar(p, kernels()?, slips.clone(), passes)?;
        let out = sim.record()?;
        let header = sim.header();
        let col = |n: &str| header.iter().position(|h| h == n).expect("drawbar column");
        let (ci, ct, cf) = (col("slip"), col("thrust_N"), col("thrust_closed_form_N"));
        panel.series.push((
            format!("{label}: grid"),
            out.iter().map(|r| (r[ci], r[ct])).collect(),
        ));
        panel.series.push((
            format!("{label}: closed form"),
            out.iter().map(|r| (r[ci], r[cf])).collect(),
        ));
        for r in &out {
            rows.push(Row {
                quantity: format!("steady thrust, {label}, slip {:.2}", r[ci]),
                reference: "SPEC §4 closed form, j = i·x integrated over the contact".into(),
                expected: r[cf],
                value: r[ct],
                unit: "N",
                tolerance: 0.02,
                why: "first order in h: +0.1 … +0.3 % at L/100",
            });
        }
    }
    Ok(panel)
}

/// docs/physics.md, Bulldozing: a flat, level rig with vertical ends, buried zB = 6 cm in Xia's clay, feels
/// the Rankine passive force on its leading face.
fn passive_wall(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let (kc, kphi, n, z_b, b) = (810.0f64, 38800.0f64, 0.48f64, 0.06f64, 0.4f64);
    let load = (kc / b + kphi) * z_b.powf(n) * b;
    let cell = if quick { "0.02" } else { "0.01" };
    let s = vec![
        "rig.length_m=1.0".to_string(),
        format!("rig.width_m={b}"),
        "rig.wheel_radius_m=0.0".into(),
        "rig.pitch_free=false".into(),
        "rig.settle_lengths=1.05".into(),
        "rig.measure_lengths=0.1".into(),
        "terrain.size_m=[2.5, 0.6]".into(),
        "soil.bulldozing=passive".into(),
        format!("terrain.cell_m={cell}"),
        format!("rig.load_n={load}"),
        format!("soil.kc={kc}"),
        format!("soil.kphi={kphi}"),
        format!("soil.n={n}"),
        "soil.c_pa=5000.0".into(),
        "soil.phi_deg=6.0".into(),
        "soil.gamma_n_m3=14157.0".into(),
        "soil.nc=7.77".into(),
        "soil.ngamma=0.65".into(),
    ];
    let p = scene(LETE, &s)?;
    let (e, c) = (p.estimators, p.soil.c as f64);
    let mut sim = Simulation::drawbar(p, kernels()?, vec![0.1], 1)?;
    let out = sim.record()?;
    let h = sim.header();
    let col = |name: &str| h.iter().position(|x| x == name).map(|i| out[0][i]);
    let (Some(zb), Some(got)) = (col("sinkage_rear_m"), col("R_passive_N")) else {
        return Err(Error::Argument("validate: drawbar columns missing".into()));
    };
    rows.push(Row {
        quantity: format!(
            "passive force on a vertical wall buried {:.3} m, Xia clay ({cell} m grid)",
            zb
        ),
        reference: "Rankine Rb = b·[0.67·c·zB·Kc + 0.5·zB²·γs·Kγ] (docs/physics.md, Bulldozing)"
            .into(),
        expected: estimators::bulldozing(b, c, e.phi, e.gamma_n_m3, e.nc, e.ngamma, zb),
        value: got,
        unit: "N",
        tolerance: 0.02,
        why: "the face is shared by hat weights that sum to one; exact to f32 on an aligned grid",
    });
    Ok(())
}

/// Soil flow (docs/physics.md) over a short Xia run with bulldozing: the loose soil the grid holds
/// equals the volume the flow deposited, which is `flow_fraction` of what the tracks pushed
/// below their compression fronts.
fn flow_volume(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let p = scene(
        XIA,
        &sets(&[
            if quick {
                "terrain.cell_m=0.04"
            } else {
                "terrain.cell_m=0.02"
            },
            "sim.dt_s=0.004",
            "sim.settle_s=2.0",
            "sim.duration_s=3.0",
            "report.window_s=[0.0, 3.0]",
            "soil.bulldozing=passive",
            "soil.flow_fraction=0.3",
            "soil.repose_deg=35.0",
        ]),
    )?;
    let h = p.grid.cell_m as f64;
    let mut sim = Simulation::vehicle(p, kernels()?)?;
    sim.record()?;
    let v = sim.grid().flow_totals();
    let loose: f64 = sim.cells()?.iter().map(|c| c.zf as f64).sum::<f64>() * h * h;
    rows.push(Row {
        quantity: "loose soil on the grid after a Xia run with bulldozing and flow".into(),
        reference: "the volume deposited by the flow (docs/physics.md, Soil flow: volume balance)"
            .into(),
        expected: v.deposited_m3,
        value: loose,
        unit: "m³",
        tolerance: 1e-4,
        why: "the exchange is antisymmetric; f32 round-off over the run",
    });
    rows.push(Row {
        quantity: "deposited volume".into(),
        reference: "flow_fraction 0.3 × the volume pushed below the compression fronts".into(),
        expected: 0.3 * v.displaced_m3,
        value: v.deposited_m3,
        unit: "m³",
        tolerance: 1e-6,
        why: "both sums in f64 from the same per-step reductions",
    });
    Ok(())
}

/// The value of column `name` in `row` of a run whose header is `header`.
fn column(header: &[String], row: &[f64], name: &str) -> Result<f64, Error> {
    header
        .iter()
        .position(|h| h == name)
        .map(|i| row[i])
        .ok_or_else(|| Error::Argument(format!("validate: the run has no column {name}")))
}

/// SPEC §6, a track in a rut (Xia eqs. 18, 24–27): the Xia vehicle on flat footprints runs
/// until its rear tracks lie wholly in the front tracks' ruts; the rear track's second
/// compression depth, compaction and bulldozing estimators against the formulas evaluated
/// here from the grid's rut floor and the track's rear sinkage.
fn rut_estimators(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let p = scene(
        XIA,
        &sets(&[
            if quick {
                "terrain.cell_m=0.04"
            } else {
                "terrain.cell_m=0.02"
            },
            "vehicle.footprint=flat",
            "vehicle.velocity_coefficient=false",
            "sim.duration_s=9.0",
            "report.window_s=[8.0, 9.0]",
        ]),
    )?;
    if p.soil.slip_sinkage != crate::soil::SLIP_NONE || p.soil.bulldozing != 0 {
        return Err(Error::Argument(
            "validate: the rut check needs a scene without slip sinkage and bulldozing".into(),
        ));
    }
    let v = p.vehicle.clone().expect("the Xia scene has a vehicle");
    let front = &v.tracks[0];
    let rear = v
        .tracks
        .iter()
        .min_by(|a, b| a.mount_m[0].total_cmp(&b.mount_m[0]))
        .expect("tracks");
    let (kc, kphi, n) = (p.soil.kc as f64, p.soil.kphi as f64, p.soil.n as f64);
    let rs = p.soil.rs as f64;
    let e = p.estimators;
    let (b, c) = (rear.width_m as f64, p.soil.c as f64);
    // The rear track lies wholly on soil the front one loaded once the vehicle has moved
    // the gap between their centres plus one contact length.
    let needed = (front.mount_m[0] - rear.mount_m[0]) as f64 + rear.length_m as f64;
    let mut sim = Simulation::vehicle(p, kernels()?)?;
    let out = sim.record()?;
    let h = sim.header();
    let last = out
        .last()
        .ok_or_else(|| Error::Argument("validate: the rut run wrote no rows".into()))?;
    let first = out
        .iter()
        .find(|r| r[0].abs() < 1e-9)
        .ok_or_else(|| Error::Argument("validate: the rut run has no row at t = 0".into()))?;
    let moved = column(&h, last, "x_m")? - column(&h, first, "x_m")?;
    if moved < needed + 0.1 {
        return Err(Error::Argument(format!(
            "validate: the vehicle moved {moved:.2} m, its rear tracks need {needed:.2} m to lie in the ruts"
        )));
    }
    let name = &rear.name;
    let z = column(&h, last, &format!("{name}.sinkage_rear_m"))?.max(0.0);
    let floor = column(&h, last, &format!("{name}.rut_floor_m"))?;
    // No slip sinkage, no bulldozing: the rut floor is the earlier pass's rebound surface
    // (1 − rs)·z1 (SPEC §3.3), so its compression front lay at z1 = floor/(1 − rs).
    let z1 = floor / (1.0 - rs);
    let zr = z.max(z1) - floor;
    rows.push(Row {
        quantity: format!("{name} in the front track's rut: second compression depth z_r"),
        reference: "Xia eq. 27: z_r = max(z, z1) − rut floor, z1 = floor/(1 − rs) (SPEC §6)".into(),
        expected: zr,
        value: column(&h, last, &format!("{name}.z_r_m"))?,
        unit: "m",
        tolerance: 1e-4,
        why: "the floor is read from the grid's f32 rut sums under the track",
    });
    let mut rc = estimators::compaction(b, e.kcr, e.kphir, n, zr);
    if z > z1 {
        rc +=
            estimators::compaction(b, kc, kphi, n, z) - estimators::compaction(b, kc, kphi, n, z1);
    }
    rows.push(Row {
        quantity: format!("{name} in the rut: compaction estimator"),
        reference:
            "Rc,r = b/(n+1)·(kcr/b + kφr)·z_r^(n+1) + virgin part past z1 (SPEC §6, Xia eq. 18)"
                .into(),
        expected: rc,
        value: column(&h, last, &format!("{name}.R_compaction_N"))?,
        unit: "N",
        tolerance: 1e-3,
        why: "same inputs (Xia's velocity coefficient switched off for this check)",
    });
    rows.push(Row {
        quantity: format!("{name} in the rut: bulldozing estimator"),
        reference:
            "Rb,r = b·[0.67·c·z_r·Kcr + 0.5·z_r²·γs·Kγr], φr, Ncr, Nγr (SPEC §6, Xia eqs. 24–26)"
                .into(),
        expected: estimators::bulldozing(b, c, e.phi_r, e.gamma_n_m3, e.ncr, e.ngammar, zr),
        value: column(&h, last, &format!("{name}.R_bulldozing_N"))?,
        unit: "N",
        tolerance: 1e-3,
        why: "same inputs (Xia's velocity coefficient switched off for this check)",
    });
    Ok(())
}

/// Janarthanan's two configurations (same contact area and pressure): the whole vehicle's
/// drawbar pull (tracks × one track on the rig) of two long tracks over four short ones,
/// against the same ratio from the closed forms (SPEC §4 thrust; §6 compaction and
/// bulldozing at Bekker's static sinkage).
fn two_vs_four(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let (cell, slips) = if quick {
        ("terrain.cell_m=0.04", vec![0.2f32])
    } else {
        ("terrain.cell_m=0.02", vec![0.1, 0.3, 0.5])
    };
    let mut pulls = Vec::new();
    for (src, count) in [(TWO_TRACK, 2.0f64), (FOUR_TRACK, 4.0f64)] {
        let p = scene(src, &sets(&[cell]))?;
        let rig = p.rig.clone().expect("the Janarthanan scenes have rigs");
        let (b, l) = (rig.width_m as f64, rig.length_m as f64);
        let s = &p.soil;
        let e = p.estimators;
        let z = static_sinkage(
            s.kc as f64,
            s.kphi as f64,
            s.n as f64,
            b,
            rig.load_n as f64 / (b * l),
        );
        let resist = estimators::compaction(b, s.kc as f64, s.kphi as f64, s.n as f64, z)
            + estimators::bulldozing(b, s.c as f64, e.phi, e.gamma_n_m3, e.nc, e.ngamma, z);
        let mut sim = Simulation::drawbar(p, kernels()?, slips.clone(), 1)?;
        let out = sim.record()?;
        let h = sim.header();
        let mut side = Vec::new();
        for r in &out {
            let cf = column(&h, r, "thrust_closed_form_N")? - resist;
            side.push((count * column(&h, r, "drawbar_N")?, count * cf));
        }
        pulls.push(side);
    }
    for (k, i) in slips.iter().enumerate() {
        let ((a, a_cf), (b, b_cf)) = (pulls[0][k], pulls[1][k]);
        rows.push(Row {
            quantity: format!("two tracks over four, drawbar pull ratio at slip {i:.2} (Janarthanan, {}; below 1: four tracks pull more, as the paper reports)", &cell[15..]),
            reference: "2·(T − Rc − Rb)(L = 5.2 m) / 4·(T − Rc − Rb)(L = 2.6 m): §4 thrust, §6 at Bekker's sinkage".into(),
            expected: a_cf / b_cf,
            value: a / b,
            unit: "",
            tolerance: 0.02,
            why: "the grid's thrust runs above the closed form by first-order-in-h terms, more on the shorter track",
        });
    }
    Ok(())
}

/// Rahman's carrier in its steady skid-steer turn: the yaw rate against the tracks' ground
/// speeds (v·(1 − i) from the measured slips) over the track spacing, and the normal load
/// moved to the outer track by the centripetal force against m·ω²R·h/(B/2).
fn turn(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let p = scene(
        TURNING,
        &sets(&[
            if quick {
                "terrain.cell_m=0.04"
            } else {
                "terrain.cell_m=0.02"
            },
            "sim.duration_s=6.0",
            "report.window_s=[3.0, 6.0]",
        ]),
    )?;
    let v = p.vehicle.clone().expect("the turning scene has a vehicle");
    let (left, right) = (&v.tracks[0], &v.tracks[1]);
    let spacing = (left.mount_m[1] - right.mount_m[1]).abs() as f64;
    let mut sim = Simulation::vehicle(p, kernels()?)?;
    let out = sim.record()?;
    let h = sim.header();
    let (mut yaw, mut kin, mut dn, mut cent, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for r in out.iter().filter(|r| r[0] >= 3.0 - 1e-9) {
        let t = r[0] as f32;
        let belt = |tr: &crate::params::TrackParams, drive: &[crate::scene::StepSegment]| {
            (crate::vehicle::Schedule::new(drive).omega(t) * tr.sprocket_radius_m) as f64
        };
        let (vl, vr) = (belt(left, &v.drive_left), belt(right, &v.drive_right));
        let il = column(&h, r, &format!("{}.slip", left.name))?;
        let ir = column(&h, r, &format!("{}.slip", right.name))?;
        let w = column(&h, r, "yaw_rate_dps")?;
        yaw += w;
        kin += ((vr * (1.0 - ir) - vl * (1.0 - il)) / spacing).to_degrees();
        dn += column(&h, r, "outer.normal_N")? - column(&h, r, "inner.normal_N")?;
        let radius = column(&h, r, "turn_radius_m")?;
        let wr = w.to_radians();
        // Moments about the CG: the ground's centripetal force m·ω²R acts h below it.
        cent += 2.0 * v.mass_kg as f64 * wr * wr * radius * v.cg_height_m as f64 / spacing;
        m += 1.0;
    }
    if m == 0.0 {
        return Err(Error::Argument(
            "validate: the turn wrote no rows after 3 s".into(),
        ));
    }
    rows.push(Row {
        quantity: "steady turn (Rahman carrier on peat): yaw rate".into(),
        reference: "(v_outer·(1 − i_outer) − v_inner·(1 − i_inner))/B, the measured slips".into(),
        expected: kin / m,
        value: yaw / m,
        unit: "°/s",
        tolerance: 1e-3,
        why: "rigid-body kinematics with the slips taken at the track centres; f32 round-off",
    });
    rows.push(Row {
        quantity: "steady turn: normal load moved to the outer track".into(),
        reference: "2·m·ω²R·h/B, centripetal force at the ground, CG height h".into(),
        expected: cent / m,
        value: dn / m,
        unit: "N",
        tolerance: 0.05,
        why: "the lateral soil forces act over the grousers' sunk depth, not at one height",
    });
    Ok(())
}
