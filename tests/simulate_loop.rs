//! Closed-loop runs on the built-in rotor through the DLL's session (issue 7 done-when).
//! Each test prints what it measured.

#[path = "common/closed_loop.rs"]
mod closed_loop;

use closed_loop::turbulent;
use hydropitch::model::sim::Wind;
use hydropitch::tools::harness::simulate::{stats, SimResult};

const RATED_GEN_RADPS: f64 = 122.9096;

fn run(json: &str, wind: &Wind, duration_s: f64) -> SimResult {
    closed_loop::run(json, wind, duration_s, "sim-test")
}

fn second_half_mean_gen_speed(r: &SimResult) -> f64 {
    let t_end = r.rows.last().unwrap().time_s;
    stats(
        r.rows
            .iter()
            .filter(|x| x.time_s >= 0.5 * t_end)
            .map(|x| x.gen_speed_radps),
    )
    .0
}

#[test]
fn healthy_steady_17_mps_holds_rated_speed() {
    let t0 = std::time::Instant::now();
    let r = run("{}", &Wind::Steady(17.0), 600.0);
    let m = second_half_mean_gen_speed(&r);
    println!(
        "steady 17 m/s, healthy, 600 s ({:.1} s wall): mean generator speed over 300-600 s = {m:.3} rad/s ({:+.3} % of rated {RATED_GEN_RADPS})",
        t0.elapsed().as_secs_f64(),
        100.0 * (m / RATED_GEN_RADPS - 1.0)
    );
    assert!((m / RATED_GEN_RADPS - 1.0).abs() < 0.02);
}

#[test]
fn healthy_turbulent_lc3_holds_rated_speed_on_average() {
    // The paper's load case 3: 17 m/s, IEC class C, seed 1, 600 s.
    let t0 = std::time::Instant::now();
    let wind = turbulent(17.0, 1, 600.0);
    let r = run("{}", &wind, 600.0);
    let m = second_half_mean_gen_speed(&r);
    let (_, sd, mx) = stats(r.rows.iter().map(|x| x.gen_speed_radps));
    let (wm, wsd, _) = stats(r.rows.iter().map(|x| x.wind_hub_mps));
    println!(
        "LC3 (17 m/s class C seed 1, 600 s, {:.1} s wall): hub wind {wm:.2} ± {wsd:.2} m/s; generator speed over 300-600 s mean {m:.3} rad/s ({:+.3} % of rated), whole run std {sd:.3}, max {mx:.3} rad/s",
        t0.elapsed().as_secs_f64(),
        100.0 * (m / RATED_GEN_RADPS - 1.0)
    );
    assert!((m / RATED_GEN_RADPS - 1.0).abs() < 0.02);
    // Turbulence does move the rotor: the speed is not held exactly.
    assert!(sd > 0.2);
}

fn mean_over(
    r: &SimResult,
    from: f64,
    to: f64,
    f: impl Fn(&hydropitch::tools::harness::simulate::SimRow) -> f64,
) -> f64 {
    stats(
        r.rows
            .iter()
            .filter(|x| x.time_s >= from && x.time_s <= to)
            .map(f),
    )
    .0
}

#[test]
fn vsl_plus_on_blade_3_slows_the_rotor_while_blades_1_and_2_pitch_to_zero() {
    let wind = Wind::Steady(17.0);
    let r = run(
        r#"{"faults": [{"blade": 3, "preset": "VSL+", "t_on_s": 100}]}"#,
        &wind,
        300.0,
    );
    let before = mean_over(&r, 50.0, 100.0, |x| x.gen_speed_radps);
    let after = mean_over(&r, 250.0, 300.0, |x| x.gen_speed_radps);
    let p1_before = mean_over(&r, 50.0, 100.0, |x| x.pitch_rad[0]).to_degrees();
    let last = r.rows.last().unwrap();
    let (p1, p2, p3) = (
        last.pitch_rad[0].to_degrees(),
        last.pitch_rad[1].to_degrees(),
        last.pitch_rad[2].to_degrees(),
    );
    let pw_before = mean_over(&r, 50.0, 100.0, |x| x.power_w) * 1e-3;
    let pw_after = mean_over(&r, 250.0, 300.0, |x| x.power_w) * 1e-3;
    println!(
        "VSL+ blade 3 at 100 s, steady 17 m/s: gen speed {before:.2} -> {after:.2} rad/s (250-300 s); power {pw_before:.0} -> {pw_after:.0} kW; pitch 1 {p1_before:.2}° -> {p1:.2}°, 2 -> {p2:.2}°, 3 -> {p3:.2}° at 300 s"
    );
    assert!(after < 0.95 * before, "rotor slows");
    assert!(p3 > 80.0, "blade 3 runs to feather");
    assert!(
        p1 < 1.0 && p2 < 1.0 && p1_before > 10.0,
        "blades 1-2 pitch to 0°"
    );
}

#[test]
fn vsl_minus_on_blade_3_drives_it_to_zero_while_blades_1_and_2_pitch_up_at_rated_speed() {
    let wind = Wind::Steady(17.0);
    let r = run(
        r#"{"faults": [{"blade": 3, "preset": "VSL-", "t_on_s": 100}]}"#,
        &wind,
        300.0,
    );
    let after = mean_over(&r, 200.0, 300.0, |x| x.gen_speed_radps);
    let max_dev = r
        .rows
        .iter()
        .filter(|x| x.time_s >= 100.0)
        .map(|x| (x.gen_speed_radps / RATED_GEN_RADPS - 1.0).abs())
        .fold(0.0, f64::max);
    let p1_before = mean_over(&r, 50.0, 100.0, |x| x.pitch_rad[0]).to_degrees();
    let last = r.rows.last().unwrap();
    let (p1, p2, p3) = (
        last.pitch_rad[0].to_degrees(),
        last.pitch_rad[1].to_degrees(),
        last.pitch_rad[2].to_degrees(),
    );
    println!(
        "VSL- blade 3 at 100 s, steady 17 m/s: gen speed 200-300 s mean {after:.3} rad/s ({:+.2} % of rated), max deviation after onset {:.2} %; pitch 1 {p1_before:.2}° -> {p1:.2}°, 2 -> {p2:.2}°, 3 -> {p3:.3}°",
        100.0 * (after / RATED_GEN_RADPS - 1.0),
        100.0 * max_dev
    );
    assert!(p3.abs() < 0.01, "blade 3 at 0°");
    assert!(
        p1 > p1_before + 2.0 && p2 > p1_before + 2.0,
        "blades 1-2 pitch up"
    );
    assert!(
        (after / RATED_GEN_RADPS - 1.0).abs() < 0.02,
        "speed stays near rated"
    );
}
