//! The detector's active excitation (`docs/design/detector.md` §9): a known square-wave voltage
//! added to each blade's valve voltage, so that the spool moves by millimetres even when the
//! pitch loop asks for a tenth of a millimetre, and a valve that cannot follow (VCS, VWV, VEF)
//! shows it within a few calls. Off by default; with it off nothing here runs and every
//! result is bit for bit the same as without this module.
//!
//! The probe of blade b (0-based) over the interval that starts at the k-th command
//! (k = 1 for the first status-1 call) is
//! p_b(k) = +A if ⌊(k + b) / H⌋ is even, −A otherwise,
//! A = `amplitude_v`, H = `hold_calls`: a square wave of period 2H calls (20 Hz at H = 2 and
//! DT = 0.0125 s), each blade one call behind the previous one, so that the three blades'
//! pitch ripples do not add in phase. The value is held over the interval (it enters the PI's
//! output through [`crate::model::actuator::PiTrim::probe_v`], after the trim and before the ±u_max
//! saturation), so the voltage the controller sends — and the detector reads — contains it;
//! the detector needs no other knowledge of it.
//!
//! While a blade's detector statistic is at its threshold and the isolation has not yet named
//! the class, that blade's amplitude is `isolation_amplitude_v` (default 2 u_max, so that the
//! sent voltage is at the saturation ±u_max whatever the PI asks): a spool that stays put
//! under the full drive of the solenoid is seized or unpowered, not held by friction (any
//! friction the valve can overcome is below that drive).

use serde::{Deserialize, Serialize};

use crate::util::error::ConfigError;

/// `detector.excitation`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationConfig {
    /// Add the probe to the valve voltage (false: the controller sends the PI's voltage only).
    pub enabled: bool,
    /// Square-wave amplitude A (V).
    pub amplitude_v: f64,
    /// Calls per half-period H (the probe holds its sign this many calls).
    pub hold_calls: u32,
    /// Amplitude on a blade whose detector statistic is at its threshold while the isolation
    /// has not named the class yet (V; 0: the same as `amplitude_v`). The default, twice the
    /// valve's saturation, puts the sent voltage at ±u_max whatever the PI asks (|u_PI| <
    /// u_max): a full drive no friction counted as VEF can hold.
    pub isolation_amplitude_v: f64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        ExcitationConfig {
            enabled: false,
            amplitude_v: 1.0,
            hold_calls: 2,
            isolation_amplitude_v: 20.0,
        }
    }
}

/// Largest `hold_calls` accepted: a half-period of 64 calls (0.8 s at 80 Hz) is already inside
/// the pitch loop's bandwidth, where the probe would move the blade rather than the spool.
pub const HOLD_CALLS_MAX: u32 = 64;

impl ExcitationConfig {
    /// Check values against the valve's saturation `u_max_v`; errors name the key
    /// (`detector.excitation.<key>`) and the value.
    pub fn check(&self, u_max_v: f64) -> Result<(), ConfigError> {
        let a = self.amplitude_v;
        if !(a.is_finite() && a > 0.0 && a <= u_max_v) {
            return Err(ConfigError::new(
                "detector.excitation.amplitude_v",
                a,
                format!("must be > 0 and <= the valve's saturation u_max = {u_max_v} V"),
            ));
        }
        let i = self.isolation_amplitude_v;
        if !(i.is_finite() && (i == 0.0 || (i >= a && i <= 2.0 * u_max_v))) {
            return Err(ConfigError::new(
                "detector.excitation.isolation_amplitude_v",
                i,
                format!(
                    "must be 0 (none) or within amplitude_v = {a} ... 2 u_max = {} V",
                    2.0 * u_max_v
                ),
            ));
        }
        let h = self.hold_calls;
        if !(1..=HOLD_CALLS_MAX).contains(&h) {
            return Err(ConfigError::new(
                "detector.excitation.hold_calls",
                h,
                format!("must be within 1 ... {HOLD_CALLS_MAX}"),
            ));
        }
        Ok(())
    }
}

/// The probe generator of one turbine: the number of commands issued so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Excitation {
    amplitude_v: f64,
    isolation_amplitude_v: f64,
    hold_calls: u32,
    /// Commands issued since the start (the first status-1 call issues command 1).
    calls: u64,
}

impl Excitation {
    /// None when the excitation is off.
    pub fn new(cfg: &ExcitationConfig) -> Option<Self> {
        cfg.enabled.then_some(Excitation {
            amplitude_v: cfg.amplitude_v,
            isolation_amplitude_v: if cfg.isolation_amplitude_v > 0.0 {
                cfg.isolation_amplitude_v
            } else {
                cfg.amplitude_v
            },
            hold_calls: cfg.hold_calls.max(1),
            calls: 0,
        })
    }

    /// The probe of each blade for the interval after the next command (V), advancing the
    /// count; `isolating[b]`: blade b's detector is at its threshold without a class yet
    /// (the isolation amplitude).
    pub fn next(&mut self, isolating: [bool; 3]) -> [f64; 3] {
        self.calls += 1;
        let mut p = [0.0; 3];
        for (b, v) in p.iter_mut().enumerate() {
            let a = if isolating[b] {
                self.isolation_amplitude_v
            } else {
                self.amplitude_v
            };
            let half = (self.calls + b as u64) / u64::from(self.hold_calls);
            *v = if half % 2 == 0 { a } else { -a };
        }
        p
    }

    pub fn amplitude_v(&self) -> f64 {
        self.amplitude_v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::actuator::params::{PlantParams, Preset};
    use crate::model::actuator::PiTrim;

    fn on(amplitude_v: f64, hold_calls: u32, isolation_amplitude_v: f64) -> Excitation {
        Excitation::new(&ExcitationConfig {
            enabled: true,
            amplitude_v,
            hold_calls,
            isolation_amplitude_v,
        })
        .unwrap()
    }

    #[test]
    fn off_gives_no_generator() {
        assert!(Excitation::new(&ExcitationConfig::default()).is_none());
    }

    #[test]
    fn square_wave_of_period_two_holds_each_blade_one_call_behind_the_previous() {
        let mut e = on(1.5, 2, 0.0);
        let seq: Vec<[f64; 3]> = (0..8).map(|_| e.next([false; 3])).collect();
        // Blade 1 (b = 0): commands 1..8 → ⌊k/2⌋ = 0,1,1,2,2,3,3,4.
        let b1: Vec<f64> = seq.iter().map(|p| p[0]).collect();
        assert_eq!(b1, [1.5, -1.5, -1.5, 1.5, 1.5, -1.5, -1.5, 1.5]);
        for k in 1..8 {
            // Blade b+1 is where blade b was one call later.
            assert_eq!(seq[k - 1][1], seq[k][0]);
            assert_eq!(seq[k - 1][2], seq[k][1]);
        }
        // Zero mean over a period, every value ±A.
        for b in 0..3 {
            let s: f64 = seq[..4].iter().map(|p| p[b]).sum();
            assert_eq!(s, 0.0);
        }
    }

    #[test]
    fn the_isolating_blade_gets_the_isolation_amplitude_with_the_same_sign() {
        let mut a = on(1.0, 1, 10.0);
        let mut b = on(1.0, 1, 10.0);
        for _ in 0..5 {
            let p = a.next([false; 3]);
            let q = b.next([false, true, false]);
            assert_eq!(p[0], q[0]);
            assert_eq!(p[2], q[2]);
            assert_eq!(10.0 * p[1], q[1]);
        }
        // 0: the isolation amplitude is the probe's own.
        let mut c = on(2.0, 3, 0.0);
        assert_eq!(c.next([true; 3]).map(f64::abs), [2.0; 3]);
    }

    #[test]
    fn a_zero_probe_leaves_the_pi_voltage_bit_for_bit_and_a_probe_adds_exactly() {
        let plant = &PlantParams::preset(Preset::Default);
        let mut trims = [PiTrim::NEUTRAL; 2];
        trims[1].gain = 3.5;
        trims[1].friction_mps2 = 120.0;
        trims[1].band_m = 4e-4;
        for t in trims {
            for u in [-0.0, 0.0, 1e-300, -3.7, 12.0, 0.123_456_789] {
                for x in [0.0, -2e-3, 5e-3] {
                    let base = t.apply(plant, u, x);
                    let zero = PiTrim { probe_v: 0.0, ..t };
                    assert_eq!(zero.apply(plant, u, x).to_bits(), base.to_bits());
                    let probed = PiTrim { probe_v: 1.25, ..t };
                    assert_eq!(probed.apply(plant, u, x), base + 1.25);
                }
            }
        }
    }
}
