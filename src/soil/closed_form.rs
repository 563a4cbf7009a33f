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
