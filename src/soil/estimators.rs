//! Classical resistance estimators (docs/physics.md, "Resistance estimators"): textbook formulas reported beside the grid's
//! own forces so users can compare with hand calculations. They never act on the vehicle.

/// Bearing-capacity factors (Nc, Nγ) estimated from φ when a scene gives none:
/// Prandtl/Reissner Nq = e^(π·tanφ)·tan²(45° + φ/2), Nc = (Nq − 1)·cotφ (5.14 at φ = 0),
/// Vesić Nγ = 2·(Nq + 1)·tanφ.
pub fn bearing_factors(phi_rad: f64) -> (f64, f64) {
    let t = phi_rad.tan();
    let nq = (std::f64::consts::PI * t).exp()
        * (std::f64::consts::FRAC_PI_4 + 0.5 * phi_rad).tan().powi(2);
    let nc = if t > 1e-9 {
        (nq - 1.0) / t
    } else {
        2.0 + std::f64::consts::PI
    };
    (nc, 2.0 * (nq + 1.0) * t)
}

/// Compaction resistance Rc = b/(n+1)·(kc/b + kφ)·z^(n+1) [N], z = rut depth at the rear.
pub fn compaction(b: f64, kc: f64, kphi: f64, n: f64, z: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    b / (n + 1.0) * (kc / b + kphi) * z.powf(n + 1.0)
}

/// Compaction of Wong's peat mat: b·∫0..z (kp·z + 4·mm/D_h·z²) dz, D_h = 2Lb/(L + b) [N].
pub fn compaction_peat(b: f64, l: f64, kp: f64, mm: f64, z: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    let dh = 2.0 * l * b / (l + b);
    b * (kp * z * z / 2.0 + 4.0 * mm / dh * z * z * z / 3.0)
}

/// Baek's total sinkage over the static one at slip displacement `j_mm` [mm] (their eq. 6
/// plus the static part): z_t/z0 = 3.78 − 2.78·e^(−0.009·j^1.77).
pub fn baek_total_ratio(j_mm: f64) -> f64 {
    3.78 - 2.78 * (-0.009 * j_mm.powf(1.77)).exp()
}

/// Compaction with Baek slip sinkage (their eq. 13): Rc0/L·∫0..L (3.78 − 2.78·e^(−0.009·(i·x)^1.77))^(n+1) dx,
/// i·x in mm inside the exponent (midpoint rule, 2000 intervals); it tends to 3.78^(n+1)·Rc0
/// on a long track.
pub fn compaction_baek(rc0: f64, n: f64, i: f64, l: f64) -> f64 {
    let m = 2000;
    let dx = l / m as f64;
    let s: f64 = (0..m)
        .map(|k| {
            let x_mm = (k as f64 + 0.5) * dx * 1000.0;
            baek_total_ratio(i.abs() * x_mm).powf(n + 1.0)
        })
        .sum();
    rc0 * s * dx / l
}

/// The passive coefficients (Kc, Kγ) = ((Nc − tanφ)·cos²φ, (2·Nγ/tanφ + 1)·cos²φ); at φ = 0
/// Kγ takes its limit of Rankine's Kp = 1 (Nγ/tanφ stays finite, the formula's is taken as 0).
pub fn passive_coefficients(phi_rad: f64, nc: f64, ngamma: f64) -> (f64, f64) {
    let (t, c2) = (phi_rad.tan(), phi_rad.cos().powi(2));
    let kc = (nc - t) * c2;
    let kg = if t > 1e-9 {
        (2.0 * ngamma / t + 1.0) * c2
    } else {
        c2
    };
    (kc, kg)
}

/// Rankine passive bulldozing resistance Rb = b·[0.67·c·z·Kc + 0.5·z²·γs·Kγ] [N],
/// Kc = (Nc − tanφ)·cos²φ, Kγ = (2·Nγ/tanφ + 1)·cos²φ.
pub fn bulldozing(b: f64, c: f64, phi_rad: f64, gamma: f64, nc: f64, ngamma: f64, z: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    let (kc, kg) = passive_coefficients(phi_rad, nc, ngamma);
    b * (0.67 * c * z * kc + 0.5 * z * z * gamma * kg)
}

/// Wong's bulldozing resistance as Rahman et al. take it (their eq. 6):
/// Rb = b·[½·γs·z²·tan²(45° + φ/2) + 2·c·z·tan(45° + φ/2)] [N], z the sinkage at the front.
pub fn bulldozing_wong(b: f64, c: f64, phi_rad: f64, gamma: f64, z: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    let t = (std::f64::consts::FRAC_PI_4 + 0.5 * phi_rad).tan();
    b * (0.5 * gamma * z * z * t * t + 2.0 * c * z * t)
}

/// Xia's velocity coefficient CsV = 2·[1 − 1/(1 + (Vx/V0)^0.75)].
pub fn velocity_coefficient(vx: f64, v0: f64) -> f64 {
    2.0 * (1.0 - 1.0 / (1.0 + (vx.abs() / v0).powf(0.75)))
}

/// Wang's slip-sinkage resistance R_I = p_w·A·h_g·i/(L·(1 − i)) [N].
pub fn slip_sinkage_resistance(p: f64, area: f64, hg: f64, i: f64, l: f64) -> f64 {
    if i <= 0.0 || i >= 1.0 {
        return 0.0;
    }
    p * area * hg * i / (l * (1.0 - i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bearing_factors_match_tables() {
        let (nc, ng) = bearing_factors(0.0);
        assert!((nc - 5.14).abs() < 0.01 && ng.abs() < 1e-12);
        // φ = 30°: Nc = 30.14, Nγ(Vesić) = 22.40.
        let (nc, ng) = bearing_factors(30f64.to_radians());
        assert!((nc - 30.14).abs() < 0.01, "{nc}");
        assert!((ng - 22.40).abs() < 0.01, "{ng}");
    }

    #[test]
    fn compaction_is_the_work_of_pressing_a_rut() {
        // Rc = b·∫0..z p dz for Bekker p.
        let (b, kc, kphi, n, z) = (0.55, 810.0, 38800.0, 0.48, 0.287);
        let m = 100_000;
        let dz = z / m as f64;
        let w: f64 = (0..m)
            .map(|k| (kc / b + kphi) * ((k as f64 + 0.5) * dz).powf(n))
            .sum::<f64>()
            * dz
            * b;
        assert!((compaction(b, kc, kphi, n, z) - w).abs() < 1e-6 * w);
    }

    #[test]
    fn baek_compaction_exceeds_static_and_grows_with_slip() {
        let a = compaction_baek(100.0, 0.8, 0.1, 0.155);
        let b = compaction_baek(100.0, 0.8, 0.5, 0.155);
        assert!(a > 100.0 && b > a);
        assert!((compaction_baek(100.0, 0.8, 0.0, 0.155) - 100.0).abs() < 1e-9);
    }

    /// Wong's form against a hand calculation (φ = 30°: tan 60° = √3), and against Rankine's
    /// with the bearing factors at equal inputs: on Rahman's peat (c 1.36 kPa, φ 26°, γ
    /// 1.53 kN/m³, Nc and Nγ from φ) at 0.1 m Rankine's is 4.23× Wong's (578 N against 137 N
    /// on a 0.3 m track): the factor the Rahman scenes' estimate changes by.
    #[test]
    fn wong_bulldozing_is_rahmans_eq_6() {
        let (b, c, g, z) = (0.3, 1000.0, 10_000.0, 0.1);
        let want = b * (0.5 * g * z * z * 3.0 + 2.0 * c * z * 3f64.sqrt());
        let got = bulldozing_wong(b, c, 30f64.to_radians(), g, z);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        let phi = 26f64.to_radians();
        let (nc, ng) = bearing_factors(phi);
        let ratio = bulldozing(0.3, 1360.0, phi, 1530.0, nc, ng, 0.1)
            / bulldozing_wong(0.3, 1360.0, phi, 1530.0, 0.1);
        assert!((ratio - 4.234).abs() < 0.01, "Rankine over Wong {ratio}");
    }

    #[test]
    fn velocity_coefficient_is_one_at_v0() {
        assert!((velocity_coefficient(0.5, 0.5) - 1.0).abs() < 1e-12);
    }
}
