//! Sprocket angular-velocity schedules built from RecurDyn-style STEP segments.

use crate::scene::StepSegment;

/// ω(t) from STEP segments [t0, t1, from, to] (deg/s): before the first segment the first
/// `from`; inside a segment the cubic h0 + (h1 − h0)·Δ²·(3 − 2Δ); between and after
/// segments the last `to`.
#[derive(Clone, Debug, Default)]
pub struct Schedule {
    segments: Vec<StepSegment>,
}

impl Schedule {
    /// A schedule from scene segments.
    pub fn new(segments: &[StepSegment]) -> Self {
        Schedule {
            segments: segments.to_vec(),
        }
    }

    /// Sprocket angular velocity at `t` [rad/s].
    pub fn omega(&self, t: f32) -> f32 {
        let Some(first) = self.segments.first() else {
            return 0.0;
        };
        let mut w = first[2];
        for s in &self.segments {
            let [t0, t1, h0, h1] = *s;
            if t < t0 {
                break;
            }
            if t >= t1 {
                w = h1;
                continue;
            }
            let d = (t - t0) / (t1 - t0);
            w = h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d);
            break;
        }
        w.to_radians()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xia_schedule_ramps_holds_and_stops() {
        let s = Schedule::new(&[[0.0, 1.0, 0.0, 126.7606], [44.0, 45.0, 126.7606, 0.0]]);
        assert_eq!(s.omega(-1.0), 0.0);
        assert!((s.omega(0.5) - 63.3803f32.to_radians()).abs() < 1e-6);
        assert!((s.omega(20.0) - 126.7606f32.to_radians()).abs() < 1e-6);
        assert_eq!(s.omega(46.0), 0.0);
        // 126.7606 °/s on a 226 mm pitch radius is 0.5 m/s of belt.
        assert!((s.omega(20.0) * 0.226 - 0.5).abs() < 1e-4);
    }
}
