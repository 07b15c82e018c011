//! One blade's detector: the spool residual against the nominal model, a CUSUM change
//! detector on it, and the isolation of the fault class from the residual signature over the
//! window since the change began. Sees only [`BladeReading`]s and the valve's design data.
//! Fixed-size state, no allocation.

use super::reading::BladeReading;
use super::spool::{SpoolStep, ValveDesign};
use super::{FaultClassBits, Settings};

/// A latched alarm on one blade.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Alarm {
    /// Time of the call that raised it (s).
    pub time_s: f64,
    /// One class bit (1 VEF, 2 VSL, 4 VWV, 8 VCS).
    pub class: FaultClassBits,
}

/// The magnitude estimates of the latched class (0 where not identified).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimates {
    /// VSL: the seized spool position (m).
    pub spool_m: f64,
    /// VWV: the valve voltage gain (m/V).
    pub k_u_m_per_v: f64,
    /// VEF: the Coulomb friction (m/s²), from the largest drive the stuck spool withstood.
    pub friction_mps2: f64,
}

/// What the isolation says about the current window.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
enum Verdict {
    Wait,
    Class(FaultClassBits),
}

/// Sums over the window since the CUSUM last left zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Window {
    n: u32,
    /// Measured spool (bias-corrected) just before the window (m).
    x_prev: f64,
    /// Zero-voltage response of the nominal spool from the state at the window start.
    free: [f64; 2],
    s_mm: f64,
    s_mg: f64,
    s_gg: f64,
    s_m: f64,
    s_m2: f64,
    /// Largest distance of an early sample outside the envelope friction allows (m).
    jump_m: f64,
    /// Largest |k_u u − x| seen (m), and while the spool stood still (m).
    drive_max_m: f64,
    drive_stuck_m: f64,
    /// Drive of the last sample if the spool stood still into it (m; −1: it moved).
    drive_pending_m: f64,
    m_last: f64,
    t_start_s: f64,
}

/// Detector state of one blade.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BladeDetector {
    nominal: [f64; 2],
    started: bool,
    bias_m: f64,
    stat: f64,
    window: Window,
    /// Residual x_meas − bias − x̂ of the last call (m).
    pub residual_m: f64,
    pub alarm: Option<Alarm>,
    pub estimates: Estimates,
    /// Largest CUSUM statistic seen as a fraction of the threshold (before any alarm).
    pub max_stat_fraction: f64,
    /// First time the statistic reached the threshold (s): detection, before isolation.
    pub crossed_s: Option<f64>,
}

impl BladeDetector {
    pub fn new() -> Self {
        BladeDetector {
            nominal: [0.0; 2],
            started: false,
            bias_m: 0.0,
            stat: 0.0,
            window: Window::default(),
            residual_m: 0.0,
            alarm: None,
            estimates: Estimates::default(),
            max_stat_fraction: 0.0,
            crossed_s: None,
        }
    }

    /// The CUSUM statistic as a fraction of the threshold.
    pub fn stat_fraction(&self, s: &Settings) -> f64 {
        self.stat / s.threshold
    }

    /// Advance one call. Returns the alarm if this call raised it.
    pub fn update(
        &mut self,
        s: &Settings,
        v: &ValveDesign,
        step: &SpoolStep,
        time_s: f64,
        r: &BladeReading,
    ) -> Option<Alarm> {
        if !r.is_finite() {
            return None;
        }
        if !self.started {
            // The spool at rest where the LVDT says, as the healthy model would hold it.
            self.started = true;
            self.nominal = [v.k_u_m_per_v * r.u_end_v(), 0.0];
            self.window.m_last = r.x_vs_meas_m();
            return None;
        }
        let prev = self.nominal;
        self.nominal = step.apply(prev, r.u_start_v(), r.u_end_v(), v.x_vs_max_m);
        let m = r.x_vs_meas_m() - self.bias_m;
        let h = self.nominal[0];
        let res = m - h;
        self.residual_m = res;
        let z = res.abs() / s.sigma_m;
        let was_zero = self.stat == 0.0;
        self.stat = (self.stat + z - s.drift).max(0.0);
        if self.alarm.is_none() {
            self.max_stat_fraction = self.max_stat_fraction.max(self.stat / s.threshold);
        }
        if self.stat == 0.0 && self.alarm.is_none() {
            // Healthy sample: auto-zero of the LVDT (slow, so a fault cannot hide in it).
            self.bias_m += s.bias_gain * res;
            self.window.n = 0;
            self.window.m_last = m;
            return None;
        }
        if was_zero && self.alarm.is_none() {
            let x_prev = self.window.m_last;
            self.window = Window {
                x_prev,
                drive_pending_m: -1.0,
                free: [x_prev, prev[1]],
                m_last: x_prev,
                t_start_s: time_s,
                ..Window::default()
            };
        }
        self.accumulate(s, v, step, m, h, r.u_end_v());
        if let Some(a) = self.alarm {
            self.estimate(v, a.class);
            return None;
        }
        if self.stat < s.threshold {
            return None;
        }
        self.crossed_s.get_or_insert(time_s);
        if self.window.n < s.min_samples {
            return None;
        }
        let verdict = match self.isolate(s, v) {
            Verdict::Wait if time_s - self.window.t_start_s > s.max_wait_s => {
                Verdict::Class(self.best_guess(s))
            }
            other => other,
        };
        if let Verdict::Class(c) = verdict {
            let a = Alarm { time_s, class: c };
            self.alarm = Some(a);
            self.estimate(v, c);
            return Some(a);
        }
        None
    }

    fn accumulate(
        &mut self,
        s: &Settings,
        v: &ValveDesign,
        step: &SpoolStep,
        m: f64,
        h: f64,
        u_end: f64,
    ) {
        let w = &mut self.window;
        w.free = step.free(w.free);
        let f = w.free[0];
        let (a, b) = (m - f, h - f);
        w.n += 1;
        w.s_mm += a * a;
        w.s_mg += a * b;
        w.s_gg += b * b;
        w.s_m += m;
        w.s_m2 += m * m;
        if w.n <= 2 {
            // Friction only slows the spool: it stays between where it was and where the
            // healthy spool goes. A sample outside that envelope is a jump friction cannot make.
            let lo = w.x_prev.min(h).min(f);
            let hi = w.x_prev.max(h).max(f);
            let out = (lo - m).max(m - hi).max(0.0);
            w.jump_m = w.jump_m.max(out);
        }
        let drive = (v.k_u_m_per_v * u_end - m).abs();
        w.drive_max_m = w.drive_max_m.max(drive);
        // A sample counts as stuck when the spool stood still into it and out of it.
        let still = (m - w.m_last).abs() <= 2.0 * std::f64::consts::SQRT_2 * s.sigma_m;
        if still && w.drive_pending_m >= 0.0 {
            w.drive_stuck_m = w.drive_stuck_m.max(w.drive_pending_m);
        }
        w.drive_pending_m = if still { drive } else { -1.0 };
        w.m_last = m;
    }

    fn fit_tolerance(&self, s: &Settings) -> f64 {
        let n = f64::from(self.window.n);
        s.sigma_m * s.sigma_m * (n + 4.0 * (2.0 * n).sqrt() + 4.0)
    }

    fn const_fit(&self) -> (f64, f64) {
        let w = &self.window;
        let n = f64::from(w.n);
        let c = w.s_m / n;
        ((w.s_m2 - w.s_m * c).max(0.0), c)
    }

    fn gain_fit(&self) -> (f64, f64, f64) {
        let w = &self.window;
        if w.s_gg <= 0.0 {
            return (w.s_mm, 1.0, f64::INFINITY);
        }
        let g = w.s_mg / w.s_gg;
        ((w.s_mm - w.s_mg * g).max(0.0), g, 1.0 / w.s_gg.sqrt())
    }

    fn isolate(&self, s: &Settings, v: &ValveDesign) -> Verdict {
        let tol = self.fit_tolerance(s);
        let (sse_c, c) = self.const_fit();
        let (sse_g, g, sg_per_sigma) = self.gain_fit();
        let sigma_g = s.sigma_m * sg_per_sigma;
        let const_ok = sse_c <= tol;
        let gain_ok = sse_g <= tol;
        let w = &self.window;
        let w2 = v.omega_vs_radps * v.omega_vs_radps;
        let friction_cannot_hold = w2 * w.drive_stuck_m > s.friction_max_mps2;
        // VWV with a small ratio and VCS differ only in g: report VCS once g is clearly below
        // the smallest ratio counted as VWV, and VWV once g is clearly above zero.
        let vcs_plausible = g - 2.0 * sigma_g <= 0.0;
        let vwv_plausible = g + 2.0 * sigma_g >= s.vwv_min_ratio;
        let centred = c.abs() <= 3.0 * s.sigma_m;
        // VCS: the spool follows the zero-voltage response (g ≈ 0) to the centre.
        if gain_ok && vcs_plausible && vwv_plausible && !friction_cannot_hold {
            return Verdict::Wait;
        }
        if gain_ok && g.abs() <= 3.0 * sigma_g {
            let came_from_centre = w.x_prev.abs() <= 4.0 * s.sigma_m;
            if const_ok && came_from_centre && !friction_cannot_hold {
                // Also a spool stuck at the centre by friction: not yet separable.
                return Verdict::Wait;
            }
            return Verdict::Class(FaultClassBits::VCS);
        }
        if const_ok && gain_ok {
            return Verdict::Wait;
        }
        if const_ok {
            if centred {
                return if friction_cannot_hold {
                    Verdict::Class(FaultClassBits::VCS)
                } else {
                    Verdict::Wait
                };
            }
            if w.jump_m > 4.0 * s.sigma_m || friction_cannot_hold {
                return Verdict::Class(FaultClassBits::VSL);
            }
            // Stuck open where it was: friction (VEF) until it breaks free, or seized (VSL)
            // once it withstands more drive than any friction could. Not yet separable.
            return Verdict::Wait;
        }
        // A scaled copy of the healthy spool, with white residuals (tight χ² bound) over
        // enough samples that stick-slip would show.
        let n = f64::from(w.n);
        let tight = s.sigma_m * s.sigma_m * (n + 2.0 * (2.0 * n).sqrt());
        if sse_g <= tight && w.n >= 2 * s.min_samples && (g - 1.0).abs() > 5.0 * sigma_g {
            return Verdict::Class(FaultClassBits::VWV);
        }
        if friction_cannot_hold {
            // Seized beyond what friction can hold, though not a clean constant (the window
            // began before the seizure): by where it stands.
            return Verdict::Class(if w.m_last.abs() <= 3.0 * s.sigma_m {
                FaultClassBits::VCS
            } else {
                FaultClassBits::VSL
            });
        }
        if w.n >= 2 * s.min_samples {
            return Verdict::Class(FaultClassBits::VEF);
        }
        Verdict::Wait
    }

    fn best_guess(&self, s: &Settings) -> FaultClassBits {
        let (sse_c, c) = self.const_fit();
        let (sse_g, _, _) = self.gain_fit();
        if sse_g <= sse_c {
            FaultClassBits::VWV
        } else if c.abs() <= 3.0 * s.sigma_m {
            FaultClassBits::VCS
        } else {
            FaultClassBits::VSL
        }
    }

    fn estimate(&mut self, v: &ValveDesign, class: FaultClassBits) {
        let w2 = v.omega_vs_radps * v.omega_vs_radps;
        let mut e = Estimates::default();
        if class == FaultClassBits::VSL {
            e.spool_m = self.const_fit().1;
        } else if class == FaultClassBits::VWV {
            e.k_u_m_per_v = self.gain_fit().1 * v.k_u_m_per_v;
        } else if class == FaultClassBits::VEF {
            e.friction_mps2 = w2 * self.window.drive_stuck_m;
        }
        self.estimates = e;
    }
}

impl Default for BladeDetector {
    fn default() -> Self {
        Self::new()
    }
}
