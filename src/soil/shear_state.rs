//! The shear state's parameters (docs/physics.md, "Shear as a state"): how stiff the
//! elastic branch may be made for a soil's shear law, and its defaults.
//!
//! A cell's stress changes elastically with stiffness k_e = τmax/`elastic_m` inside the
//! envelope τ(j) and yields onto it. On monotonic loading the stress equals the law only if
//! every step's elastic trial reaches the envelope, that is k_e ≥ the envelope's steepest
//! slope: `elastic_m` ≤ [`elastic_limit_m`].

use super::{SoilGpu, SHEAR_SSP, SHEAR_WONG};

/// `soil.shear.elastic_m` default as a share of [`elastic_limit_m`]: the elastic branch
/// ten times as stiff as the law at its steepest. Wong's repetitive shear tests unload
/// almost vertically (the stress falls to zero while j hardly moves back), so the branch is
/// far stiffer than virgin loading; ten times keeps its oscillation of a vehicle on its
/// held tracks slow enough for the scenes' steps (docs/physics.md, "The time step").
pub const ELASTIC_SHARE: f32 = 0.1;

/// `soil.shear.damping_s` default [s]: the elastic branch's viscous stress is
/// −k_e·damping_s·v_s. A tenth of a 60 rad/s oscillation's period, so that a vehicle held on
/// its tracks comes to rest within a second.
pub const DAMPING_S: f32 = 0.01;

/// The largest allowed `elastic_m` [m]: τmax over the steepest slope of the soil's envelope
/// (its own law at the surface and in every layer, and the residual J-H law where cells
/// sheared before use it). J-H: K; Wong: Kw/(Kr·(1 + a·e)), its slope at j = 0; SSP: Kω over
/// the largest slope of its shape, sampled over e^(−j/Kω) ∈ (0, 1].
pub fn elastic_limit_m(g: &SoilGpu) -> f32 {
    let per_k = |k: f32| -> f32 {
        match g.shear_model {
            SHEAR_WONG => {
                let a = (1.0 / (g.kr as f64 * (1.0 - (-1.0f64).exp())) - 1.0) * 1.0f64.exp();
                (k as f64 / (g.kr as f64 * (1.0 + a))) as f32
            }
            SHEAR_SSP => {
                let slope = (1..=1000)
                    .map(|i| {
                        let e = i as f64 / 1000.0;
                        let m = 2.0 * (e - g.cpm as f64) * e;
                        let r = -2.0 * (e - g.cpr as f64) * e;
                        (g.kpm as f64 * m + g.kpr as f64 * r * g.ssp_res_ratio as f64).abs()
                    })
                    .fold(1.0e-6, f64::max);
                (k as f64 / slope) as f32
            }
            _ => k,
        }
    };
    let own = match g.shear_model {
        SHEAR_WONG => g.kw,
        SHEAR_SSP => g.k_omega,
        _ => g.k_jh,
    };
    let mut lim = per_k(own);
    for l in &g.layers[..(g.n_layers as usize).min(g.layers.len())] {
        lim = lim.min(per_k(l.k_m));
    }
    if g.residual_on_sheared == 1 {
        lim = lim.min(g.k_jh);
    }
    lim
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::soil::shear_envelope;
    use crate::soil::SHEAR_JH;

    /// The limit is the envelope's steepest slope: sampled slopes of each law at unit τmax
    /// stay at or below 1/limit, and reach it within 1e-3.
    #[test]
    fn limit_is_the_steepest_slope() {
        let mut jh = SoilGpu {
            shear_model: SHEAR_JH,
            k_jh: 0.02,
            c: 1.0,
            ..Default::default()
        };
        let mut wong = jh;
        wong.shear_model = SHEAR_WONG;
        wong.kr = 0.42;
        wong.kw = 0.037;
        let mut ssp = jh;
        ssp.shear_model = SHEAR_SSP;
        ssp.k_omega = 0.01;
        ssp.cpm = 0.5;
        ssp.cpr = 1.0;
        ssp.kpm = 4.0;
        ssp.kpr = 1.0;
        ssp.ssp_res_ratio = 0.6;
        for g in [&mut jh, &mut wong, &mut ssp] {
            g.residual_on_sheared = 0;
            let lim = elastic_limit_m(g) as f64;
            let k = match g.shear_model {
                SHEAR_WONG => g.kw,
                SHEAR_SSP => g.k_omega,
                _ => g.k_jh,
            } as f64;
            let steep = (0..4000)
                .map(|i| shear_envelope(g, (i as f64 * 2.5e-3 * k) as f32, 0.0, false).y as f64)
                .fold(0.0, f64::max);
            assert!(
                steep <= 1.0 / lim * (1.0 + 1e-3),
                "{} > {}",
                steep,
                1.0 / lim
            );
            assert!(
                steep >= 1.0 / lim * (1.0 - 1e-3),
                "{} < {}",
                steep,
                1.0 / lim
            );
        }
    }
}
