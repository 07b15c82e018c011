//! Step-response metrics (for the Figure 8 test, run by `harness::step` on the session's plant)
//! and the closed-form full-spool pitch rate of the steady orifice / damping balance.
//!
//! Owns nothing persistent; allocation is fine (not on the per-call path). It must not alter
//! the parameters or model.

use super::params::HydraulicParams;
use super::snapshot::BladeSnapshot;

/// One sample of a step response: the time, the command and the blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSample {
    pub t_s: f64,
    pub beta_cmd_rad: f64,
    pub blade: BladeSnapshot,
}

/// Step-response metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// 10 %→90 % rise time (s).
    pub rise_time_s: f64,
    /// Peak overshoot beyond the target, in % of the step.
    pub overshoot_pct: f64,
    /// Time after which |β − β_C| stays within 2 % of the step (s); ∞ if never.
    pub settling_time_s: f64,
    /// Largest |x_vs| (m) and |u_v| (V) at the samples.
    pub peak_spool_m: f64,
    pub peak_voltage_v: f64,
    /// Time (s) for which |u_v| stays at its limit, summed over samples.
    pub voltage_saturated_s: f64,
}

/// Metrics of sampled step-response data (blade 1 samples, uniform interval `dt`).
pub fn step_metrics(s: &[StepSample], from: f64, to: f64, u_max: f64, dt: f64) -> StepMetrics {
    let step = to - from;
    let frac = |x: &StepSample| (x.blade.beta_rad - from) / step;
    let cross = |level: f64| -> f64 {
        for w in s.windows(2) {
            let (f0, f1) = (frac(&w[0]), frac(&w[1]));
            if f0 < level && f1 >= level {
                return w[0].t_s + (level - f0) / (f1 - f0) * (w[1].t_s - w[0].t_s);
            }
        }
        f64::INFINITY
    };
    let rise_time_s = cross(0.9) - cross(0.1);
    let overshoot_pct = s
        .iter()
        .map(|x| (frac(x) - 1.0) * 100.0)
        .fold(f64::NEG_INFINITY, f64::max)
        .max(0.0);
    let band = 0.02;
    let settling_time_s = match s.iter().rposition(|x| (frac(x) - 1.0).abs() > band) {
        None => 0.0,
        Some(i) if i + 1 < s.len() => s[i + 1].t_s,
        Some(_) => f64::INFINITY,
    };
    StepMetrics {
        rise_time_s,
        overshoot_pct,
        settling_time_s,
        peak_spool_m: s.iter().map(|x| x.blade.x_vs_m.abs()).fold(0.0, f64::max),
        peak_voltage_v: s.iter().map(|x| x.blade.u_v.abs()).fold(0.0, f64::max),
        voltage_saturated_s: s
            .iter()
            .filter(|x| x.blade.u_v.abs() >= u_max * (1.0 - 1e-9))
            .count() as f64
            * dt,
    }
}

/// Steady pitch rate (rad/s) with the spool held fully open (`dir` = +1: x_vs = +x_max,
/// pitching up; −1: −x_max, pitching down) at `beta_rad` under `m_a_nm`, from the steady
/// balance of eq 2 (un-regularised roots), eq 5 with ṗ = 0 (q_A = A_A ẋ_p, q_B = −A_B ẋ_p),
/// and eq 10 with β̈ = 0. With s = |ẋ_p| and c = (A_A³ + A_B³)/(k_q x_max)²:
/// up: F = A_A p_R − A_B p_S + c s²; down: F = A_A p_S − A_B p_R − c s²; then
/// F·dx_p/dβ − B_bp β̇ + M_A = 0 with β̇ = −dir·s/(dx_p/dβ) is a quadratic in s > 0.
pub fn full_spool_rate_radps(p: &HydraulicParams, beta_rad: f64, m_a_nm: f64, dir: i8) -> f64 {
    let a = p.dx_p_dbeta_m(beta_rad);
    let kx = p.k_q_m2_per_s_per_sqrt_pa * p.x_vs_max_m;
    let c = (p.a_a_m2.powi(3) + p.a_b_m2.powi(3)) / (kx * kx);
    let b = p.b_bp_nms_per_rad;
    // β̇ = −d·s/a with d = dir; moment: a·F − B β̇ + M_A = 0.
    let d = f64::from(dir.signum());
    let f0 = if d > 0.0 {
        p.a_a_m2 * p.p_r_pa - p.a_b_m2 * p.p_s_pa
    } else {
        p.a_a_m2 * p.p_s_pa - p.a_b_m2 * p.p_r_pa
    };
    // a(f0 + d c s²) + B d s / a + M_A = 0  →  (a d c) s² + (B d / a) s + (a f0 + M_A) = 0
    let qa = a * d * c;
    let qb = b * d / a;
    let qc = a * f0 + m_a_nm;
    let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
    let r1 = (-qb + disc) / (2.0 * qa);
    let r2 = (-qb - disc) / (2.0 * qa);
    let s = if r1 > 0.0 && (r2 <= 0.0 || r1 < r2) {
        r1
    } else {
        r2.max(0.0)
    };
    -d * s / a
}
