//! Excessive friction (VEF, eqs 17–18, with stiction) and wrong voltage gain (VWV, eq 20) on
//! blade 3 at 100 s, driven by `fixtures/hydraulic/cmd_500s.csv.gz` with the default
//! parameter set. The checks are orderings (more friction, less gain: more error), the stiction
//! law itself, the spool-opening bound k_u·u_max, and convergence in the sub-step.

mod common;
use common::{cmd_500s as commands, hydraulic_setup as resolve};

use std::path::Path;
use std::sync::OnceLock;

use hydropitch::config::{fault_limits, Config};
use hydropitch::model::faults::PRESETS;
use hydropitch::tools::harness::{preset_campaign, track, CaseResult};

const T_ON: f64 = 100.0;

/// The Table-7 campaign (fault-free and every preset on blade 3 from 100 s), run once for
/// all tests of this file.
fn campaign() -> &'static [CaseResult] {
    static R: OnceLock<Vec<CaseResult>> = OnceLock::new();
    R.get_or_init(|| {
        let (p, _) = resolve("{}");
        let r = preset_campaign(&p, commands(), 3, T_ON).unwrap();
        for c in &r {
            eprintln!(
                "{:<10} e_IEBP blade 3 = {:.6} rad²s",
                c.name, c.e_iebp_rad2s[2]
            );
        }
        r
    })
}

fn e3(name: &str) -> f64 {
    campaign()
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no case {name}"))
        .e_iebp_rad2s[2]
}

#[test]
fn campaign_covers_every_preset_and_leaves_healthy_blades_alone() {
    let r = campaign();
    assert_eq!(r.len(), PRESETS.len() + 1);
    let free = e3("fault-free");
    assert!(free > 0.0);
    for c in r {
        for b in 0..2 {
            assert!(
                (c.e_iebp_rad2s[b] - free).abs() <= 1e-9 * free,
                "{}: blade {} e_IEBP {} vs fault-free {free}",
                c.name,
                b + 1,
                c.e_iebp_rad2s[b]
            );
        }
        if c.name != "fault-free" {
            assert!(
                c.e_iebp_rad2s[2] > free,
                "{} not worse than fault-free",
                c.name
            );
        }
    }
}

#[test]
fn pitch_error_grows_strictly_with_friction_m1_m2_m3() {
    let e = [e3("fault-free"), e3("VEF-M1"), e3("VEF-M2"), e3("VEF-M3")];
    assert!(e.windows(2).all(|w| w[0] < w[1]), "{e:?}");
}

#[test]
fn pitch_error_grows_strictly_as_voltage_gain_falls_m1_m2_m3() {
    let e = [e3("fault-free"), e3("VWV-M1"), e3("VWV-M2"), e3("VWV-M3")];
    assert!(e.windows(2).all(|w| w[0] < w[1]), "{e:?}");
}

#[test]
fn friction_holds_the_spool_while_the_solenoid_drive_is_below_it() {
    // Stiction (eq 17–18 made well-posed): a spool at rest stays exactly at rest while the
    // drive |ω²(k_u u − x_vs)| does not exceed F_C. Checked on every call interval after
    // onset that starts stuck and whose drive stays below F_C at both ends (1 % margin:
    // within 12.5 ms the drive, a PI output of a slowly varying error, is near linear).
    let name = "VEF-M3";
    let fc = PRESETS.iter().find(|p| p.0 == name).unwrap().2;
    let (p, faults) = resolve(r#"{"faults": [{"blade": 3, "preset": "VEF-M3", "t_on_s": 100}]}"#);
    let w2 = p.omega_vs_radps.powi(2);
    let (rows, _) = track(p.clone(), faults, Some(T_ON), commands());
    let drive = |i: usize| w2 * (p.k_u_m_per_v * rows[i].blades[2].u_v - rows[i].blades[2].x_vs_m);
    let (mut held, mut moved) = (0, 0);
    for i in 1..rows.len() - 1 {
        if rows[i].t_s <= T_ON {
            continue;
        }
        let stuck = rows[i].blades[2].x_vs_m == rows[i - 1].blades[2].x_vs_m;
        if rows[i + 1].blades[2].x_vs_m != rows[i].blades[2].x_vs_m {
            moved += 1;
        }
        if stuck && drive(i).abs() < 0.99 * fc && drive(i + 1).abs() < 0.99 * fc {
            assert_eq!(
                rows[i + 1].blades[2].x_vs_m,
                rows[i].blades[2].x_vs_m,
                "spool moved at t = {} s with drive {} / {} m/s² below F_C = {fc}",
                rows[i + 1].t_s,
                drive(i),
                drive(i + 1)
            );
            held += 1;
        }
    }
    eprintln!("{name}: {held} stuck intervals checked, spool moved in {moved} intervals");
    // Not vacuous: the spool sticks for long stretches and also breaks free many times.
    assert!(held > 1000 && moved > 100, "{held} {moved}");
}

#[test]
fn reduced_voltage_gain_caps_the_spool_opening_at_k_u_times_u_max() {
    // Eq 1 with |u| ≤ u_max: the spool follows k_u·u through a second-order filter (ζ = 0.74,
    // step overshoot e^{−πζ/√(1−ζ²)} ≈ 3 %); for any input history bounded by k_u·u_max its
    // output stays within ∫|h| dt · k_u u_max ≈ 1.07 k_u u_max. 0.1 s after onset (10 valve
    // time constants) the onset state has decayed.
    for name in ["VWV-M1", "VWV-M2", "VWV-M3"] {
        let ku = PRESETS.iter().find(|p| p.0 == name).unwrap().2;
        let (p, faults) = resolve(&format!(
            r#"{{"faults": [{{"blade": 3, "preset": "{name}", "t_on_s": 100}}]}}"#
        ));
        let cap = ku * p.u_max_v;
        assert!(cap < p.x_vs_max_m);
        let (rows, _) = track(p.clone(), faults, Some(T_ON), commands());
        let peak = rows
            .iter()
            .filter(|r| r.t_s > T_ON + 0.1)
            .map(|r| r.blades[2].x_vs_m.abs())
            .fold(0.0, f64::max);
        let saturated = rows
            .iter()
            .filter(|r| r.t_s > T_ON && r.blades[2].u_v.abs() >= p.u_max_v)
            .count();
        eprintln!(
            "{name}: k_u u_max = {cap:.4} m, peak |x_vs| = {peak:.5} m, {saturated} samples at u_max"
        );
        assert!(peak <= 1.1 * cap, "{name}: peak spool {peak} vs cap {cap}");
    }
}

#[test]
fn friction_results_agree_at_half_the_sub_step() {
    // e_IEBP of each friction preset with the default integrator (the campaign: the adaptive
    // pair, within 1 % of the 0.05-ms reference, docs/design/performance.md §2) and with the fixed
    // step at 0.25 ms, half its default, set via `actuator.hydraulic.substep_max_s`.
    // Stick-slip hunting is phase-sensitive, so the comparison is of the integral, within 5 %.
    let names = ["VEF-M1", "VEF-M2", "VEF-M3"];
    let half: Vec<f64> = std::thread::scope(|s| {
        let h: Vec<_> = names
            .iter()
            .map(|name| {
                s.spawn(move || {
                    let (p, faults) = resolve(&format!(
                        r#"{{"actuator": {{"hydraulic": {{"integrator": "rk4-fixed", "substep_max_s": 0.00025}}}},
                            "faults": [{{"blade": 3, "preset": "{name}", "t_on_s": 100}}]}}"#
                    ));
                    assert_eq!(p.substep_max_s, 0.00025);
                    track(p, faults, Some(T_ON), commands()).1[2]
                })
            })
            .collect();
        h.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (name, e_half) in names.iter().zip(half) {
        let e_h = e3(name);
        let rel = (e_half / e_h - 1.0).abs();
        eprintln!("{name}: e_IEBP h = {e_h:.6}, h/2 = {e_half:.6}, relative difference {rel:.2e}");
        assert!(rel < 0.05, "{name}: {e_h} vs {e_half}");
    }
}

#[test]
fn friction_limit_comes_from_the_largest_solenoid_drive() {
    // At or above ω²·k_u·u_max the solenoid can never break the spool free: that is a seized
    // spool (VSL), and the config rejects it as VEF. Table 7's "< 400" permissible range is
    // this limit: 141² · 0.002 · 10 = 397.6 m/s².
    let (p, _) = resolve("{}");
    let lim = fault_limits(&p).max_drive_mps2;
    assert!((lim - 141.0f64.powi(2) * 0.002 * 10.0).abs() < 1e-9);
    assert!(PRESETS
        .iter()
        .filter(|p| p.0.starts_with("VEF"))
        .all(|p| p.2 < lim));
    let f = Path::new("f.json");
    let json = format!(
        r#"{{"faults": [{{"blade": 1, "kind": "VEF", "friction_mps2": {lim}, "t_on_s": 1}}]}}"#
    );
    let e = Config::from_json(&json, f).unwrap().resolve(f).unwrap_err();
    assert!(e.to_string().contains("faults[0].friction_mps2"), "{e}");
}

/// `docs/design/faults.md` §4 quotes what `hydropitch faults --command
/// fixtures/hydraulic/cmd_500s.csv.gz` prints (this campaign): every case's blade-3 e_IEBP,
/// within one unit of its last printed digit.
#[test]
fn the_table_7_comparison_in_the_docs_is_what_the_faults_command_prints() {
    let text = common::doc("design/faults.md");
    for c in campaign() {
        // The doc writes VSL− with a minus sign and a magnitude beside VEF/VWV names.
        let label = c.name.replace("VSL-", "VSL−");
        let row: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with('|'))
            .map(|l| {
                l.trim_matches('|')
                    .split('|')
                    .map(str::trim)
                    .collect::<Vec<_>>()
            })
            .find(|cells| cells[0] == label || cells[0].starts_with(&format!("{label} (")))
            .unwrap_or_else(|| panic!("docs/design/faults.md: no Table 7 row for {label}"));
        let (quoted, unit) = common::doc_number(row[1]);
        let e = c.e_iebp_rad2s[2];
        assert!(
            (quoted - e).abs() <= unit,
            "docs/design/faults.md, Table 7 comparison, {label}: quoted {quoted}, the campaign gives {e:.6}"
        );
    }
}
