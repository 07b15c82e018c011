//! One blade's detector: the spool residual against the nominal model, two change detectors
//! on it — a CUSUM on the residual magnitude (a spool where the voltage cannot put it: VSL) and
//! a bank of likelihood-ratio CUSUMs on the spool gain (a spool that moves less than the voltage
//! asks: VCS, VWV, VEF) — and the isolation of the fault class from the residual signature over
//! the window since the statistic that crossed last left zero. Sees only [`BladeReading`]s and
//! the valve's design data. Fixed-size state, no allocation.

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
    /// Largest and smallest voltage sent at the end of a sample (V; the excitation's test of
    /// a spool that withstands the full drive).
    #[serde(default)]
    u_hi_v: f64,
    #[serde(default)]
    u_lo_v: f64,
    /// The gain sums over the samples whose probe was at the base amplitude (not the
    /// isolation amplitude): the excitation's test of a gain that depends on the amplitude.
    #[serde(default)]
    n_lo: u32,
    #[serde(default)]
    s_mg_lo: f64,
    #[serde(default)]
    s_gg_lo: f64,
}

/// The spool gains g of the likelihood-ratio bank (the spool moves g·x̂ + (1 − g)·f instead of
/// x̂; f the zero-voltage response): 0 is an unpowered valve (VCS) and a spool held by
/// friction while the loop asks little of it (VEF), 0.1 and 0.25 span the weak-valve range
/// (VWV).
pub const GAIN_BANK: [f64; 3] = [0.0, 0.1, 0.25];

/// Log-likelihood ratio (nats) by which one of two models that both fit within the χ² bound
/// (the gain model and the constant spool) must beat the other before the isolation picks it:
/// odds of e⁵ ≈ 150 : 1; both models have one parameter.
const MODEL_LR_NATS: f64 = 5.0;

/// With the excitation on: the gain at the isolation amplitude counts as known once its σ_g is
/// this small (Σ(x̂ − f)² ≥ (σ_r / this)²); the probe then returns to the base amplitude for
/// the comparison of the gain at both amplitudes (a valve is linear; friction is not).
const GAIN_KNOWN: f64 = 0.01;

/// Base-amplitude samples needed in a window before the excitation's linearity test.
const LINEARITY_MIN_SAMPLES: u32 = 4;

/// Healthy samples over which the LVDT auto-zero starts as a running mean before it becomes
/// the slow exponential tracker (at 80 Hz: 10 s).
const BIAS_MEAN_SAMPLES: u32 = 800;

/// Samples the LVDT auto-zero averages before the change detectors start. The bias estimate
/// b̂ is then the mean of n residuals, its error N(0, σ_r²/n); the statistics are held at zero
/// and no alarm is possible until σ_r/√n ≤ σ_r/10, so that an offset of 4σ_b (one start-up in
/// 16 000) is 0.4σ_r, well inside the drift κσ_r = 3σ_r (docs/design/detector.md §2).
pub const AUTO_ZERO_GATE_SAMPLES: u32 = 100;

/// `a.max(b)` for operands that are never NaN and never −0.0 (statistics, drives and maxima
/// that start at +0 and are only ever replaced by such values): the larger, by one comparison
/// (one `maxsd`), where `f64::max` also tests for NaN. For these operands the two are the same
/// value; which of two equal operands is returned does not matter, equal means equal bits here.
#[inline(always)]
fn max_of(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// `a.min(b)` for operands that are never NaN and never −0.0 ([`max_of`]).
#[inline(always)]
fn min_of(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// `e.max(0.0)` for an `e` that is never −0.0: e where it is positive, else +0 (NaN included,
/// as `f64::max` gives). A CUSUM update `st + … − c` with st ≥ +0 and c ≠ 0 (or st never −0)
/// is never −0: in round-to-nearest x − y is −0 only for x = −0 and y = +0.
#[inline(always)]
fn pos(e: f64) -> f64 {
    if e > 0.0 {
        e
    } else {
        0.0
    }
}

impl Window {
    /// A window starting after the healthy sample `x_prev` (m), the nominal spool's velocity
    /// there `v_prev` (m/s), at `time_s`.
    fn start(x_prev: f64, v_prev: f64, time_s: f64) -> Window {
        Window {
            x_prev,
            drive_pending_m: -1.0,
            free: [x_prev, v_prev],
            m_last: x_prev,
            t_start_s: time_s,
            ..Window::default()
        }
    }
}

/// How [`BladeDetector::update_inner`] ended.
enum Exit {
    /// With the alarm latched or no statistic at its threshold: not isolating.
    NotIsolating,
    /// Otherwise, with the alarm raised on this call if any.
    Done(Option<Alarm>),
}

/// Detector state of one blade.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BladeDetector {
    nominal: [f64; 2],
    started: bool,
    bias_m: f64,
    /// Healthy samples the auto-zero has averaged (saturates at [`BIAS_MEAN_SAMPLES`]).
    bias_n: u32,
    /// Magnitude CUSUM (units of σ_r) and its window.
    stat: f64,
    window: Window,
    /// Likelihood-ratio CUSUMs of [`GAIN_BANK`] against g = 1 (nats) and their common window
    /// (since all of them were last at zero).
    gain_stat: [f64; GAIN_BANK.len()],
    gain_window: Window,
    /// The alarm was raised on the gain window (else on the magnitude window).
    alarm_on_gain: bool,
    /// Residual x_meas − bias − x̂ of the last call (m).
    pub residual_m: f64,
    pub alarm: Option<Alarm>,
    pub estimates: Estimates,
    /// Largest CUSUM statistic seen as a fraction of the threshold (before any alarm).
    pub max_stat_fraction: f64,
    /// First time the statistic reached the threshold (s): detection, before isolation.
    pub crossed_s: Option<f64>,
    /// The probe of the interval that ends at the next reading is at the isolation amplitude
    /// ([`BladeDetector::isolating`] after the last update).
    #[serde(default)]
    probe_boosted: bool,
    /// The gain at the isolation amplitude is known (σ_g ≤ [`GAIN_KNOWN`]): back to the base
    /// amplitude, to compare the gain there (cleared when the statistics return to zero).
    #[serde(default)]
    low_wanted: bool,
}

impl BladeDetector {
    pub fn new() -> Self {
        BladeDetector {
            nominal: [0.0; 2],
            started: false,
            bias_m: 0.0,
            bias_n: 0,
            stat: 0.0,
            window: Window::default(),
            gain_stat: [0.0; GAIN_BANK.len()],
            gain_window: Window::default(),
            alarm_on_gain: false,
            residual_m: 0.0,
            alarm: None,
            estimates: Estimates::default(),
            max_stat_fraction: 0.0,
            crossed_s: None,
            probe_boosted: false,
            low_wanted: false,
        }
    }

    /// The detector statistic as a fraction of its threshold: the larger of the magnitude
    /// CUSUM / h and the largest gain likelihood ratio / h_g (1 = alarm level).
    pub fn stat_fraction(&self, s: &Settings) -> f64 {
        (self.stat / s.threshold).max(self.gain_stat_max() / s.gain_threshold)
    }

    /// A statistic is at its threshold and no class is named yet (the isolation waits).
    pub fn isolating(&self, s: &Settings) -> bool {
        // A statistic of the bank at its threshold: `gain_stat_max() >= h_g` without the
        // maximum (the same answer for every value: h_g > 0, and a NaN counts in neither).
        self.alarm.is_none()
            && !self.low_wanted
            && (self.stat >= s.threshold || {
                let [g0, g1, g2] = self.gain_stat;
                let h = s.gain_threshold;
                g0 >= h || g1 >= h || g2 >= h
            })
    }

    /// The magnitude CUSUM statistic (units of σ_r).
    pub fn magnitude_stat(&self) -> f64 {
        self.stat
    }

    /// The largest likelihood-ratio CUSUM of the gain bank (nats).
    pub fn gain_stat_max(&self) -> f64 {
        // The fold `0.0.max(g₀).max(g₁).max(g₂)` written out (the iterator's form was not
        // unrolled).
        // The statistics are never NaN or −0 ([`pos`]): [`max_of`] is `f64::max` for them.
        let [g0, g1, g2] = self.gain_stat;
        max_of(max_of(max_of(0.0, g0), g1), g2)
    }

    /// The gain of the bank's largest statistic (1 when all are at zero).
    pub fn gain_winner(&self) -> f64 {
        let mut best = (0.0, 1.0);
        for (&st, &g) in self.gain_stat.iter().zip(GAIN_BANK.iter()) {
            if st > best.0 {
                best = (st, g);
            }
        }
        best.1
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
        self.update_scaled(s, v, step, time_s, r, 1.0 / (s.sigma_m * s.sigma_m), false)
    }

    /// [`Self::update`] with 1/σ_r² given (`inv_var`, the same value, taken once for the
    /// three blades by [`super::Detector::update`]), and `known_finite`: the reading is known
    /// to be finite (`BladeReading::all_finite_quick` of the three said so), so that its own
    /// `is_finite` (true then) is not evaluated.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(super) fn update_scaled(
        &mut self,
        s: &Settings,
        v: &ValveDesign,
        step: &SpoolStep,
        time_s: f64,
        r: &BladeReading,
        inv_var: f64,
        known_finite: bool,
    ) -> Option<Alarm> {
        // The excitation sets the next interval's probe from `isolating` after the update
        // (`Monitor::issue`); where the update ended with no statistic at its threshold, or
        // with the alarm latched, `isolating` is false without evaluating it.
        match self.update_inner(s, v, step, time_s, r, inv_var, known_finite) {
            Exit::NotIsolating => {
                self.probe_boosted = false;
                None
            }
            Exit::Done(out) => {
                self.probe_boosted = self.isolating(s);
                out
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_inner(
        &mut self,
        s: &Settings,
        v: &ValveDesign,
        step: &SpoolStep,
        time_s: f64,
        r: &BladeReading,
        inv_var: f64,
        known_finite: bool,
    ) -> Exit {
        if !known_finite && !r.is_finite() {
            return Exit::Done(None);
        }
        if !self.started {
            // The spool at rest where the LVDT says, as the healthy model would hold it.
            self.started = true;
            self.nominal = [v.k_u_m_per_v * r.u_end_v(), 0.0];
            self.window.m_last = r.x_vs_meas_m();
            self.gain_window.m_last = r.x_vs_meas_m();
            return Exit::Done(None);
        }
        let boosted = self.probe_boosted;
        let prev = self.nominal;
        self.nominal = step.apply(prev, r.u_start_v(), r.u_end_v(), v.x_vs_max_m);
        let m = r.x_vs_meas_m() - self.bias_m;
        let h = self.nominal[0];
        let res = m - h;
        self.residual_m = res;
        let pre_alarm = self.alarm.is_none();

        if self.bias_n < AUTO_ZERO_GATE_SAMPLES {
            // Start-up: the auto-zero is the mean of every residual so far, bounded by the
            // LVDT's bias bound (the truth lies inside it, so the bound only shrinks the
            // error); the statistics stay at zero until its variance σ_r²/n is small.
            self.bias_n += 1;
            let b = self.bias_m + res / f64::from(self.bias_n);
            self.bias_m = b.clamp(-s.bias_bound_m, s.bias_bound_m);
            self.window.n = 0;
            self.window.m_last = m;
            self.gain_window.n = 0;
            self.gain_window.m_last = m;
            self.low_wanted = false;
            return Exit::NotIsolating;
        }

        // Magnitude CUSUM: residuals beyond κσ.
        let z = res.abs() / s.sigma_m;
        let was_zero = self.stat == 0.0;
        // `.max(0.0)` ([`pos`]: the drift κ > 0 is validated, so the sum is never −0).
        self.stat = pos(self.stat + z - s.drift);

        // Gain bank: under H_g the spool is g·x̂ + (1 − g)·f (f the zero-voltage response from
        // the state where the statistics last left zero), so m − (g·x̂ + (1−g)·f) = res + d,
        // d = (1 − g)(x̂ − f), and the log-likelihood ratio of H_g against g = 1 is
        // (res² − (res + d)²) / (2σ²) = −d (res + d/2) / σ².
        let [g0, g1, g2] = self.gain_stat;
        let gain_was_zero = g0 == 0.0 && g1 == 0.0 && g2 == 0.0;
        let f = if gain_was_zero && pre_alarm {
            step.free([self.gain_window.m_last, prev[1]])[0]
        } else {
            step.free(self.gain_window.free)[0]
        };
        // The bank's three statistics written out (the zipped iterators were not unrolled).
        let h_f = h - f;
        let lr_step = |st: f64, g: f64| {
            let d = (1.0 - g) * h_f;
            // `.max(0.0)` ([`pos`]: st is +0 or positive, so st − … is never −0).
            pos(st - d * (res + 0.5 * d) * inv_var)
        };
        self.gain_stat = [
            lr_step(g0, GAIN_BANK[0]),
            lr_step(g1, GAIN_BANK[1]),
            lr_step(g2, GAIN_BANK[2]),
        ];
        let gain_max = self.gain_stat_max();
        if pre_alarm {
            // `.max(…).max(…)` ([`max_of`]: ratios of statistics ≥ +0 to thresholds > 0). A
            // statistic at +0 gives the ratio +0, which leaves the maximum (≥ +0) as it is: its
            // division is skipped (the statistics are +0 on most healthy calls).
            let mut fraction = self.max_stat_fraction;
            if self.stat > 0.0 {
                fraction = max_of(fraction, self.stat / s.threshold);
            }
            if gain_max > 0.0 {
                fraction = max_of(fraction, gain_max / s.gain_threshold);
            }
            self.max_stat_fraction = fraction;
        }
        let gain_zero = gain_max == 0.0;

        if pre_alarm {
            if self.stat == 0.0 {
                // Healthy sample: auto-zero of the LVDT, a running mean at first, then slow
                // (so a fault cannot hide in it). Conditioned only on the magnitude statistic,
                // which is symmetric in the residual, so the estimate stays unbiased.
                self.bias_n = (self.bias_n + 1).min(BIAS_MEAN_SAMPLES);
                // `.max(bias_gain)` ([`max_of`]: two positive gains).
                // 1/n, once saturated the constant 1/800 (the same quotient, without the
                // division).
                let inv_n = if self.bias_n == BIAS_MEAN_SAMPLES {
                    1.0 / BIAS_MEAN_SAMPLES as f64
                } else {
                    1.0 / f64::from(self.bias_n)
                };
                let k = max_of(inv_n, s.bias_gain);
                self.bias_m = (self.bias_m + k * res).clamp(-s.bias_bound_m, s.bias_bound_m);
                self.window.n = 0;
                self.window.m_last = m;
            } else if was_zero {
                self.window = Window::start(self.window.m_last, prev[1], time_s);
            }
            if gain_zero {
                self.gain_window.n = 0;
                self.gain_window.m_last = m;
            } else if gain_was_zero {
                self.gain_window = Window::start(self.gain_window.m_last, prev[1], time_s);
            }
            if self.stat > 0.0 {
                Self::accumulate(&mut self.window, s, v, step, m, h, r.u_end_v(), boosted);
            }
            if !gain_zero {
                Self::accumulate(
                    &mut self.gain_window,
                    s,
                    v,
                    step,
                    m,
                    h,
                    r.u_end_v(),
                    boosted,
                );
            }
        } else {
            let w = if self.alarm_on_gain {
                &mut self.gain_window
            } else {
                &mut self.window
            };
            Self::accumulate(w, s, v, step, m, h, r.u_end_v(), boosted);
        }
        if let Some(a) = self.alarm {
            self.estimate(v, a.class);
            return Exit::NotIsolating;
        }
        let mag_cross = self.stat >= s.threshold;
        let gain_cross = gain_max >= s.gain_threshold;
        if !mag_cross && !gain_cross {
            // Neither statistic at its threshold: the magnitude one below it, and every one of
            // the bank at most their maximum, below h_g (none is NaN, [`pos`]).
            self.low_wanted = false;
            return Exit::NotIsolating;
        }
        self.crossed_s.get_or_insert(time_s);
        // The window of the statistic that crossed; the magnitude one first (a seized spool
        // is told by its first samples, which the magnitude window starts at).
        let on_gain = !mag_cross;
        let w = if on_gain {
            &self.gain_window
        } else {
            &self.window
        };
        if s.excited && (w.s_gg - w.s_gg_lo) * GAIN_KNOWN * GAIN_KNOWN >= s.sigma_m * s.sigma_m {
            // The gain at the isolation amplitude is known: compare it at the base amplitude.
            self.low_wanted = true;
        }
        if w.n < s.min_samples {
            return Exit::Done(None);
        }
        let verdict = match Self::isolate(w, s, v) {
            Verdict::Wait if time_s - w.t_start_s > s.max_wait_s => {
                Verdict::Class(Self::best_guess(w, s))
            }
            other => other,
        };
        if let Verdict::Class(c) = verdict {
            let a = Alarm { time_s, class: c };
            self.alarm = Some(a);
            self.alarm_on_gain = on_gain;
            self.estimate(v, c);
            return Exit::Done(Some(a));
        }
        Exit::Done(None)
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn accumulate(
        w: &mut Window,
        s: &Settings,
        v: &ValveDesign,
        step: &SpoolStep,
        m: f64,
        h: f64,
        u_end: f64,
        boosted: bool,
    ) {
        w.free = step.free(w.free);
        let f = w.free[0];
        let (a, b) = (m - f, h - f);
        w.n += 1;
        w.s_mm += a * a;
        w.s_mg += a * b;
        w.s_gg += b * b;
        w.s_m += m;
        w.s_m2 += m * m;
        if !boosted {
            w.n_lo += 1;
            w.s_mg_lo += a * b;
            w.s_gg_lo += b * b;
        }
        if w.n <= 2 {
            // Friction only slows the spool: it stays between where it was and where the
            // healthy spool goes. A sample outside that envelope is a jump friction cannot make.
            let lo = w.x_prev.min(h).min(f);
            let hi = w.x_prev.max(h).max(f);
            let out = (lo - m).max(m - hi).max(0.0);
            w.jump_m = w.jump_m.max(out);
        }
        // `.max`/`.min` ([`max_of`], [`min_of`]): the extremes start at +0 and the voltage sent
        // is finite (a reading is checked) and never −0 (k_p·(x_p − x_p,C + I/T_i) is −0 only
        // if the difference x_p − x_p,C is, which a difference never is); drives are `abs`.
        w.u_hi_v = max_of(w.u_hi_v, u_end);
        w.u_lo_v = min_of(w.u_lo_v, u_end);
        let drive = (v.k_u_m_per_v * u_end - m).abs();
        w.drive_max_m = max_of(w.drive_max_m, drive);
        // A sample counts as stuck when the spool stood still into it and out of it.
        let still = (m - w.m_last).abs() <= 2.0 * std::f64::consts::SQRT_2 * s.sigma_m;
        if still && w.drive_pending_m >= 0.0 {
            w.drive_stuck_m = max_of(w.drive_stuck_m, w.drive_pending_m);
        }
        w.drive_pending_m = if still { drive } else { -1.0 };
        w.m_last = m;
    }

    fn fit_tolerance(w: &Window, s: &Settings) -> f64 {
        let n = f64::from(w.n);
        s.sigma_m * s.sigma_m * (n + 4.0 * (2.0 * n).sqrt() + 4.0)
    }

    fn const_fit(w: &Window) -> (f64, f64) {
        let n = f64::from(w.n);
        let c = w.s_m / n;
        ((w.s_m2 - w.s_m * c).max(0.0), c)
    }

    fn gain_fit(w: &Window) -> (f64, f64, f64) {
        if w.s_gg <= 0.0 {
            return (w.s_mm, 1.0, f64::INFINITY);
        }
        let g = w.s_mg / w.s_gg;
        ((w.s_mm - w.s_mg * g).max(0.0), g, 1.0 / w.s_gg.sqrt())
    }

    fn isolate(w: &Window, s: &Settings, v: &ValveDesign) -> Verdict {
        let tol = Self::fit_tolerance(w, s);
        let (sse_c, c) = Self::const_fit(w);
        let (sse_g, g, sg_per_sigma) = Self::gain_fit(w);
        let sigma_g = s.sigma_m * sg_per_sigma;
        let const_ok = sse_c <= tol;
        let gain_ok = sse_g <= tol;
        let w2 = v.omega_vs_radps * v.omega_vs_radps;
        let n = f64::from(w.n);
        // With the excitation on, the isolation amplitude puts the full voltage on the valve
        // in both directions: a spool that stayed at ĉ over the window (the constant or the
        // zero-gain model fits) withstood the drive ω²|k_u u − ĉ| at the window's extreme
        // voltages, judged on the window mean ĉ (σ_r/√n) rather than on one noisy sample.
        // At the centre that drive is ω² k_u u_max, the largest friction counted as VEF, which
        // any VEF (F_C below it) cannot hold; 3σ of ĉ is allowed for the noise.
        let full_drive_withstood = s.excited && {
            let k = v.k_u_m_per_v;
            let d = (k * w.u_hi_v - c).abs().max((k * w.u_lo_v - c).abs());
            w2 * d >= s.friction_max_mps2 - 3.0 * w2 * s.sigma_m / n.sqrt()
        };
        let friction_cannot_hold = w2 * w.drive_stuck_m > s.friction_max_mps2
            || (full_drive_withstood
                && (const_ok || (gain_ok && g + 2.0 * sigma_g < s.vwv_min_ratio)));
        // VWV with a small ratio and VCS differ only in g: report VCS once g is clearly (2σ_g)
        // below the smallest ratio counted as VWV, VWV only once g is clearly above zero, and
        // wait while both are plausible (one rule for both sides: a weak valve whose g is
        // 2–3σ_g above zero is not VCS).
        let vcs_plausible = g - 2.0 * sigma_g <= 0.0;
        let vwv_plausible = g + 2.0 * sigma_g >= s.vwv_min_ratio;
        let centred = c.abs() <= 3.0 * s.sigma_m;
        if gain_ok && vcs_plausible && vwv_plausible {
            return Verdict::Wait;
        }
        // VCS: the spool follows the zero-voltage response (g ≈ 0) to the centre.
        if gain_ok && !vwv_plausible {
            // Also a spool stuck at (or returned to) the centre by friction, unless it came
            // there from an open position or withstood more drive than friction can hold: not
            // yet separable.
            let came_from_centre = w.x_prev.abs() <= 4.0 * s.sigma_m;
            if came_from_centre && !friction_cannot_hold {
                return Verdict::Wait;
            }
            return Verdict::Class(FaultClassBits::VCS);
        }
        let tight = s.sigma_m * s.sigma_m * (n + 2.0 * (2.0 * n).sqrt());
        // With the excitation on, a weak valve is linear: the gain fitted on the samples at the
        // base amplitude and on those at the isolation amplitude must agree (3σ). Friction is
        // not: it holds the spool against the small probe and lets it move under the large
        // one, so the gain grows with the amplitude — VEF.
        let (linear, nonlinear) = if s.excited {
            let s_gg_hi = w.s_gg - w.s_gg_lo;
            if w.n_lo >= LINEARITY_MIN_SAMPLES && w.s_gg_lo > 0.0 && s_gg_hi > 0.0 {
                let g_lo = w.s_mg_lo / w.s_gg_lo;
                let g_hi = (w.s_mg - w.s_mg_lo) / s_gg_hi;
                let sd = s.sigma_m * (1.0 / w.s_gg_lo + 1.0 / s_gg_hi).sqrt();
                let differ = (g_hi - g_lo).abs() > 3.0 * sd;
                (!differ, differ)
            } else {
                (false, false)
            }
        } else {
            (true, false)
        };
        let vwv_fit =
            sse_g <= tight && w.n >= 2 * s.min_samples && (g - 1.0).abs() > 5.0 * sigma_g && linear;
        if const_ok && gain_ok {
            // Both fit: a spool asked for less than the noise. The log-likelihood ratio of the
            // gain model against the constant one decides, once it is beyond ±MODEL_LR_NATS.
            let lr = (sse_c - sse_g) / (2.0 * s.sigma_m * s.sigma_m);
            if lr > MODEL_LR_NATS && !vcs_plausible && vwv_fit {
                return Verdict::Class(FaultClassBits::VWV);
            }
            if lr > -MODEL_LR_NATS {
                return Verdict::Wait;
            }
            // The constant spool is clearly better: stuck (below).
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
        if vwv_fit {
            return Verdict::Class(FaultClassBits::VWV);
        }
        if nonlinear && !friction_cannot_hold {
            return Verdict::Class(FaultClassBits::VEF);
        }
        if gain_ok && !vcs_plausible {
            // A scaled copy of the healthy spool fits within the loose bound, clearly above
            // g = 0: a weak valve whose residuals are not yet white enough, or friction not
            // yet seen to stick. More samples separate them.
            return Verdict::Wait;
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

    fn best_guess(w: &Window, s: &Settings) -> FaultClassBits {
        let (sse_c, c) = Self::const_fit(w);
        let (sse_g, _, _) = Self::gain_fit(w);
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
        let w = if self.alarm_on_gain {
            &self.gain_window
        } else {
            &self.window
        };
        let mut e = Estimates::default();
        if class == FaultClassBits::VSL {
            e.spool_m = Self::const_fit(w).1;
        } else if class == FaultClassBits::VWV {
            e.k_u_m_per_v = Self::gain_fit(w).1 * v.k_u_m_per_v;
        } else if class == FaultClassBits::VEF {
            e.friction_mps2 = w2 * w.drive_stuck_m;
        }
        self.estimates = e;
    }
}

impl Default for BladeDetector {
    fn default() -> Self {
        Self::new()
    }
}
