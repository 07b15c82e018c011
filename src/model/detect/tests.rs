//! The detector against the stand-alone HydraulicPlant driven by the recorded command series
//! (`fixtures/hydraulic/cmd_500s.csv.gz`), sensor noise and bias on.

use std::path::Path;

use super::*;
use crate::config::{ActuatorSetup, Config};
use crate::model::actuator::{HydraulicParams, HydraulicPlant};
use crate::model::faults::FaultSet;
use crate::tools::harness::CommandRow;

fn commands() -> &'static [CommandRow] {
    static C: std::sync::OnceLock<Vec<CommandRow>> = std::sync::OnceLock::new();
    C.get_or_init(|| {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/hydraulic/cmd_500s.csv.gz");
        crate::tools::harness::read_commands(&p).unwrap()
    })
}

fn setup(faults_json: &str) -> (Box<HydraulicParams>, FaultSet) {
    let f = Path::new("t.json");
    let r = Config::from_json(&format!("{{\"faults\": {faults_json}}}"), f)
        .unwrap()
        .resolve(f)
        .unwrap();
    let ActuatorSetup::Hydraulic(p) = r.actuator else {
        panic!()
    };
    (p, r.faults)
}

/// Outcome of one monitored run.
#[derive(Debug, Clone, Copy)]
pub(super) struct Run {
    pub alarms: [Option<Alarm>; 3],
    pub estimates: [Estimates; 3],
    pub max_fraction: [f64; 3],
    pub residual_rms_m: [f64; 3],
    pub crossed_s: [Option<f64>; 3],
}

/// The plant under `faults_json` at the first recorded command of [t0, t1] (s), with those
/// commands.
fn plant_on_commands(
    faults_json: &str,
    t0: f64,
    t1: f64,
) -> (Box<HydraulicParams>, Vec<CommandRow>, HydraulicPlant) {
    let (p, faults) = setup(faults_json);
    let cmds: Vec<CommandRow> = commands()
        .iter()
        .copied()
        .filter(|c| c.t_s >= t0 - 1e-9 && c.t_s <= t1 + 1e-9)
        .collect();
    let c0 = cmds[0];
    let plant = HydraulicPlant::new(
        p.clone(),
        faults,
        None,
        c0.t_s,
        [c0.beta_cmd_rad; 3],
        [c0.m_a_nm; 3],
    );
    (p, cmds, plant)
}

/// Drive the plant with the fixture from `t0` to `t1` (s) under `faults_json`, monitored.
pub(super) fn run(faults_json: &str, cfg: &DetectorConfig, t0: f64, t1: f64) -> Run {
    let (p, cmds, mut plant) = plant_on_commands(faults_json, t0, t1);
    let c0 = cmds[0];
    let mut mon = Monitor::new(cfg, &p, &plant, [c0.beta_cmd_rad; 3]);
    let mut alarms = [None; 3];
    let mut sq = [0.0; 3];
    let mut n = 0.0;
    for w in cmds.windows(2) {
        let (held, next) = (w[0], w[1]);
        plant.advance_to(next.t_s, [held.beta_cmd_rad; 3], [held.m_a_nm; 3]);
        let a = mon.observe(&plant, [held.beta_cmd_rad; 3]);
        for b in 0..3 {
            if alarms[b].is_none() {
                alarms[b] = a[b];
            }
            let r = mon.detector.blades[b].residual_m;
            sq[b] += r * r;
        }
        n += 1.0;
        mon.command_issued(&plant, [next.beta_cmd_rad; 3]);
    }
    let d = &mon.detector.blades;
    Run {
        alarms,
        estimates: [d[0].estimates, d[1].estimates, d[2].estimates],
        max_fraction: [
            d[0].max_stat_fraction,
            d[1].max_stat_fraction,
            d[2].max_stat_fraction,
        ],
        crossed_s: [d[0].crossed_s, d[1].crossed_s, d[2].crossed_s],
        residual_rms_m: [(sq[0] / n).sqrt(), (sq[1] / n).sqrt(), (sq[2] / n).sqrt()],
    }
}

fn cfg_seed(seed: u64) -> DetectorConfig {
    DetectorConfig {
        seed,
        ..DetectorConfig::default()
    }
}

fn fault(blade: usize, preset: &str, t_on: f64) -> String {
    format!("[{{\"blade\": {blade}, \"preset\": \"{preset}\", \"t_on_s\": {t_on}}}]")
}

/// Run `preset` on `blade` (1–3) from `t_on − 10 s` to `t_on + after`; the alarm must be on that
/// blade only, with `class`, within `limit_s`. Returns the delay and the estimates.
fn check(
    blade: usize,
    preset: &str,
    t_on: f64,
    class: FaultClassBits,
    limit_s: f64,
    after: f64,
    seed: u64,
) -> (f64, Estimates) {
    let r = run(
        &fault(blade, preset, t_on),
        &cfg_seed(seed),
        t_on - 10.0,
        t_on + after,
    );
    for b in 0..3 {
        if b + 1 != blade {
            assert!(
                r.alarms[b].is_none(),
                "{preset} on blade {blade}: false alarm on blade {} {:?}",
                b + 1,
                r.alarms[b]
            );
        }
    }
    let a = r.alarms[blade - 1]
        .unwrap_or_else(|| panic!("{preset} at {t_on} s on blade {blade}: no alarm"));
    let delay = a.time_s - t_on;
    assert_eq!(
        a.class,
        class,
        "{preset} at {t_on} s: class {} after {delay} s",
        a.class.name()
    );
    assert!(
        delay >= 0.0 && delay <= limit_s,
        "{preset} at {t_on} s: delay {delay} s > {limit_s} s"
    );
    (delay, r.estimates[blade - 1])
}

#[test]
fn reading_holds_the_seven_sensor_values_and_nothing_else() {
    // β_C, u at the start and end of the interval, β, x_vs, p_A, p_B: seven f64s, no room for
    // a fault list, a condition, a state reference or anything else.
    assert_eq!(
        std::mem::size_of::<BladeReading>(),
        7 * std::mem::size_of::<f64>()
    );
    let r = BladeReading::new(0.1, 1.0, 2.0, 0.11, 0.001, 9.0e6, 1.5e7);
    assert_eq!(
        [
            r.beta_cmd_rad(),
            r.u_start_v(),
            r.u_end_v(),
            r.beta_meas_rad(),
            r.x_vs_meas_m(),
            r.p_a_meas_pa(),
            r.p_b_meas_pa()
        ],
        [0.1, 1.0, 2.0, 0.11, 0.001, 9.0e6, 1.5e7]
    );
}

#[test]
fn detector_core_sees_no_fault_or_plant_state() {
    // The detector's own sources (everything in src/detect/ except the sensors, which stand
    // for the physical transducers, and these tests) name no fault or actuator-state type.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/model/detect");
    for f in ["mod.rs", "blade.rs", "spool.rs", "reading.rs"] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        let code: String = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for banned in [
            "crate::model::faults",
            "FaultSet",
            "ValveCondition",
            "SpoolLock",
            "BladeState",
            "HydraulicPlant",
            "HydraulicBank",
            "fault_codes",
            "pi_integral",
        ] {
            assert!(
                !code.contains(banned),
                "src/model/detect/{f} uses `{banned}`"
            );
        }
    }
}

#[test]
fn nominal_spool_matches_the_healthy_valve_to_far_below_the_model_error_floor() {
    let mut quiet = DetectorConfig::default();
    quiet.sensors.noise = false;
    let r = run("[]", &quiet, 60.0, 160.0);
    for b in 0..3 {
        assert!(r.alarms[b].is_none());
        assert!(
            r.residual_rms_m[b] < 0.1 * quiet.model_error_m,
            "blade {}: {} m",
            b + 1,
            r.residual_rms_m[b]
        );
    }
}

#[test]
fn fault_free_with_noise_stays_below_half_the_threshold() {
    // The threshold (10 σ) is at least twice the largest fault-free statistic.
    for seed in 1..=3 {
        let r = run("[]", &cfg_seed(seed), 0.0, 150.0);
        for b in 0..3 {
            assert!(r.alarms[b].is_none(), "seed {seed} blade {}", b + 1);
            assert!(
                r.max_fraction[b] < 0.5,
                "seed {seed} blade {}: {}",
                b + 1,
                r.max_fraction[b]
            );
            // Residual ≈ the LVDT noise (0.2 mm): the model adds nothing visible.
            assert!(
                (r.residual_rms_m[b] / 2.0e-4 - 1.0).abs() < 0.05,
                "{}",
                r.residual_rms_m[b]
            );
        }
    }
}

#[test]
fn seized_spool_is_found_within_eight_calls_with_its_position() {
    // Onsets where the seized position differs from where the spool was (at 211.7 s VSL+
    // seizes it close to where it already is; see docs/design/detector.md for that case).
    for (preset, x, t_on) in [
        ("VSL+", 0.005, 100.0),
        ("VSL-", -0.005, 100.0),
        ("VSL+", 0.005, 300.1),
        ("VSL-", -0.005, 211.7),
    ] {
        let (_, e) = check(3, preset, t_on, FaultClassBits::VSL, 0.1, 1.0, 1);
        assert!((e.spool_m - x).abs() < 2.0e-4, "{preset}: {} m", e.spool_m);
    }
}

#[test]
fn seized_spool_near_its_position_is_told_from_friction_once_friction_cannot_hold_it() {
    check(3, "VSL+", 211.7, FaultClassBits::VSL, 1.5, 2.0, 1);
}

#[test]
fn short_circuit_is_found_within_eight_calls_when_the_spool_is_open() {
    check(3, "VCS", 211.7, FaultClassBits::VCS, 0.1, 1.0, 1);
}

#[test]
fn short_circuit_with_the_spool_at_centre_waits_until_friction_is_ruled_out() {
    // At 100 s the spool is at the centre: a spool held there by friction looks the same until
    // the drive exceeds what any VEF can hold. Bounded by max_wait_s.
    check(3, "VCS", 100.0, FaultClassBits::VCS, 10.0, 11.0, 1);
}

#[test]
fn wrong_voltage_gain_is_found_within_a_second_with_its_gain() {
    for t_on in [211.7, 403.9] {
        for (preset, k) in [("VWV-M1", 5.0e-4), ("VWV-M2", 3.0e-4), ("VWV-M3", 2.3e-4)] {
            let (_, e) = check(3, preset, t_on, FaultClassBits::VWV, 1.0, 1.5, 2);
            assert!(
                (e.k_u_m_per_v / k - 1.0).abs() < 0.05,
                "{preset}: {} m/V",
                e.k_u_m_per_v
            );
        }
    }
}

#[test]
fn excessive_friction_is_found_within_six_seconds_with_its_level() {
    for t_on in [100.0, 211.7] {
        for (preset, f) in [("VEF-M1", 45.0), ("VEF-M2", 155.0), ("VEF-M3", 260.0)] {
            let (_, e) = check(3, preset, t_on, FaultClassBits::VEF, 6.0, 6.5, 3);
            assert!(
                (e.friction_mps2 / f - 1.0).abs() < 0.35,
                "{preset}: {} m/s²",
                e.friction_mps2
            );
        }
    }
}

#[test]
fn isolation_holds_on_blades_one_and_two() {
    check(1, "VSL-", 211.7, FaultClassBits::VSL, 0.1, 1.0, 4);
    check(2, "VSL+", 100.0, FaultClassBits::VSL, 0.1, 1.0, 5);
    check(1, "VWV-M2", 211.7, FaultClassBits::VWV, 1.0, 1.5, 6);
    check(2, "VEF-M1", 100.0, FaultClassBits::VEF, 6.0, 6.5, 7);
    check(2, "VCS", 211.7, FaultClassBits::VCS, 0.1, 1.0, 8);
}

#[test]
#[ignore]
fn explore() {
    let mut quiet = DetectorConfig::default();
    quiet.sensors.noise = false;
    let r = run("[]", &quiet, 0.0, 500.0);
    println!("noise-free fault-free: {r:?}");
    for seed in 1..=1 {
        let r = run("[]", &cfg_seed(seed), 0.0, 500.0);
        println!(
            "seed {seed} fault-free: {:?} {:?}",
            r.max_fraction, r.residual_rms_m
        );
    }
    for preset in [
        "VSL+", "VSL-", "VCS", "VWV-M1", "VWV-M2", "VWV-M3", "VEF-M1", "VEF-M2", "VEF-M3",
    ] {
        for t_on in [100.0, 137.3, 211.7, 300.1, 403.9] {
            for seed in 1..=1 {
                let f = format!("[{{\"blade\": 3, \"preset\": \"{preset}\", \"t_on_s\": {t_on}}}]");
                let r = run(&f, &cfg_seed(seed), t_on - 60.0, t_on + 15.0);
                let a = r.alarms[2];
                println!(
                    "{preset:7} t_on {t_on} seed {seed}: {:?} cross {:?} delay {:?} est {:?} others {:?} {:?}",
                    a.map(|a| a.class.name()),
                    r.crossed_s[2].map(|t| t - t_on),
                    a.map(|a| a.time_s - t_on),
                    r.estimates[2],
                    r.alarms[0].map(|a| a.class.name()),
                    r.alarms[1].map(|a| a.class.name())
                );
            }
        }
    }
}

/// A deterministic standard normal sequence (SplitMix64 + Box–Muller) for the synthetic tests.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// Outcome of [`synthetic`].
struct Synthetic {
    /// Largest gain statistic (nats) and largest magnitude CUSUM (σ_r) before any alarm.
    gain_max: f64,
    magnitude_max: f64,
    /// The gain statistic at the end (nats) and Σ x̂² / (2σ_r²) over the run.
    gain_end: f64,
    evidence: f64,
    alarm: Option<Alarm>,
}

/// One blade's detector fed synthetic readings at 80 Hz: the voltage a 2-Hz sine asking the
/// spool for `stroke_m` (amplitude), the LVDT reading `gain` × the healthy spool + 0.2-mm
/// noise.
fn synthetic(gain: f64, stroke_m: f64, n: usize, seed: u64) -> Synthetic {
    let cfg = DetectorConfig::default();
    let (p, _) = setup("[]");
    let v = sensors::valve_design(&p);
    let s = cfg.settings(&v);
    let dt = 0.0125;
    let step = SpoolStep::new(&v, dt);
    let mut d = BladeDetector::new();
    let mut truth = [0.0; 2];
    let mut rng = Normal(seed);
    let u =
        |k: usize| stroke_m / v.k_u_m_per_v * (std::f64::consts::TAU * 2.0 * k as f64 * dt).sin();
    let mut out = Synthetic {
        gain_max: 0.0,
        magnitude_max: 0.0,
        gain_end: 0.0,
        evidence: 0.0,
        alarm: None,
    };
    for k in 0..n {
        let (u0, u1) = (u(k.saturating_sub(1)), u(k));
        truth = step.apply(truth, u0, u1, v.x_vs_max_m);
        let x = gain * truth[0] + cfg.sensors.spool_noise_m * rng.next();
        let r = BladeReading::new(0.0, u0, u1, 0.0, x, 0.0, 0.0);
        if let Some(a) = d.update(&s, &v, &step, k as f64 * dt, &r) {
            out.alarm.get_or_insert(a);
        }
        if k > 0 {
            out.evidence += truth[0] * truth[0] / (2.0 * s.sigma_m * s.sigma_m);
        }
        if out.alarm.is_none() {
            out.gain_max = out.gain_max.max(d.gain_stat_max());
            out.magnitude_max = out.magnitude_max.max(d.magnitude_stat());
        }
    }
    out.gain_end = d.gain_stat_max();
    out
}

#[test]
fn gain_likelihood_ratio_gathers_the_evidence_an_unpowered_spool_gives_below_the_noise() {
    // The loop asks the spool for 0.1 mm (half the LVDT noise σ), as above rated; the spool
    // does not move (g = 0). Per call the expected log-likelihood ratio of g = 0 against g = 1
    // is x̂²/(2σ²) (docs/design/detector.md §3), so over 10 s (800 calls) the g = 0 statistic is
    // Σ x̂²/(2σ²) ± √(Σ x̂²/σ²); the magnitude CUSUM (κ = 3σ) sees nothing.
    let cfg = DetectorConfig::default();
    let r = synthetic(0.0, 1.0e-4, 800, 11);
    let spread = (2.0 * r.evidence).sqrt();
    println!(
        "evidence {:.1} nats, gain max {:.1}, magnitude max {:.2} σ, alarm {:?}",
        r.evidence, r.gain_max, r.magnitude_max, r.alarm
    );
    assert!(r.evidence > 2.0 * cfg.gain_threshold_nats, "{}", r.evidence);
    // It crossed its threshold (and stops counting at the alarm, or keeps growing).
    assert!(
        r.gain_max >= cfg.gain_threshold_nats || r.gain_end >= r.evidence - 3.0 * spread,
        "gain statistic {} / {} against evidence {}",
        r.gain_max,
        r.gain_end,
        r.evidence
    );
    assert!(
        (r.gain_end - r.evidence).abs() <= 3.0 * spread + 5.0,
        "end {} evidence {}",
        r.gain_end,
        r.evidence
    );
    // The magnitude CUSUM stays far below its threshold on the same samples.
    assert!(
        r.magnitude_max < 0.5 * cfg.threshold_sigma,
        "{}",
        r.magnitude_max
    );
}

#[test]
fn gain_threshold_is_above_one_and_a_half_times_the_fault_free_statistic_at_low_stroke() {
    // Healthy spool, asked for 0.1 mm (the closed-loop regime where the gain statistic's
    // healthy drift −x̂²/(2σ²) per call is weakest), 10 min at 80 Hz, three noise seeds: the
    // largest statistic stays below the threshold / 1.5 (closed-loop hours: §7 (c)).
    let cfg = DetectorConfig::default();
    for seed in 1..=3 {
        let r = synthetic(1.0, 1.0e-4, 48_000, seed);
        println!("seed {seed}: fault-free gain max {:.2} nats", r.gain_max);
        assert!(r.alarm.is_none(), "seed {seed}: {:?}", r.alarm);
        assert!(
            r.gain_max * 1.5 < cfg.gain_threshold_nats,
            "seed {seed}: {} nats",
            r.gain_max
        );
    }
}

#[test]
fn anchored_sent_voltage_is_sent_voltage_to_rounding() {
    // A faulted plant (stick-slip on blade 3, a wrong gain on blade 1) over 20 s of the
    // recorded command, the anchors used in the monitor's order (angle and held command at the
    // observation, angle and new command at the issue) and, every 7th call, out of order, with
    // commands off the blade's angle by up to a span of the anchor and beyond it.
    let faults = r#"[{"blade": 3, "preset": "VEF-M3", "t_on_s": 101},
                     {"blade": 1, "preset": "VWV-M2", "t_on_s": 103}]"#;
    let (p, cmds, mut plant) = plant_on_commands(faults, 100.0, 120.0);
    let mut anchors = sensors::PistonAnchors::default();
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (k, w) in cmds.windows(2).enumerate() {
        let (held, next) = (w[0], w[1]);
        plant.advance_to(next.t_s, [held.beta_cmd_rad; 3], [held.m_a_nm; 3]);
        for b in 0..3 {
            let s = &plant.bank.blades[b];
            let mut order = [
                held.beta_cmd_rad,
                next.beta_cmd_rad,
                s.beta_rad + 1e-3,
                s.beta_rad - 0.015,
                s.beta_rad + 0.05,
            ];
            if k % 7 == 0 {
                order.reverse();
            }
            for c in order {
                let direct = sensors::sent_voltage(&p, s, c);
                let lk = crate::model::actuator::params::Linkage::new(&p);
                let anchored = sensors::sent_voltage_anchored(&p, &lk, s, c, &mut anchors, b);
                worst = worst.max((direct - anchored).abs());
                checked += 1;
            }
        }
    }
    assert!(checked > 6000);
    // The voltage is k_p times a difference of two piston positions: a few ulp of x_p, times
    // k_p (the libm form itself rounds x_p to half an ulp), not a different voltage.
    let x_p_ulp_m = f64::EPSILON * p.x_p_m(cmds[0].beta_cmd_rad).abs();
    let bound_v = 4.0 * x_p_ulp_m * p.pi.kp;
    eprintln!(
        "largest difference {worst:e} V, bound {bound_v:e} V (k_p {} V/m)",
        p.pi.kp
    );
    assert!(
        worst <= bound_v,
        "largest difference {worst:e} V > {bound_v:e} V"
    );
}

#[test]
fn monitor_pressures_drawn_on_demand_are_the_drawn_readings() {
    // The monitor leaves its pressure readings to be drawn when asked for: they are the
    // readings `Sensors::measure_all` gives for the same state, bit for bit, the generator
    // ends where it does, and the checkpoint's form carries them (restored, the same monitor
    // and readings). A faulted plant over 10 s of the recorded command.
    let faults = r#"[{"blade": 2, "preset": "VSL-", "t_on_s": 104}]"#;
    let (p, cmds, mut plant) = plant_on_commands(faults, 100.0, 110.0);
    let cfg = DetectorConfig::default();
    let mut mon = Monitor::new(&cfg, &p, &plant, [cmds[0].beta_cmd_rad; 3]);
    let mut lazy = 0;
    for (k, w) in cmds.windows(2).enumerate() {
        let (held, next) = (w[0], w[1]);
        plant.advance_to(next.t_s, [held.beta_cmd_rad; 3], [held.m_a_nm; 3]);
        let truth = [0, 1, 2].map(|b| {
            let s = &plant.bank.blades[b];
            [s.beta_rad, s.x_vs_m, s.p_a_pa, s.p_b_pa]
        });
        let mut eager = mon.sensors.clone();
        let expect = eager.measure_all(&truth);
        mon.observe(&plant, [held.beta_cmd_rad; 3]);
        lazy += usize::from(mon.pressures_pending());
        let got = mon.last_readings();
        for b in 0..3 {
            let r = &got[b];
            let g = [
                r.beta_meas_rad(),
                r.x_vs_meas_m(),
                r.p_a_meas_pa(),
                r.p_b_meas_pa(),
            ];
            assert_eq!(g.map(f64::to_bits), expect[b].map(f64::to_bits), "call {k}");
        }
        assert_eq!(mon.sensors, eager, "call {k}");
        if k % 97 == 0 {
            let json = serde_json::to_string(&mon).unwrap();
            let back: Monitor = serde_json::from_str(&json).unwrap();
            assert!(!back.pressures_pending());
            assert_eq!(back, mon, "call {k}");
            let again = serde_json::to_string(&back).unwrap();
            assert_eq!(json, again, "call {k}");
        }
        mon.issue(&mut plant, [next.beta_cmd_rad; 3]);
    }
    assert!(lazy > 700, "{lazy}");
}
