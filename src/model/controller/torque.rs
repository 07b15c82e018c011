//! The variable-speed generator-torque controller (F7:151–158,
//! F7:338–393): the five-region torque–speed law, the maximum-torque clamp, the torque-rate
//! limit and the update-interval gate.
//!
//! Owns the derived torque-law constants, the last torque demand (`LastGenTrq`) and the time
//! of the last torque update (`LastTimeVS`). It reads the filtered speed and blade 1's last
//! pitch command as arguments; it must not filter, touch pitch state or know about records.

use serde::{Deserialize, Serialize};

use super::constants::*;
use super::{interval_elapsed, Variant};

/// Which part of the torque–speed curve applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Region {
    /// Below cut-in speed: zero torque.
    Region1,
    /// Linear start-up ramp from cut-in to the start of region 2.
    Region1Half,
    /// Optimal tip-speed ratio: k·ω².
    Region2,
    /// Induction-generator-like line up to rated speed.
    Region2Half,
    /// Above rated speed, or blade-1 pitch command at or above 1°.
    Region3,
}

/// The torque–speed law of one variant with its derived constants (F7:151–158).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TorqueLaw {
    /// Gain set and region-3 law.
    pub variant: Variant,
    /// Synchronous speed of the region-2½ line `VS_SySp` (rad/s).
    pub sy_sp_radps: f64,
    /// Region-1½ slope `VS_Slope15` (N·m/(rad/s)).
    pub slope15_nm_per_radps: f64,
    /// Region-2½ slope `VS_Slope25` (N·m/(rad/s)).
    pub slope25_nm_per_radps: f64,
    /// Region 2 / 2½ transition speed `VS_TrGnSp` (rad/s).
    pub tr_gn_sp_radps: f64,
}

impl TorqueLaw {
    /// Derived constants as the first call computes them (F7:151–158, R:166–173). They are
    /// evaluated in f64 from the float32 parameters and not rounded back to float32.
    pub fn new(variant: Variant) -> Self {
        let sy_sp = VS_RT_GN_SP_RADPS / (1.0 + 0.01 * VS_SL_PC_PCT);
        let slope15 = (VS_RGN2K_NM_PER_RADPS2 * VS_RGN2_SP_RADPS * VS_RGN2_SP_RADPS)
            / (VS_RGN2_SP_RADPS - VS_CT_IN_SP_RADPS);
        // F7:153 (OC3: PC_RefSpd) vs F7b:153 (5MW: VS_RtGnSp).
        let rated_torque = match variant {
            Variant::Oc3Hywind => VS_RT_PWR_W / PC_REF_SPD_RADPS,
            Variant::Nrel5mw => VS_RT_PWR_W / VS_RT_GN_SP_RADPS,
        };
        let slope25 = rated_torque / (VS_RT_GN_SP_RADPS - sy_sp);
        let k = VS_RGN2K_NM_PER_RADPS2;
        let tr_gn_sp = if k == 0.0 {
            sy_sp
        } else {
            (slope25 - (slope25 * (slope25 - 4.0 * k * sy_sp)).sqrt()) / (2.0 * k)
        };
        TorqueLaw {
            variant,
            sy_sp_radps: sy_sp,
            slope15_nm_per_radps: slope15,
            slope25_nm_per_radps: slope25,
            tr_gn_sp_radps: tr_gn_sp,
        }
    }

    /// Region for filtered speed `gen_speed_f_radps` and blade 1's previous pitch command
    /// `pitch_cmd1_rad` (F7:351–367). Tests in this order: region 3 (`>=`), region 1 (`<=`),
    /// 1½ (`<`), 2 (`<`), else 2½.
    pub fn region(&self, gen_speed_f_radps: f64, pitch_cmd1_rad: f64) -> Region {
        let w = gen_speed_f_radps;
        if w >= VS_RT_GN_SP_RADPS || pitch_cmd1_rad >= VS_RGN3MP_RAD {
            Region::Region3
        } else if w <= VS_CT_IN_SP_RADPS {
            Region::Region1
        } else if w < VS_RGN2_SP_RADPS {
            Region::Region1Half
        } else if w < self.tr_gn_sp_radps {
            Region::Region2
        } else {
            Region::Region2Half
        }
    }

    /// Torque demand of the law before rate limiting, including the `VS_MaxTq` upper clamp
    /// (F7:351–370). There is no lower clamp.
    pub fn torque_nm(&self, gen_speed_f_radps: f64, pitch_cmd1_rad: f64) -> f64 {
        let w = gen_speed_f_radps;
        let t = match self.region(w, pitch_cmd1_rad) {
            Region::Region3 => match self.variant {
                Variant::Oc3Hywind => VS_RT_PWR_W / PC_REF_SPD_RADPS, // F7:353
                Variant::Nrel5mw => VS_RT_PWR_W / w,                  // F7b:353
            },
            Region::Region1 => 0.0,
            Region::Region1Half => self.slope15_nm_per_radps * (w - VS_CT_IN_SP_RADPS),
            Region::Region2 => VS_RGN2K_NM_PER_RADPS2 * w * w,
            Region::Region2Half => self.slope25_nm_per_radps * (w - self.sy_sp_radps),
        };
        t.min(VS_MAX_TQ_NM)
    }
}

/// State of the torque controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TorqueController {
    /// The torque–speed law (derived constants are SAVEd state in the Fortran).
    pub law: TorqueLaw,
    /// Last torque demand `LastGenTrq` (N·m); what record 47 carries.
    pub last_gen_torque_nm: f64,
    /// Time of the last torque update `LastTimeVS` (s).
    pub last_time_vs_s: f64,
}

impl TorqueController {
    /// A controller for `variant` with zeroed state (as Fortran SAVE variables start).
    pub fn new(variant: Variant) -> Self {
        TorqueController {
            law: TorqueLaw::new(variant),
            last_gen_torque_nm: 0.0,
            last_time_vs_s: 0.0,
        }
    }

    /// First call (F7:278): `LastTimeVS = Time − VS_DT`, which forces an update on this call
    /// with ElapTime = VS_DT. `LastGenTrq` is set by that update, so it is only
    /// zeroed here.
    pub fn initialise(&mut self, variant: Variant, time_s: f64) {
        self.law = TorqueLaw::new(variant);
        self.last_gen_torque_nm = 0.0;
        self.last_time_vs_s = time_s - VS_DT_S;
    }

    /// One main-block call. If at least VS_DT has passed since the last update,
    /// evaluates the law, rate-limits it to ±VS_MaxRat from the last demand (not on the first
    /// call, F7:371) and stores it; otherwise holds. Returns `LastGenTrq` (N·m).
    pub fn update(
        &mut self,
        time_s: f64,
        gen_speed_f_radps: f64,
        pitch_cmd1_rad: f64,
        first_call: bool,
    ) -> f64 {
        let elap_time_s = time_s - self.last_time_vs_s;
        if interval_elapsed(time_s, self.last_time_vs_s, VS_DT_S) {
            let target = self.law.torque_nm(gen_speed_f_radps, pitch_cmd1_rad);
            if first_call {
                self.last_gen_torque_nm = target;
            }
            let rate = ((target - self.last_gen_torque_nm) / elap_time_s)
                .clamp(-VS_MAX_RAT_NMPS, VS_MAX_RAT_NMPS);
            self.last_gen_torque_nm += rate * elap_time_s;
            self.last_time_vs_s = time_s;
        }
        self.last_gen_torque_nm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: f64, want: f64, rel: f64) {
        assert!(
            ((got - want) / want).abs() < rel,
            "got {got}, want {want} (rel {rel})"
        );
    }

    #[test]
    fn derived_constants_match_spec_section_3_for_both_variants() {
        let oc3 = TorqueLaw::new(Variant::Oc3Hywind);
        let onshore = TorqueLaw::new(Variant::Nrel5mw);
        // The reference values are NREL's float32 results; f64 evaluation agrees to a few float32 ulps.
        for l in [oc3, onshore] {
            close(l.sy_sp_radps, 110.618629, 1e-7);
            close(l.slope15_nm_per_radps, 921.830261, 1e-7);
        }
        // VS_RtGnSp − VS_SySp cancels digits, so the slopes differ by ~3e-7 relative.
        close(oc3.slope25_nm_per_radps, 3895.68457, 5e-7);
        close(onshore.slope25_nm_per_radps, 3935.03491, 5e-7);
        close(oc3.tr_gn_sp_radps, 119.112663, 5e-7);
        close(onshore.tr_gn_sp_radps, 119.013748, 5e-7);
    }

    #[test]
    fn region1_gives_zero_torque_up_to_and_including_cut_in() {
        let l = TorqueLaw::new(Variant::Oc3Hywind);
        assert_eq!(l.region(VS_CT_IN_SP_RADPS, 0.0), Region::Region1);
        assert_eq!(l.torque_nm(VS_CT_IN_SP_RADPS, 0.0), 0.0);
        assert_eq!(l.torque_nm(10.0, 0.0), 0.0);
        assert_eq!(l.torque_nm(-5.0, 0.0), 0.0);
    }

    #[test]
    fn region1half_is_a_ramp_of_slope15_reaching_k_omega_squared_at_rgn2sp() {
        let l = TorqueLaw::new(Variant::Oc3Hywind);
        let w = 80.0;
        assert_eq!(l.region(w, 0.0), Region::Region1Half);
        close(l.torque_nm(w, 0.0), 921.830261 * (80.0 - 70.1622391), 1e-7);
        // Continuity with region 2 at VS_Rgn2Sp: k·91.210907² = 19403.28 N·m.
        let just_below = VS_RGN2_SP_RADPS - 1e-9;
        close(
            l.torque_nm(just_below, 0.0),
            2.33228707 * 91.210907f64.powi(2),
            1e-7,
        );
        assert_eq!(l.region(VS_RGN2_SP_RADPS, 0.0), Region::Region2);
    }

    #[test]
    fn region2_is_k_omega_squared_below_transition_speed() {
        for v in [Variant::Oc3Hywind, Variant::Nrel5mw] {
            let l = TorqueLaw::new(v);
            assert_eq!(l.region(100.0, 0.0), Region::Region2);
            close(l.torque_nm(100.0, 0.0), 23322.8707, 1e-8);
            assert_eq!(l.region(l.tr_gn_sp_radps, 0.0), Region::Region2Half);
        }
        // Torque at the transition: 33090.1 (OC3) and 33035.1 (5MW) N·m.
        let oc3 = TorqueLaw::new(Variant::Oc3Hywind);
        close(oc3.torque_nm(oc3.tr_gn_sp_radps - 1e-9, 0.0), 33090.1, 2e-6);
        let onshore = TorqueLaw::new(Variant::Nrel5mw);
        close(
            onshore.torque_nm(onshore.tr_gn_sp_radps - 1e-9, 0.0),
            33035.1,
            2e-6,
        );
    }

    #[test]
    fn region2half_line_meets_rated_torque_at_rated_speed() {
        let oc3 = TorqueLaw::new(Variant::Oc3Hywind);
        let w = 120.0;
        assert_eq!(oc3.region(w, 0.0), Region::Region2Half);
        let line = oc3.slope25_nm_per_radps * (120.0 - oc3.sy_sp_radps);
        assert_eq!(oc3.torque_nm(w, 0.0), line);
        // Float32 constants: 3895.68457 · (120 − 110.618629).
        close(line, 3895.68457 * (120.0 - 110.618629), 3e-7);
        let below_rated = VS_RT_GN_SP_RADPS - 1e-9;
        close(oc3.torque_nm(below_rated, 0.0), 43093.54, 1e-6);
        let onshore = TorqueLaw::new(Variant::Nrel5mw);
        close(onshore.torque_nm(below_rated, 0.0), 43528.83, 1e-6);
    }

    #[test]
    fn region3_oc3_is_constant_torque_and_5mw_is_constant_power() {
        let oc3 = TorqueLaw::new(Variant::Oc3Hywind);
        let onshore = TorqueLaw::new(Variant::Nrel5mw);
        for w in [VS_RT_GN_SP_RADPS, 122.9096, 130.0, 140.0] {
            assert_eq!(oc3.region(w, 0.0), Region::Region3);
            close(oc3.torque_nm(w, 0.0), 43093.543, 1e-7);
            close(onshore.torque_nm(w, 0.0), 5296610.0 / w, 1e-7);
        }
        close(onshore.torque_nm(VS_RT_GN_SP_RADPS, 0.0), 43528.83, 1e-6);
    }

    #[test]
    fn region3_is_entered_by_pitch_command_at_or_above_one_degree_at_any_speed() {
        let oc3 = TorqueLaw::new(Variant::Oc3Hywind);
        assert_eq!(oc3.region(50.0, VS_RGN3MP_RAD), Region::Region3);
        assert_eq!(oc3.region(50.0, VS_RGN3MP_RAD - 1e-9), Region::Region1);
        close(oc3.torque_nm(50.0, 0.02), 43093.543, 1e-7);
        // 5MW: P/ω exceeds VS_MaxTq below 111.736 rad/s and is clamped; P/0 = +Inf → MaxTq.
        let onshore = TorqueLaw::new(Variant::Nrel5mw);
        assert_eq!(onshore.torque_nm(100.0, 0.02), VS_MAX_TQ_NM);
        assert_eq!(onshore.torque_nm(0.0, 1.5), VS_MAX_TQ_NM);
        close(onshore.torque_nm(112.0, 0.02), 5296610.0 / 112.0, 1e-7);
        // Standstill feathered, OC3: constant torque.
        close(oc3.torque_nm(0.0, 1.5), 43093.543, 1e-7);
    }

    #[test]
    fn max_torque_clamp_is_47402p91() {
        assert!((VS_MAX_TQ_NM - 47402.9102).abs() < 1e-3);
        let onshore = TorqueLaw::new(Variant::Nrel5mw);
        // VS_RtPwr/ω reaches VS_MaxTq at 111.736 rad/s.
        assert_eq!(onshore.torque_nm(111.7, 0.05), VS_MAX_TQ_NM);
        assert!(onshore.torque_nm(111.8, 0.05) < VS_MAX_TQ_NM);
    }

    #[test]
    fn first_update_is_not_rate_limited_then_rate_is_15000_nm_per_s() {
        let mut t = TorqueController::new(Variant::Oc3Hywind);
        t.initialise(Variant::Oc3Hywind, 0.0);
        // First call: straight to the law's torque, 43093.54 in region 3.
        let q0 = t.update(0.0, 125.0, 0.0, true);
        close(q0, 43093.543, 1e-7);
        // Drop to region 1: falls by at most 15000 N·m/s × 0.0125 s = 187.5 N·m.
        let q1 = t.update(0.0125, 60.0, 0.0, false);
        close(q0 - q1, 187.5, 1e-6);
        // Back up: rises by at most 187.5 N·m per 12.5 ms too.
        let q2 = t.update(0.025, 125.0, 0.0, false);
        close(q2 - q1, 187.5, 1e-6);
        assert_eq!(t.last_gen_torque_nm, q2);
    }

    #[test]
    fn update_is_skipped_and_held_until_vs_dt_has_passed() {
        let mut t = TorqueController::new(Variant::Oc3Hywind);
        t.initialise(Variant::Oc3Hywind, 0.0);
        let q0 = t.update(0.0, 100.0, 0.0, true);
        let held = t.update(0.0005, 60.0, 0.0, false);
        assert_eq!(held, q0);
        assert_eq!(t.last_time_vs_s, 0.0);
    }
}
