//! Simulation time in f64 from the host's float32 time record.
//!
//! Hosts send time as float32 (record 2). float32 has 24 significant bits, so from
//! 2^24·DT·(some fraction) on it can no longer resolve one communication interval: at
//! DT = 12.5 ms the float32 spacing reaches 1/32 s at 262 144 s, and the sent time then stalls
//! on every other call. NREL's original then divides a zero interval by zero.
//!
//! [`HostClock`] keeps the time in f64. While float32 resolves DT to 1 % (its spacing at the
//! current time is at most DT/100) the host's time is used exactly as sent, so short runs are
//! unchanged bit for bit. Beyond that the time is counted: anchor + n·DT, with n the number of
//! calls since the anchor, as long as the host's time agrees with it to the float32 spacing;
//! the previous call's time sent again (to float32) keeps the time; any other host time (a DT
//! change, a jump) becomes the new anchor. Where float32 cannot resolve even one DT (its
//! spacing ≥ DT), a repeated time cannot be told from a stalled one and counts as a step.
//! A zero interval is treated by the controller and the actuators as "nothing has elapsed".
//!
//! Owns only this bookkeeping; it knows nothing of records or controllers.

use serde::{Deserialize, Serialize};

/// Largest |time| accepted (s), about 31.7 years: f64 still resolves 1 µs there, and a larger
/// time is a broken record, not a simulation.
pub const MAX_TIME_S: f64 = 1.0e9;

/// Spacing of float32 numbers at `x` (the gap to the next larger magnitude).
pub fn f32_spacing(x: f64) -> f64 {
    let a = (x.abs() as f32).max(f32::MIN_POSITIVE);
    let next = f32::from_bits(a.to_bits() + 1);
    (next - a) as f64
}

/// Host time, reconstructed in f64.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HostClock {
    /// Time of the last anchor (s): a host time taken as sent.
    anchor_s: f64,
    /// Calls counted since the anchor.
    steps: u64,
    /// The current time (s).
    now_s: f64,
}

impl HostClock {
    /// Start at the host's time of the first call.
    pub fn start(host_time_s: f64) -> Self {
        HostClock {
            anchor_s: host_time_s,
            steps: 0,
            now_s: host_time_s,
        }
    }

    /// The current time (s).
    pub fn now_s(&self) -> f64 {
        self.now_s
    }

    /// The clock after a call with host time `host_time_s` (float32, widened) and
    /// communication interval `dt_s`. Pure: the caller commits it when the call succeeds.
    pub fn next(&self, host_time_s: f64, dt_s: f64) -> HostClock {
        let q = f32_spacing(host_time_s.abs().max(self.now_s.abs()));
        if dt_s.is_finite() && dt_s > 0.0 && q > 0.01 * dt_s {
            let steps = self.steps + 1;
            let counted = self.anchor_s + steps as f64 * dt_s;
            if (counted - host_time_s).abs() <= q {
                return HostClock {
                    anchor_s: self.anchor_s,
                    steps,
                    now_s: counted,
                };
            }
            // The host sent the time of the previous call again (to float32): nothing elapsed.
            if (self.now_s - host_time_s).abs() <= q {
                return *self;
            }
        }
        HostClock::start(host_time_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacing_of_float32() {
        assert_eq!(f32_spacing(1.0), f32::EPSILON as f64);
        assert_eq!(f32_spacing(262_144.0), 1.0 / 32.0);
        assert_eq!(f32_spacing(-262_144.0), 1.0 / 32.0);
    }

    #[test]
    fn short_runs_use_the_host_time_exactly() {
        let mut c = HostClock::start(0.0);
        for k in 1..48_000 {
            let t = (k as f32 * 0.0125f32) as f64;
            c = c.next(t, 0.0125f32 as f64);
            assert_eq!(c.now_s(), t);
        }
    }

    #[test]
    fn a_stalled_float32_time_is_counted_on() {
        let dt = 0.0125;
        let t0 = 262_144.0;
        let mut c = HostClock::start(t0);
        for k in 1..10_000u64 {
            let exact = t0 + k as f64 * dt;
            c = c.next(exact as f32 as f64, dt);
            assert!(
                (c.now_s() - exact).abs() < 1e-9,
                "{k}: {} vs {exact}",
                c.now_s()
            );
        }
    }

    #[test]
    fn a_jump_re_anchors_and_a_repeat_holds_when_float32_resolves_dt() {
        let c = HostClock::start(100.0).next(100.0125, 0.0125);
        assert_eq!(c.next(100.0125, 0.0125).now_s(), 100.0125);
        let j = HostClock::start(70_000.0).next(70_010.0, 0.0125);
        assert_eq!(j.now_s(), 70_010.0);
        // Counted on to 20 000.0125; the host repeats its float32 time 20 000.0117.
        let c = HostClock::start(20_000.0).next((20_000.012_5_f64 as f32) as f64, 0.0125);
        assert_eq!(c.now_s(), 20_000.012_5);
        assert_eq!(c.next((20_000.012_5_f64 as f32) as f64, 0.0125), c);
    }
}
