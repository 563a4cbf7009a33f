//! The classical resistance estimators of SPEC §6 applied to one track: compaction
//! (Bekker, peat mat, Baek slip sinkage, Wang's slip-sinkage resistance for Reece),
//! bulldozing with rutted-soil values, and Xia's velocity coefficient. Shared by the
//! vehicle run and the drawbar rig; they report, they never act on the vehicle.

use crate::params::{Params, VehicleParams};
use crate::soil::{estimators, SLIP_BAEK, SLIP_REECE};

/// Soil inputs of the estimators for one scene.
#[derive(Clone, Debug)]
pub struct Resistances {
    kc: f64,
    kphi: f64,
    n: f64,
    c: f64,
    phi: f64,
    phi_r: f64,
    gamma: f64,
    nc: f64,
    ngamma: f64,
    ncr: f64,
    ngammar: f64,
    bekker: bool,
    kp: f64,
    mm: f64,
    slip_sinkage: u32,
    v0: f64,
    velocity: bool,
}

/// One track's state for the estimators.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrackLoad {
    /// Runs in another track's rut (rutted φr, Ncr, Nγr, no cohesion).
    pub rutted: bool,
    /// Width b [m].
    pub width_m: f64,
    /// Contact length L [m].
    pub length_m: f64,
    /// Grouser height [m].
    pub grouser_h_m: f64,
    /// Sinkage of the front end [m] (Baek's static sinkage: before slip sinkage develops).
    pub sinkage_front_m: f64,
    /// Sinkage of the rear end [m] (rut depth zB).
    pub sinkage_rear_m: f64,
    /// Slip [-].
    pub slip: f64,
    /// Forward speed [m/s] (velocity coefficient).
    pub vx_mps: f64,
    /// Vertical load [N] (Wang's slip-sinkage resistance).
    pub load_n: f64,
}

/// Tracks mounted behind another track in the same lateral band run in its rut.
pub fn rutted_tracks(v: &VehicleParams) -> Vec<bool> {
    v.tracks
        .iter()
        .map(|t| {
            v.tracks.iter().any(|o| {
                o.mount_m[0] > t.mount_m[0]
                    && (o.mount_m[1] - t.mount_m[1]).abs() < 0.5 * t.width_m.max(o.width_m)
            })
        })
        .collect()
}

impl Resistances {
    /// Estimator inputs from a scene's resolved soil; `v0` [m/s] and `velocity` for Xia's CsV.
    pub fn new(p: &Params, v0: f64, velocity: bool) -> Self {
        let (s, e) = (&p.soil, &p.estimators);
        Resistances {
            kc: s.kc as f64,
            kphi: s.kphi as f64,
            n: s.n as f64,
            c: s.c as f64,
            phi: e.phi,
            phi_r: e.phi_r,
            gamma: e.gamma_n_m3,
            nc: e.nc,
            ngamma: e.ngamma,
            ncr: e.ncr,
            ngammar: e.ngammar,
            bekker: e.bekker,
            kp: s.kp as f64,
            mm: s.mm as f64,
            slip_sinkage: s.slip_sinkage,
            v0,
            velocity,
        }
    }

    fn compaction_at(&self, b: f64, l: f64, z: f64) -> f64 {
        if self.bekker {
            estimators::compaction(b, self.kc, self.kphi, self.n, z)
        } else {
            estimators::compaction_peat(b, l, self.kp, self.mm, z)
        }
    }

    /// (compaction, bulldozing) [N] of one track. Compaction uses the rear sinkage; with
    /// Baek slip sinkage it is Baek's integral over the front (static) sinkage's Rc0; with
    /// Reece it adds Wang's R_I = p·A·h_g·i/(L·(1 − i)). Bulldozing uses zB = rear sinkage.
    pub fn track(&self, t: &TrackLoad) -> (f64, f64) {
        let (b, l) = (t.width_m, t.length_m);
        let z = t.sinkage_rear_m.max(0.0);
        let mut rc = match self.slip_sinkage {
            SLIP_BAEK if self.bekker => {
                let rc0 = self.compaction_at(b, l, t.sinkage_front_m.max(0.0));
                estimators::compaction_baek(rc0, self.n, t.slip, l)
            }
            SLIP_REECE => {
                let area = b * l;
                let p = if area > 0.0 { t.load_n / area } else { 0.0 };
                self.compaction_at(b, l, z)
                    + estimators::slip_sinkage_resistance(p, area, t.grouser_h_m, t.slip, l)
            }
            _ => self.compaction_at(b, l, z),
        };
        let (phi, nc, ng, c) = if t.rutted {
            (self.phi_r, self.ncr, self.ngammar, 0.0)
        } else {
            (self.phi, self.nc, self.ngamma, self.c)
        };
        let mut rb = estimators::bulldozing(b, c, phi, self.gamma, nc, ng, z);
        if self.velocity {
            let csv = estimators::velocity_coefficient(t.vx_mps, self.v0);
            rb *= csv;
            let zd = 0.05;
            if z > zd {
                let at_zd = self.compaction_at(b, l, zd);
                rc = at_zd + csv * (rc - at_zd);
            }
        }
        (rc, rb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xia(sets: &[&str]) -> Resistances {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_plate.toml");
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Resistances::new(&Params::load(&path, &sets).unwrap(), 0.5, false)
    }

    fn load(slip: f64) -> TrackLoad {
        TrackLoad {
            width_m: 0.55,
            length_m: 1.41,
            grouser_h_m: 0.045,
            sinkage_front_m: 0.25,
            sinkage_rear_m: 0.28,
            slip,
            load_n: 17177.0,
            ..Default::default()
        }
    }

    #[test]
    fn plain_compaction_and_bulldozing_use_the_rear_sinkage() {
        let (rc, rb) = xia(&["soil.nc=7.77", "soil.ngamma=0.65"]).track(&load(0.2));
        assert!((rc - estimators::compaction(0.55, 810.0, 38800.0, 0.48, 0.28)).abs() < 1e-6 * rc);
        let (t, c2) = (6f64.to_radians().tan(), 6f64.to_radians().cos().powi(2));
        let (kc, kg) = ((7.77 - t) * c2, (2.0 * 0.65 / t + 1.0) * c2);
        let want = 0.55 * (0.67 * 5000.0 * 0.28 * kc + 0.5 * 0.28 * 0.28 * 14157.0 * kg);
        assert!((rb - want).abs() < 1e-3 * want, "{rb} vs {want}");
    }

    #[test]
    fn rutted_track_bulldozes_less() {
        let r = xia(&[]);
        let (_, virgin) = r.track(&load(0.1));
        let (_, rutted) = r.track(&TrackLoad {
            rutted: true,
            ..load(0.1)
        });
        assert!(rutted < 0.5 * virgin, "{rutted} vs {virgin}");
    }

    #[test]
    fn reece_adds_wangs_slip_sinkage_resistance_and_baek_integrates() {
        let (plain, _) = xia(&[]).track(&load(0.2));
        let (reece, _) = xia(&["soil.slip_sinkage=reece"]).track(&load(0.2));
        let p = 17177.0 / (0.55 * 1.41);
        let ri = p * 0.55 * 1.41 * 0.045 * 0.2 / (1.41 * 0.8);
        assert!((reece - plain - ri).abs() < 1e-6 * reece);
        let baek = xia(&["soil.slip_sinkage=baek"]);
        let (at0, _) = baek.track(&load(0.0));
        assert!(
            (at0 - estimators::compaction(0.55, 810.0, 38800.0, 0.48, 0.25)).abs() < 1e-6 * at0
        );
        assert!(baek.track(&load(0.3)).0 > at0);
    }
}
