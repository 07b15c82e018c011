//! The NREL 5-MW baseline controller (Jonkman et al. 2009, NREL/TP-500-38060) with the
//! OC3-Hywind changes (Jonkman 2010, NREL/TP-500-47535): generator-speed filter, five-region
//! torque law, gain-scheduled PI collective pitch with integral saturation, rate and angle
//! limits, update-interval gating and first-call initialisation, reproduced as NREL's
//! compiled FAST v7 Fortran (`DISCON_OC3Hywind.f90`, "F7") behaves.
//!
//! Owns only controller state, split by block: [`filter::SpeedFilter`],
//! [`torque::TorqueController`], [`pitch::PitchController`]; [`BaselineController`] composes
//! them in the Fortran order (filter → torque → pitch). It knows nothing of
//! avrSWAP, status −1, files, messages or the actuator, allocates nothing, does no I/O and
//! has no globals.
//!
//! Numerics: internals are f64; inputs are float32 host values widened exactly;
//! constants are the float32 values of NREL's `REAL(4), PARAMETER`s ([`constants`]).
//! Replaying the FAST v7 reference trace (`fixtures/nrel-baseline/above_rated_600s.*`, 48 001
//! calls) gives max deviations of 2.5e-7 rad pitch / 3.1e-5 N·m torque with file pitch fed
//! back (`csvpitch`, [`RateLimitFrom::Measured`]) and 5.5e-7 rad / 0.19 N·m with own demands
//! fed back (`echopitch`, either base), against tolerances of 2e-5 rad / 0.5 N·m.

pub mod constants;
pub mod filter;
pub mod pitch;
pub mod torque;

#[cfg(test)]
mod replay_tests;

use serde::{Deserialize, Serialize};

pub use constants::{PC_DT_S, VS_DT_S};
pub use filter::SpeedFilter;
pub use pitch::{gain_schedule, PitchController};
pub use torque::{Region, TorqueController, TorqueLaw};

/// Which gain set and region-3 torque law.
///
/// Both variants use the FAST v7 update interval PC_DT = VS_DT = 0.00125 s
/// ([`constants::PC_DT_S`]; F7:43, F7b:43); the later 5MW copies V8 and R5 use 0.000125 s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Variant {
    /// Detuned gains (ωn = 0.2 rad/s), constant torque above rated (default; the paper's).
    #[default]
    #[serde(rename = "oc3-hywind")]
    Oc3Hywind,
    /// Onshore gains (ωn = 0.6 rad/s), constant power above rated.
    #[serde(rename = "nrel-5mw")]
    Nrel5mw,
}

impl Variant {
    /// The name the config file uses for this variant (`controller.variant`).
    pub fn config_name(self) -> &'static str {
        match self {
            Variant::Oc3Hywind => "oc3-hywind",
            Variant::Nrel5mw => "nrel-5mw",
        }
    }

    /// Pitch PI gains at zero pitch, `(PC_KP (s), PC_KI (–))` (F7:44–46, F7b:44–46).
    pub fn gains(self) -> (f64, f64) {
        match self {
            Variant::Oc3Hywind => (constants::PC_KP_OC3_S, constants::PC_KI_OC3),
            Variant::Nrel5mw => (constants::PC_KP_5MW_S, constants::PC_KI_5MW),
        }
    }
}

/// Where the per-blade pitch-rate limit starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum RateLimitFrom {
    /// From the previous command PitCom(K), then clamped to [PC_MinPit, PC_MaxPit] after the
    /// rate limit (current OpenFAST regression copy R/R5: R:468–472, R5:485–489). Default.
    #[default]
    #[serde(rename = "command")]
    Command,
    /// From the measured pitch BlPitch(K), with no clamp afterwards (FAST v7 exactly:
    /// F7:453–455). A blade's command then stays within PC_MaxRat·Δt of its measurement.
    #[serde(rename = "measured")]
    Measured,
}

impl RateLimitFrom {
    /// The name the config file uses (`controller.pitch_rate_limit_from`).
    pub fn config_name(self) -> &'static str {
        match self {
            RateLimitFrom::Command => "command",
            RateLimitFrom::Measured => "measured",
        }
    }
}

/// What the controller reads each call (SI).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurements {
    /// Simulation time (s). Arrives as float32 from the host; passed here exactly.
    pub time_s: f64,
    /// Measured high-speed-shaft generator speed (rad/s).
    pub gen_speed_radps: f64,
    /// Measured pitch of blades 1–3 (rad).
    pub pitch_rad: [f64; 3],
}

/// What the controller demands each call (SI).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Demands {
    /// Pitch command β_C of blades 1–3 (rad).
    pub pitch_rad: [f64; 3],
    /// Generator torque demand (N·m, high-speed shaft).
    pub gen_torque_nm: f64,
}

/// One baseline controller instance; all its state is in this plain struct.
///
/// A fresh instance (from [`BaselineController::new`]) has zeroed state like Fortran SAVE
/// variables; call [`BaselineController::initialise`] on the status-0 call before any
/// [`BaselineController::step`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaselineController {
    pub variant: Variant,
    pub rate_limit_from: RateLimitFrom,
    /// Generator-speed filter state (`GenSpeedF`, `LastTime`).
    pub filter: SpeedFilter,
    /// Torque-controller state (derived constants, `LastGenTrq`, `LastTimeVS`).
    pub torque: TorqueController,
    /// Pitch-controller state (gains, `IntSpdErr`, `PitCom`, `LastTimePC`).
    pub pitch: PitchController,
}

/// The update gate `Time·OnePlusEps − LastTimeXX ≥ XX_DT` (F7:340, F7:405).
///
/// Two departures from the Fortran, both invisible for the usual t ≥ 0 with time advancing:
/// the float32 slack is `|Time|·ε`, so that a negative time does not close the gate; and the
/// gate stays shut unless time has strictly advanced, because the update divides by the
/// elapsed time (at t ≳ 10 486 s the slack alone exceeds PC_DT, and NREL's code then divides
/// zero by zero when a host repeats a time).
fn interval_elapsed(time_s: f64, last_update_s: f64, dt_s: f64) -> bool {
    time_s > last_update_s
        && time_s + time_s.abs() * (constants::ONE_PLUS_EPS - 1.0) - last_update_s >= dt_s
}

impl BaselineController {
    /// An uninitialised controller: derived constants and gains of `variant`, all other state
    /// zero. Changing `variant` afterwards takes effect at the next [`Self::initialise`].
    pub fn new(variant: Variant, rate_limit_from: RateLimitFrom) -> Self {
        BaselineController {
            variant,
            rate_limit_from,
            filter: SpeedFilter::default(),
            torque: TorqueController::new(variant),
            pitch: PitchController::new(variant),
        }
    }

    /// Status-0 call: initialise from the measurements and run the first update, exactly as
    /// NREL's code does (ElapTime = PC_DT on this call). Re-initialises fully when called again.
    ///
    /// F7:151–158, 271–278: derived constants and gains from `self.variant`;
    /// filtered speed = measured speed; commands = measured pitch; integral =
    /// θ₁/(GK·PC_KI) from blade 1's measured pitch; `LastTimePC/VS = Time − PC_DT/VS_DT`.
    /// Then the main block with the torque not rate limited (F7:371). The
    /// returned demands are this call's outputs (records 42–45 and 47 on status 0).
    pub fn initialise(&mut self, m: &Measurements) -> Demands {
        self.filter.initialise(m.time_s, m.gen_speed_radps);
        self.torque.initialise(self.variant, m.time_s);
        self.pitch.initialise(self.variant, m.time_s, m.pitch_rad);
        self.main_block(m, true)
    }

    /// Status ≥ 1 call.
    ///
    /// The filter runs on every call; torque and pitch update only when at
    /// least VS_DT / PC_DT has passed since their last update and hold otherwise.
    pub fn step(&mut self, m: &Measurements) -> Demands {
        self.main_block(m, false)
    }

    /// The torque law of this controller's variant at filtered speed and blade-1 command,
    /// before rate limiting (clamped to VS_MaxTq).
    pub fn torque_law(&self, gen_speed_f_radps: f64, pitch_cmd1_rad: f64) -> f64 {
        self.torque.law.torque_nm(gen_speed_f_radps, pitch_cmd1_rad)
    }

    /// Filter → torque (with blade 1's *previous* command) → pitch.
    fn main_block(&mut self, m: &Measurements, first_call: bool) -> Demands {
        let speed_f = self.filter.update(m.time_s, m.gen_speed_radps);
        let gen_torque_nm =
            self.torque
                .update(m.time_s, speed_f, self.pitch.pitch_cmd_rad[0], first_call);
        let pitch_rad = self
            .pitch
            .update(m.time_s, speed_f, m.pitch_rad, self.rate_limit_from);
        Demands {
            pitch_rad,
            gen_torque_nm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_names_are_what_the_config_file_accepts() {
        for v in [Variant::Oc3Hywind, Variant::Nrel5mw] {
            let json = format!("\"{}\"", v.config_name());
            assert_eq!(serde_json::to_string(&v).unwrap(), json);
            assert_eq!(serde_json::from_str::<Variant>(&json).unwrap(), v);
        }
        for r in [RateLimitFrom::Command, RateLimitFrom::Measured] {
            let json = format!("\"{}\"", r.config_name());
            assert_eq!(serde_json::to_string(&r).unwrap(), json);
            assert_eq!(serde_json::from_str::<RateLimitFrom>(&json).unwrap(), r);
        }
    }

    fn meas(time_s: f64, speed: f64, pitch: f64) -> Measurements {
        Measurements {
            time_s,
            gen_speed_radps: speed,
            pitch_rad: [pitch; 3],
        }
    }

    #[test]
    fn first_call_is_bumpless_and_step_limited_to_max_rate_times_pc_dt() {
        for from in [RateLimitFrom::Measured, RateLimitFrom::Command] {
            // Exactly rated speed: zero error, integral = measured pitch ⇒ no move.
            let mut c = BaselineController::new(Variant::Oc3Hywind, from);
            let d = c.initialise(&meas(0.0, constants::PC_REF_SPD_RADPS, 0.12));
            for p in d.pitch_rad {
                assert!((p - 0.12).abs() < 1e-15);
            }
            // Large overspeed: first step is MaxRat·PC_DT = 1.745e-4 rad.
            let d = c.initialise(&meas(0.0, 200.0, 0.12));
            for p in d.pitch_rad {
                assert!((p - (0.12 + 0.139626294 * 0.00124999997)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn first_call_matches_the_fixture_first_row() {
        // Row 0 of the reference: speed 117.9096, pitch 0.12 ⇒ 0.119825467 rad, 43093.543 N·m.
        let mut c = BaselineController::new(Variant::Oc3Hywind, RateLimitFrom::Measured);
        let d = c.initialise(&Measurements {
            time_s: 0.0,
            gen_speed_radps: 117.9096_f32 as f64,
            pitch_rad: [0.12_f32 as f64; 3],
        });
        for p in d.pitch_rad {
            assert!((p - 0.119825467).abs() < 1e-8, "{p}");
        }
        assert!((d.gen_torque_nm - 43093.543).abs() < 1e-2);
    }

    #[test]
    fn first_call_torque_is_not_rate_limited() {
        let mut c = BaselineController::new(Variant::Oc3Hywind, RateLimitFrom::Command);
        let d = c.initialise(&meas(10.0, 100.0, 0.0));
        let k = constants::VS_RGN2K_NM_PER_RADPS2;
        assert!((d.gen_torque_nm - k * 100.0 * 100.0).abs() < 1e-9);
        assert!((d.gen_torque_nm - 23322.8707).abs() < 1e-3);
    }

    #[test]
    fn reinitialise_resets_all_state() {
        let mut fresh = BaselineController::new(Variant::Nrel5mw, RateLimitFrom::Measured);
        let mut used = fresh.clone();
        used.initialise(&meas(0.0, 110.0, 0.05));
        for i in 1..500 {
            used.step(&meas(i as f64 * 0.0125, 130.0, 0.1));
        }
        let a = fresh.initialise(&meas(7.0, 118.0, 0.02));
        let b = used.initialise(&meas(7.0, 118.0, 0.02));
        assert_eq!(a, b);
        assert_eq!(fresh, used);
    }

    #[test]
    fn filter_runs_every_call_and_controllers_update_every_third_call_at_0p5ms() {
        let mut c = BaselineController::new(Variant::Oc3Hywind, RateLimitFrom::Command);
        let mut prev = c.initialise(&meas(0.0, 118.0, 0.1));
        let mut prev_f = c.filter.gen_speed_f_radps;
        let mut updates = Vec::new();
        for i in 1..=30 {
            // Times as the host sends them: float32.
            let t = (i as f32 * 0.0005_f32) as f64;
            let d = c.step(&meas(t, 130.0, 0.1));
            let f = c.filter.gen_speed_f_radps;
            assert!(f > prev_f, "filter must move on every call (call {i})");
            let alpha = filter::alpha(t - (((i - 1) as f32 * 0.0005_f32) as f64));
            assert!((f - ((1.0 - alpha) * 130.0 + alpha * prev_f)).abs() < 1e-9);
            prev_f = f;
            let changed = d != prev;
            if changed {
                updates.push(i);
            } else {
                // Held: gate not open ⇒ last update times unchanged.
                assert!(c.pitch.last_time_pc_s < t && c.torque.last_time_vs_s < t);
            }
            prev = d;
        }
        // 1.5 ms ≥ 1.25 ms after the previous update: calls 3, 6, 9, ….
        assert_eq!(updates, (1..=10).map(|k| 3 * k).collect::<Vec<_>>());
    }

    #[test]
    fn stuck_blade_command_follows_measurement_with_measured_base_but_not_with_command_base() {
        let run = |from| {
            let mut c = BaselineController::new(Variant::Oc3Hywind, from);
            let mut d = c.initialise(&meas(0.0, 130.0, 0.1));
            let mut max_gap: f64 = 0.0;
            for i in 1..=800 {
                let t = (i as f32 * 0.0125_f32) as f64;
                // Blades 1 and 2 follow their commands; blade 3 is stuck at 0.1 rad.
                let m = Measurements {
                    time_s: t,
                    gen_speed_radps: 130.0,
                    pitch_rad: [d.pitch_rad[0], d.pitch_rad[1], 0.1],
                };
                let last_t = c.pitch.last_time_pc_s;
                d = c.step(&m);
                let gap = (d.pitch_rad[2] - 0.1).abs();
                if from == RateLimitFrom::Measured {
                    assert!(gap <= constants::PC_MAX_RAT_RADPS * (t - last_t) * (1.0 + 1e-12));
                }
                max_gap = max_gap.max(gap);
            }
            max_gap
        };
        // MaxRat·Δt = 0.00175 rad at Δt = 0.0125 s, Δt jittering with float32 time.
        assert!(run(RateLimitFrom::Measured) <= 0.00175);
        // With Command the stuck blade's command integrates freely: far above 0.1 rad.
        assert!(run(RateLimitFrom::Command) > 0.02);
    }

    #[test]
    fn torque_region_test_uses_previous_blade1_command() {
        let c = BaselineController::new(Variant::Oc3Hywind, RateLimitFrom::Command);
        let k = constants::VS_RGN2K_NM_PER_RADPS2;
        assert_eq!(c.torque_law(100.0, 0.0), k * 100.0 * 100.0);
        assert!((c.torque_law(100.0, 0.02) - 43093.543).abs() < 1e-2);
        // In the main block: measured pitch 0, but blade 1's previous *command* ≥ 1° selects
        // region 3, so the torque rises toward 43093.54 at the 15 kN·m/s limit.
        let mut c = c;
        let q0 = c.initialise(&meas(0.0, 100.0, 0.0)).gen_torque_nm;
        assert!((q0 - k * 1e4).abs() < 1e-9);
        c.pitch.pitch_cmd_rad[0] = 0.02;
        let q1 = c.step(&meas(0.0125, 100.0, 0.0)).gen_torque_nm;
        assert!((q1 - (q0 + 15000.0 * 0.0125)).abs() < 1e-9);
    }

    #[test]
    fn serde_round_trip_keeps_state() {
        let mut c = BaselineController::new(Variant::Nrel5mw, RateLimitFrom::Measured);
        c.initialise(&meas(0.0, 118.0, 0.1));
        let s = serde_json::to_string(&c).unwrap();
        let mut back: BaselineController = serde_json::from_str(&s).unwrap();
        // serde_json without `float_roundtrip` may be 1 ulp off in parsing: compare closely.
        assert_eq!(
            (back.variant, back.rate_limit_from),
            (c.variant, c.rate_limit_from)
        );
        let m = meas(0.0125, 125.0, 0.1);
        let (a, b) = (c.step(&m), back.step(&m));
        for k in 0..3 {
            assert!((a.pitch_rad[k] - b.pitch_rad[k]).abs() < 1e-12);
        }
        assert!((a.gen_torque_nm - b.gen_torque_nm).abs() < 1e-9);
        assert!(s.contains("\"nrel-5mw\"") && s.contains("\"measured\""));
    }
}
