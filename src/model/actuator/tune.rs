//! Linearised tuning (eqs 12–16): the small-signal plant about the static balance at each
//! pitch angle, closed with a proportional spool controller, its eigenvalues (nalgebra), the
//! critical gain and period at which an oscillatory pair reaches the imaginary axis, and the
//! Ziegler–Nichols PI gains k_p = 0.45 k_crit, T_i = T_c/1.2 from the least critical gain.
//!
//! Owns pure analysis of a parameter set; runs once at initialisation (allocation is fine
//! here). It must not alter parameters or state.

use std::fmt;

use nalgebra::SMatrix;

use super::model::{null_pressures, sroot};
use super::params::{PiError, PlantParams};

/// One pitch angle of the tuning sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TuneRow {
    pub beta_rad: f64,
    /// Hydraulic natural frequency ω_p = |g| r_p √(E/J (A_A²/V_A + A_B²/V_B)) (eq 14 with g²).
    pub omega_p_radps: f64,
    /// ζ_p = B_bp / (2 J_bp ω_p) (eq 14 with g²).
    pub zeta_p: f64,
    /// Critical proportional gain (V/m or V/rad, by `pi_error`).
    pub k_crit: f64,
    /// Period of the critical oscillation (s).
    pub t_c_s: f64,
}

/// Result of [`tune`].
#[derive(Clone, Debug, PartialEq)]
pub struct TuneReport {
    pub pi_error: PiError,
    pub rows: Vec<TuneRow>,
    /// Least critical gain over the pitch range, and where it occurs.
    pub k_crit: f64,
    pub t_c_s: f64,
    pub beta_crit_rad: f64,
    /// Ziegler–Nichols PI gains.
    pub kp: f64,
    pub ti_s: f64,
}

type M6 = SMatrix<f64, 6, 6>;

/// Small-signal flow gains ∂q_A/∂x_vs, ∂q_B/∂x_vs (m²/s) at the null pressures: the mean of
/// the eq 2a and eq 2b slopes, which is the first-harmonic (describing-function) gain of the
/// kinked flow law for a small symmetric spool oscillation about x_vs = 0.
pub fn null_flow_gains(p: &PlantParams, p_a_pa: f64, p_b_pa: f64) -> (f64, f64) {
    let (kq, d) = (p.k_q_m2_per_s_per_sqrt_pa, p.sqrt_reg_pa);
    let ka = -kq * 0.5 * (sroot(p_a_pa - p.p_r_pa, d) + sroot(p.p_s_pa - p_a_pa, d));
    let kb = kq * 0.5 * (sroot(p.p_s_pa - p_b_pa, d) + sroot(p_b_pa - p.p_r_pa, d));
    (ka, kb)
}

/// Closed-loop system matrix with P-only control u = k·e about β at static balance with
/// `m_a_nm`. States: x_vs, v_vs, p_A, p_B, β, β̇. The mean-pressure mode is a zero eigenvalue
/// (∂q/∂p = 0 at x_vs = 0), which is neutral and excluded from the stability test.
pub fn closed_loop_matrix(
    p: &PlantParams,
    error: PiError,
    beta_rad: f64,
    m_a_nm: f64,
    k: f64,
) -> M6 {
    let mut m = open_loop_matrix(p, beta_rad, m_a_nm);
    set_gain(&mut m, p, error, beta_rad, k);
    m
}

/// [`closed_loop_matrix`] with the gain entry left zero: everything that does not depend on
/// k (the null pressures' bisection above all), computed once per β by [`critical_gain`].
fn open_loop_matrix(p: &PlantParams, beta_rad: f64, m_a_nm: f64) -> M6 {
    let (pa, pb) = null_pressures(p, beta_rad, m_a_nm);
    let (ka, kb) = null_flow_gains(p, pa, pb);
    let a = p.dx_p_dbeta_m(beta_rad);
    let a2 = p.d2x_p_dbeta2_m(beta_rad);
    let f0 = pa * p.a_a_m2 - pb * p.a_b_m2;
    let (va, vb) = p.volumes_m3(p.x_p_m(beta_rad));
    let w = p.omega_vs_radps;
    let (e, j) = (p.e_eff_pa, p.j_bp_kgm2);
    let mut m = M6::zeros();
    m[(0, 1)] = 1.0;
    m[(1, 0)] = -w * w;
    m[(1, 1)] = -2.0 * p.zeta_vs * w;
    m[(2, 0)] = e / va * ka;
    m[(2, 5)] = -e / va * p.a_a_m2 * a;
    m[(3, 0)] = e / vb * kb;
    m[(3, 5)] = e / vb * p.a_b_m2 * a;
    m[(4, 5)] = 1.0;
    m[(5, 2)] = p.a_a_m2 * a / j;
    m[(5, 3)] = -p.a_b_m2 * a / j;
    m[(5, 4)] = f0 * a2 / j;
    m[(5, 5)] = -p.b_bp_nms_per_rad / j;
    m
}

/// The closed loop's one gain-dependent entry: u = k·e drives the spool through β.
fn set_gain(m: &mut M6, p: &PlantParams, error: PiError, beta_rad: f64, k: f64) {
    let w = p.omega_vs_radps;
    let c = error.slope(p, beta_rad);
    m[(1, 4)] = w * w * p.k_u_m_per_v * k * c;
}

/// Largest real part among the oscillatory eigenvalues (|Im λ| > 1e-6 rad/s), and the
/// |Im λ| of that pair.
fn oscillatory_abscissa(m: &M6) -> (f64, f64) {
    let ev = m.complex_eigenvalues();
    let mut best = (f64::NEG_INFINITY, 0.0);
    for l in ev.iter() {
        if l.im.abs() > 1e-6 && l.re > best.0 {
            best = (l.re, l.im.abs());
        }
    }
    best
}

/// Hydraulic natural frequency and damping ratio at β (eq 14 with g²; see docs).
pub fn omega_zeta_p(p: &PlantParams, beta_rad: f64) -> (f64, f64) {
    let (va, vb) = p.volumes_m3(p.x_p_m(beta_rad));
    let a = p.dx_p_dbeta_m(beta_rad);
    let kh = p.e_eff_pa * (p.a_a_m2 * p.a_a_m2 / va + p.a_b_m2 * p.a_b_m2 / vb);
    let wp = a.abs() * (kh / p.j_bp_kgm2).sqrt();
    (wp, p.b_bp_nms_per_rad / (2.0 * p.j_bp_kgm2 * wp))
}

/// Critical P gain and period at β (M_A = 0): bisection on k for the oscillatory abscissa
/// crossing zero. Returns (∞, NaN) if no instability is found below 1e12.
pub fn critical_gain(p: &PlantParams, error: PiError, beta_rad: f64) -> (f64, f64) {
    let open = open_loop_matrix(p, beta_rad, 0.0);
    let closed = |k: f64| {
        let mut m = open;
        set_gain(&mut m, p, error, beta_rad, k);
        m
    };
    let stable = |k: f64| oscillatory_abscissa(&closed(k)).0 < 0.0;
    let mut hi = 1.0;
    while stable(hi) {
        hi *= 2.0;
        if hi > 1e12 {
            return (f64::INFINITY, f64::NAN);
        }
    }
    let mut lo = 0.0;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    let k = 0.5 * (lo + hi);
    let (_, im) = oscillatory_abscissa(&closed(k));
    (k, 2.0 * std::f64::consts::PI / im)
}

/// One row of the sweep.
pub fn tune_row(p: &PlantParams, error: PiError, beta_rad: f64) -> TuneRow {
    let (wp, zp) = omega_zeta_p(p, beta_rad);
    let (k, tc) = critical_gain(p, error, beta_rad);
    TuneRow {
        beta_rad,
        omega_p_radps: wp,
        zeta_p: zp,
        k_crit: k,
        t_c_s: tc,
    }
}

/// Sweep β over the pitch range in ≤ 5° rows (reported) and 0.5° steps (searched), then
/// refine the least critical gain by golden section between its neighbours.
pub fn tune(p: &PlantParams, error: PiError) -> TuneReport {
    let (b0, b1) = (p.beta_min_rad, p.beta_max_rad);
    let n_rows = ((b1 - b0).to_degrees() / 5.0).ceil().max(1.0) as usize;
    let rows: Vec<TuneRow> = (0..=n_rows)
        .map(|i| tune_row(p, error, b0 + (b1 - b0) * i as f64 / n_rows as f64))
        .collect();
    let n_fine = ((b1 - b0).to_degrees() / 0.5).ceil().max(1.0) as usize;
    let beta_i = |i: usize| b0 + (b1 - b0) * i as f64 / n_fine as f64;
    let (mut imin, mut kmin) = (0, f64::INFINITY);
    for i in 0..=n_fine {
        let k = critical_gain(p, error, beta_i(i)).0;
        if k < kmin {
            imin = i;
            kmin = k;
        }
    }
    let (mut lo, mut hi) = (
        beta_i(imin.saturating_sub(1)),
        beta_i((imin + 1).min(n_fine)),
    );
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    let f = |b: f64| critical_gain(p, error, b).0;
    let (mut c, mut d) = (hi - gr * (hi - lo), lo + gr * (hi - lo));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..40 {
        if fc < fd {
            hi = d;
            d = c;
            fd = fc;
            c = hi - gr * (hi - lo);
            fc = f(c);
        } else {
            lo = c;
            c = d;
            fc = fd;
            d = lo + gr * (hi - lo);
            fd = f(d);
        }
    }
    // Compare the refined interior point with the grid ends (the minimum may be at a stop).
    let mut beta_crit = 0.5 * (lo + hi);
    let mut best = critical_gain(p, error, beta_crit);
    for b in [beta_i(imin), b0, b1] {
        let r = critical_gain(p, error, b);
        if r.0 < best.0 {
            best = r;
            beta_crit = b;
        }
    }
    TuneReport {
        pi_error: error,
        rows,
        k_crit: best.0,
        t_c_s: best.1,
        beta_crit_rad: beta_crit,
        kp: 0.45 * best.0,
        ti_s: best.1 / 1.2,
    }
}

impl fmt::Display for TuneReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = self.pi_error.gain_unit();
        writeln!(
            f,
            "Linearised closed loop, P-only spool control (eqs 12-16), M_A = 0"
        )?;
        writeln!(
            f,
            "{:>8} {:>10} {:>7} {:>14} {:>9}",
            "beta", "omega_p", "zeta_p", "k_crit", "T_c"
        )?;
        writeln!(
            f,
            "{:>8} {:>10} {:>7} {:>14} {:>9}",
            "[deg]",
            "[rad/s]",
            "[-]",
            format!("[{unit}]"),
            "[s]"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:>8.2} {:>10.3} {:>7.4} {:>14.3} {:>9.4}",
                r.beta_rad.to_degrees(),
                r.omega_p_radps,
                r.zeta_p,
                r.k_crit,
                r.t_c_s
            )?;
        }
        writeln!(
            f,
            "critical position beta_crit = {:.3} deg",
            self.beta_crit_rad.to_degrees()
        )?;
        writeln!(
            f,
            "k_crit = {:.3} {unit}, T_c = {:.4} s",
            self.k_crit, self.t_c_s
        )?;
        writeln!(
            f,
            "Ziegler-Nichols PI: k_p = 0.45 k_crit = {:.3} {unit}, T_i = T_c/1.2 = {:.4} s",
            self.kp, self.ti_s
        )
    }
}
