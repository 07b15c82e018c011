//! The adaptive integrator at its default tolerances against the 0.05-ms fixed-step RK4 reference, on shorter
//! runs than the accuracy–cost table of docs/design/performance.md (`cargo bench --bench accuracy`):
//! the claims made there for it must hold here.

mod common;

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::integrate::spool_velocity_scale_mps;
use hydropitch::model::actuator::{IntegratorKind, StepInput};
use hydropitch::model::faults::FaultSet;
use hydropitch::tools::harness::accuracy::{self, REFERENCE_STEP_S};

fn no_clock() -> f64 {
    0.0
}

#[test]
fn adaptive_integrator_tracks_the_reference_within_the_stated_errors() {
    let mut p = HydraulicConfig::default().resolve("t").unwrap();
    p.integrator = IntegratorKind::Bs32Adaptive;
    let mut r = p.clone();
    r.integrator = IntegratorKind::Rk4Fixed;
    r.substep_max_s = REFERENCE_STEP_S;
    let cmds = accuracy::tracking_commands(60.0, 0.0125);
    let a = accuracy::run(&p, FaultSet::default(), None, &cmds, no_clock);
    let b = accuracy::run(&r, FaultSet::default(), None, &cmds, no_clock);
    let (db, dp) = accuracy::max_errors(&a, &b);
    // Stated in docs/design/performance.md: ≤ 1e-6 rad and ≤ 0.01 bar.
    assert!(db <= 1e-6, "pitch error {db} rad");
    assert!(dp <= 1e3, "pressure error {dp} Pa");
    // And it is far cheaper than the fixed 0.5-ms step (4 × 25 × 3 = 300 evaluations per
    // call; docs/design/performance.md §2: 38 at the default tolerances on the 600-s run): at most a
    // quarter of it.
    let per_call = a.stats.rhs_evals as f64 / (cmds.len() - 1) as f64;
    assert!(per_call < 75.0, "{per_call} evaluations per call");
}

/// Every fault preset (and the fault-free case) on blade 3 from 10 s over the first 200 s of
/// the command series: e_IEBP within 1 % of the reference's at the default tolerances (the
/// issue's bound). 200 s rather than the bench's 500: long enough that the stick–slip hops
/// of VEF-M1 decide, which with the former spool-velocity scale ω_vs·x_vs,max put its e_IEBP
/// 1.35 % off here (docs/design/performance.md §2); the cases run on parallel threads.
#[test]
fn adaptive_integrator_keeps_every_fault_preset_e_iebp_within_one_percent() {
    let mut p = HydraulicConfig::default().resolve("t").unwrap();
    p.integrator = IntegratorKind::Bs32Adaptive;
    let mut r = p.clone();
    r.integrator = IntegratorKind::Rk4Fixed;
    r.substep_max_s = REFERENCE_STEP_S;
    let cmds = &common::cmd_500s()[..16001]; // 200 s
    let cases = accuracy::preset_cases(&p, 3, 10.0);
    assert_eq!(cases.len(), 10, "fault-free and the nine presets");
    let results: Vec<(String, f64, f64)> = std::thread::scope(|s| {
        let hs: Vec<_> = cases
            .iter()
            .map(|(name, set)| {
                let (p, r) = (&p, &r);
                s.spawn(move || {
                    let a = accuracy::run(p, set.clone(), Some(10.0), cmds, no_clock);
                    let b = accuracy::run(r, set.clone(), Some(10.0), cmds, no_clock);
                    (name.clone(), a.e_iebp_rad2s[2], b.e_iebp_rad2s[2])
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (name, ea, eb) in results {
        assert!(eb > 0.0, "{name}");
        assert!(
            (ea - eb).abs() <= 0.01 * eb,
            "{name}: e_IEBP {ea} vs reference {eb} ({:+.2} %)",
            100.0 * (ea - eb) / eb
        );
    }
}

/// The spool velocity's tolerance scale under friction is a stick–slip hop's velocity
/// λ·2F_C/ω_vs² (`actuator::integrate::spool_velocity_scale_mps`): the fastest spool motion in
/// the reference's VEF runs (the largest mean speed over one call interval) is of that order,
/// far below the frictionless scale ω_vs·x_vs,max.
#[test]
fn the_stick_slip_velocity_scale_is_the_hop_speed_of_the_friction_presets() {
    let p = HydraulicConfig::default().resolve("t").unwrap();
    let full = p.omega_vs_radps * p.x_vs_max_m;
    let free = StepInput::new(&p, 0.2, 0.0, 0.0, p.k_u_m_per_v, false, None);
    assert_eq!(spool_velocity_scale_mps(&p, &free), full);
    let cmds = &common::cmd_500s()[..16001];
    for (name, set) in accuracy::preset_cases(&p, 3, 10.0) {
        let fc = set.conditions_at(50.0).0[2].friction_mps2;
        if fc <= 0.0 {
            continue;
        }
        let inp = StepInput::new(&p, 0.2, 0.0, fc, p.k_u_m_per_v, false, None);
        let v_hop = spool_velocity_scale_mps(&p, &inp);
        assert!(v_hop < 0.1 * full, "{name}: {v_hop} m/s");
        // The fixed 0.5-ms step: its e_IEBP is within 1e-4 of the fine reference's (§2), and
        // it does not depend on the tolerance scale under test.
        let mut fixed = p.clone();
        fixed.integrator = IntegratorKind::Rk4Fixed;
        let run = accuracy::run(&fixed, set, Some(10.0), cmds, no_clock);
        let fastest = run
            .rows
            .windows(2)
            .filter(|w| w[0].t_s >= 10.0)
            .map(|w| (w[1].blades[2].x_vs_m - w[0].blades[2].x_vs_m).abs() / (w[1].t_s - w[0].t_s))
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: F_C = {fc} m/s², derived hop velocity {v_hop:.4} m/s, fastest mean spool \
             speed over one call {fastest:.4} m/s"
        );
        assert!(
            fastest > 0.5 * v_hop && fastest < 1.5 * v_hop,
            "{name}: fastest hop {fastest} m/s, derived {v_hop} m/s"
        );
    }
}
