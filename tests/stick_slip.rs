//! The spool's stick–slip law (VEF, eqs 17–18 with stiction; docs/design/numerics.md): the
//! switching conditions against closed-form answers in both steppers, friction acting from
//! its onset on a moving spool, and the default integrator against a fine fixed step through
//! stick–slip hunting.

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::integrate::Blade;
use hydropitch::model::actuator::model::{
    self, Mode, StepInput, IX_BETA, IX_PA, IX_PB, IX_V, IX_X, IX_Z, N, Y,
};
use hydropitch::model::actuator::{
    BladeState, HydraulicParams, IntegratorKind, SpoolLock, ValveCondition,
};
use hydropitch::model::faults::{FaultEntry, FaultSet};
use hydropitch::model::integrate::{Method, Stepper};
use hydropitch::tools::harness::synth::SynthSpec;
use hydropitch::tools::harness::{track, CommandRow};

const DT: f64 = 0.0125;

fn params() -> HydraulicParams {
    HydraulicConfig::default().resolve("stick_slip").unwrap()
}

/// The two steppers as the configuration gives them (the adaptive pair at its defaults).
fn methods(p: &HydraulicParams) -> [Method; 2] {
    [
        Method::Rk4Fixed {
            h_max_s: p.substep_max_s,
        },
        Method::Bs32 {
            rtol: p.rtol,
            atol: p.atol,
            h_max_s: p.step_max_s,
        },
    ]
}

/// A blade held at its lower end stop by a load moment far beyond what the piston can lift,
/// so that the PI error e is constant and the spool's drive ω²(k_u·u − x_vs) moves only with
/// ∫e (u = k_p(e + ∫e/T_i)): the spool alone, with the drive a known function of time.
fn held_blade(p: &HydraulicParams, beta_cmd_rad: f64, friction_mps2: f64) -> (StepInput, Y) {
    let mut i = StepInput::new(
        p,
        beta_cmd_rad,
        -1.0e8,
        friction_mps2,
        p.k_u_m_per_v,
        false,
        None,
    )
    .anchored_at(p, p.beta_min_rad);
    i.pi_modes = true;
    let mut y = [0.0; N];
    (y[IX_PA], y[IX_PB]) = (p.p_s_pa / 2.0, p.p_s_pa / 2.0);
    y[IX_BETA] = p.beta_min_rad;
    (i, y)
}

/// One call interval; the end times of the stepper's pieces (s from the interval's start).
fn advance(
    method: Method,
    i: &StepInput,
    p: &HydraulicParams,
    mode: &mut Mode,
    y: &mut Y,
) -> Vec<f64> {
    let mut inp = *i;
    inp.pi_modes = matches!(method, Method::Bs32 { .. });
    let mut st = Stepper::new(method);
    let (mut t, mut ends) = (0.0, Vec::new());
    st.advance(&Blade::new(p, &inp), mode, y, DT, |pc| {
        t += pc.h_s;
        ends.push(t);
    })
    .unwrap();
    ends
}

/// Stick → slip: a spool held by static friction F_C under a drive d(t) that rises linearly
/// through F_C breaks free exactly when d = F_C and not before. With ξ = x_vs − x_0 and
/// s = t − t*, the free spool then obeys ξ'' + 2ζω ξ' + ω² ξ = d(t) − F_C = ḋ s from rest:
/// ξ(s) = (ḋ/ω²)(s − 2ζ/ω + e^{−ζωs}((2ζ/ω) cos ω_d s + ((2ζ² − 1)/ω_d) sin ω_d s)).
#[test]
fn stuck_spool_breaks_free_exactly_when_the_ramped_drive_reaches_static_friction() {
    let p = params();
    let fc = 155.0;
    let (w, zeta) = (p.omega_vs_radps, p.zeta_vs);
    let w2 = w * w;
    let (i, mut y0) = held_blade(&p, p.beta_min_rad + 0.01, fc);
    let (e, _) = model::pi_error_and_output(&p, &i, &y0);
    assert!(e > 0.0, "{e}");
    let x0 = 2.0e-4;
    // d(t) = ω²(k_u k_p (e + (z_0 + e t)/T_i) − x_0); ḋ = ω² k_u k_p e / T_i.
    let ddot = w2 * p.k_u_m_per_v * p.pi.kp * e / p.pi.ti_s;
    let t_star = 1.2 * DT;
    // z_0 with d(t*) = F_C.
    let u_star = (fc / w2 + x0) / p.k_u_m_per_v;
    y0[IX_Z] = (u_star / p.pi.kp - e) * p.pi.ti_s - e * t_star;
    y0[IX_X] = x0;
    assert!(u_star.abs() < 0.5 * p.u_max_v);
    let xi = |s: f64| {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        ddot / w2
            * (s - 2.0 * zeta / w
                + (-zeta * w * s).exp()
                    * (2.0 * zeta / w * (wd * s).cos()
                        + (2.0 * zeta * zeta - 1.0) / wd * (wd * s).sin()))
    };
    for method in methods(&p) {
        let mut y = y0;
        let mut mode = Mode {
            spool_stuck: true,
            slide: 1,
            branch: 1,
            pitch_stop: -1,
            ..Mode::default()
        };
        // First interval: the drive stays below F_C, the spool does not move at all.
        advance(method, &i, &p, &mut mode, &mut y);
        assert!(mode.spool_stuck, "{method:?}");
        assert_eq!((y[IX_X], y[IX_V]), (x0, 0.0), "{method:?}");
        // Second: it breaks at t* = 1.2 DT and slides forward as the closed form says: the
        // fixed step to 1e-4 of ξ; the adaptive pair cuts a step at t* (to the locator's
        // 1e-9 of the interval) and follows ξ within 1 %, its spool-position tolerance
        // atol·x_vs,max = 2e-7 m being 1 % of ξ here.
        let ends = advance(method, &i, &p, &mut mode, &mut y);
        assert!(!mode.spool_stuck && mode.slide == 1, "{method:?}: {mode:?}");
        let want = xi(2.0 * DT - t_star);
        let got = y[IX_X] - x0;
        assert!(want > 1e-5, "{want}");
        let rel = match method {
            Method::Rk4Fixed { .. } => 1e-4,
            Method::Bs32 { .. } => {
                let near = ends
                    .iter()
                    .map(|&te| (te + DT - t_star).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    near <= 1e-9 * DT,
                    "{method:?}: no piece ends at t* ({near:e} s off)"
                );
                1e-2
            }
        };
        assert!(
            (got - want).abs() <= rel * want,
            "{method:?}: ξ = {got:e}, closed form {want:e}"
        );
    }
}

/// Slip → stick: with the PI error zero (the command at the held blade's angle) the voltage
/// is constant, and a sliding spool (slide +1) is the free damped oscillator about its
/// sliding equilibrium x_s = k_u·u − F_C/ω²: η = x_vs − x_s, η'' + 2ζω η' + ω² η = 0.
/// Released from rest at η_0 < 0 it stops where η' first vanishes, t_s = π/ω_d, at
/// η(t_s) = −η_0 e^{−ζω t_s}, and there |drive| = |F_C − ω² η(t_s)| ≤ F_C for
/// 0 ≤ ω² η(t_s) ≤ 2F_C: it sticks and stays at x_s + η(t_s).
#[test]
fn sliding_spool_sticks_where_its_velocity_first_vanishes_and_stays() {
    let p = params();
    let fc = 45.0;
    let (w, zeta) = (p.omega_vs_radps, p.zeta_vs);
    let w2 = w * w;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let (i, mut y0) = held_blade(&p, p.beta_min_rad, fc);
    y0[IX_Z] = p.pi.ti_s * 2.0 / p.pi.kp; // u = 2 V
    let (e, u) = model::pi_error_and_output(&p, &i, &y0);
    assert_eq!(e, 0.0);
    let x_s = p.k_u_m_per_v * u - fc / w2;
    // Released from rest 6 mm below x_s: η(t) = η_0 e^{−ζωt}(cos ω_d t + (ζω/ω_d) sin ω_d t),
    // η'(t) = −η_0 (ω²/ω_d) e^{−ζωt} sin ω_d t.
    let eta0 = -6.0e-3;
    let t_s = std::f64::consts::PI / wd;
    let eta_s = -eta0 * (-zeta * w * t_s).exp();
    assert!(w2 * eta_s > 0.0 && w2 * eta_s < 2.0 * fc, "{}", w2 * eta_s);
    let calls = (t_s / DT).ceil() as usize;
    y0[IX_X] = x_s + eta0;
    for method in methods(&p) {
        let mut y = y0;
        let mut mode = Mode {
            slide: 1,
            branch: 1,
            pitch_stop: -1,
            ..Mode::default()
        };
        // At rest with a drive F_C + ω²·6 mm: not stuck, sliding forward until t_s.
        for k in 0..calls {
            advance(method, &i, &p, &mut mode, &mut y);
            assert_eq!(
                mode.spool_stuck,
                k + 1 == calls,
                "{method:?}, call {k}: {mode:?}"
            );
        }
        let stop = y[IX_X];
        assert!(
            (stop - (x_s + eta_s)).abs() <= 1e-3 * eta_s.abs(),
            "{method:?}: stuck at {stop:e}, closed form {:e}",
            x_s + eta_s
        );
        for _ in 0..8 {
            advance(method, &i, &p, &mut mode, &mut y);
        }
        assert!(mode.spool_stuck, "{method:?}");
        assert_eq!((y[IX_X], y[IX_V]), (stop, 0.0), "{method:?}");
    }
}

/// Friction that sets in on a moving spool brakes it: the velocity is continuous at the onset
/// (v_vs + a·h over a short first interval, a = ω²(k_u u − x_vs) − 2ζω v_vs − F_C sgn v_vs),
/// whatever the slide sign the frictionless phase left in the mode.
#[test]
fn friction_onset_brakes_a_moving_spool_instead_of_stopping_it() {
    let p = params();
    let fc = 260.0;
    for v0 in [-0.05, 0.05] {
        let mut b = BladeState::at_rest(&p, 0.2, -2.0e4);
        b.v_vs_mps = v0;
        b.x_vs_m = 1.0e-3;
        let valve = ValveCondition {
            friction_mps2: fc,
            spool_lock: SpoolLock::Free,
            k_u_m_per_v: None,
            voltage_short: false,
        };
        let h = 1.0e-5;
        let u = p.pi.kp * p.pi_error_of(0.2, 0.2); // 0: the PI at rest, command = pitch
        let a = p.omega_vs_radps.powi(2) * (p.k_u_m_per_v * u - b.x_vs_m)
            - 2.0 * p.zeta_vs * p.omega_vs_radps * v0
            - fc * v0.signum();
        for kind in [IntegratorKind::Rk4Fixed, IntegratorKind::Bs32Adaptive] {
            let mut q = p.clone();
            q.integrator = kind;
            let mut bb = b.clone();
            bb.advance(&q, h, 0.2, -2.0e4, &valve);
            let want = v0 + a * h;
            assert!(
                (bb.v_vs_mps - want).abs() <= 0.02 * (a * h).abs(),
                "{kind:?}, v0 = {v0}: v = {} after {h} s, want {want}",
                bb.v_vs_mps
            );
            assert!(!bb.mode.spool_stuck);
        }
    }
}

/// The first 300 s of a command of the kind of `fixtures/hydraulic/cmd_500s.csv.gz` (harness::synth,
/// β_C = 12.5° ± 2° at 0.05–0.2 Hz, M_A = −20 ± 10 kN·m at 0.05–0.5 Hz, seed 15; the
/// convergence sweep's command `seed 15`, on which VEF-M3 hunts between the spool's stuck
/// openings near ±7 mm with the PI voltage at its limits): blade 3's e_IEBP from the default
/// integrator within 2 % of the fixed 0.5-ms step's (which is within 1e-5 of the 0.1-ms
/// step's on it), VEF-M3 on blade 3 from 100 s.
#[test]
fn default_integrator_follows_the_fine_step_through_stick_slip_hunting() {
    let spec = format!(
        r#"{{"duration_s": 500, "dt_s": 0.0125,
            "pitch_rad": {{"mean": {}, "noise": {{"std": {}, "f_lo_hz": 0.05, "f_hi_hz": 0.2, "seed": 15}}}},
            "m_a_nm": {{"mean": -20000, "noise": {{"std": 10000, "f_lo_hz": 0.05, "f_hi_hz": 0.5, "seed": 1015}}}}}}"#,
        12.5f64.to_radians(),
        2.0f64.to_radians()
    );
    // Generated over the sweep's 500 s (the noise depends on the length), the first 300 s kept.
    let s = SynthSpec::load(&spec).unwrap().generate();
    let cmds: Vec<CommandRow> = (0..=24000)
        .map(|k| CommandRow {
            t_s: s.time_s[k],
            beta_cmd_rad: s.pitch_rad[k],
            m_a_nm: s.m_a_nm[2][k],
        })
        .collect();
    let p = params();
    assert_eq!(p.integrator, IntegratorKind::Bs32Adaptive);
    let entry = FaultEntry {
        blade: 3,
        kind: None,
        preset: Some("VEF-M3".into()),
        t_on_s: 100.0,
        t_off_s: None,
        friction_mps2: None,
        spool_m: None,
        k_u_m_per_v: None,
    };
    let faults = FaultSet::from_entries(&[entry], &hydropitch::config::fault_limits(&p)).unwrap();
    let mut fine = p.clone();
    fine.integrator = IntegratorKind::Rk4Fixed;
    fine.substep_max_s = 5e-4;
    let (e_default, e_fine) = std::thread::scope(|sc| {
        let a = sc.spawn(|| track(Box::new(p.clone()), faults.clone(), Some(100.0), &cmds).1[2]);
        let b = sc.spawn(|| track(Box::new(fine.clone()), faults.clone(), Some(100.0), &cmds).1[2]);
        (a.join().unwrap(), b.join().unwrap())
    });
    eprintln!("e_IEBP blade 3, 100–300 s: default {e_default:.6}, rk4 0.5 ms {e_fine:.6}");
    assert!(
        (e_default - e_fine).abs() <= 0.02 * e_fine,
        "default {e_default} against the fine step's {e_fine} ({:+.1} %)",
        100.0 * (e_default / e_fine - 1.0)
    );
}
