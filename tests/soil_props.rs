//! Properties of the per-cell soil laws (CPU twins), over random parameters.

use proptest::prelude::*;
use rutgrid::soil::{SoilGpu, RELOAD_LINEAR, RELOAD_RUTTED, SHEAR_JH, SHEAR_SSP, SHEAR_WONG};

fn soil(reload: u32, shear: u32, n: f32, rs: f32) -> SoilGpu {
    SoilGpu {
        kc: 810.0,
        kphi: 38800.0,
        n,
        rs,
        reload_law: reload,
        kcr: 2450.0,
        kphir: 117000.0,
        c: 5000.0,
        tan_phi: 0.105,
        tan_phir: 0.078,
        k_jh: 0.025,
        kr: 0.42,
        kw: 0.037,
        shear_model: shear,
        k_omega: 0.02,
        cpm: 0.3,
        cpr: 0.1,
        kpm: 2.5,
        kpr: 0.5,
        ssp_res_ratio: 0.5,
        mat_thickness_m: f32::MAX,
        ..Default::default()
    }
}

proptest! {
    /// Loading is monotone along every branch: virgin, unload/reload (linear or rutted),
    /// and the hand-over at z1; the unloaded surface carries nothing.
    #[test]
    fn pressure_is_monotone_in_sinkage(n in 0.3f32..1.2, rs in 0.05f32..0.5, z1 in 0.01f32..0.5,
                                       a in 0.0f32..1.0, b in 0.0f32..1.0, rutted in any::<bool>()) {
        let s = soil(if rutted { RELOAD_RUTTED } else { RELOAD_LINEAR }, SHEAR_JH, n, rs);
        let p1 = rutgrid::cpu::soil::virgin_pressure(&s, 0.55, 0.8, z1);
        let (lo, hi) = (a.min(b) * 1.5 * z1, a.max(b) * 1.5 * z1);
        let p_lo = rutgrid::cpu::soil::cell_pressure(&s, 0.55, 0.8, z1, p1, lo, true);
        let p_hi = rutgrid::cpu::soil::cell_pressure(&s, 0.55, 0.8, z1, p1, hi, true);
        prop_assert!(p_lo <= p_hi * (1.0 + 1e-6) + 1e-3, "p({lo}) = {p_lo} > p({hi}) = {p_hi}");
        let zu = rutgrid::cpu::soil::rebound_sinkage(&s, z1);
        prop_assert_eq!(rutgrid::cpu::soil::cell_pressure(&s, 0.55, 0.8, z1, p1, zu * 0.999, true), 0.0);
        prop_assert!(rutgrid::cpu::soil::cell_pressure(&s, 0.55, 0.8, z1, p1, z1, true) <= p1 * (1.0 + 1e-6));
    }

    /// Shear stress is non-negative and bounded: J-H below τmax, Wong's hump at most ~1.4 %
    /// above τmax (Kr = 0.42), SSP within its parameters' envelope; residual below p·tanφr.
    #[test]
    fn shear_stress_is_bounded(j in 0.0f32..1.0, p in 0.0f32..1.0e5) {
        let tmax = 5000.0 + p * 0.105;
        for (model, bound) in [(SHEAR_JH, 1.0f32), (SHEAR_WONG, 1.015), (SHEAR_SSP, 1.1)] {
            let s = soil(RELOAD_LINEAR, model, 0.48, 0.1);
            let t = rutgrid::cpu::soil::shear_stress(&s, j, p, false);
            prop_assert!(t >= -1e-3 * tmax && t <= bound * tmax, "model {model}: τ({j}) = {t}, τmax {tmax}");
        }
        let s = soil(RELOAD_LINEAR, SHEAR_WONG, 0.48, 0.1);
        let r = rutgrid::cpu::soil::shear_stress(&s, j, p, true);
        prop_assert!(r >= 0.0 && r <= p * 0.078 * (1.0 + 1e-6));
    }
}
