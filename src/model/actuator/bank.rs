//! The three-blade bank: per-blade state ([`BladeState`]), initialisation at static balance,
//! and the per-call [`HydraulicBank::advance`] that maps a [`ValveCondition`] to model inputs,
//! splits the interval into equal sub-steps and accumulates ∫(β − β_C)² dt (eq 22).
//!
//! Owns per-blade state only. It must not allocate on the per-call path, read fault schedules
//! or know about avrSWAP; a fault reaches it only as the condition of the current interval.

use serde::{Deserialize, Serialize};

use super::integrate::Blade;
use super::model::{
    self, Mode, PiTrim, StepInput, IX_BETA, IX_OMEGA, IX_PA, IX_PB, IX_V, IX_X, IX_Z, Y,
};
use super::params::{HydraulicParams, PiError};
use super::{SpoolLock, ValveCondition};
use crate::model::integrate::{self, Kind, Method, Stats, Stepper};

/// State of one blade's actuator (SI).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct BladeState {
    pub x_vs_m: f64,
    pub v_vs_mps: f64,
    pub p_a_pa: f64,
    pub p_b_pa: f64,
    pub beta_rad: f64,
    pub beta_dot_radps: f64,
    /// Valve voltage u_vs at the end of the last interval (V), after faults.
    pub u_v: f64,
    /// ∫(β − β_C)² dt since reset (rad²·s), for e_IEBP (eq 22).
    pub sq_err_integral_rad2s: f64,
    /// ∫e dt of the spool PI (m·s or rad·s, by `pi_error`).
    pub pi_integral: f64,
    /// Discrete modes (stiction, spool hard stop, pitch end stop, flow branch).
    pub mode: Mode,
    /// Spool position latched when a `SpoolLock::Hold` began (m); `None` when free.
    pub lock_latch_m: Option<f64>,
    /// Integrator counters since the blade was created.
    #[serde(default)]
    pub stats: Stats,
    /// Step size the adaptive integrator tries first in the next interval (s); 0 = none yet.
    #[serde(default)]
    pub h_next_s: f64,
    /// The spool PI's fault-tolerant adjustment (neutral unless a detector reaction set it,
    /// `docs/design/detector.md` §8).
    #[serde(default)]
    pub trim: PiTrim,
    /// Last integrator failure (state turned non-finite); the state is left at its last
    /// finite value.
    #[serde(default, skip)]
    pub error: Option<integrate::Error>,
    /// x_p(β) as the end of the last interval computed it for the valve voltage, for the
    /// snapshot of the same state (a logged row) to take instead of a second libm `cos`.
    #[serde(skip)]
    pub x_p_end: XpAtAngle,
}

/// x_p(β) (eq 8, [`PlantParams::x_p_m`](super::params::PlantParams::x_p_m)) kept with the bits of the angle it was computed
/// at. A pure cache: [`XpAtAngle::x_p_m`] returns the kept value only for that very angle and
/// computes it otherwise, so a state whose angle was set any other way (a restored
/// checkpoint, which does not carry it, or a test) gets the same value; it is not part of the
/// state's equality.
#[derive(Clone, Copy, Debug, Default)]
pub struct XpAtAngle(Option<(u64, f64)>);

impl PartialEq for XpAtAngle {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl XpAtAngle {
    /// `p.x_p_m(beta_rad)`, bit for bit.
    #[inline]
    pub fn x_p_m(&self, p: &HydraulicParams, beta_rad: f64) -> f64 {
        match self.0 {
            Some((k, x)) if k == beta_rad.to_bits() => x,
            _ => x_p_computed(p, beta_rad),
        }
    }
}

/// `p.x_p_m(beta_rad)` out of line: the rare miss of [`XpAtAngle::x_p_m`] (its caller keeps
/// its registers for the common hit).
#[cold]
#[inline(never)]
fn x_p_computed(p: &HydraulicParams, beta_rad: f64) -> f64 {
    p.x_p_m(beta_rad)
}

impl BladeState {
    /// Blade at rest at `beta0_rad` (clamped to the end stops), spool centred, pressures at
    /// [`model::null_pressures`] for `m_a_nm`, PI integrator zero (so u = 0 with β_C = β0).
    pub fn at_rest(p: &HydraulicParams, beta0_rad: f64, m_a_nm: f64) -> Self {
        let beta = beta0_rad.clamp(p.beta_min_rad, p.beta_max_rad);
        let (pa, pb) = model::null_pressures(p, beta, m_a_nm);
        BladeState {
            p_a_pa: pa,
            p_b_pa: pb,
            beta_rad: beta,
            mode: Mode {
                slide: 1,
                branch: 1,
                ..Mode::default()
            },
            ..BladeState::default()
        }
    }

    fn y(&self) -> Y {
        [
            self.x_vs_m,
            self.v_vs_mps,
            self.p_a_pa,
            self.p_b_pa,
            self.beta_rad,
            self.beta_dot_radps,
            self.pi_integral,
        ]
    }

    fn set_y(&mut self, y: &Y) {
        self.x_vs_m = y[IX_X];
        self.v_vs_mps = y[IX_V];
        self.p_a_pa = y[IX_PA];
        self.p_b_pa = y[IX_PB];
        self.beta_rad = y[IX_BETA];
        self.beta_dot_radps = y[IX_OMEGA];
        self.pi_integral = y[IX_Z];
    }

    /// Piston force F (N), eq 7.
    pub fn piston_force_n(&self, p: &HydraulicParams) -> f64 {
        model::piston_force_n(p, self.p_a_pa, self.p_b_pa)
    }

    /// Hydraulic moment on the blade M_T = F·r_p·g(β) (N·m), eq 9.
    pub fn hydraulic_moment_nm(&self, p: &HydraulicParams) -> f64 {
        self.piston_force_n(p) * p.dx_p_dbeta_m(self.beta_rad)
    }

    /// Advance this blade by `dt_s` with the condition held, by the configured integrator.
    pub fn advance(
        &mut self,
        p: &HydraulicParams,
        dt_s: f64,
        beta_cmd_rad: f64,
        m_a_nm: f64,
        valve: &ValveCondition,
    ) {
        let locked_at_m = match valve.spool_lock {
            SpoolLock::Free => {
                self.lock_latch_m = None;
                None
            }
            SpoolLock::At(x) => {
                self.lock_latch_m = None;
                Some(x.clamp(-p.x_vs_max_m, p.x_vs_max_m))
            }
            SpoolLock::Hold => Some(*self.lock_latch_m.get_or_insert(self.x_vs_m)),
        };
        let mut inp = StepInput::anchored_new(
            p,
            beta_cmd_rad,
            m_a_nm,
            valve.friction_mps2.max(0.0),
            valve.k_u_m_per_v.unwrap_or(p.k_u_m_per_v),
            valve.voltage_short,
            locked_at_m,
            self.beta_rad,
        );
        inp.trim = self.trim;
        let mut y = self.y();
        if let Some(x) = locked_at_m {
            y[IX_X] = x;
            y[IX_V] = 0.0;
            self.mode.spool_stuck = false;
            self.mode.spool_limit = 0;
            if x != 0.0 {
                self.mode.branch = if x > 0.0 { 1 } else { -1 };
            }
        }
        if dt_s > 0.0 {
            let method = method_of(p);
            let adaptive = !matches!(method, Method::Rk4Fixed { .. });
            // Long steps: the PI's saturation and anti-windup switch as located modes, and
            // the Hermite quadrature of eq 22.
            inp.pi_modes = adaptive;
            let mut stepper = Stepper {
                method,
                h_next_s: self.h_next_s,
                stats: self.stats,
            };
            let mut sq = self.sq_err_integral_rad2s;
            let r = stepper.advance(&Blade::new(p, &inp), &mut self.mode, &mut y, dt_s, |pc| {
                sq += sq_err_piece(pc.h_s, pc.y0, pc.y1, beta_cmd_rad, adaptive);
            });
            self.sq_err_integral_rad2s = sq;
            self.stats = stepper.stats;
            self.h_next_s = stepper.h_next_s;
            if let Err(e) = r {
                self.error = Some(e);
            }
        }
        self.u_v = if !inp.voltage_short && matches!(p.pi.error, PiError::PistonM) {
            let x_p = p.x_p_m(y[IX_BETA]);
            self.x_p_end = XpAtAngle(Some((y[IX_BETA].to_bits(), x_p)));
            model::valve_voltage_at(p, &inp, &y, x_p)
        } else {
            model::valve_voltage(p, &inp, &y)
        };
        self.set_y(&y);
    }
}

/// The integrator the parameters select.
pub fn method_of(p: &HydraulicParams) -> Method {
    match p.integrator {
        Kind::Rk4Fixed => Method::Rk4Fixed {
            h_max_s: p.substep_max_s,
        },
        Kind::Bs32Adaptive => Method::Bs32 {
            rtol: p.rtol,
            atol: p.atol,
            h_max_s: p.step_max_s,
        },
    }
}

/// ∫(β − β_C)² dt over one step piece of length h. Fixed RK4 sub-steps: the trapezoid rule on
/// the end values. Adaptive steps (long): Simpson's rule with the midpoint error from the cubic
/// Hermite interpolant of β (end values and slopes β̇), exact for a cubic β.
#[inline]
fn sq_err_piece(h: f64, y0: &Y, y1: &Y, beta_cmd_rad: f64, hermite: bool) -> f64 {
    let e0 = y0[IX_BETA] - beta_cmd_rad;
    let e1 = y1[IX_BETA] - beta_cmd_rad;
    if hermite {
        let em = 0.5 * (e0 + e1) + 0.125 * h * (y0[IX_OMEGA] - y1[IX_OMEGA]);
        h / 6.0 * (e0 * e0 + 4.0 * em * em + e1 * e1)
    } else {
        0.5 * h * (e0 * e0 + e1 * e1)
    }
}

/// The three blade actuators of one turbine.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct HydraulicBank {
    pub blades: [BladeState; 3],
}

/// Number of equal fixed RK4 sub-steps for an interval: ⌈dt / h_max⌉ (at least 1).
pub fn substeps_for(p: &HydraulicParams, dt_s: f64) -> u32 {
    integrate::fixed::substeps_for(p.substep_max_s, dt_s)
}

impl HydraulicBank {
    /// Blades at rest at `beta0_rad`, pressures balancing `m_a_nm`, PI integrators set so the
    /// spool is at rest.
    pub fn new(p: &HydraulicParams, beta0_rad: [f64; 3], m_a_nm: [f64; 3]) -> Self {
        HydraulicBank {
            blades: [
                BladeState::at_rest(p, beta0_rad[0], m_a_nm[0]),
                BladeState::at_rest(p, beta0_rad[1], m_a_nm[1]),
                BladeState::at_rest(p, beta0_rad[2], m_a_nm[2]),
            ],
        }
    }

    /// Advance all three blades by `dt_s` with the command, aerodynamic moment and valve
    /// condition held over the interval, by the configured integrator (fixed RK4: sub-steps of
    /// at most the configured size, equal, aligned to the interval). Must not allocate.
    pub fn advance(
        &mut self,
        p: &HydraulicParams,
        dt_s: f64,
        beta_cmd_rad: [f64; 3],
        m_a_nm: [f64; 3],
        valve: &[ValveCondition; 3],
    ) {
        for (i, b) in self.blades.iter_mut().enumerate() {
            b.advance(p, dt_s, beta_cmd_rad[i], m_a_nm[i], &valve[i]);
        }
    }

    pub fn pitch_rad(&self) -> [f64; 3] {
        [
            self.blades[0].beta_rad,
            self.blades[1].beta_rad,
            self.blades[2].beta_rad,
        ]
    }
}
