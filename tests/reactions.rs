//! Reactions (fault-tolerant control) to the detector's report on the built-in rotor
//! (`docs/design/detector.md` §8). Each test prints what it measured.

#[path = "common/closed_loop.rs"]
mod closed_loop;

use std::path::Path;

use closed_loop::{first_alarm as alarm, turbulent};
use hydropitch::config::Config;
use hydropitch::model::sim::Wind;
use hydropitch::tools::harness::simulate::SimResult;

fn run(json: &str, wind: &Wind, duration_s: f64) -> SimResult {
    closed_loop::run(json, wind, duration_s, "react-test")
}

fn cfg(faults: &str, reactions: &str) -> String {
    format!(r#"{{"faults": [{faults}], "detector": {{"reactions": {{{reactions}}}}}}}"#)
}

const RATED_GEN_RADPS: f64 = 122.9096;

#[test]
fn vsl_plus_with_the_shutdown_feathers_the_healthy_blades_at_the_limited_rate_and_slows_the_rotor()
{
    // Steady 17 m/s, blade 3's spool seized at +5 mm at 20 s (it runs to feather by itself).
    let wind = Wind::Steady(17.0);
    let fault = r#"{"blade": 3, "preset": "VSL+", "t_on_s": 20}"#;
    let rate_deg_s = 3.0;
    let on = run(
        &cfg(
            fault,
            &format!(r#""vsl_shutdown": true, "shutdown_pitch_rate_deg_per_s": {rate_deg_s}"#),
        ),
        &wind,
        80.0,
    );
    let off = run(&cfg(fault, ""), &wind, 80.0);
    let (t_alarm, class) = alarm(&on, 2).expect("no alarm on blade 3");
    assert_eq!(class, 2, "blade 3 classed {class}, not VSL");
    assert!(t_alarm - 20.0 <= 0.1, "alarm at {t_alarm} s");
    assert!(alarm(&on, 0).is_none() && alarm(&on, 1).is_none());
    let at = |r: &SimResult, t: f64| *r.rows.iter().find(|x| x.time_s >= t - 1e-9).unwrap();
    let beta0 = at(&on, t_alarm).pitch_rad[0].to_degrees();
    // The shutdown's command rises at exactly the rate; the healthy blades follow it, the
    // spool PI's ramp response overshooting the rate briefly (measured over 2-s windows: the
    // blade's mean rate).
    let rate = |r: &SimResult, n: usize, cmd: bool| {
        let mut fastest: f64 = 0.0;
        for w in r.rows.windows(n + 1).filter(|w| w[0].time_s >= t_alarm) {
            for b in 0..2 {
                let p = |x: &hydropitch::tools::harness::simulate::SimRow| {
                    if cmd {
                        x.pitch_cmd_rad[b]
                    } else {
                        x.pitch_rad[b]
                    }
                };
                let r = (p(&w[n]) - p(&w[0])).to_degrees() / (w[n].time_s - w[0].time_s);
                fastest = fastest.max(r);
            }
        }
        fastest
    };
    let cmd_rate = rate(&on, 80, true);
    let fastest = rate(&on, 160, false);
    let fastest_short = rate(&on, 8, false);
    let t_feather = t_alarm + (90.0 - beta0) / rate_deg_s + 3.0;
    let at_feather = at(&on, t_feather);
    let end_on = *on.rows.last().unwrap();
    let end_off = *off.rows.last().unwrap();
    println!(
        "VSL+ blade 3 at 20 s, shutdown at {rate_deg_s} deg/s: alarm {t_alarm:.4} s; blades 1-2 from {beta0:.2} deg, command rate {cmd_rate:.4} deg/s, fastest blade rate {fastest:.3} deg/s over 2 s ({fastest_short:.3} over 0.1 s), at {t_feather:.1} s {:.2}/{:.2} deg; generator speed at 80 s {:.1} rad/s with, {:.1} rad/s without (blades 1-2 at {:.2} deg); torque at 80 s {:.0} N-m; stop flag {:?}",
        at_feather.pitch_rad[0].to_degrees(),
        at_feather.pitch_rad[1].to_degrees(),
        end_on.gen_speed_radps,
        end_off.gen_speed_radps,
        end_off.pitch_rad[0].to_degrees(),
        end_on.gen_torque_nm,
        end_on.reactions.map(|r| r[2].shutdown)
    );
    // (The DLL's interval is the host's float32 time difference: 1e-3 relative.)
    assert!(
        (cmd_rate / rate_deg_s - 1.0).abs() < 1e-3,
        "command {cmd_rate} deg/s"
    );
    assert!(
        fastest <= 1.1 * rate_deg_s && fastest >= 0.9 * rate_deg_s,
        "fastest {fastest} deg/s"
    );
    for b in 0..2 {
        assert!(at_feather.pitch_rad[b].to_degrees() > 89.0);
    }
    // The rotor comes down (far below the speed the two-blade run without the reaction holds),
    // and the torque demand never rises above its value at the alarm.
    let speeds: Vec<String> = [30.0, 40.0, 50.0, 60.0, 70.0, 80.0]
        .iter()
        .map(|t| format!("{t}: {:.1}", at(&on, *t).gen_speed_radps))
        .collect();
    println!(
        "generator speed with the shutdown (s: rad/s) {}",
        speeds.join(", ")
    );
    assert!(on
        .rows
        .iter()
        .filter(|x| x.time_s >= 50.0)
        .all(|x| x.gen_speed_radps < 0.6 * RATED_GEN_RADPS));
    assert!(
        end_off.gen_speed_radps > 0.75 * RATED_GEN_RADPS && end_off.pitch_rad[0].to_degrees() < 5.0
    );
    let tq0 = at(&on, t_alarm).gen_torque_nm;
    assert!(on
        .rows
        .iter()
        .filter(|x| x.time_s >= t_alarm)
        .all(|x| x.gen_torque_nm <= tq0 + 1e-6));
    assert_eq!(end_on.reactions.unwrap()[2].shutdown, 1);
    assert!(
        off.rows.last().unwrap().reactions.is_none(),
        "reaction channels without a reaction"
    );
}

#[test]
fn vcs_with_the_shutdown_feathers_the_healthy_blades() {
    // VCS is found in seconds in turbulence (docs/design/detector.md §7); the shutdown follows.
    let wind = turbulent(14.0, 1, 100.0);
    let fault = r#"{"blade": 3, "preset": "VCS", "t_on_s": 30}"#;
    let on = run(&cfg(fault, r#""vcs_shutdown": true"#), &wind, 100.0);
    let (t_alarm, class) = alarm(&on, 2).expect("no alarm on blade 3");
    let end = *on.rows.last().unwrap();
    println!(
        "VCS blade 3 at 30 s, 14 m/s seed 1: alarm {t_alarm:.4} s class {class}; at 100 s blades {:.2}/{:.2}/{:.2} deg, generator speed {:.1} rad/s (at 80 s {:.1})",
        end.pitch_rad[0].to_degrees(),
        end.pitch_rad[1].to_degrees(),
        end.pitch_rad[2].to_degrees(),
        end.gen_speed_radps,
        on.rows.iter().find(|x| x.time_s >= 80.0).unwrap().gen_speed_radps
    );
    assert_eq!(class, 8);
    assert!(
        t_alarm < 100.0 - 25.0,
        "alarm too late for the check: {t_alarm}"
    );
    for b in 0..2 {
        assert!(end.pitch_rad[b].to_degrees() > 89.0);
    }
    // The rotor comes down from rated and stays below it (blade 3, held near its angle,
    // still drives it; the generator brakes it with the region-2 law).
    let after: Vec<f64> = on
        .rows
        .iter()
        .filter(|x| x.time_s >= 80.0)
        .map(|x| x.gen_speed_radps)
        .collect();
    assert!(
        after.iter().all(|w| *w < 0.85 * RATED_GEN_RADPS),
        "max after 80 s {:?}",
        after.iter().copied().fold(0.0, f64::max)
    );
    assert_eq!(end.reactions.unwrap()[2].shutdown, 1);
}

#[test]
fn vwv_with_the_rescaled_pi_tracks_the_command_better() {
    // VWV-M3 (k_u 2.3e-4 of 2e-3 m/V) on blade 3 at 50 s, 11.2 m/s class C seed 3: the
    // detector reports VWV about 5 s later (docs/design/detector.md §7 shows where it does not).
    let wind = turbulent(11.2, 3, 150.0);
    let fault = r#"{"blade": 3, "preset": "VWV-M3", "t_on_s": 50}"#;
    let on = run(&cfg(fault, r#""vwv_rescale_pi": true"#), &wind, 150.0);
    let off = run(&cfg(fault, ""), &wind, 150.0);
    let (t_alarm, class) = alarm(&on, 2).expect("no alarm on blade 3");
    let gain = on.rows.last().unwrap().reactions.unwrap()[2].pi_gain;
    let est = on.rows.last().unwrap().detector.unwrap()[2].est_k_u_m_per_v;
    let (e_on, e_off) = (on.e_iebp_rad2s.unwrap()[2], off.e_iebp_rad2s.unwrap()[2]);
    let (h_on, h_off) = (on.e_iebp_rad2s.unwrap()[0], off.e_iebp_rad2s.unwrap()[0]);
    println!(
        "VWV-M3 blade 3 at 50 s, 11.2 m/s seed 3: alarm {t_alarm:.4} s class {class}, k_u estimate {est:.4e} m/V, PI factor {gain:.3}; e_IEBP(50-150 s) blade 3 {e_on:.4e} with, {e_off:.4e} without; blade 1 {h_on:.4e} / {h_off:.4e}"
    );
    assert_eq!(class, 4);
    // The factor is the estimated ratio k_u / k̂_u (true ratio 8.70).
    assert!((gain - 2.0e-3 / est).abs() < 1e-9 * gain && (6.0..=10.0).contains(&gain));
    assert!(e_on < 0.5 * e_off, "e_IEBP {e_on} with, {e_off} without");
    // The healthy blade is left as it was.
    assert!((h_on / h_off - 1.0).abs() < 0.2);
}

#[test]
fn vef_with_the_friction_compensation_tracks_the_command_better() {
    // VEF-M3 (260 m/s²) on blade 3 at 50 s, 17 m/s class C seed 1: reported VEF about 6 s
    // later; then the compensation.
    let wind = turbulent(17.0, 1, 150.0);
    let fault = r#"{"blade": 3, "preset": "VEF-M3", "t_on_s": 50}"#;
    let on = run(
        &cfg(fault, r#""vef_compensate_friction": true"#),
        &wind,
        150.0,
    );
    let off = run(&cfg(fault, ""), &wind, 150.0);
    let (t_alarm, class) = alarm(&on, 2).expect("no alarm on blade 3");
    let fc = on.rows.last().unwrap().reactions.unwrap()[2].friction_mps2;
    let (e_on, e_off) = (on.e_iebp_rad2s.unwrap()[2], off.e_iebp_rad2s.unwrap()[2]);
    println!(
        "VEF-M3 blade 3 at 50 s, 17 m/s seed 1: alarm {t_alarm:.4} s class {class}, friction compensated {fc:.1} m/s^2; e_IEBP(50-150 s) blade 3 {e_on:.4e} with, {e_off:.4e} without"
    );
    assert_eq!(class, 1);
    assert!(fc > 200.0 && fc < 397.6, "compensated {fc}");
    assert!(e_on < 0.1 * e_off, "e_IEBP {e_on} with, {e_off} without");
}

#[test]
fn a_reaction_for_another_class_changes_nothing() {
    // Shutdown on VSL and VCS switched on, the fault is VEF (reported VEF): bit for bit the
    // run without reactions; the reaction channels are there and neutral.
    let wind = turbulent(17.0, 1, 80.0);
    let fault = r#"{"blade": 3, "preset": "VEF-M3", "t_on_s": 30}"#;
    let on = run(
        &cfg(fault, r#""vsl_shutdown": true, "vcs_shutdown": true"#),
        &wind,
        80.0,
    );
    let off = run(&cfg(fault, ""), &wind, 80.0);
    assert_eq!(alarm(&on, 2).map(|a| a.1), Some(1));
    for (a, b) in on.rows.iter().zip(&off.rows) {
        assert_eq!(a.pitch_rad, b.pitch_rad);
        assert_eq!(a.gen_torque_nm.to_bits(), b.gen_torque_nm.to_bits());
        let r = a.reactions.unwrap();
        assert!(r
            .iter()
            .all(|x| x.pi_gain == 1.0 && x.friction_mps2 == 0.0 && x.shutdown == 0));
    }
}

#[test]
fn reaction_keys_are_checked() {
    let err = |j: &str| {
        let f = Path::new("r.json");
        match Config::from_json(j, f).and_then(|c| c.resolve(f)) {
            Ok(_) => panic!("accepted: {j}"),
            Err(e) => e.to_string(),
        }
    };
    let m = err(r#"{"detector": {"reactions": {"vsl_shutdwn": true}}}"#);
    assert!(
        m.contains("detector.reactions.vsl_shutdwn") && m.contains("unknown field"),
        "{m}"
    );
    let m = err(r#"{"detector": {"reactions": {"shutdown_pitch_rate_deg_per_s": 12}}}"#);
    assert!(
        m.contains("detector.reactions.shutdown_pitch_rate_deg_per_s") && m.contains("12"),
        "{m}"
    );
    let m = err(r#"{"detector": {"reactions": {"vwv_max_gain_ratio": 0.5}}}"#);
    assert!(
        m.contains("detector.reactions.vwv_max_gain_ratio") && m.contains("0.5"),
        "{m}"
    );
    let m = err(r#"{"detector": {"reactions": {"vef_band_m": 0}}}"#);
    assert!(
        m.contains("detector.reactions.vef_band_m") && m.contains("= 0"),
        "{m}"
    );
    let m = err(r#"{"detector": {"reactions": {"vef_friction_fraction": -1}}}"#);
    assert!(
        m.contains("detector.reactions.vef_friction_fraction"),
        "{m}"
    );
    let m = err(r#"{"detector": {"reactions": {"shutdown_torque_rate_nm_per_s": 1e9}}}"#);
    assert!(
        m.contains("detector.reactions.shutdown_torque_rate_nm_per_s"),
        "{m}"
    );
    let m = err(r#"{"detector": {"enabled": false, "reactions": {"vcs_shutdown": true}}}"#);
    assert!(m.contains("detector.enabled") && m.contains("false"), "{m}");
    let m = err(
        r#"{"actuator": {"model": "ideal"}, "detector": {"reactions": {"vwv_rescale_pi": true}}}"#,
    );
    assert!(m.contains("actuator.model") && m.contains("ideal"), "{m}");
}
