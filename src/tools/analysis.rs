//! Measures of recorded runs: the lag between two series, RMS differences. (Step-response
//! metrics live with the actuator: [`crate::model::actuator::step_metrics`].)
//!
//! Pure functions over slices; used by the harness to report and by the tests to assert, so
//! that a number in the docs and the test that checks it come from one definition.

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
    let (kbest, _) =
        costs.iter().enumerate().fold(
            (0, f64::INFINITY),
            |acc, (k, &c)| if c < acc.1 { (k, c) } else { acc },
        );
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
        let a: Vec<f64> = t
            .iter()
            .map(|&t| (0.7 * t).sin() + 0.3 * (2.1 * t).sin())
            .collect();
        let d = 0.1337;
        let b: Vec<f64> = t
            .iter()
            .map(|&t| (0.7 * (t - d)).sin() + 0.3 * (2.1 * (t - d)).sin())
            .collect();
        let l = lag_s(&a, &b, dt, 1.0);
        assert!((l - d).abs() < 0.002, "lag {l}");
    }
}
