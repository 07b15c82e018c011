//! The detector's active excitation (`detector.excitation`, `docs/design/detector.md` §9) on the
//! built-in rotor, sensor noise on. Each test prints what it measured.

#[path = "common/closed_loop.rs"]
mod closed_loop;

use std::path::Path;

use closed_loop::{first_alarm as alarm, turbulent};
use hydropitch::config::Config;
use hydropitch::model::sim::Wind;
use hydropitch::tools::harness::simulate::SimResult;

const ON: &str = r#""excitation": {"enabled": true}"#;

fn cfg(faults: &str, detector: &str) -> String {
    format!(r#"{{"faults": [{faults}], "detector": {{{detector}}}}}"#)
}

fn run(json: &str, wind: &Wind, duration_s: f64) -> SimResult {
    closed_loop::run(json, wind, duration_s, "excite-test")
}

/// The onset: after the LVDT auto-zero's first 10 s (800 calls).
const T_ON_S: f64 = 15.0;

#[test]
fn vcs_on_blade_2_with_the_excitation_is_classed_vcs_within_0_1_s() {
    // Above rated, where the pitch loop asks the spool for ≈ 0.1 mm and the passive detector
    // needs seconds (docs/design/detector.md §7: 3.1–6.6 s).
    let wind = turbulent(14.0, 1, 17.0);
    let fault = format!(r#"{{"blade": 2, "preset": "VCS", "t_on_s": {T_ON_S}}}"#);
    let on = run(&cfg(&fault, ON), &wind, 17.0);
    let off = run(&cfg(&fault, ""), &wind, 17.0);
    let a_on = alarm(&on, 1);
    let a_off = alarm(&off, 1);
    println!("VCS blade 2, 14 m/s: with the excitation {a_on:?}, without {a_off:?}");
    let (t, class) = a_on.expect("no alarm on blade 2 with the excitation");
    assert_eq!(class, 8, "classed {class}, not VCS");
    assert!(
        t - T_ON_S <= 0.1 + 1e-9,
        "alarm {} s after the onset",
        t - T_ON_S
    );
    for b in [0, 2] {
        assert!(alarm(&on, b).is_none(), "blade {} alarmed", b + 1);
    }
    // Without the probe the same fault is not classed within 0.1 s: the feature does it.
    assert!(
        a_off.is_none_or(|(t, _)| t - T_ON_S > 0.1),
        "without the excitation: {a_off:?}"
    );
}

#[test]
fn vwv_with_the_excitation_is_classed_within_1_s_with_the_gain_within_10_percent() {
    let wind = turbulent(17.0, 2, 16.0);
    let fault = format!(r#"{{"blade": 1, "preset": "VWV-M2", "t_on_s": {T_ON_S}}}"#);
    let on = run(&cfg(&fault, ON), &wind, 16.0);
    let (t, class) = alarm(&on, 0).expect("no alarm on blade 1");
    let est = on.rows.last().unwrap().detector.unwrap()[0].est_k_u_m_per_v;
    let k_true = 3.0e-4;
    println!(
        "VWV-M2 blade 1, 17 m/s: alarm {:.4} s after the onset, class {class}, k_u estimate {est:e} m/V at {T_ON_S} + 1 s (true {k_true:e}, error {:+.2} %)",
        t - T_ON_S,
        100.0 * (est / k_true - 1.0)
    );
    assert_eq!(class, 4, "classed {class}, not VWV");
    assert!(t - T_ON_S <= 1.0);
    // One second after the onset the fit has ≈ 3 samples at the isolation amplitude and ≈ 77
    // at the 1-V probe: σ_g ≈ σ_r / √Σ(x̂ − f)² ≈ 0.0075, 5 % of g = 0.15 (docs/design/detector.md
    // §9); 10 % is 2σ.
    assert!((est / k_true - 1.0).abs() < 0.10, "k_u estimate {est}");
    for b in [1, 2] {
        assert!(alarm(&on, b).is_none(), "blade {} alarmed", b + 1);
    }
}

#[test]
fn vef_and_vsl_with_the_excitation_are_classed_within_their_targets() {
    let wind = turbulent(20.0, 3, 17.0);
    for (preset, class, target_s) in [("VEF-M3", 1, 6.0), ("VSL+", 2, 0.1), ("VEF-M1", 1, 6.0)] {
        let fault = format!(r#"{{"blade": 3, "preset": "{preset}", "t_on_s": {T_ON_S}}}"#);
        let on = run(&cfg(&fault, ON), &wind, 17.0);
        let a = alarm(&on, 2);
        let last = on.rows.last().unwrap().detector.unwrap()[2];
        println!(
            "{preset} blade 3, 20 m/s: {a:?}, estimates x_vs {} m, F_C {} m/s^2",
            last.est_spool_m, last.est_friction_mps2
        );
        let (t, c) = a.unwrap_or_else(|| panic!("{preset}: no alarm"));
        assert_eq!(c, class, "{preset} classed {c}");
        assert!(t - T_ON_S <= target_s + 1e-9, "{preset}: {} s", t - T_ON_S);
        for b in [0, 1] {
            assert!(alarm(&on, b).is_none(), "{preset}: blade {} alarmed", b + 1);
        }
    }
}

#[test]
fn excitation_off_changes_nothing_and_on_costs_a_bounded_ripple() {
    // Off: whatever the other keys say, the run is the default one bit for bit.
    let wind = turbulent(17.0, 1, 40.0);
    let default = run("{}", &wind, 40.0);
    let off = run(
        r#"{"detector": {"excitation": {"enabled": false, "amplitude_v": 7, "hold_calls": 5, "isolation_amplitude_v": 9}}}"#,
        &wind,
        40.0,
    );
    assert!(default.rows == off.rows, "excitation off changed the run");
    assert_eq!(default.e_iebp_rad2s, off.e_iebp_rad2s);
    // On, fault-free: no alarm; the blades ripple by hundredths of a degree around the run
    // without it, the rotor does not notice.
    let on = run(&cfg("", ON), &wind, 40.0);
    assert!(default.rows.len() == on.rows.len());
    let (mut dpitch, mut dspeed, mut dpower): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (a, b) in default
        .rows
        .iter()
        .zip(&on.rows)
        .filter(|(a, _)| a.time_s >= 10.0)
    {
        for k in 0..3 {
            dpitch = dpitch.max((a.pitch_rad[k] - b.pitch_rad[k]).abs().to_degrees());
        }
        dspeed = dspeed.max((a.rotor_speed_radps - b.rotor_speed_radps).abs());
        dpower = dpower.max((a.power_w - b.power_w).abs() / 5.0e6);
    }
    println!(
        "excitation on vs off, 17 m/s, 10-40 s: largest pitch difference {dpitch:.4} deg, rotor speed {dspeed:.2e} rad/s, power {:.2e} of rated; e_IEBP {:?} vs {:?}",
        dpower, on.e_iebp_rad2s, default.e_iebp_rad2s
    );
    assert!(dpitch > 1e-4, "the probe did not reach the blades");
    assert!(dpitch < 0.05, "pitch ripple {dpitch} deg");
    assert!(dspeed < 1e-3 && dpower < 1e-3);
    for b in 0..3 {
        assert!(alarm(&on, b).is_none(), "false alarm on blade {}", b + 1);
    }
}

#[test]
fn excitation_keys_are_checked() {
    let err = |j: &str| {
        let f = Path::new("x.json");
        match Config::from_json(j, f).and_then(|c| c.resolve(f)) {
            Ok(_) => panic!("accepted: {j}"),
            Err(e) => e.to_string(),
        }
    };
    for (json, key, value) in [
        (r#"{"amplitude_v": 0}"#, "amplitude_v", "0"),
        (r#"{"amplitude_v": 12}"#, "amplitude_v", "12"),
        (r#"{"hold_calls": 0}"#, "hold_calls", "0"),
        (r#"{"hold_calls": 65}"#, "hold_calls", "65"),
        (
            r#"{"amplitude_v": 2, "isolation_amplitude_v": 1}"#,
            "isolation_amplitude_v",
            "1",
        ),
        (
            r#"{"isolation_amplitude_v": 21}"#,
            "isolation_amplitude_v",
            "21",
        ),
        (r#"{"amplitud_v": 1}"#, "amplitud_v", "unknown field"),
    ] {
        let m = err(&format!(r#"{{"detector": {{"excitation": {json}}}}}"#));
        assert!(
            m.contains("x.json")
                && m.contains(&format!("detector.excitation.{key}"))
                && m.contains(value),
            "{json}: {m}"
        );
    }
    let m = err(r#"{"detector": {"enabled": false, "excitation": {"enabled": true}}}"#);
    assert!(m.contains("detector.enabled") && m.contains("false"), "{m}");
    let m =
        err(r#"{"actuator": {"model": "ideal"}, "detector": {"excitation": {"enabled": true}}}"#);
    assert!(m.contains("actuator.model") && m.contains("ideal"), "{m}");
    // Accepted: the defaults, switched on.
    let f = Path::new("x.json");
    Config::from_json(r#"{"detector": {"excitation": {"enabled": true}}}"#, f)
        .and_then(|c| c.resolve(f))
        .unwrap();
}
