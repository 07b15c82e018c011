//! The adaptive integrator at its default tolerances against the 0.05-ms fixed-step RK4 reference, on shorter
//! runs than the accuracy–cost table of docs/performance.md (`cargo bench --bench accuracy`):
//! the claims made there for it must hold here.

mod common;

use hydropitch::actuator::IntegratorKind;
use hydropitch::config::HydraulicConfig;
use hydropitch::faults::FaultSet;
use hydropitch::harness::accuracy::{self, REFERENCE_STEP_S};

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
    // Stated in docs/performance.md: ≤ 1e-6 rad and ≤ 0.01 bar.
    assert!(db <= 1e-6, "pitch error {db} rad");
    assert!(dp <= 1e3, "pressure error {dp} Pa");
    // And it is cheaper than the fixed 0.5-ms default step (4 × 25 × 3 = 300 evaluations per
    // call; docs/performance.md: 143 at the default tolerances).
    let per_call = a.stats.rhs_evals as f64 / (cmds.len() - 1) as f64;
    assert!(per_call < 200.0, "{per_call} evaluations per call");
}

#[test]
fn adaptive_integrator_keeps_fault_preset_e_iebp_within_one_percent() {
    let mut p = HydraulicConfig::default().resolve("t").unwrap();
    p.integrator = IntegratorKind::Bs32Adaptive;
    let mut r = p.clone();
    r.integrator = IntegratorKind::Rk4Fixed;
    r.substep_max_s = REFERENCE_STEP_S;
    let cmds = &common::cmd_500s()[..4801]; // 60 s
    for (name, set) in accuracy::preset_cases(&p, 3, 10.0) {
        if !matches!(name.as_str(), "VEF-M3" | "VWV-M2" | "VSL-" | "VCS") {
            continue;
        }
        let a = accuracy::run(&p, set.clone(), Some(10.0), cmds, no_clock);
        let b = accuracy::run(&r, set, Some(10.0), cmds, no_clock);
        let (ea, eb) = (a.e_iebp_rad2s[2], b.e_iebp_rad2s[2]);
        assert!(eb > 0.0);
        assert!(
            (ea - eb).abs() <= 0.01 * eb,
            "{name}: e_IEBP {ea} vs reference {eb}"
        );
    }
}
