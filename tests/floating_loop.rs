//! Closed-loop runs on the floating OC3-Hywind structure through the DLL's session. Each test
//! prints what it measured.

#[path = "common/closed_loop.rs"]
mod closed_loop;

use hydropitch::model::sim::floating::waves::SeaState;
use hydropitch::model::sim::floating::{parse_initial, FloatingSpec};
use hydropitch::model::sim::Wind;
use hydropitch::tools::harness::simulate::{
    floating_values, stats, write_out, SimResult, FLOATING_CHANNELS,
};

fn channel(r: &SimResult, name: &str, from_s: f64) -> Vec<f64> {
    let k = FLOATING_CHANNELS.iter().position(|c| c.0 == name).unwrap();
    r.rows
        .iter()
        .filter(|x| x.time_s >= from_s)
        .map(|x| floating_values(&x.floating.unwrap())[k])
        .collect()
}

fn rms_about_mean(v: &[f64]) -> f64 {
    stats(v.iter().copied()).1
}

#[test]
fn parked_pitch_decay_starts_where_asked_and_writes_openfast_channels() {
    let fs = FloatingSpec {
        sea: None,
        parked: true,
        initial: vec![parse_initial("PtfmPitch=5").unwrap()],
    };
    let r = closed_loop::run_floating("{}", &Wind::Steady(0.0), 20.0, "fl-decay", &fs);
    let p = channel(&r, "PtfmPitch", 0.0);
    // At t = 0 the displacement given; half a pitch period (≈ 15 s) later on the other side.
    assert!((p[0] - 5.0).abs() < 1e-9, "{}", p[0]);
    let at15 = p[(15.0 / 0.0125) as usize];
    println!("PtfmPitch: 5 deg at t = 0, {at15:.3} deg at 15 s");
    assert!(at15 < -2.0);
    assert!(r
        .rows
        .iter()
        .all(|x| x.pitch_rad == [std::f64::consts::FRAC_PI_2; 3]));
    let dir = std::env::temp_dir().join("hydropitch-floating-loop");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("decay.out");
    write_out(&out, &r.rows[..10], ["a", "b"], "c").unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let names: Vec<&str> = text.lines().nth(6).unwrap().split('\t').collect();
    for (n, _) in FLOATING_CHANNELS {
        assert!(names.contains(&n), "{n} missing");
    }
}

#[test]
fn a_blade_stuck_at_fine_pitch_raises_tower_torsion_and_platform_yaw() {
    // Steady 17 m/s, JONSWAP H_s 6 m, T_p 10 s; VSL− on blade 3 at 20 s drives blade 3 to 0°
    // while the others pitch up: the unequal thrust gives a 1P yaw moment at the hub.
    let fs = FloatingSpec {
        sea: Some(SeaState {
            hs_m: 6.0,
            tp_s: 10.0,
            gamma: None,
            seed: 1,
        }),
        parked: false,
        initial: vec![],
    };
    let wind = Wind::Steady(17.0);
    let healthy = closed_loop::run_floating("{}", &wind, 80.0, "fl-none", &fs);
    let fault = closed_loop::run_floating(
        r#"{"faults": [{"blade": 3, "preset": "VSL-", "t_on_s": 20}]}"#,
        &wind,
        80.0,
        "fl-vsl",
        &fs,
    );
    let ratio = |name: &str| {
        rms_about_mean(&channel(&fault, name, 40.0))
            / rms_about_mean(&channel(&healthy, name, 40.0))
    };
    let (tz, yaw) = (ratio("TwrBsMzt"), ratio("PtfmYaw"));
    println!("VSL- / fault-free std over 40-80 s: TwrBsMzt {tz:.2}, PtfmYaw {yaw:.2}");
    assert!(tz > 5.0, "{tz}");
    assert!(yaw > 1.5, "{yaw}");
}
