//! Linearised tuning (eqs 12–16, Ziegler–Nichols) checked against the paper's design results
//! and against an independent simulation of the nonlinear loop.

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::*;

fn default_params() -> HydraulicParams {
    HydraulicConfig::default()
        .resolve("actuator.hydraulic")
        .unwrap()
}

#[test]
fn least_damping_ratio_is_paper_design_value_at_feather() {
    // §2.4: B_bp was sized (eq 14) for a minimum damping ratio of 0.2; with r_p = 1 m and
    // |g(90°)| = 1 the least damped position is β = 90°.
    let p = default_params();
    let rep = tune(&p, p.pi.error);
    let last = rep.rows.last().unwrap();
    assert!((last.beta_rad.to_degrees() - 90.0).abs() < 1e-9);
    assert!(
        (last.zeta_p - 0.200).abs() <= 0.005,
        "zeta_p(90) = {}",
        last.zeta_p
    );
    let zmin = rep
        .rows
        .iter()
        .map(|r| r.zeta_p)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(zmin, last.zeta_p, "90 deg must be the least damped row");
}

#[test]
fn critical_period_matches_paper_at_critical_position() {
    // §2.4: T_c = 0.3012 s.
    let p = default_params();
    let rep = tune(&p, p.pi.error);
    assert!(
        (rep.t_c_s - 0.3012).abs() <= 0.02 * 0.3012,
        "T_c = {}",
        rep.t_c_s
    );
    // The least critical gain is at the fine-pitch stop, where |dx_p/dβ| is smallest.
    assert!(
        rep.beta_crit_rad.to_degrees().abs() < 0.5,
        "beta_crit = {}",
        rep.beta_crit_rad.to_degrees()
    );
    for r in &rep.rows {
        assert!(r.k_crit >= rep.k_crit * (1.0 - 1e-9));
    }
}

#[test]
fn ziegler_nichols_gains_are_applied_by_resolve() {
    let p = default_params();
    let rep = tune(&p, p.pi.error);
    assert!((p.pi.kp - 0.45 * rep.k_crit).abs() < 1e-9 * p.pi.kp);
    assert!((p.pi.ti_s - rep.t_c_s / 1.2).abs() < 1e-12);
    assert!((rep.kp - p.pi.kp).abs() < 1e-9 * p.pi.kp);
}

#[test]
fn gain_overrides_skip_tuning() {
    let cfg = HydraulicConfig {
        kp_v_per_m: Some(123.0),
        ti_s: Some(0.5),
        ..Default::default()
    };
    let p = cfg.resolve("x").unwrap();
    assert_eq!((p.pi.kp, p.pi.ti_s), (123.0, 0.5));
}

#[test]
fn paper_gains_preset_reproduces_paper_critical_gain() {
    // §2.4: k_p,crit = 139.2 V/rad.
    let p = HydraulicConfig {
        preset: Preset::PaperGains,
        ..Default::default()
    }
    .resolve("a")
    .unwrap();
    assert_eq!(p.pi.error, PiError::PitchRad);
    let rep = tune(&p, p.pi.error);
    assert!(
        (rep.k_crit - 139.2).abs() <= 0.03 * 139.2,
        "k_crit = {}",
        rep.k_crit
    );
    assert!((rep.t_c_s - 0.3012).abs() <= 0.02 * 0.3012);
}

#[test]
fn critical_gain_scales_inversely_with_flow_gain_and_period_does_not_change() {
    // Linear loop gain ∝ k_q·k_p; the phase (hence T_c) does not depend on k_q.
    let p = default_params();
    let mut q = p.clone();
    q.k_q_m2_per_s_per_sqrt_pa *= 2.0;
    let b = 20f64.to_radians();
    let (k1, t1) = tune::critical_gain(&p, p.pi.error, b);
    let (k2, t2) = tune::critical_gain(&q, q.pi.error, b);
    assert!((k1 / k2 - 2.0).abs() < 1e-6, "{k1} {k2}");
    assert!((t1 - t2).abs() < 1e-6 * t1);
}

#[test]
fn rad_and_metre_critical_gains_differ_by_the_geometry_slope() {
    // e_m = x_p(β) − x_p(β_C) ≈ (dx_p/dβ)·(β − β_C): k_crit[V/rad] = |dx_p/dβ|·k_crit[V/m].
    let p = default_params();
    let mut q = p.clone();
    q.pi.error = PiError::PitchRad;
    let b = 30f64.to_radians();
    let (km, _) = tune::critical_gain(&p, p.pi.error, b);
    let (kr, _) = tune::critical_gain(&q, q.pi.error, b);
    assert!((kr - km * p.dx_p_dbeta_m(b).abs()).abs() < 1e-6 * kr);
}

/// Largest |β − β_C| in consecutive 1-s windows of a P-only run after a 0.002° command step.
fn p_only_envelope(p: &HydraulicParams, beta0: f64, kp: f64) -> Vec<f64> {
    let mut q = p.clone();
    q.pi.kp = kp;
    q.pi.ti_s = 1.0e9; // integral action negligible: P-only
    let mut bank = HydraulicBank::new(&q, [beta0; 3], [0.0; 3]);
    let cmd = beta0 + 0.002f64.to_radians();
    let healthy = [ValveCondition::default(); 3];
    let mut out = Vec::new();
    let mut m: f64 = 0.0;
    for i in 1..=480 {
        bank.advance(&q, 0.0125, [cmd; 3], [0.0; 3], &healthy);
        m = m.max((bank.blades[0].beta_rad - cmd).abs());
        if i % 80 == 0 {
            out.push(m);
            m = 0.0;
        }
    }
    out
}

#[test]
fn nonlinear_loop_is_stable_below_and_unstable_above_critical_gain() {
    // Independent check of the eigenvalue analysis: the full nonlinear model under P-only
    // control decays at 0.95·k_crit and grows at 1.05·k_crit. Checked near the critical
    // position (3°, off the 0° stop, which would arrest the oscillation) and mid-range.
    let p = default_params();
    for beta_deg in [3.0f64, 45.0] {
        let b = beta_deg.to_radians();
        let (kc, _) = tune::critical_gain(&p, p.pi.error, b);
        let lo = p_only_envelope(&p, b, 0.95 * kc);
        let hi = p_only_envelope(&p, b, 1.05 * kc);
        assert!(lo[4] < 0.7 * lo[1], "{beta_deg} deg, 0.95 k_crit: {lo:?}");
        assert!(hi[4] > 1.3 * hi[1], "{beta_deg} deg, 1.05 k_crit: {hi:?}");
    }
}

#[test]
fn dead_volume_a_follows_from_paper_damping_ratio() {
    // Docs derivation: ζ_p(90°) = 0.2 → ω_p = B/(2 J ζ) → Σ A²/V = ω_p² J / (E g²) → V_A0.
    let p = default_params();
    let b = 90f64.to_radians();
    let wp = p.b_bp_nms_per_rad / (2.0 * p.j_bp_kgm2 * 0.2);
    let g = p.g(b);
    let sum = wp * wp * p.j_bp_kgm2 / (p.e_eff_pa * g * g);
    let (_, vb) = p.volumes_m3(p.x_p_m(b));
    let va = p.a_a_m2 * p.a_a_m2 / (sum - p.a_b_m2 * p.a_b_m2 / vb);
    let va0 = va - p.a_a_m2 * p.x_p_m(b);
    assert!(
        (va0 - p.v_a0_m3).abs() < 0.02e-3,
        "derived V_A0 = {} L",
        va0 * 1e3
    );
}

#[test]
fn report_prints_a_table() {
    let s = tune(&default_params(), default_params().pi.error).to_string();
    assert!(s.contains("k_crit") && s.contains("T_c") && s.contains("V/m"));
    assert!(s.lines().count() >= 20);
}
