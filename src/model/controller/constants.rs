//! The NREL 5-MW baseline controller's parameters, as f64 copies of the float32
//! values the Fortran uses, plus the gate and interval constants.
//!
//! Owns only compile-time constants; it holds no state and must not compute anything that
//! depends on a variant at run time (that is `torque::TorqueLaw` and
//! [`super::Variant::gains`]).
//!
//! Every constant is written as `<literal>_f32 as f64`: the literal is the one in NREL's
//! source (F7 lines cited per item), rounded to float32 as the `REAL(4), PARAMETER` is, then
//! widened exactly. This keeps an f64 implementation within the replay tolerances of the
//! float32 original (2e-5 rad, 0.5 N·m; `docs/design/controller.md`).

/// Corner frequency of the generator-speed low-pass filter, 0.25 Hz (rad/s). F7:31, R:56.
// NREL's literal 1.570796 (float32 1.57079601), deliberately not π/2 (float32 1.57079637).
#[allow(clippy::approx_constant)]
pub const CORNER_FREQ_RADPS: f64 = 1.570796_f32 as f64;

/// Time-comparison fudge factor 1 + 2⁻²³ (`1.0 + EPSILON(OnePlusEps)`). F7:42, R:67.
pub const ONE_PLUS_EPS: f64 = 1.0 + f32::EPSILON as f64;

/// Pitch-controller update interval (s).
///
/// 0.00125 s is the value of F7 and F7b (FAST v7, both OC3-Hywind and onshore 5MW, F7:43),
/// V8-OC3 and R. It is used here for **both** variants. Note that the later 5MW copies V8 and
/// R5 use 0.000125 s (R5:70); with those the first call's pitch step and integral increment
/// are ten times smaller, which is not reproduced here.
pub const PC_DT_S: f64 = 0.00125_f32 as f64;

/// Torque-controller update interval (s); equal to [`PC_DT_S`] (F7:62, R:87), with the same
/// choice of the FAST v7 value for both variants.
pub const VS_DT_S: f64 = PC_DT_S;

/// OC3-Hywind proportional gain at zero pitch (s). F7:46, R:71.
pub const PC_KP_OC3_S: f64 = 0.006275604_f32 as f64;
/// OC3-Hywind integral gain at zero pitch (–). F7:44, R:69.
pub const PC_KI_OC3: f64 = 0.0008965149_f32 as f64;
/// Onshore 5-MW proportional gain at zero pitch (s). F7b:46, R5:73.
pub const PC_KP_5MW_S: f64 = 0.01882681_f32 as f64;
/// Onshore 5-MW integral gain at zero pitch (–). F7b:44, R5:71.
pub const PC_KI_5MW: f64 = 0.008068634_f32 as f64;

/// Pitch at which the pitch sensitivity has doubled: the gain-schedule knee (rad). F7:45.
pub const PC_KK_RAD: f64 = 0.1099965_f32 as f64;
/// Maximum pitch, 90° (rad). F7:47.
// NREL's literal 1.570796, deliberately not π/2 (see CORNER_FREQ_RADPS).
#[allow(clippy::approx_constant)]
pub const PC_MAX_PIT_RAD: f64 = 1.570796_f32 as f64;
/// Minimum pitch, 0° (rad). F7:49.
pub const PC_MIN_PIT_RAD: f64 = 0.0;
/// Maximum pitch rate magnitude, 8°/s (rad/s). F7:48.
pub const PC_MAX_RAT_RADPS: f64 = 0.1396263_f32 as f64;
/// Pitch-controller generator-speed set point, 1173.7 rpm (rad/s, HSS). F7:50.
pub const PC_REF_SPD_RADPS: f64 = 122.9096_f32 as f64;

/// Region 1 / 1½ boundary, 670 rpm (rad/s). F7:61.
pub const VS_CT_IN_SP_RADPS: f64 = 70.16224_f32 as f64;
/// Region 1½ / 2 boundary, 871 rpm (rad/s). F7:66.
pub const VS_RGN2_SP_RADPS: f64 = 91.21091_f32 as f64;
/// Region 2½ / 3 boundary, 99 % of [`PC_REF_SPD_RADPS`] (rad/s). F7:68.
pub const VS_RT_GN_SP_RADPS: f64 = 121.6805_f32 as f64;
/// Region-2 k·ω² constant (N·m/(rad/s)²). F7:65.
pub const VS_RGN2K_NM_PER_RADPS2: f64 = 2.332287_f32 as f64;
/// Rated mechanical power, 5 MW / 0.944 (W). F7:69.
pub const VS_RT_PWR_W: f64 = 5296610.0_f32 as f64;
/// Maximum generator torque (N·m, HSS). F7:64.
pub const VS_MAX_TQ_NM: f64 = 47402.91_f32 as f64;
/// Maximum torque rate magnitude (N·m/s). F7:63.
pub const VS_MAX_RAT_NMPS: f64 = 15000.0;
/// Region-2½ induction-generator slip (%). F7:72.
pub const VS_SL_PC_PCT: f64 = 10.0;
/// Pitch command of blade 1 above which region-3 torque is used at any speed, 1° (rad). F7:67.
pub const VS_RGN3MP_RAD: f64 = 0.01745329_f32 as f64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_equal_the_float32_values_of_nrels_parameters() {
        // The float32 values of NREL's `REAL(4), PARAMETER`s, to 9 significant digits.
        let cases = [
            (PC_KP_OC3_S, 0.00627560401),
            (PC_KI_OC3, 0.000896514917),
            (PC_KP_5MW_S, 0.0188268106),
            (PC_KI_5MW, 0.0080686342),
            (PC_KK_RAD, 0.109996498),
            (PC_MAX_PIT_RAD, 1.57079601),
            (CORNER_FREQ_RADPS, 1.57079601),
            (PC_MAX_RAT_RADPS, 0.139626294),
            (PC_REF_SPD_RADPS, 122.909599),
            (VS_CT_IN_SP_RADPS, 70.1622391),
            (VS_RGN2_SP_RADPS, 91.210907),
            (VS_RT_GN_SP_RADPS, 121.680496),
            (VS_RGN2K_NM_PER_RADPS2, 2.33228707),
            (VS_MAX_TQ_NM, 47402.9102),
            (VS_RGN3MP_RAD, 0.0174532905),
            (VS_DT_S, 0.00124999997),
        ];
        for (got, want) in cases {
            assert!(((got - want) / want).abs() < 5e-9, "{got} vs {want}");
        }
        assert_eq!(ONE_PLUS_EPS, 1.0 + 2f64.powi(-23));
    }
}
