//! The 15° step of Figure 8 with the Ziegler–Nichols PI, with and without anti-windup.
//! Bounds are physical: during the rise the voltage and spool sit at their limits, so the
//! blade moves at the full-spool rate of the steady orifice/damping balance.

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::*;

fn params(anti_windup: bool) -> HydraulicParams {
    HydraulicConfig {
        anti_windup,
        ..Default::default()
    }
    .resolve("a")
    .unwrap()
}

/// The step as the CLI's `hydropitch step` runs it (the session's plant), sampled at the
/// 12.5-ms call interval, blade 1.
struct Step {
    rows: Vec<hydropitch::tools::harness::TrackRow>,
    metrics: StepMetrics,
}

fn step(p: &HydraulicParams) -> Step {
    let to = 15f64.to_radians();
    let rows = hydropitch::tools::harness::step(Box::new(p.clone()), 0.0, to, 0.0, 8.0, 0.0125);
    let metrics = hydropitch::tools::harness::step_metrics(&rows, 0, 0.0, to, p.u_max_v, 0.0125);
    Step { rows, metrics }
}

/// 10 %→90 % rise time if the blade moved at the full-spool rate: ∫ dβ / rate(β).
fn rise_time_at_full_spool(p: &HydraulicParams) -> f64 {
    let (b0, b1) = (1.5f64.to_radians(), 13.5f64.to_radians());
    let n = 200;
    let db = (b1 - b0) / n as f64;
    (0..n)
        .map(|i| db / full_spool_rate_radps(p, b0 + (i as f64 + 0.5) * db, 0.0, 1))
        .sum()
}

#[test]
fn step_saturates_voltage_and_spool_and_rises_at_full_spool_rate() {
    for aw in [false, true] {
        let p = params(aw);
        let m = step(&p).metrics;
        // The initial error (0.3 m of piston travel, k_p ≈ 440 V/m) demands far more than
        // 10 V: the voltage saturates, and k_u·10 V = 0.02 m puts the spool on its stop.
        assert!((m.peak_voltage_v - p.u_max_v).abs() < 1e-9, "{m:?}");
        assert!((m.peak_spool_m - p.x_vs_max_m).abs() < 1e-9, "{m:?}");
        let tr = rise_time_at_full_spool(&p);
        // The blade must first accelerate (≈0.1 s hydraulic time constant): allow 15 %.
        assert!(
            m.rise_time_s >= 0.97 * tr && m.rise_time_s <= 1.15 * tr,
            "aw={aw} rise {} vs {tr}",
            m.rise_time_s
        );
    }
}

#[test]
fn step_without_anti_windup_overshoots_strongly() {
    // The integrator winds up over the ≈1.1-s saturated rise (∫e ≈ 0.15 m·s, adding
    // k_p/T_i·∫e ≫ 10 V): large overshoot, long saturation, slow settling.
    let p = params(false);
    let m = step(&p).metrics;
    assert!(m.overshoot_pct > 50.0 && m.overshoot_pct < 100.0, "{m:?}");
    assert!(m.voltage_saturated_s > 2.0, "{m:?}");
    assert!(m.settling_time_s > 3.0, "{m:?}");
}

#[test]
fn step_with_anti_windup_settles_quickly_with_small_overshoot() {
    let p = params(true);
    let m = step(&p).metrics;
    assert!(m.overshoot_pct < 10.0, "{m:?}");
    // Settling after the ≈1.2-s rise plus a few T_c (0.3 s): < 2.5 s.
    assert!(m.settling_time_s < 2.5, "{m:?}");
    let m0 = step(&params(false)).metrics;
    assert!(m.settling_time_s < m0.settling_time_s && m.overshoot_pct < m0.overshoot_pct);
}

#[test]
fn step_ends_at_target_and_at_rest() {
    for aw in [false, true] {
        let r = step(&params(aw));
        let last = r.rows.last().unwrap();
        for b in 0..3 {
            assert!(
                (last.blades[b].beta_rad - 15f64.to_radians()).abs() < 0.02 * 15f64.to_radians()
            );
            assert!(last.blades[b].x_vs_m.abs() < 1e-3);
        }
    }
}
