//! Fault schedules: faults that end (`t_off_s`), several faults on one blade, faults on several
//! blades, and the default e_IEBP window. Command fixture `fixtures/hydraulic/cmd_500s.csv.gz`,
//! default parameter set.

mod common;
use common::{cmd_500s as commands, hydraulic_setup as resolve};

use std::sync::OnceLock;

use hydropitch::model::actuator::HydraulicPlant;
use hydropitch::model::actuator::{BladeState, HydraulicParams};
use hydropitch::tools::harness::{track, CommandRow, TrackRow};

fn faults_json(entries: &str) -> String {
    format!(r#"{{"faults": [{entries}]}}"#)
}

fn run(entries: &str) -> (Vec<TrackRow>, [f64; 3]) {
    let (p, f) = resolve(&faults_json(entries));
    track(p, f, None, commands())
}

fn fault_free() -> &'static (Vec<TrackRow>, [f64; 3]) {
    static F: OnceLock<(Vec<TrackRow>, [f64; 3])> = OnceLock::new();
    F.get_or_init(|| {
        let (p, f) = resolve("{}");
        track(p, f, Some(100.0), commands())
    })
}

/// A plant driven by the commands (zero-order hold, as `track`) up to `t_end` exactly.
fn plant_until(json: &str, t_end: f64) -> (HydraulicPlant, CommandRow) {
    let (p, f) = resolve(json);
    let cmds = commands();
    let c0 = cmds[0];
    let mut plant = HydraulicPlant::new(p, f, None, c0.t_s, [c0.beta_cmd_rad; 3], [c0.m_a_nm; 3]);
    for w in cmds.windows(2) {
        if w[1].t_s > t_end {
            return (plant, w[0]);
        }
        plant.advance_to(w[1].t_s, [w[0].beta_cmd_rad; 3], [w[0].m_a_nm; 3]);
    }
    panic!("t_end beyond the commands")
}

/// Largest rates of change the model allows (bounds on the right-hand side of eqs 1, 5–6,
/// 10): used to show that the state moves only by (rate × dt) across a fault's end.
struct RateBounds {
    x: f64,
    v: f64,
    p: f64,
    beta: f64,
}

fn rate_bounds(p: &HydraulicParams, s: &BladeState, m_a: f64, fc: f64) -> RateBounds {
    let w = p.omega_vs_radps;
    let vmax = s.v_vs_mps.abs() + 1.0; // the spool speed cannot grow by 1 m/s in 10 µs
    let a_spool =
        w * w * (p.k_u_m_per_v * p.u_max_v + p.x_vs_max_m) + 2.0 * p.zeta_vs * w * vmax + fc;
    let q = p.k_q_m2_per_s_per_sqrt_pa * p.x_vs_max_m * (p.relief_pa - p.p_min_pa).sqrt();
    let (va, vb) = p.volumes_m3(p.x_p_m(s.beta_rad));
    let beta_dot = s.beta_dot_radps.abs() + 1.0;
    let xp_dot = p.dx_p_dbeta_m(s.beta_rad).abs() * beta_dot;
    let f_max = p.relief_pa * (p.a_a_m2 + p.a_b_m2);
    RateBounds {
        x: vmax,
        v: a_spool,
        p: p.e_eff_pa / va.min(vb) * (q + p.a_a_m2.max(p.a_b_m2) * xp_dot),
        beta: beta_dot + (f_max + m_a.abs() + p.b_bp_nms_per_rad * beta_dot) / p.j_bp_kgm2,
    }
}

#[test]
fn fault_that_ends_releases_the_valve_without_a_jump_and_the_blade_tracks_again() {
    let (ff_rows, _) = fault_free();
    // The spool PI of eq 11 has no anti-windup by default (as in the paper). A VSL stall
    // against a stop with the voltage saturated winds the integrator up for 50 s; after the
    // release it unwinds only at the rate of the opposite error, so the blade first runs to the
    // other stop (VSL+ 100–150 s: still at 0° at 500 s; VSL−: back on track by ≈ 250 s).
    // Tracking is therefore checked for VCS (integrator unsaturated: u is forced to 0, not
    // saturated) and for VSL± with `anti_windup` on; continuity for all.
    let cases = [
        ("VCS", false, true),
        ("VSL+", true, true),
        ("VSL-", true, true),
        ("VSL-", false, true),
        ("VSL+", false, false),
    ];
    for (preset, anti_windup, tracks) in cases {
        let entry =
            format!(r#"{{"blade": 3, "preset": "{preset}", "t_on_s": 100, "t_off_s": 150}}"#);
        let json = format!(
            r#"{{"actuator": {{"hydraulic": {{"anti_windup": {anti_windup}}}}}, "faults": [{entry}]}}"#
        );
        // Across the end: advance 10 µs past 150 s; every state moves by at most its largest
        // possible rate times 10 µs (the valve model switches, the state is carried over).
        let (mut plant, held) = plant_until(&json, 150.0);
        assert_eq!(plant.time_s, 150.0);
        assert_eq!(plant.fault_codes[2], if preset == "VCS" { 8 } else { 2 });
        let before = plant.bank.blades[2].clone();
        let dt = 1e-5;
        plant.advance_to(150.0 + dt, [held.beta_cmd_rad; 3], [held.m_a_nm; 3]);
        assert_eq!(plant.fault_codes, [0; 3]);
        let after = &plant.bank.blades[2];
        let p = &plant.params;
        let r = rate_bounds(p, &before, held.m_a_nm, 0.0);
        assert!(
            (after.x_vs_m - before.x_vs_m).abs() <= r.x * dt,
            "{preset}: x_vs jump"
        );
        assert!(
            (after.v_vs_mps - before.v_vs_mps).abs() <= r.v * dt,
            "{preset}: v_vs jump"
        );
        assert!(
            (after.p_a_pa - before.p_a_pa).abs() <= r.p * dt,
            "{preset}: p_A jump"
        );
        assert!(
            (after.p_b_pa - before.p_b_pa).abs() <= r.p * dt,
            "{preset}: p_B jump"
        );
        assert!(
            (after.beta_rad - before.beta_rad).abs() <= r.beta * dt,
            "{preset}: β jump"
        );
        assert_eq!(after.lock_latch_m, None);

        // Afterwards the healthy loop forgets the fault: the blade rejoins the fault-free
        // trajectory (the tracking loop is asymptotically stable, its initial condition
        // decays). Checked over the last 200 s against 1 % of the command's ±2° swing.
        let (p, f) = resolve(&json);
        let (rows, _) = track(p, f, None, commands());
        let mut rejoin = None;
        let mut worst_late = 0.0f64;
        for (a, b) in rows.iter().zip(ff_rows.iter()) {
            assert_eq!(a.t_s, b.t_s);
            let d = (a.blades[2].beta_rad - b.blades[2].beta_rad).abs();
            if a.t_s > 150.0 && d > 0.01f64.to_radians() {
                rejoin = None;
            } else if a.t_s > 150.0 && rejoin.is_none() {
                rejoin = Some(a.t_s);
            }
            if a.t_s >= 300.0 {
                worst_late = worst_late.max(d);
            }
            if a.t_s < 100.0 || a.t_s > 150.0 + 0.0125 {
                assert_eq!(a.blades[2].fault_code, 0, "{preset} at {}", a.t_s);
            } else if a.t_s > 100.0 && a.t_s <= 150.0 {
                assert_ne!(a.blades[2].fault_code, 0, "{preset} at {}", a.t_s);
            }
        }
        eprintln!(
            "{preset} 100–150 s, anti_windup {anti_windup}: blade 3 within 0.01° of fault-free from t = {:?} s; \
             max |Δβ| over 300–500 s = {:.3e}°",
            rejoin,
            worst_late.to_degrees()
        );
        if tracks {
            assert!(worst_late < 0.02f64.to_radians(), "{preset}: {worst_late}");
            assert!(rejoin.is_some_and(|t| t < 300.0));
        } else {
            // Wound up: held at the opposite (0°) stop with the voltage saturated downward.
            let last = rows.last().unwrap();
            assert_eq!(last.blades[2].beta_rad, 0.0);
            assert_eq!(last.blades[2].u_v, -plant.params.u_max_v);
        }
    }
}

fn assert_same_blade(a: &[TrackRow], b: &[TrackRow], blade: usize, what: &str) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        let close = |u: f64, v: f64, scale: f64| (u - v).abs() <= 1e-9 * scale;
        assert!(
            close(x.blades[blade].beta_rad, y.blades[blade].beta_rad, 1.0)
                && close(x.blades[blade].x_vs_m, y.blades[blade].x_vs_m, 0.02)
                && close(x.blades[blade].p_a_pa, y.blades[blade].p_a_pa, 3e7)
                && close(x.blades[blade].p_b_pa, y.blades[blade].p_b_pa, 3e7),
            "{what}: blade {} differs at t = {}",
            blade + 1,
            x.t_s
        );
    }
}

#[test]
fn simultaneous_faults_on_one_blade_combine_by_their_physics() {
    // A short (u = 0) makes the voltage gain irrelevant: k_u·0 = 0. VWV + VCS ≡ VCS.
    let (vcs, e_vcs) = run(r#"{"blade": 3, "preset": "VCS", "t_on_s": 100}"#);
    let (both, e_both) = run(
        r#"{"blade": 3, "preset": "VWV-M2", "t_on_s": 100}, {"blade": 3, "preset": "VCS", "t_on_s": 100}"#,
    );
    assert_same_blade(&vcs, &both, 2, "VWV-M2 + VCS vs VCS");
    assert!((e_vcs[2] - e_both[2]).abs() <= 1e-9 * e_vcs[2]);
    assert_eq!(both.last().unwrap().blades[2].fault_code, 4 | 8);
    // A seized spool does not move, so friction on it does nothing. VEF + VSL ≡ VSL.
    let (vsl, _) = run(r#"{"blade": 3, "preset": "VSL-", "t_on_s": 100}"#);
    let (both, _) = run(
        r#"{"blade": 3, "preset": "VEF-M3", "t_on_s": 100}, {"blade": 3, "preset": "VSL-", "t_on_s": 100}"#,
    );
    assert_same_blade(&vsl, &both, 2, "VEF-M3 + VSL- vs VSL-");
    assert_eq!(both.last().unwrap().blades[2].fault_code, 1 | 2);
    // Friction first, then the short from 120 s on top: the fault code carries both bits,
    // and once shorted the spool decays to neutral just as under VCS alone (friction can
    // only stop it earlier: it is then held where the spring force drops below F_C).
    let (rows, _) = run(
        r#"{"blade": 3, "preset": "VEF-M1", "t_on_s": 100}, {"blade": 3, "preset": "VCS", "t_on_s": 120}"#,
    );
    let r = rows.iter().find(|r| r.t_s >= 121.0).unwrap();
    assert_eq!(r.blades[2].fault_code, 1 | 8);
    assert_eq!(r.blades[2].u_v, 0.0);
    let p = resolve("{}").0;
    // Held by stiction where ω²|x| ≤ F_C: |x| ≤ 45/141² ≈ 2.3 mm.
    assert!(r.blades[2].x_vs_m.abs() <= 45.0 / p.omega_vs_radps.powi(2) * (1.0 + 1e-9));
}

#[test]
fn faults_on_several_blades_act_independently_and_each_window_opens_at_its_own_onset() {
    let entries = [
        r#"{"blade": 1, "preset": "VSL+", "t_on_s": 100}"#,
        r#"{"blade": 2, "preset": "VCS", "t_on_s": 120}"#,
        r#"{"blade": 3, "preset": "VEF-M2", "t_on_s": 100, "t_off_s": 300}"#,
    ];
    let (p, f) = resolve(&faults_json(&entries.join(",")));
    let c0 = commands()[0];
    let plant = HydraulicPlant::new(p, f, None, c0.t_s, [c0.beta_cmd_rad; 3], [c0.m_a_nm; 3]);
    assert_eq!(plant.iebp_from_s, [100.0, 120.0, 100.0]);
    let (all, e_all) = run(&entries.join(","));
    let codes = all
        .iter()
        .find(|r| r.t_s >= 200.0)
        .unwrap()
        .blades
        .map(|b| b.fault_code);
    assert_eq!(codes, [2, 8, 1]);
    assert_eq!(all.last().unwrap().blades.map(|b| b.fault_code), [2, 8, 0]);
    for (b, entry) in entries.iter().enumerate() {
        let (alone, e_alone) = run(entry);
        assert_same_blade(&all, &alone, b, entry);
        // Same window start: the blade's own first onset in both runs.
        assert!(
            (e_all[b] - e_alone[b]).abs() <= 1e-9 * e_alone[b],
            "blade {}: {} vs {}",
            b + 1,
            e_all[b],
            e_alone[b]
        );
    }
    // With one fault, blades without a fault open their window at that onset (120 s), so
    // their e_IEBP is the fault-free integral from 120 s, less than from 100 s.
    let (_, e_one) = run(entries[1]);
    let e_ff_100 = fault_free().1[0];
    assert!(e_one[0] == e_one[2] && e_one[0] > 0.0 && e_one[0] < e_ff_100);
}
