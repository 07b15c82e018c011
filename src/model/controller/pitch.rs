//! The gain-scheduled PI collective-pitch controller (F7:271–274,
//! F7:403–484): gain schedule, integral with saturation of the integral state, collective
//! angle limits, per-blade rate limit and the update-interval gate.
//!
//! Owns the integrated speed error (`IntSpdErr`), the per-blade pitch commands (`PitCom`) and
//! the time of the last pitch update (`LastTimePC`). It reads the filtered speed and the
//! measured pitch as arguments; it must not filter, touch torque state or know about records.

use serde::{Deserialize, Serialize};

use super::constants::*;
use super::{interval_elapsed, RateLimitFrom, Variant};

/// Gain-schedule factor GK = 1/(1 + θ/PC_KK) at pitch `pitch_rad` (F7:420). At θ = PC_KK the
/// gains are halved.
pub fn gain_schedule(pitch_rad: f64) -> f64 {
    1.0 / (1.0 + pitch_rad / PC_KK_RAD)
}

/// State of the pitch controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PitchController {
    /// Proportional gain at zero pitch `PC_KP` (s).
    pub kp_s: f64,
    /// Integral gain at zero pitch `PC_KI` (–).
    pub ki: f64,
    /// Integrated generator-speed error `IntSpdErr` (rad of HSS angle).
    pub int_spd_err_rad: f64,
    /// Pitch commands `PitCom(1..3)` (rad).
    pub pitch_cmd_rad: [f64; 3],
    /// Time of the last pitch update `LastTimePC` (s).
    pub last_time_pc_s: f64,
}

impl PitchController {
    /// A controller with `variant`'s gains and zeroed state (as Fortran SAVE variables start).
    pub fn new(variant: Variant) -> Self {
        let (kp_s, ki) = variant.gains();
        PitchController {
            kp_s,
            ki,
            int_spd_err_rad: 0.0,
            pitch_cmd_rad: [0.0; 3],
            last_time_pc_s: 0.0,
        }
    }

    /// First call (F7:272–277): commands = measured pitch; integral set so that the integral
    /// term alone equals blade 1's measured pitch (bumpless start); `LastTimePC = Time − PC_DT`
    /// forces an update on this call with ElapTime = PC_DT.
    pub fn initialise(&mut self, variant: Variant, time_s: f64, measured_pitch_rad: [f64; 3]) {
        let (kp_s, ki) = variant.gains();
        self.kp_s = kp_s;
        self.ki = ki;
        self.pitch_cmd_rad = measured_pitch_rad;
        let gk = gain_schedule(self.pitch_cmd_rad[0]);
        self.int_spd_err_rad = self.pitch_cmd_rad[0] / (gk * self.ki);
        self.last_time_pc_s = time_s - PC_DT_S;
    }

    /// One main-block call. If at least PC_DT has passed since the last update:
    /// PI on filtered speed with GK from blade 1's previous command, integral clamped to
    /// [PC_MinPit, PC_MaxPit]/(GK·KI), collective demand clamped to [PC_MinPit, PC_MaxPit],
    /// then per blade a ±PC_MaxRat rate limit from `rate_limit_from`'s base:
    /// * [`RateLimitFrom::Measured`]: base = measured pitch of that blade, no clamp afterwards
    ///   (F7:453–455, exactly F7/F7b);
    /// * [`RateLimitFrom::Command`]: base = that blade's previous command, then clamped to
    ///   [PC_MinPit, PC_MaxPit] (R:468–472, R5:485–489).
    ///
    /// Otherwise holds. Returns the commands (rad).
    ///
    /// Limits are written `max(lo).min(hi)` like Fortran `MIN(MAX(x, lo), hi)` rather than
    /// `f64::clamp`, which would panic if a bound such as `PC_MaxPit/(GK·KI)` were NaN.
    #[allow(clippy::manual_clamp)]
    pub fn update(
        &mut self,
        time_s: f64,
        gen_speed_f_radps: f64,
        measured_pitch_rad: [f64; 3],
        rate_limit_from: RateLimitFrom,
    ) -> [f64; 3] {
        let elap_time_s = time_s - self.last_time_pc_s;
        if interval_elapsed(time_s, self.last_time_pc_s, PC_DT_S) {
            let gk = gain_schedule(self.pitch_cmd_rad[0]);
            let spd_err_radps = gen_speed_f_radps - PC_REF_SPD_RADPS;
            self.int_spd_err_rad += spd_err_radps * elap_time_s;
            // Explicit max-then-min (not f64::clamp): never panics, same as MIN(MAX(..)).
            self.int_spd_err_rad = self
                .int_spd_err_rad
                .max(PC_MIN_PIT_RAD / (gk * self.ki))
                .min(PC_MAX_PIT_RAD / (gk * self.ki));
            let pit_com_p = (gk * self.kp_s) * spd_err_radps;
            let pit_com_i = (gk * self.ki) * self.int_spd_err_rad;
            let pit_com_t = (pit_com_p + pit_com_i)
                .max(PC_MIN_PIT_RAD)
                .min(PC_MAX_PIT_RAD);
            for (cmd, measured) in self.pitch_cmd_rad.iter_mut().zip(measured_pitch_rad) {
                let base = match rate_limit_from {
                    RateLimitFrom::Measured => measured,
                    RateLimitFrom::Command => *cmd,
                };
                let rate = ((pit_com_t - base) / elap_time_s)
                    .max(-PC_MAX_RAT_RADPS)
                    .min(PC_MAX_RAT_RADPS);
                *cmd = base + rate * elap_time_s;
                if rate_limit_from == RateLimitFrom::Command {
                    *cmd = cmd.max(PC_MIN_PIT_RAD).min(PC_MAX_PIT_RAD);
                }
            }
            self.last_time_pc_s = time_s;
        }
        self.pitch_cmd_rad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn started(variant: Variant, pitch: f64) -> PitchController {
        let mut p = PitchController::new(variant);
        p.initialise(variant, 0.0, [pitch; 3]);
        p
    }

    #[test]
    fn gain_schedule_is_one_at_zero_pitch_and_halves_at_pc_kk() {
        assert_eq!(gain_schedule(0.0), 1.0);
        assert!((gain_schedule(PC_KK_RAD) - 0.5).abs() < 1e-15);
        assert!((gain_schedule(2.0 * PC_KK_RAD) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn integral_is_initialised_from_measured_pitch_of_blade_1() {
        let mut p = PitchController::new(Variant::Oc3Hywind);
        p.initialise(Variant::Oc3Hywind, 5.0, [0.12, 0.3, 0.0]);
        let gk = gain_schedule(0.12);
        assert!((gk - 1.0 / (1.0 + 0.12 / 0.109996498)).abs() < 1e-9);
        let want = 0.12 / (gk * 0.000896514917);
        assert!((p.int_spd_err_rad - want).abs() / want < 1e-8);
        assert!((p.int_spd_err_rad * gk * p.ki - 0.12).abs() < 1e-15);
        assert_eq!(p.pitch_cmd_rad, [0.12, 0.3, 0.0]);
        assert_eq!(p.last_time_pc_s, 5.0 - PC_DT_S);
    }

    #[test]
    fn integral_never_goes_negative() {
        let mut p = started(Variant::Oc3Hywind, 0.0);
        // Far below rated: the integral would go negative; it is held at 0.
        let cmd = p.update(0.0, 60.0, [0.0; 3], RateLimitFrom::Command);
        assert_eq!(p.int_spd_err_rad, 0.0);
        assert_eq!(cmd, [0.0; 3]);
        for i in 1..100 {
            p.update(i as f64 * 0.0125, 60.0, [0.0; 3], RateLimitFrom::Command);
            assert_eq!(p.int_spd_err_rad, 0.0);
        }
    }

    #[test]
    fn integral_upper_bound_is_max_pitch_over_gk_ki() {
        let mut p = started(Variant::Oc3Hywind, 0.0);
        p.int_spd_err_rad = 1e9;
        p.pitch_cmd_rad = [0.2; 3];
        p.update(0.0, 130.0, [0.2; 3], RateLimitFrom::Command);
        let gk = gain_schedule(0.2);
        let bound = 1.57079601 / (gk * 0.000896514917);
        assert!((p.int_spd_err_rad - bound).abs() / bound < 1e-8);
    }

    #[test]
    fn first_update_moves_by_at_most_max_rate_times_pc_dt() {
        // At rated speed from 0.12 rad: the PI asks for more than MaxRat·PC_DT away.
        let mut p = started(Variant::Oc3Hywind, 0.12);
        let cmd = p.update(0.0, 140.0, [0.12; 3], RateLimitFrom::Measured);
        let step = 0.139626294 * 0.00124999997; // 1.745e-4 rad
        for c in cmd {
            assert!((c - (0.12 + step)).abs() < 1e-12, "{c}");
        }
    }

    #[test]
    fn bumpless_start_at_rated_speed_keeps_pitch() {
        // Zero speed error: P = 0, I = measured pitch ⇒ the command equals the measured pitch.
        let mut p = started(Variant::Oc3Hywind, 0.12);
        let cmd = p.update(0.0, PC_REF_SPD_RADPS, [0.12; 3], RateLimitFrom::Measured);
        for c in cmd {
            assert!((c - 0.12).abs() < 1e-15);
        }
    }

    #[test]
    fn pitch_rate_is_limited_to_8_deg_per_s() {
        let mut p = started(Variant::Oc3Hywind, 0.1);
        let mut last = p.pitch_cmd_rad[0];
        for i in 0..200 {
            let t = i as f64 * 0.0125;
            let cmd = p.update(t, 2000.0, [0.0; 3], RateLimitFrom::Command);
            let rate = (cmd[0] - last) / 0.0125;
            assert!(rate <= PC_MAX_RAT_RADPS * (1.0 + 1e-12), "rate {rate}");
            last = cmd[0];
        }
        // 8°/s over 199 × 12.5 ms (+ a first step over 1.25 ms) is well above the start.
        assert!(last > 0.1 + 0.139626294 * 2.0);
    }

    #[test]
    fn collective_demand_is_clamped_to_0_and_90_degrees() {
        // Overspeed with the integral at its bound: demand = PC_MaxPit exactly.
        let mut p = started(Variant::Oc3Hywind, PC_MAX_PIT_RAD);
        for i in 0..10 {
            let cmd = p.update(
                i as f64 * 0.0125,
                500.0,
                [PC_MAX_PIT_RAD; 3],
                RateLimitFrom::Command,
            );
            assert_eq!(cmd, [PC_MAX_PIT_RAD; 3]);
        }
        // Underspeed from 0: demand = 0 exactly.
        let mut p = started(Variant::Oc3Hywind, 0.0);
        let cmd = p.update(0.0, 0.0, [0.0; 3], RateLimitFrom::Measured);
        assert_eq!(cmd, [0.0; 3]);
    }

    #[test]
    fn command_mode_clamps_after_rate_limit_and_measured_mode_does_not() {
        // Measured pitch below 0 with zero demand: the rate limit lands above the measurement.
        let measured = [-0.01; 3];
        let mut m = started(Variant::Oc3Hywind, 0.0);
        let cm = m.update(0.0, 60.0, measured, RateLimitFrom::Measured);
        // F7: base −0.01 + MaxRat·PC_DT, still negative, not clamped.
        assert!((cm[0] - (-0.01 + 0.139626294 * 0.00124999997)).abs() < 1e-12);
        let mut c = started(Variant::Oc3Hywind, 0.0);
        c.pitch_cmd_rad = [-0.01; 3];
        let cc = c.update(0.0, 60.0, measured, RateLimitFrom::Command);
        assert_eq!(cc, [0.0; 3]);
    }

    #[test]
    fn gains_are_the_variant_gains() {
        let p = PitchController::new(Variant::Nrel5mw);
        assert_eq!((p.kp_s, p.ki), (PC_KP_5MW_S, PC_KI_5MW));
        let p = PitchController::new(Variant::Oc3Hywind);
        assert_eq!((p.kp_s, p.ki), (PC_KP_OC3_S, PC_KI_OC3));
    }
}
