//! A side's motor at the sprocket (docs/physics.md, "Motors"): a torque–speed envelope
//! (constant torque up to the base speed, then constant power), a speed loop toward the
//! commanded sprocket speed, and the drive train's inertia, so the sprocket turns as fast as
//! the soil lets it rather than at the commanded speed.

use crate::params::MotorParams;

/// One side's motor state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motor {
    /// Sprocket speed [rad/s].
    pub omega: f32,
    /// Motor torque of the last step [N·m].
    pub torque: f32,
}

/// The most torque the motor gives at sprocket speed `omega` [N·m]: `max_torque_nm` up to
/// the base speed, `power_limit_w`/|ω| above it (never more than `max_torque_nm`).
pub fn available_torque(m: &MotorParams, omega: f32) -> f32 {
    let w = omega.abs();
    if w <= m.base_speed_rad_s {
        m.max_torque_nm
            .min(m.power_limit_w / m.base_speed_rad_s.max(1e-6))
    } else {
        m.max_torque_nm.min(m.power_limit_w / w)
    }
}

impl Motor {
    /// One step of `dt` [s]: the speed loop drives toward `command` [rad/s] against the soil's
    /// `load_nm` (the side's thrust × sprocket radius, resisting the belt), which grows with
    /// ω at up to `soil_damping` [N·m·s/rad]. Both the loop's proportional part and that
    /// growth are implicit in ω, so the step is stable for any gain, soil and dt (taken
    /// explicitly, the soil's thrust, which follows the slip within a step, made the belt
    /// flip between slipping and skidding every other step on firm sand); where the loop's
    /// torque exceeds the envelope at the step's starting speed, the envelope's torque is
    /// applied.
    pub fn step(
        &mut self,
        m: &MotorParams,
        command: f32,
        load_nm: f32,
        soil_damping: f32,
        dt: f32,
    ) {
        let (j, g, c) = (m.inertia_kgm2, m.speed_gain_nms_rad, soil_damping.max(0.0));
        let dw = (g * (command - self.omega) - load_nm) / (j / dt + c + g);
        let torque = g * (command - self.omega - dw);
        let cap = available_torque(m, self.omega);
        if torque.abs() <= cap {
            self.omega += dw;
            self.torque = torque;
        } else {
            self.torque = cap * torque.signum();
            self.omega += (self.torque - load_nm) / (j / dt + c);
        }
    }

    /// Mechanical power of the last step [W].
    pub fn power(&self) -> f32 {
        self.torque * self.omega
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motor() -> MotorParams {
        MotorParams {
            max_torque_nm: 1000.0,
            base_speed_rad_s: 2.0,
            power_limit_w: 2000.0,
            inertia_kgm2: 10.0,
            speed_gain_nms_rad: 1.0e5,
        }
    }

    #[test]
    fn the_envelope_is_constant_torque_then_constant_power() {
        let m = motor();
        assert_eq!(available_torque(&m, 1.0), 1000.0);
        assert_eq!(available_torque(&m, -2.0), 1000.0);
        assert!((available_torque(&m, 4.0) - 500.0).abs() < 1e-3);
        let low = MotorParams {
            power_limit_w: 1000.0,
            ..m
        };
        assert!((available_torque(&low, 1.0) - 500.0).abs() < 1e-3);
    }

    #[test]
    fn unloaded_it_accelerates_at_full_torque_then_at_full_power() {
        let m = motor();
        let mut s = Motor::default();
        let dt = 1e-3;
        let mut t = 0.0;
        while s.omega < 1.9 {
            s.step(&m, 10.0, 0.0, 0.0, dt);
            t += dt;
            assert_eq!(s.torque, 1000.0);
        }
        // ω = T/J·t below the base speed.
        assert!((s.omega - 100.0 * t).abs() < 0.2);
        // Above it ω² grows as 2·P·t/J: the power is the limit all the way to the command.
        // (The envelope is taken at the step's starting speed: at dt = 1e-4 that is a lag of
        // under 0.5 % in power.)
        let (w0, mut t, dt) = (s.omega, 0.0, 1e-4);
        while s.omega < 9.0 {
            s.step(&m, 10.0, 0.0, 0.0, dt);
            t += dt;
            if s.omega > 2.2 {
                assert!((s.power() - 2000.0).abs() < 10.0, "{s:?}");
            }
        }
        let want = (w0 * w0 + 2.0 * 2000.0 * t / 10.0).sqrt();
        assert!((s.omega - want).abs() < 0.05, "{} vs {want}", s.omega);
        // Held at the command once reached, with the load balanced.
        for _ in 0..200_000 {
            s.step(&m, 3.0, 400.0, 0.0, 1e-3);
        }
        assert!(
            (s.omega - 3.0).abs() < 0.01 && (s.torque - 400.0).abs() < 1.0,
            "{s:?}"
        );
    }
}
