//! `rutgrid validate`: the grid's physics against closed forms and the sources' numbers, one
//! row per check (quantity, reference with its docs/physics.md section, rutgrid's value, error,
//! tolerance, pass/fail), written as `validation.md`.
//!
//! Every check runs the library as a user would: a shipped scene (embedded, so the binary
//! validates anywhere) with `--set`-style overrides, through [`Simulation`] on the kernels
//! the caller supplies. `quick` uses coarser grids and fewer slips (for CI); the full run is
//! what `docs/validation.md` records.

use std::path::Path;

mod baek;
mod belts;
mod bulldozing;
mod plates;
mod soils;
mod vehicles;

use crate::error::Error;
use crate::kernels::Kernels;
use crate::output::line_plot::Panel;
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
const RAHMAN: (&str, &str) = (
    "scenes/rahman_peat_carrier.toml",
    include_str!("../scenes/rahman_peat_carrier.toml"),
);
const RAHMAN_DESIGNED: (&str, &str) = (
    "scenes/rahman_designed_vehicle.toml",
    include_str!("../scenes/rahman_designed_vehicle.toml"),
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
    /// The reference: closed form or source, with its docs/physics.md section.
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
    /// The one-line verdict of a report written to `path`: an error when a row failed.
    pub fn verdict(&self, path: &Path) -> Result<String, Error> {
        let failed = self.rows.iter().filter(|r| !r.pass()).count();
        if failed > 0 {
            return Err(Error::Argument(format!(
                "validate: {failed} of {} rows failed; see {}",
                self.rows.len(),
                path.display()
            )));
        }
        Ok(format!(
            "validate: {} rows pass on {} → {}",
            self.rows.len(),
            self.adapter,
            path.display()
        ))
    }

    /// Whether every row passed.
    pub fn pass(&self) -> bool {
        self.rows.iter().all(Row::pass)
    }

    /// The report as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::from("# rutgrid validation\n\n");
        s += &format!(
            "`rutgrid validate{}` on {}. Each row: the quantity, its reference (closed form or \
             source, with the docs/physics.md section), rutgrid's value, the relative error and the \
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
            crate::output::line_plot::write_plot_png(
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

/// `rutgrid validate` takes no overrides: every check sets its own scene keys.
pub fn refuse_overrides(sets: &[String]) -> Result<(), Error> {
    if sets.is_empty() {
        Ok(())
    } else {
        Err(Error::Argument(
            "validate: --set is not accepted (nor --unset); every check sets its own scene keys"
                .into(),
        ))
    }
}

/// Run every check; `quick` on coarse grids.
pub fn run(quick: bool, kernels: KernelSource) -> Result<Report, Error> {
    let mut rep = Report {
        quick,
        ..Default::default()
    };
    let k = kernels()?;
    rep.adapter = k.describe().name;
    drop(k);
    let p = plates::plate(
        PLATE,
        "Xia clay",
        ["0.02", "0.01"],
        quick,
        kernels,
        &mut rep.rows,
    )?;
    rep.plots.push(("plate_xia_clay.png".into(), p));
    let p = plates::plate(
        LETE_PLATE,
        "LETE sand",
        ["0.01", "0.005"],
        quick,
        kernels,
        &mut rep.rows,
    )?;
    rep.plots.push(("plate_lete_sand.png".into(), p));
    plates::peat_plate(quick, kernels, &mut rep.rows)?;
    plates::rahman_peat(quick, kernels, &mut rep.rows)?;
    soils::soils_that_vary(quick, kernels, &mut rep.rows)?;
    vehicles::vehicle(quick, kernels, &mut rep.rows)?;
    let p = thrust(quick, kernels, &mut rep.rows)?;
    rep.plots.push(("thrust_vs_slip.png".into(), p));
    passive_wall(quick, kernels, &mut rep.rows)?;
    bulldozing::passive_profile(quick, kernels, &mut rep.rows)?;
    flow_volume(quick, kernels, &mut rep.rows)?;
    bulldozing::bulldozing_drives(quick, kernels, &mut rep.rows)?;
    vehicles::rut_estimators(quick, kernels, &mut rep.rows)?;
    let p = baek::baek(quick, kernels, &mut rep.rows)?;
    rep.plots.push(("baek_slip_sinkage.png".into(), p));
    vehicles::two_vs_four(quick, kernels, &mut rep.rows)?;
    vehicles::turn(quick, kernels, &mut rep.rows)?;
    vehicles::tow_spring(quick, kernels, &mut rep.rows)?;
    belts::belts(quick, kernels, &mut rep.rows)?;
    rep.rows.push(Row {
        quantity: "residual friction angle φr from Ip = 88.2 % (Xia soil)".into(),
        reference: "Xia et al. 2023: φr = 4.46° (docs/physics.md, \"Shear laws\", φr = 1988·Ip^−1.36)".into(),
        expected: 4.46,
        value: phi_r_from_ip_deg(88.2),
        unit: "°",
        tolerance: 0.01,
        why: "Xia's fit φr = 1988·Ip^−1.36, its coefficients rounded, gives 4.49° for the 4.46° it lists",
    });
    Ok(rep)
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
        title: "steady thrust vs slip: grid and the closed forms (docs/physics.md, \"Shear laws\")"
            .into(),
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
                reference: "closed form (docs/physics.md, \"Shear laws\"), j = i·x integrated over the contact".into(),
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
    let (e, c) = (p.estimators, p.soil().c as f64);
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
