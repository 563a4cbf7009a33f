//! Closed-form results of docs/physics.md, "Pressure–sinkage" to "Shear laws" in f64: the oracles the grid is tested against and
//! the numbers `rutgrid drawbar` prints beside the grid's own.

/// Static Bekker sinkage [m] under uniform pressure `p` [Pa] on width `b` [m] (docs/physics.md, "Pressure–sinkage").
pub fn static_sinkage(kc: f64, kphi: f64, n: f64, b: f64, p: f64) -> f64 {
    (p / (kc / b + kphi)).powf(1.0 / n)
}

/// Mean over [0, L] of e^(−i·x/K), with U = i·L/K: (1 − e^(−U))/U.
fn mean_exp(u: f64) -> f64 {
    if u.abs() < 1e-12 {
        1.0
    } else {
        (1.0 - (-u).exp()) / u
    }
}

/// Whole-track Janosi–Hanamoto thrust [N] at slip `i`: (A·c + W·tanφ)·[1 − (1 − e^(−U))/U], U = i·L/K.
pub fn thrust_jh(area: f64, w: f64, c: f64, tan_phi: f64, i: f64, l: f64, k: f64) -> f64 {
    let u = i.abs() * l / k;
    (area * c + w * tan_phi) * (1.0 - mean_exp(u)) * i.signum()
}

/// Residual J-H thrust on sheared soil [N]: c = 0, φ → φr.
pub fn thrust_residual(w: f64, tan_phir: f64, i: f64, l: f64, k: f64) -> f64 {
    thrust_jh(0.0, w, 0.0, tan_phir, i, l, k)
}

/// Whole-track Wong-hump thrust [N] at slip `i` (docs/physics.md, "Shear laws"), U = i·L/Kw.
#[allow(clippy::too_many_arguments)]
pub fn thrust_wong(
    area: f64,
    w: f64,
    c: f64,
    tan_phi: f64,
    i: f64,
    l: f64,
    kr: f64,
    kw: f64,
) -> f64 {
    let u = i.abs() * l / kw;
    let a = 1.0 / (kr * (1.0 - (-1.0f64).exp())) - 1.0;
    let e1 = mean_exp(u);
    let e2 = mean_exp(2.0 * u);
    (area * c + w * tan_phi) * kr * (1.0 - e1 + a * std::f64::consts::E * (e1 - e2)) * i.signum()
}

/// SSP shear parameters (docs/physics.md, "Shear laws"; τres given as a fraction of τmax).
#[derive(Clone, Copy, Debug)]
pub struct Ssp {
    /// Kω [m].
    pub k_omega: f64,
    /// cpm.
    pub cpm: f64,
    /// cpr.
    pub cpr: f64,
    /// kpm.
    pub kpm: f64,
    /// kpr.
    pub kpr: f64,
    /// τres/τmax.
    pub res_ratio: f64,
}

/// Whole-track SSP thrust [N]: the SSP τ integrated over [0, L] with j = i·x, using
/// the closed-form means of e^(−ix/Kω) and e^(−2ix/Kω).
pub fn thrust_ssp(area: f64, w: f64, c: f64, tan_phi: f64, i: f64, l: f64, s: Ssp) -> f64 {
    let u = i.abs() * l / s.k_omega;
    let e1 = mean_exp(u);
    let e2 = mean_exp(2.0 * u);
    let m = 1.0 - 2.0 * s.cpm - e2 + 2.0 * s.cpm * e1;
    let r = e2 - 2.0 * s.cpr * e1 - 1.0 + 2.0 * s.cpr;
    (area * c + w * tan_phi) * (s.kpm * m + s.kpr * s.res_ratio * r) * i.signum()
}

impl Ssp {
    /// The SSP parameters of a soil record.
    pub fn of(g: &crate::soil::SoilGpu) -> Self {
        Ssp {
            k_omega: g.k_omega as f64,
            cpm: g.cpm as f64,
            cpr: g.cpr as f64,
            kpm: g.kpm as f64,
            kpr: g.kpr as f64,
            res_ratio: g.ssp_res_ratio as f64,
        }
    }

    /// The peak of τ/τmax over j ≥ 0: τ is a quadratic in e = e^(−j/Kω) ∈ (0, 1], so its
    /// maximum lies at an end or at the vertex.
    pub fn peak_ratio(&self) -> f64 {
        let at = |e: f64| {
            self.kpm * ((1.0 - self.cpm).powi(2) - (e - self.cpm).powi(2))
                + self.kpr * self.res_ratio * ((e - self.cpr).powi(2) - (1.0 - self.cpr).powi(2))
        };
        // d/de: −2·kpm·(e − cpm) + 2·kpr·r·(e − cpr) = 0.
        let (a, b) = (
            self.kpr * self.res_ratio - self.kpm,
            self.kpm * self.cpm - self.kpr * self.res_ratio * self.cpr,
        );
        let mut best = at(0.0).max(at(1.0));
        if a.abs() > 1e-12 {
            let e = -b / a;
            if (0.0..=1.0).contains(&e) {
                best = best.max(at(e));
            }
        }
        best
    }
}

/// A shear law's τ/τmax as α + β·e^(−j/K) + γ·e^(−2j/K) (docs/physics.md, "Shear laws"):
/// the form the whole-track thrusts above integrate, kept apart so that a track over
/// several soils can integrate each soil's stretch of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearShape {
    /// α [-].
    pub alpha: f64,
    /// β [-].
    pub beta: f64,
    /// γ [-].
    pub gamma: f64,
    /// K [m].
    pub k_m: f64,
}

impl ShearShape {
    /// Janosi–Hanamoto: 1 − e^(−j/K).
    pub fn jh(k_m: f64) -> Self {
        ShearShape {
            alpha: 1.0,
            beta: -1.0,
            gamma: 0.0,
            k_m,
        }
    }

    /// Wong's hump: Kr·(1 + a·e·e^(−j/Kw))·(1 − e^(−j/Kw)), a = 1/(Kr·(1 − 1/e)) − 1.
    pub fn wong(kr: f64, kw: f64) -> Self {
        let ae = (1.0 / (kr * (1.0 - (-1.0f64).exp())) - 1.0) * std::f64::consts::E;
        ShearShape {
            alpha: kr,
            beta: kr * (ae - 1.0),
            gamma: -kr * ae,
            k_m: kw,
        }
    }

    /// SSP: kpm·((1 − cpm)² − (e − cpm)²) + kpr·r·((e − cpr)² − (1 − cpr)²), e = e^(−j/Kω).
    pub fn ssp(s: Ssp) -> Self {
        let r = s.res_ratio;
        ShearShape {
            alpha: s.kpm * (1.0 - 2.0 * s.cpm) + s.kpr * r * (2.0 * s.cpr - 1.0),
            beta: 2.0 * (s.kpm * s.cpm - s.kpr * r * s.cpr),
            gamma: s.kpr * r - s.kpm,
            k_m: s.k_omega,
        }
    }

    /// ∫ τ/τmax ds [m] over [sa, sb] of a track at slip `i`, s measured back from its front
    /// (j = |i|·s); negative for i < 0.
    pub fn integral(&self, i: f64, sa: f64, sb: f64) -> f64 {
        let (ua, du) = (i.abs() * sa / self.k_m, i.abs() * (sb - sa) / self.k_m);
        let e1 = (-ua).exp() * mean_exp(du);
        let e2 = (-2.0 * ua).exp() * mean_exp(2.0 * du);
        (sb - sa) * (self.alpha + self.beta * e1 + self.gamma * e2) * i.signum()
    }
}

/// Residual friction angle [deg] estimated from the plasticity index Ip [%]: 1988·Ip^(−1.36).
pub fn phi_r_from_ip_deg(ip_percent: f64) -> f64 {
    1988.0 * ip_percent.powf(-1.36)
}

/// Closed-form steady thrust [N] of the rig's track on fresh soil (or, with `residual`,
/// on soil sheared in an earlier pass) for the scene's shear model (docs/physics.md, "Shear laws").
pub fn closed_form_thrust(
    spec: &crate::params::RigParams,
    soil: &crate::soil::SoilGpu,
    slip: f64,
    residual: bool,
) -> f64 {
    let (l, b) = (spec.length_m as f64, spec.width_m as f64);
    let area = l * b;
    let w = spec.load_n as f64;
    let factor = if spec.side_shear {
        (b + 2.0 * spec.grouser_h_m as f64) / b
    } else {
        1.0
    };
    let (c, tphi) = (soil.c as f64, soil.tan_phi as f64);
    let f = if residual {
        thrust_residual(w, soil.tan_phir as f64, slip, l, soil.k_jh as f64)
    } else {
        match soil.shear_model {
            crate::soil::SHEAR_WONG => {
                thrust_wong(area, w, c, tphi, slip, l, soil.kr as f64, soil.kw as f64)
            }
            crate::soil::SHEAR_SSP => thrust_ssp(area, w, c, tphi, slip, l, Ssp::of(soil)),
            _ => thrust_jh(area, w, c, tphi, slip, l, soil.k_jh as f64),
        }
    };
    f * factor
}

/// Closed-form steady thrust [N] of the rig's level track, flat L × b at sinkage `z_m`,
/// over the scene's soils (docs/physics.md, "Soils that vary" and "Shear laws"), averaged
/// over the track centres `centres_x`. Each point of the track takes the soil `map` names
/// there (soil 0 without a map), that soil's shear parameters at `z_m` (its layer, c grown
/// with depth) and its virgin pressure at `z_m`, the pressures scaled together so that
/// they carry the load; τ integrates along the track with j = i·s from the front, each
/// soil's stretch of each strip in closed form. One soil without layers gives
/// [`closed_form_thrust`].
#[allow(clippy::too_many_arguments)]
pub fn closed_form_thrust_over_soils(
    spec: &crate::params::RigParams,
    soils: &[crate::soil::SoilGpu],
    map: Option<&crate::grid::soil_map::SoilMap>,
    y: f32,
    centres_x: &[f32],
    z_m: f64,
    slip: f64,
    residual: bool,
) -> f64 {
    // Strips across the track and samples along each: where a soil's stretch of a strip
    // starts and ends is known to L/SAMPLES, a small share of a stretch of a map's pixels.
    const STRIPS: usize = 64;
    const SAMPLES: usize = 1024;
    let (l, b) = (spec.length_m as f64, spec.width_m as f64);
    let dh = 2.0 * l * b / (l + b);
    let factor = if spec.side_shear {
        (b + 2.0 * spec.grouser_h_m as f64) / b
    } else {
        1.0
    };
    let at: Vec<crate::soil::SoilGpu> = soils
        .iter()
        .map(|s| crate::cpu::soil::soil_at(s, z_m as f32))
        .collect();
    let pressure: Vec<f64> = soils
        .iter()
        .map(|s| crate::cpu::soil::virgin_pressure(s, b as f32, dh as f32, z_m as f32) as f64)
        .collect();
    let shape = |s: &crate::soil::SoilGpu| {
        if residual {
            return ShearShape::jh(s.k_jh as f64);
        }
        match s.shear_model {
            crate::soil::SHEAR_WONG => ShearShape::wong(s.kr as f64, s.kw as f64),
            crate::soil::SHEAR_SSP => ShearShape::ssp(Ssp::of(s)),
            _ => ShearShape::jh(s.k_jh as f64),
        }
    };
    let shapes: Vec<ShearShape> = at.iter().map(shape).collect();
    let (dy, ds) = (b / STRIPS as f64, l / SAMPLES as f64);
    let mut total = 0.0;
    for &xc in centres_x {
        let front = xc as f64 + 0.5 * l;
        // Per soil: area [m²] and ∫ τ/τmax dA [m²].
        let mut area = vec![0.0; soils.len()];
        let mut shear = vec![0.0; soils.len()];
        for q in 0..STRIPS {
            let yq = y - 0.5 * b as f32 + ((q as f64 + 0.5) * dy) as f32;
            let id_at = |m: usize| {
                let x = (front - (m as f64 + 0.5) * ds) as f32;
                map.map_or(0, |m| m.id_at(x, yq) as usize)
                    .min(soils.len() - 1)
            };
            let mut start = 0;
            let mut id = id_at(0);
            for m in 1..=SAMPLES {
                let next = if m < SAMPLES { id_at(m) } else { usize::MAX };
                if next != id {
                    let (sa, sb) = (start as f64 * ds, m as f64 * ds);
                    area[id] += (sb - sa) * dy;
                    shear[id] += shapes[id].integral(slip, sa, sb) * dy;
                    start = m;
                    id = next;
                }
            }
        }
        let carried: f64 = area.iter().zip(&pressure).map(|(a, p)| a * p).sum();
        // The soils' pressures at z_m scaled to carry the load (at z_m = 0, uniform W/A).
        let w = spec.load_n as f64;
        let p_of = |k: usize| {
            if carried > 0.0 {
                pressure[k] * w / carried
            } else {
                w / (l * b)
            }
        };
        total += (0..soils.len())
            .map(|k| {
                let s = &at[k];
                let tmax = if residual {
                    p_of(k) * s.tan_phir as f64
                } else {
                    s.c as f64 + p_of(k) * s.tan_phi as f64
                };
                tmax * shear[k]
            })
            .sum::<f64>();
    }
    factor * total / centres_x.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xia_public_static_sinkage_is_28_7_cm() {
        // docs/physics.md, "Reference cases and their inputs": 7 t on 3.1 m², b = 0.55 m.
        let p = 7000.0 * 9.81 / 3.1;
        let z = static_sinkage(0.81e3, 3.88e4, 0.48, 0.55, p);
        assert!((z - 0.287).abs() < 0.0015, "z = {z}");
    }

    #[test]
    fn phi_r_estimate_matches_xia_rutted_angle() {
        // Ip = 88.2 % gives φr ≈ 4.46° in the Xia table.
        let phi = phi_r_from_ip_deg(88.2);
        assert!((phi - 4.46).abs() < 0.05, "phi_r = {phi}");
    }

    #[test]
    fn shear_shapes_integrate_to_the_whole_track_thrusts() {
        // Over [0, L] in two pieces, (A·c + W·tanφ)/L times the integral is each law's
        // whole-track thrust; at the laws' own end values τ/τmax is 0 at j = 0.
        let (a, w, c, t, l) = (1.0, 50e3, 1300.0, 0.6, 2.0);
        let tmax_per_m = (a * c + w * t) / l;
        let ssp = Ssp {
            k_omega: 0.03,
            cpm: 0.4,
            cpr: 0.2,
            kpm: 1.1,
            kpr: 0.7,
            res_ratio: 0.3,
        };
        for i in [-0.3, 0.02, 0.1, 0.6] {
            let cases = [
                (ShearShape::jh(0.012), thrust_jh(a, w, c, t, i, l, 0.012)),
                (
                    ShearShape::wong(0.42, 0.037),
                    thrust_wong(a, w, c, t, i, l, 0.42, 0.037),
                ),
                (ShearShape::ssp(ssp), thrust_ssp(a, w, c, t, i, l, ssp)),
            ];
            for (shape, whole) in cases {
                let f = tmax_per_m * (shape.integral(i, 0.0, 0.7) + shape.integral(i, 0.7, l));
                assert!(
                    (f - whole).abs() < 1e-9 * whole.abs(),
                    "{i}: {f} vs {whole}"
                );
                assert!(shape.integral(i, 0.0, 1e-9).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn wong_tends_to_residual_and_jh_to_full() {
        let f_jh = thrust_jh(1.0, 1000.0, 0.0, 1.0, 1.0, 1e6, 0.01);
        assert!((f_jh - 1000.0).abs() < 1e-3);
        let f_w = thrust_wong(1.0, 1000.0, 0.0, 1.0, 1.0, 1e6, 0.42, 0.037);
        assert!((f_w - 420.0).abs() < 0.1, "{f_w}");
    }
}
