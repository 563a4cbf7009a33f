//! When an animation's frames come: the span and step of the run they cover
//! ([`Plan`]), the default interval, the refusal of one that gives too many, and the
//! least interval a refusal or a warning names.

use crate::error::Error;
use crate::params::steps_in;

/// At most this many frames in an animation.
pub const MAX_FRAMES: usize = 300;

/// A mission's default frame interval spreads [`MAX_FRAMES`] over this many times the
/// least time its path takes ([`crate::path::Driver::least_time_s`]; within its
/// `sim.duration_s`): room for the belts to slip by up to a half before the frames run out,
/// and should they, the animation stops there and the run says so.
pub const MISSION_LEAST_TIMES: f32 = 2.0;

/// How long the animated run lasts, for spacing its frames.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// The span the default interval spreads the frames over [s]: the run's length after
    /// settling (`sim.duration_s`), for a mission at most [`MISSION_LEAST_TIMES`] times its
    /// path's least time.
    pub run_s: f32,
    /// Its step [s].
    pub dt_s: f32,
    /// Whether `run_s` is only an upper limit (a mission ends when its path is done): an
    /// interval that would give more than [`MAX_FRAMES`] over it is taken, and the frames
    /// stop there ([`super::animation::Animation::cut_note`]).
    pub open_ended: bool,
}

impl Plan {
    /// The plan of the vehicle run `p`: over its `sim.duration_s` at its `sim.dt_s`; a
    /// mission's is open-ended and spans at most [`MISSION_LEAST_TIMES`] times its path's
    /// least time.
    pub fn of(p: &crate::params::Params) -> Self {
        let least = (p.vehicle.as_ref())
            .and_then(crate::path::Driver::of_vehicle)
            .map(|d| d.least_time_s());
        Plan {
            run_s: least.map_or(p.clock.duration_s, |t| {
                p.clock.duration_s.min(MISSION_LEAST_TIMES * t)
            }),
            dt_s: p.clock.dt_s,
            open_ended: least.is_some(),
        }
    }
}

/// The fewest whole steps between frames that keep a run of `run_steps` within
/// [`MAX_FRAMES`] frames (run/(MAX_FRAMES − 1) rounded to whole steps can come out short of
/// it).
fn fewest_steps(run_steps: i64) -> i64 {
    (run_steps as u64).div_ceil(MAX_FRAMES as u64 - 1).max(1) as i64
}

/// [`fewest_steps`] as the interval `--animate-every` takes [s], rounded up to the
/// millisecond a refusal or warning prints.
pub(super) fn least_interval_s(run_steps: i64, dt_s: f32) -> f64 {
    (fewest_steps(run_steps) as f64 * dt_s as f64 * 1000.0).ceil() / 1000.0
}

/// Steps between frames for `--animate-every` `every_s` (default: the fewest whole steps,
/// at least 0.1 s, that keep a run of `run_s` in steps of `dt_s` within [`MAX_FRAMES`]
/// frames); an interval that gives more frames is refused, naming one that does not.
pub(super) fn frame_steps(every_s: Option<f32>, plan: &Plan) -> Result<i64, Error> {
    let dt_s = plan.dt_s;
    let run_steps = steps_in(plan.run_s, dt_s).max(0);
    let every_steps = match every_s {
        Some(e) if !(e.is_finite() && e > 0.0) => {
            return Err(Error::Argument(format!(
                "--animate-every {e}: allowed > 0 seconds"
            )))
        }
        Some(e) => steps_in(e, dt_s).max(1),
        None => fewest_steps(run_steps).max(steps_in(0.1, dt_s)),
    };
    let n = run_steps / every_steps + 1;
    if n as usize > MAX_FRAMES && !plan.open_ended {
        return Err(Error::Argument(format!(
            "--animate-every {}: {n} frames, at most {MAX_FRAMES}; use at least {:.3} s",
            every_s.unwrap_or_default(),
            least_interval_s(run_steps, dt_s)
        )));
    }
    Ok(every_steps)
}

#[cfg(test)]
mod tests {
    /// The default interval keeps every run within MAX_FRAMES, where run/(MAX_FRAMES − 1)
    /// rounds to a step short of it (45 s at 0.1 s / 6: 0.1505 s is 9 steps, 301 frames);
    /// a refused interval names one that is taken.
    #[test]
    fn the_default_frame_interval_keeps_within_the_frame_limit() {
        use super::{frame_steps, Plan, MAX_FRAMES};
        let plan = |run_s: f32, dt_s: f32, open_ended: bool| Plan {
            run_s,
            dt_s,
            open_ended,
        };
        for (run, dt) in [
            (45.0f32, 0.0166667f32),
            (45.0, 0.0090909),
            (900.0, 0.01),
            (1.0, 0.001),
        ] {
            let k = frame_steps(None, &plan(run, dt, false)).unwrap();
            let steps = crate::params::steps_in(run, dt);
            assert!(steps / k < MAX_FRAMES as i64, "{run} s at {dt}: every {k}");
            assert!(k as f32 * dt >= 0.1 - 1e-6);
        }
        let e = frame_steps(Some(0.15), &plan(45.0, 0.0166667, false))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("301 frames") && e.contains("use at least 0.167 s"),
            "{e}"
        );
        assert!(frame_steps(Some(0.167), &plan(45.0, 0.0166667, false)).is_ok());
        // A mission's duration is an upper limit: the interval is taken as given.
        assert_eq!(
            frame_steps(Some(0.15), &plan(45.0, 0.0166667, true)).unwrap(),
            9
        );
    }
}
