//! Step-size convergence of the fixed-step RK4 with event location: a 60-s band-limited
//! tracking run, a run into both end stops, and the VEF stiction model.

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::*;

const CALL_S: f64 = 0.0125;

/// Deterministic band-limited command (sum of sines, 0.05–0.47 Hz, mean 10°, σ ≈ 0.9°).
fn stochastic_cmd(t: f64) -> f64 {
    let comps = [
        (0.05, 0.9, 0.3),
        (0.11, 0.7, 1.1),
        (0.19, 0.5, 2.0),
        (0.31, 0.35, 0.4),
        (0.47, 0.25, 5.0),
    ];
    let s: f64 = comps
        .iter()
        .map(|(f, a, ph)| a * (2.0 * std::f64::consts::PI * f * t + ph).sin())
        .sum();
    (10.0 + s).to_radians()
}

fn m_a(t: f64) -> f64 {
    -2.0e4 + 1.0e4 * (0.3 * t).sin()
}

/// Per call: (β, p_A, p_B) of blade 1.
fn run(
    h: f64,
    secs: f64,
    beta0: f64,
    cmd: &dyn Fn(f64) -> f64,
    valve: ValveCondition,
) -> (Vec<[f64; 3]>, f64) {
    let mut p = HydraulicConfig::default().resolve("a").unwrap();
    // The fixed step's convergence (the adaptive pair is not the default of this test).
    p.integrator = IntegratorKind::Rk4Fixed;
    p.substep_max_s = h;
    let mut bank = HydraulicBank::new(&p, [beta0; 3], [m_a(0.0); 3]);
    let n = (secs / CALL_S).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * CALL_S;
        bank.advance(&p, CALL_S, [cmd(t); 3], [m_a(t); 3], &[valve; 3]);
        let b = &bank.blades[0];
        out.push([b.beta_rad, b.p_a_pa, b.p_b_pa]);
    }
    (out, bank.blades[0].sq_err_integral_rad2s)
}

fn max_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> (f64, f64) {
    let mut db: f64 = 0.0;
    let mut dp: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        db = db.max((x[0] - y[0]).abs());
        dp = dp.max((x[1] - y[1]).abs()).max((x[2] - y[2]).abs());
    }
    (db, dp)
}

/// A number as the docs print it: `6.8·10⁻¹²` or `239`.
fn doc_value(cell: &str) -> f64 {
    let cell = cell.split_whitespace().next().unwrap();
    let Some((m, e)) = cell.split_once("·10") else {
        return cell.parse().unwrap();
    };
    let sup = |c: char| "⁰¹²³⁴⁵⁶⁷⁸⁹".chars().position(|d| d == c).map(|d| d as i32);
    let neg = e.starts_with('⁻');
    let exp = e.chars().filter_map(sup).fold(0, |acc, d| 10 * acc + d);
    m.parse::<f64>().unwrap() * 10f64.powi(if neg { -exp } else { exp })
}

/// The convergence table of `docs/design/actuator-model.md` §7 quotes what these tests print
/// (`cargo test --test actuator_convergence -- --nocapture`). The differences are round-off
/// and truncation residues, so the stated tolerance is the order of magnitude: within a
/// factor of 3 either way.
fn doc_row_agrees(row: &str, db_rad: f64, dp_pa: f64) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/design/actuator-model.md"
    ))
    .unwrap();
    let cells: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(str::trim)
                .collect::<Vec<_>>()
        })
        .find(|c| c[0].starts_with(row))
        .unwrap_or_else(|| panic!("docs/design/actuator-model.md: no convergence row `{row}`"));
    for (what, quoted, v) in [
        ("max |Δβ|", doc_value(cells[1]), db_rad),
        ("max |Δp|", doc_value(cells[2]), dp_pa),
    ] {
        assert!(
            v <= 3.0 * quoted && v >= quoted / 3.0,
            "docs/design/actuator-model.md, convergence, `{row}`, {what}: quoted {quoted:e}, measured {v:e}"
        );
    }
}

#[test]
fn tracking_run_converges_with_step_size() {
    let b0 = 10f64.to_radians();
    let (a, _) = run(0.0005, 60.0, b0, &stochastic_cmd, ValveCondition::default());
    let (b, _) = run(
        0.00025,
        60.0,
        b0,
        &stochastic_cmd,
        ValveCondition::default(),
    );
    let (db, dp) = max_diff(&a, &b);
    eprintln!("60-s band-limited tracking: max |Δβ| = {db:.1e} rad, max |Δp| = {dp:.2} Pa");
    assert!(db < 1e-6, "pitch differs by {db} rad");
    assert!(dp < 1e4, "pressure differs by {dp} Pa");
    doc_row_agrees("60-s band-limited tracking", db, dp);
    // Normal tracking with a small aerodynamic moment keeps both chambers between return
    // and supply (quasi-steady orifice flow in the normal direction).
    let p = HydraulicConfig::default().resolve("a").unwrap();
    for x in &a {
        for &pr in &x[1..] {
            assert!(pr > p.p_r_pa && pr < p.p_s_pa, "pressure {pr}");
        }
    }
}

fn into_stops(t: f64) -> f64 {
    match t {
        t if t < 1.0 => 3f64.to_radians(),
        t if t < 4.0 => -2f64.to_radians(), // below the 0° stop
        _ => 5f64.to_radians(),
    }
}

fn into_high_stop(t: f64) -> f64 {
    if (1.0..4.0).contains(&t) {
        92f64.to_radians()
    } else {
        86f64.to_radians()
    }
}

#[test]
fn end_stop_run_converges_with_step_size() {
    // Stalled against a stop with the valve open the stiff pressure mode (≈ −3000 1/s) is
    // resolved; contact is located as an event. Stated bound: 1e-6 rad, 0.05 bar.
    let b0 = 3f64.to_radians();
    let (mut a, _) = run(0.0005, 10.0, b0, &into_stops, ValveCondition::default());
    let (b, _) = run(0.00025, 10.0, b0, &into_stops, ValveCondition::default());
    let (db, dp) = max_diff(&a, &b);
    assert!(db < 1e-6, "pitch differs by {db} rad");
    assert!(dp < 5e3, "pressure differs by {dp} Pa");
    // The blade did reach the fine-pitch stop and rest on it.
    assert!(a.iter().any(|x| x[0] == 0.0));
    let b0 = 86f64.to_radians();
    let (c, _) = run(0.0005, 6.0, b0, &into_high_stop, ValveCondition::default());
    let (d, _) = run(0.00025, 6.0, b0, &into_high_stop, ValveCondition::default());
    let (db2, dp2) = max_diff(&c, &d);
    assert!(db2 < 1e-6 && dp2 < 5e3, "high stop: {db2} rad, {dp2} Pa");
    let (db, dp) = (db.max(db2), dp.max(dp2));
    eprintln!("into the 0° and 90° stops: max |Δβ| = {db:.1e} rad, max |Δp| = {dp:.0} Pa");
    doc_row_agrees("into the 0° and 90° stops", db, dp);
    assert!(c.iter().any(|x| x[0] == 90f64.to_radians()));
    a.extend_from_slice(&c);
    let p = HydraulicConfig::default().resolve("a").unwrap();
    for x in &a {
        for &pr in &x[1..] {
            assert!(pr >= p.p_min_pa && pr <= p.relief_pa);
        }
    }
}

#[test]
fn friction_results_converge_with_step_size() {
    // Stiction as an event-located mode converges; a bare sgn(v) would not (docs).
    let b0 = 10f64.to_radians();
    for fc in [45.0, 260.0] {
        let v = ValveCondition {
            friction_mps2: fc,
            ..Default::default()
        };
        let (a, ea) = run(0.0005, 60.0, b0, &stochastic_cmd, v);
        let (b, eb) = run(0.00025, 60.0, b0, &stochastic_cmd, v);
        assert!(
            (ea - eb).abs() <= 0.05 * eb,
            "F_C {fc}: e_IEBP {ea} vs {eb}"
        );
        let rms =
            |x: &[[f64; 3]]| (x.iter().map(|s| s[0] * s[0]).sum::<f64>() / x.len() as f64).sqrt();
        assert!((rms(&a) - rms(&b)).abs() <= 0.05 * rms(&b));
    }
}
