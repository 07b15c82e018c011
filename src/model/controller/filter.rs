//! The generator-speed low-pass filter (F7:323–328, R:338–343): a first-order
//! exponential smoother whose step is the time since the previous call.
//!
//! Owns the filtered speed and the time of the previous call (`LastTime`). It runs on every
//! main-block call with no update-interval gating, and must not know about torque or pitch.

use serde::{Deserialize, Serialize};

use super::constants::CORNER_FREQ_RADPS;

/// Smoothing factor α = e^(−ωc·Δt) for a step of `dt_s` seconds.
pub fn alpha(dt_s: f64) -> f64 {
    (-dt_s * CORNER_FREQ_RADPS).exp()
}

/// State of the generator-speed filter.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct SpeedFilter {
    /// Filtered high-speed-shaft generator speed `GenSpeedF` (rad/s).
    pub gen_speed_f_radps: f64,
    /// Time of the previous main-block call `LastTime` (s).
    pub last_time_s: f64,
}

impl SpeedFilter {
    /// First call: start at the measured speed (F7:271) and at this call's time (F7:276).
    pub fn initialise(&mut self, time_s: f64, gen_speed_radps: f64) {
        self.gen_speed_f_radps = gen_speed_radps;
        self.last_time_s = time_s;
    }

    /// One main-block call: `GenSpeedF = (1−α)·GenSpeed + α·GenSpeedF` with
    /// α = e^((LastTime − Time)·ωc), then `LastTime = Time` (F7:492).
    /// Returns the new filtered speed (rad/s).
    pub fn update(&mut self, time_s: f64, gen_speed_radps: f64) -> f64 {
        // Written as in F7:325 (EXP((LastTime - Time)*CornerFreq)).
        let a = ((self.last_time_s - time_s) * CORNER_FREQ_RADPS).exp();
        self.gen_speed_f_radps = (1.0 - a) * gen_speed_radps + a * self.gen_speed_f_radps;
        self.last_time_s = time_s;
        self.gen_speed_f_radps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_at_host_step_12p5ms_is_0p980556548() {
        // The reference value is NREL's float32 result; f64 agrees to well within one float32 ulp.
        assert!((alpha(0.0125) - 0.980556548).abs() < 3e-8);
        assert_eq!(alpha(0.0), 1.0);
    }

    #[test]
    fn first_update_after_initialise_keeps_measured_speed() {
        let mut f = SpeedFilter::default();
        f.initialise(3.0, 117.0);
        assert_eq!(f.update(3.0, 117.0), 117.0);
    }

    #[test]
    fn step_response_moves_by_one_minus_alpha() {
        let mut f = SpeedFilter::default();
        f.initialise(0.0, 100.0);
        let y = f.update(0.0125, 110.0);
        let a = alpha(0.0125);
        assert!((y - (100.0 * a + 110.0 * (1.0 - a))).abs() < 1e-12);
        assert!((y - 100.194434).abs() < 1e-5);
        assert_eq!(f.last_time_s, 0.0125);
    }
}
