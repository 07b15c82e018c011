//! Slit lock (VSL, eq 19) and circuit short (VCS, eq 21) on blade 3 at 100 s, driven by the
//! command fixture `fixtures/hydraulic/cmd_500s.csv.gz` with the default parameter set.
//!
//! Expected values are derived from the model's physics, not copied from its output:
//! - VSL: with the spool seized at x_s both orifices stay open by |x_s|; the steady balance
//!   of `full_spool_rate_radps` (eq 2 with ṗ = 0, eq 10 with β̈ = 0) holds for any opening,
//!   because the flows of eq 2 are proportional to x_vs. Replacing x_max by |x_s| in it gives
//!   the expected runaway rate exactly.
//! - VCS: u = 0 leaves the free spool oscillator of eq 1, whose solution is bounded by its
//!   decay envelope; once the spool is closed the chambers are locked, so the blade can only
//!   move by the oil that passed while the spool closed and by the oil's compressibility.

mod common;
use common::{cmd_500s as commands, hydraulic_setup as resolve};

use hydropitch::model::actuator::HydraulicPlant;
use hydropitch::model::actuator::{full_spool_rate_radps, HydraulicParams};
use hydropitch::model::faults::VSL_PRESET_SPOOL_M;
use hydropitch::tools::harness::{track, CommandRow, TrackRow};

const T_ON: f64 = 100.0;

fn run(json: &str, cmds: &[CommandRow]) -> (Box<HydraulicParams>, Vec<TrackRow>, [f64; 3]) {
    let (p, faults) = resolve(json);
    let (rows, e) = track(p.clone(), faults, Some(T_ON), cmds);
    (p, rows, e)
}

fn fault_free_e(cmds: &[CommandRow]) -> f64 {
    let (_, _, e) = run("{}", cmds);
    // Identical blades, identical commands: identical errors.
    assert_eq!(e[0], e[1]);
    assert_eq!(e[0], e[2]);
    e[0]
}

/// Healthy blades are separate actuators: a fault on blade 3 must not change them. Their
/// sub-step grid is the same (the onset lies on the command grid), so agreement is to
/// round-off.
fn assert_healthy_blades_unchanged(e: [f64; 3], free: f64) {
    for (b, v) in e.iter().enumerate().take(2) {
        assert!(
            (v - free).abs() <= 1e-9 * free,
            "blade {}: e_IEBP {v} vs fault-free {free}",
            b + 1
        );
    }
}

#[test]
fn stuck_spool_runs_blade_to_its_stop_at_the_steady_orifice_rate_of_the_stuck_opening() {
    let cmds = commands();
    let free = fault_free_e(cmds);
    for (preset, dir) in [("VSL+", 1i8), ("VSL-", -1i8)] {
        let (p, rows, e) = run(
            &format!(r#"{{"faults": [{{"blade": 3, "preset": "{preset}", "t_on_s": {T_ON}}}]}}"#),
            cmds,
        );
        assert_healthy_blades_unchanged(e, free);
        assert!(e[2] > 100.0 * free, "{preset}: e_IEBP {}", e[2]);
        // The stuck opening is the preset's spool position.
        let mut stuck = (*p).clone();
        stuck.x_vs_max_m = VSL_PRESET_SPOOL_M;
        let stop = if dir > 0 {
            p.beta_max_rad
        } else {
            p.beta_min_rad
        };
        let last = rows.last().unwrap();
        assert_eq!(
            last.blades[2].beta_rad, stop,
            "{preset} must end on its stop"
        );
        assert_eq!(last.blades[2].x_vs_m, f64::from(dir) * VSL_PRESET_SPOOL_M);
        // Rate while travelling, 1 s after onset (pressure/inertia transients have decayed:
        // J/B ≈ 0.03 s) and clear of the stops; central differences of the 12.5-ms samples.
        let mut worst = 0.0f64;
        let mut n = 0;
        let mut reached = None;
        for w in rows.windows(3) {
            let (a, b, c) = (&w[0], &w[1], &w[2]);
            if reached.is_none() && b.t_s > T_ON && b.blades[2].beta_rad == stop {
                reached = Some(b.t_s);
            }
            let beta = b.blades[2].beta_rad;
            if b.t_s < T_ON + 1.0
                || beta < p.beta_min_rad + 2f64.to_radians()
                || beta > p.beta_max_rad - 2f64.to_radians()
                || a.blades[2].beta_rad == stop
                || c.blades[2].beta_rad == stop
            {
                continue;
            }
            let measured = (c.blades[2].beta_rad - a.blades[2].beta_rad) / (c.t_s - a.t_s);
            let expected = full_spool_rate_radps(&stuck, beta, b.m_a_nm, dir);
            assert!(expected * f64::from(dir) > 0.0);
            worst = worst.max((measured / expected - 1.0).abs());
            n += 1;
        }
        let reached = reached.expect("the stop must be reached");
        eprintln!(
            "{preset}: e_IEBP blade 3 = {:.6} rad²s; stop reached at {reached:.3} s; \
             {n} samples, worst |rate/steady - 1| = {:.4}; steady rate at 45°, M_A = -20 kN·m: {:.3} °/s",
            e[2],
            worst,
            full_spool_rate_radps(&stuck, 45f64.to_radians(), -2.0e4, dir).to_degrees()
        );
        assert!(n >= 10, "{preset}: only {n} travelling samples");
        assert!(
            worst < 0.03,
            "{preset}: rate departs from the steady balance by {worst}"
        );
        // Partial opening: strictly slower than the full-spool rate, faster than the
        // proportional scaling x_s/x_max of it (the damping share of the balance does not
        // scale with the opening).
        let b45 = 45f64.to_radians();
        let full = full_spool_rate_radps(&p, b45, -2.0e4, dir).abs();
        let part = full_spool_rate_radps(&stuck, b45, -2.0e4, dir).abs();
        assert!(part < full && part > VSL_PRESET_SPOOL_M / p.x_vs_max_m * full);
    }
}

/// Rotational stiffness of the locked chambers at `beta` (N·m/rad): with both ports closed,
/// a piston displacement Δx_p changes p_A by −E·A_A·Δx_p/V_A and p_B by +E·A_B·Δx_p/V_B, so
/// the force by −k_h·Δx_p, k_h = E (A_A²/V_A + A_B²/V_B); K_θ = k_h (dx_p/dβ)².
fn locked_stiffness(p: &HydraulicParams, beta: f64) -> (f64, f64) {
    let (va, vb) = p.volumes_m3(p.x_p_m(beta));
    let kh = p.e_eff_pa * (p.a_a_m2.powi(2) / va + p.a_b_m2.powi(2) / vb);
    (kh, kh * p.dx_p_dbeta_m(beta).powi(2))
}

/// The fixed step, the reference: the spool within its decay envelope to rounding (10⁻⁶
/// relative).
#[test]
fn short_circuit_centres_the_spool_within_the_valve_decay_and_locks_the_blade() {
    short_circuit_case("rk4-fixed");
}

/// The adaptive pair: the spool within its decay envelope plus the integrator's own spool
/// error, bounded from its error test (see `short_circuit_case`).
#[test]
fn short_circuit_decay_with_the_adaptive_integrator_within_its_error_bound() {
    short_circuit_case("bs32-adaptive");
}

fn short_circuit_case(integrator: &str) {
    let cmds = commands();
    let actuator = format!(r#""actuator": {{"hydraulic": {{"integrator": "{integrator}"}}}}"#);
    let (_, _, e_free) = run(&format!("{{{actuator}}}"), cmds);
    let free = e_free[0];
    let json =
        format!(r#"{{{actuator}, "faults": [{{"blade": 3, "preset": "VCS", "t_on_s": {T_ON}}}]}}"#);
    let (p, faults) = resolve(&json);
    let adaptive = integrator == "bs32-adaptive";
    let c0 = cmds[0];
    let mut plant = HydraulicPlant::new(
        p.clone(),
        faults,
        Some(T_ON),
        c0.t_s,
        [c0.beta_cmd_rad; 3],
        [c0.m_a_nm; 3],
    );
    let mut onset = None;
    let mut samples = Vec::new();
    let mut steps: Vec<u64> = Vec::new();
    for w in cmds.windows(2) {
        if w[0].t_s == T_ON {
            onset = Some((plant.bank.blades[2].clone(), w[0].m_a_nm));
        }
        let steps_before = plant.bank.blades[2].stats.steps;
        plant.advance_to(w[1].t_s, [w[0].beta_cmd_rad; 3], [w[0].m_a_nm; 3]);
        if w[1].t_s > T_ON {
            let s = &plant.bank.blades[2];
            samples.push((w[1].t_s, s.x_vs_m, s.beta_rad, s.u_v, w[1].m_a_nm));
            steps.push(s.stats.steps - steps_before);
        }
    }
    assert_healthy_blades_unchanged(plant.e_iebp_rad2s(), free);
    let (s0, ma0) = onset.expect("onset lies on the command grid");
    assert!(s0.x_vs_m.abs() > 1e-6, "the spool must be open at onset");

    // Eq 1 with u = 0: x'' + 2ζω x' + ω² x = 0, underdamped (ζ = 0.74), so
    // |x(t)| ≤ A·exp(−σ t), σ = ζω, A = √(x0² + ((v0 + σ x0)/ω_d)²). Spool time constant 1/σ.
    let (w, z) = (p.omega_vs_radps, p.zeta_vs);
    let sigma = z * w;
    let wd = w * (1.0 - z * z).sqrt();
    let (x0, v0) = (s0.x_vs_m, s0.v_vs_mps);
    let amp = (x0 * x0 + ((v0 + sigma * x0) / wd).powi(2)).sqrt();
    // The adaptive pair's own spool error. Its error test bounds each accepted step's local
    // error by |δx| ≤ atol·x_vs,max + rtol·|x|, |δv| ≤ atol·s_v + rtol·|v| (s_v = ω·x_vs,max,
    // the frictionless velocity scale; docs/reference/configuration.md). An error (δx, δv) made at time
    // t_k is carried by the same oscillator, so at t ≥ t_k it adds at most
    // √(δx² + ((δv + σδx)/ω_d)²)·exp(−σ(t − t_k)) to |x|. Bounding |x| ≤ A_k, |v| ≤ ω·A_k in
    // interval k (A_k the envelope at its start plus the bound so far) and dating every step
    // of interval k at its end gives E_n = Σ_k n_k·c_k·exp(−σ(t_n − t_k)), n_k the steps of
    // interval k. The fixed step: rounding only (10⁻⁶ relative, 10⁻¹⁵ m).
    let (rtol, atol) = (p.rtol, p.atol);
    let dt = cmds[1].t_s - cmds[0].t_s;
    let mut err_bound = 0.0f64;
    let mut worst_excess = 0.0f64;
    for (k, &(t, x, _, u, _)) in samples.iter().enumerate() {
        assert_eq!(u, 0.0, "valve voltage under VCS at {t}");
        let env = amp * (-sigma * (t - T_ON)).exp();
        let bound = if adaptive {
            let a_k = amp * (-sigma * (t - dt - T_ON)).exp() + err_bound;
            let dx = atol * p.x_vs_max_m + rtol * a_k;
            let dv = atol * w * p.x_vs_max_m + rtol * w * a_k;
            let c = (dx * dx + ((dv + sigma * dx) / wd).powi(2)).sqrt();
            err_bound = err_bound * (-sigma * dt).exp() + steps[k] as f64 * c;
            env + err_bound
        } else {
            env * (1.0 + 1e-6) + 1e-15
        };
        worst_excess = worst_excess.max(x.abs() - env);
        assert!(
            x.abs() <= bound,
            "{integrator}: spool {x} at {t} s outside the decay envelope {env} + error bound {}",
            bound - env
        );
    }
    eprintln!("VCS, {integrator}: largest |x| above the envelope {worst_excess:.3e} m");
    // Within five time constants (≈ 48 ms) the spool is back to < 1 % of its envelope.
    let t5 = T_ON + 5.0 / sigma;
    let x5 = samples.iter().find(|s| s.0 >= t5).unwrap().1;
    assert!(x5.abs() < 0.01 * amp, "spool {x5} m at {t5} s");

    // Band: the blade can move only by (1) the oil that passed while the spool closed,
    // |Q| ≤ k_q √Δp_max ∫|x| dt ≤ k_q √Δp_max A/σ through each port, and (2) compression of
    // the locked oil as the force changes from its onset value F0 to −M_A(t)/(dx_p/dβ)
    // (quasi-static balance). Port flows Q_A, Q_B and the force change ΔF give
    // Δx_p = [E (A_A Q_A/V_A − A_B Q_B/V_B) − ΔF] / k_h.
    let beta0 = s0.beta_rad;
    let a = p.dx_p_dbeta_m(beta0);
    let (kh, k_theta) = locked_stiffness(&p, beta0);
    let (va, vb) = p.volumes_m3(p.x_p_m(beta0));
    let dp_max = (p.relief_pa - p.p_r_pa).max(p.p_s_pa - p.p_min_pa);
    let q = p.k_q_m2_per_s_per_sqrt_pa * dp_max.sqrt() * amp / sigma;
    let closing_rad = p.e_eff_pa * q * (p.a_a_m2 / va + p.a_b_m2 / vb) / kh / a.abs();
    let f0 = s0.piston_force_n(&p);
    let mut worst_ratio = 0.0f64;
    let mut worst_dev = 0.0f64;
    let mut band_max = 0.0f64;
    for &(t, _, beta, _, ma) in &samples {
        let df = (-ma / a - f0).abs();
        // 10 % for the quasi-static and constant-volume approximations.
        let band = 1.1 * (closing_rad + df / kh / a.abs());
        let dev = (beta - beta0).abs();
        worst_ratio = worst_ratio.max(dev / band);
        worst_dev = worst_dev.max(dev);
        band_max = band_max.max(band);
        assert!(
            dev <= band,
            "t = {t}: blade moved {:.5}° from its onset angle, band {:.5}°",
            dev.to_degrees(),
            band.to_degrees()
        );
    }
    let ma_range = samples
        .iter()
        .map(|s| (s.4 - ma0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "VCS: onset β = {:.3}°, x0 = {:.3e} m; K_θ = {:.3e} N·m/rad; closing-oil bound {:.5}°; \
         max |ΔM_A| = {:.0} N·m; band up to {:.5}°; max |β − β_onset| = {:.5}° ({:.0} % of its band)",
        beta0.to_degrees(),
        x0,
        k_theta,
        closing_rad.to_degrees(),
        ma_range,
        band_max.to_degrees(),
        worst_dev.to_degrees(),
        100.0 * worst_ratio
    );
    // The band is small: well under the command's ±2° swing.
    assert!(band_max < 0.2f64.to_radians());
}
