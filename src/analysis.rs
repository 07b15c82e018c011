//! Measures of recorded runs: step-response metrics, the lag between two series, RMS.
//!
//! Pure functions over slices; used by the harness to report and by the tests to assert, so
//! that a number in the docs and the test that checks it come from one definition.

/// Metrics of a step response from `from` to `to` (same unit as the samples).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// Time from 10 % to 90 % of the step (s).
    pub rise_time_s: f64,
    /// Largest excursion beyond `to`, in % of the step.
    pub overshoot_pct: f64,
    /// Last time the response is outside ±`band` of the step around `to` (s); the run must
    /// be long enough for this to mean settled.
    pub settling_time_s: f64,
    /// The value at the end of the run.
    pub final_value: f64,
}

/// Step metrics of `y(t)`; `band` is the settling band as a fraction of the step (e.g. 0.02).
pub fn step_metrics(t: &[f64], y: &[f64], from: f64, to: f64, band: f64) -> StepMetrics {
    let step = to - from;
    let frac = |v: f64| (v - from) / step;
    let t10 = t.iter().zip(y).find(|(_, &v)| frac(v) >= 0.1).map(|(&t, _)| t).unwrap_or(f64::NAN);
    let t90 = t.iter().zip(y).find(|(_, &v)| frac(v) >= 0.9).map(|(&t, _)| t).unwrap_or(f64::NAN);
    let peak = y.iter().map(|&v| frac(v)).fold(f64::NEG_INFINITY, f64::max);
    let mut settling = t.first().copied().unwrap_or(0.0);
    for (&tt, &v) in t.iter().zip(y) {
        if (frac(v) - 1.0).abs() > band {
            settling = tt;
        }
    }
    StepMetrics {
        rise_time_s: t90 - t10,
        overshoot_pct: ((peak - 1.0) * 100.0).max(0.0),
        settling_time_s: settling - t.first().copied().unwrap_or(0.0),
        final_value: y.last().copied().unwrap_or(f64::NAN),
    }
}

/// The delay (s) by which `b` follows `a`, both sampled every `dt_s`: the shift in
/// [0, `max_lag_s`] that minimises the mean squared difference between `a(t)` and
/// `b(t + lag)`, refined between samples by a parabola through the three best points.
pub fn lag_s(a: &[f64], b: &[f64], dt_s: f64, max_lag_s: f64) -> f64 {
    let n = a.len().min(b.len());
    let max_k = ((max_lag_s / dt_s).round() as usize).min(n / 2);
    let cost = |k: usize| -> f64 {
        let m = n - k;
        (0..m).map(|i| (a[i] - b[i + k]).powi(2)).sum::<f64>() / m as f64
    };
    let costs: Vec<f64> = (0..=max_k).map(cost).collect();
    let (kbest, _) = costs.iter().enumerate().fold((0, f64::INFINITY), |acc, (k, &c)| if c < acc.1 { (k, c) } else { acc });
    let mut frac = 0.0;
    if kbest > 0 && kbest < max_k {
        let (c0, c1, c2) = (costs[kbest - 1], costs[kbest], costs[kbest + 1]);
        let den = c0 - 2.0 * c1 + c2;
        if den > 0.0 {
            frac = 0.5 * (c0 - c2) / den;
        }
    }
    (kbest as f64 + frac) * dt_s
}

/// Root mean square of `a − b`.
pub fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    ((0..n).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>() / n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lag_of_a_delayed_sine_is_found_between_samples() {
        let dt = 0.0125;
        let t: Vec<f64> = (0..8000).map(|i| i as f64 * dt).collect();
        let a: Vec<f64> = t.iter().map(|&t| (0.7 * t).sin() + 0.3 * (2.1 * t).sin()).collect();
        let d = 0.1337;
        let b: Vec<f64> = t.iter().map(|&t| (0.7 * (t - d)).sin() + 0.3 * (2.1 * (t - d)).sin()).collect();
        let l = lag_s(&a, &b, dt, 1.0);
        assert!((l - d).abs() < 0.002, "lag {l}");
    }

    #[test]
    fn first_order_step_has_textbook_metrics() {
        // y = 1 − e^{−t/τ}: rise 10→90 % = τ ln 9, no overshoot, 2 % settling = τ ln 50.
        let tau = 0.3;
        let t: Vec<f64> = (0..=10000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t / tau).exp()).collect();
        let m = step_metrics(&t, &y, 0.0, 1.0, 0.02);
        assert!((m.rise_time_s - tau * 9f64.ln()).abs() < 2e-3);
        assert_eq!(m.overshoot_pct, 0.0);
        assert!((m.settling_time_s - tau * 50f64.ln()).abs() < 2e-3);
    }
}
