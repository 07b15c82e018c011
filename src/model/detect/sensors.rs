//! The physical sensors of each pitch system, and the [`Monitor`] that feeds the detector.
//!
//! This is the one part of `detect` that reads the actuator's true state, as a real LVDT,
//! pressure transducer and pitch encoder do. Each reading = truth + bias + noise: the bias is
//! drawn once per sensor, uniformly within ±bias; the noise is white Gaussian with the given
//! standard deviation, per call. Defaults are typical data-sheet figures (docs/design/detector.md):
//! LVDT 1 % of the ±20 mm stroke (0.2 mm), pressure transducer 0.5 bar, pitch encoder 0.05°.
//! Draws come from a seeded generator (SplitMix64 + Box–Muller, its ln and sincos from
//! `detect::draw`): the same seed gives the same readings. The readings go only to the detector; the controller keeps the actuator's angle.

use serde::{Deserialize, Serialize};

use super::{BladeReading, Detector, DetectorConfig, Excitation, ValveDesign};
use crate::model::actuator::params::{AngleAnchor, Linkage};
use crate::model::actuator::{BladeState, HydraulicParams, HydraulicPlant, PiError};
use crate::util::error::ConfigError;

/// `detector.sensors`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Add noise and bias (false: ideal sensors).
    pub noise: bool,
    /// LVDT noise standard deviation and bias bound (m).
    pub spool_noise_m: f64,
    pub spool_bias_m: f64,
    /// Pressure transducers (bar).
    pub pressure_noise_bar: f64,
    pub pressure_bias_bar: f64,
    /// Pitch encoder (deg).
    pub pitch_noise_deg: f64,
    pub pitch_bias_deg: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            noise: true,
            spool_noise_m: 2.0e-4,
            spool_bias_m: 2.0e-4,
            pressure_noise_bar: 0.5,
            pressure_bias_bar: 0.5,
            pitch_noise_deg: 0.05,
            pitch_bias_deg: 0.05,
        }
    }
}

impl SensorConfig {
    pub fn check(&self) -> Result<(), ConfigError> {
        for (k, v) in [
            ("spool_noise_m", self.spool_noise_m),
            ("spool_bias_m", self.spool_bias_m),
            ("pressure_noise_bar", self.pressure_noise_bar),
            ("pressure_bias_bar", self.pressure_bias_bar),
            ("pitch_noise_deg", self.pitch_noise_deg),
            ("pitch_bias_deg", self.pitch_bias_deg),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(ConfigError::new(
                    format!("detector.sensors.{k}"),
                    v,
                    "must be finite and >= 0",
                ));
            }
        }
        Ok(())
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014) with Box–Muller normals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Rng {
    state: u64,
    spare: Option<f64>,
}

impl Rng {
    fn new(seed: u64) -> Self {
        Rng {
            state: seed ^ 0x6a09_e667_f3bc_c909,
            spare: None,
        }
    }
    /// SplitMix64's step of the state.
    const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(Self::GAMMA);
        Self::mix(self.state)
    }
    #[inline(always)]
    fn mix(mut z: u64) -> u64 {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    #[inline(always)]
    fn to_uniform(x: u64) -> f64 {
        // × 2⁻⁵³ is the division by 2⁵³ exactly.
        (((x >> 11) as i64) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        Self::to_uniform(self.next_u64())
    }
    /// The uniform that the `k`-th [`Rng::uniform`] (from 0) after the state `state0` gives:
    /// the state then is state0 + (k + 1)·γ (wrapping), whatever was drawn in between.
    #[inline(always)]
    fn uniform_at(state0: u64, k: u64) -> f64 {
        Self::to_uniform(Self::mix(
            state0.wrapping_add((k + 1).wrapping_mul(Self::GAMMA)),
        ))
    }
    fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (a, b) = self.pair(super::draw::tables());
        self.spare = Some(b);
        a
    }
    /// The two normals of one Box–Muller pair: the one [`Rng::normal`] returns, then its spare.
    #[inline(always)]
    fn pair(&mut self, t: &super::draw::Tables) -> (f64, f64) {
        let r = (-2.0 * t.ln(self.uniform())).sqrt();
        let (sin, cos) = t.sin_cos(std::f64::consts::TAU * self.uniform());
        (r * cos, r * sin)
    }
}

/// Noise σ and bias of one sensor channel.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
struct Channel {
    sigma: f64,
    bias: f64,
}

/// Whether every channel of the three blades is noisy, found at the first
/// [`Sensors::measure_all`]: a function of the channels, which do not change after
/// [`Sensors::new`]. A cache: not part of the checkpoint (a restored instance finds it again)
/// or of the equality.
#[derive(Clone, Copy, Debug, Default)]
struct AllNoisy(Option<bool>);

impl PartialEq for AllNoisy {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The four sensors of the three blades.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    rng: Rng,
    /// Per blade: pitch, spool, p_A, p_B.
    ch: [[Channel; 4]; 3],
    #[serde(skip)]
    all_noisy: AllNoisy,
    /// Whether the pressure channels' σ and |bias| are all ≤ [`MODERATE`] (found with
    /// `all_noisy`, a cache as it is).
    #[serde(skip)]
    pressures_moderate: AllNoisy,
}

/// A bound on the magnitudes for which truth + bias + σ·z is finite for every normal z of the
/// draws (|z| ≤ √(−2 ln 2⁻⁵⁴) < 9): 1e300 + 1e300 + 9·1e300 < f64::MAX.
const MODERATE: f64 = 1e300;

impl Sensors {
    pub fn new(cfg: &SensorConfig, seed: u64) -> Self {
        super::draw::init();
        let mut rng = Rng::new(seed);
        let mut ch = [[Channel::default(); 4]; 3];
        if cfg.noise {
            let spec = [
                (
                    cfg.pitch_noise_deg.to_radians(),
                    cfg.pitch_bias_deg.to_radians(),
                ),
                (cfg.spool_noise_m, cfg.spool_bias_m),
                (cfg.pressure_noise_bar * 1e5, cfg.pressure_bias_bar * 1e5),
                (cfg.pressure_noise_bar * 1e5, cfg.pressure_bias_bar * 1e5),
            ];
            for blade in ch.iter_mut() {
                for (c, (sigma, bias)) in blade.iter_mut().zip(spec) {
                    c.sigma = sigma;
                    c.bias = bias * (2.0 * rng.uniform() - 1.0);
                }
            }
        }
        Sensors {
            rng,
            ch,
            all_noisy: AllNoisy::default(),
            pressures_moderate: AllNoisy::default(),
        }
    }

    /// Every channel of the three blades noisy (a function of the channels, found once).
    #[inline(always)]
    fn all_noisy(&mut self) -> bool {
        match self.all_noisy.0 {
            Some(a) => a,
            None => {
                let a = self
                    .ch
                    .iter()
                    .flatten()
                    .all(|c| c.sigma != 0.0 || c.bias != 0.0);
                self.all_noisy.0 = Some(a);
                a
            }
        }
    }

    /// The pressure channels' σ and |bias| all ≤ [`MODERATE`] (found once).
    #[inline(always)]
    fn pressures_moderate(&mut self) -> bool {
        match self.pressures_moderate.0 {
            Some(a) => a,
            None => {
                let a = self.ch.iter().all(|b| {
                    b[2..]
                        .iter()
                        .all(|c| c.sigma <= MODERATE && c.bias.abs() <= MODERATE)
                });
                self.pressures_moderate.0 = Some(a);
                a
            }
        }
    }

    /// [`Sensors::measure_all`]'s pitch and spool readings (`[β, x_vs]` per blade), bit for
    /// bit, with its pressure readings left to [`Sensors::pressures`]: the generator steps over
    /// all twelve uniforms, but only the three pairs of the pitch and spool channels are
    /// drawn. Returns the generator's state before the call's uniforms, which
    /// [`Sensors::pressures`] takes. None (and nothing drawn) unless every channel is noisy,
    /// no spare is pending, and the pressures' truths, σ and biases are within `MODERATE` (1e300),
    /// so that the pressure readings left out are finite (the detector tests every reading
    /// for it; the caller passes the truths in their place, finite too).
    #[inline(always)]
    pub fn measure_pitch_spool(&mut self, truth: &[[f64; 4]; 3]) -> Option<(u64, [[f64; 2]; 3])> {
        let ok = |p: f64| p.abs() <= MODERATE;
        let pressures_ok = ok(truth[0][2])
            & ok(truth[0][3])
            & ok(truth[1][2])
            & ok(truth[1][3])
            & ok(truth[2][2])
            & ok(truth[2][3]);
        if self.rng.spare.is_some() || !pressures_ok || !self.all_noisy() {
            return None;
        }
        if !self.pressures_moderate() {
            return None;
        }
        let s0 = self.rng.state;
        let u = |k: u64| Rng::uniform_at(s0, k);
        // Blade b's pitch and spool normals are pair 2b of the call: uniforms 4b (ln) and
        // 4b + 1 (angle), r·cos and r·sin (`box_muller_6`'s order).
        let t = super::draw::tables();
        let (cos01, sin01) = t.box_muller_2([u(0), u(4)], [u(1), u(5)]);
        let (cos2, sin2) = t.box_muller(u(8), u(9));
        self.rng.state = s0.wrapping_add(12u64.wrapping_mul(Rng::GAMMA));
        let z = [[cos01[0], sin01[0]], [cos01[1], sin01[1]], [cos2, sin2]];
        let read = |b: usize, i: usize| {
            let c = self.ch[b][i];
            truth[b][i] + c.bias + c.sigma * z[b][i]
        };
        Some((
            s0,
            [
                [read(0, 0), read(0, 1)],
                [read(1, 0), read(1, 1)],
                [read(2, 0), read(2, 1)],
            ],
        ))
    }

    /// The pressure readings (`[p_A, p_B]` per blade) that [`Sensors::measure_all`] would
    /// have given where [`Sensors::measure_pitch_spool`] returned `state0`, for the truths
    /// `truth_pa` (pair 2b + 1 of that call: uniforms 4b + 2 and 4b + 3).
    pub fn pressures(&self, state0: u64, truth_pa: [[f64; 2]; 3]) -> [[f64; 2]; 3] {
        let t = super::draw::tables();
        std::array::from_fn(|b| {
            let k = 4 * b as u64 + 2;
            let (z2, z3) = t.box_muller(Rng::uniform_at(state0, k), Rng::uniform_at(state0, k + 1));
            let (a, c) = (self.ch[b][2], self.ch[b][3]);
            [
                truth_pa[b][0] + a.bias + a.sigma * z2,
                truth_pa[b][1] + c.bias + c.sigma * z3,
            ]
        })
    }

    fn read(&mut self, b: usize, i: usize, truth: f64) -> f64 {
        let c = self.ch[b][i];
        if c.sigma == 0.0 && c.bias == 0.0 {
            return truth;
        }
        truth + c.bias + c.sigma * self.rng.normal()
    }

    /// (β, x_vs, p_A, p_B) of the three blades (`truth[b]`) as their sensors read them:
    /// [`Sensors::measure`] of blades 0, 1, 2 in turn, bit for bit. With every channel noisy
    /// and no spare, the twelve normals are six Box–Muller pairs of the same uniforms in the
    /// same order, computed two at a time (`detect::draw`'s `box_muller_6`; test
    /// `paired_draws_are_the_sequential_draws`).
    #[inline(always)]
    pub fn measure_all(&mut self, truth: &[[f64; 4]; 3]) -> [[f64; 4]; 3] {
        let all_noisy = self.all_noisy();
        if self.rng.spare.is_none() && all_noisy {
            let mut u = [0.0; 12];
            for x in u.iter_mut() {
                *x = self.rng.uniform();
            }
            let z = super::draw::tables().box_muller_6(&u);
            let mut out = [[0.0; 4]; 3];
            for b in 0..3 {
                for i in 0..4 {
                    let c = self.ch[b][i];
                    out[b][i] = truth[b][i] + c.bias + c.sigma * z[4 * b + i];
                }
            }
            return out;
        }
        std::array::from_fn(|b| {
            let t = truth[b];
            self.measure(b, t[0], t[1], t[2], t[3])
        })
    }

    /// (β, x_vs, p_A, p_B) as the sensors of blade `b` read them.
    pub fn measure(
        &mut self,
        b: usize,
        beta_rad: f64,
        x_vs_m: f64,
        p_a_pa: f64,
        p_b_pa: f64,
    ) -> [f64; 4] {
        let ch = self.ch[b];
        if self.rng.spare.is_none() && ch.iter().all(|c| c.sigma != 0.0 || c.bias != 0.0) {
            // Four noisy channels and no spare: the draws of `read` in its order are the two
            // pairs' normals in theirs (the same values, without the spare's round trip).
            let t = super::draw::tables();
            let (z0, z1) = self.rng.pair(t);
            let (z2, z3) = self.rng.pair(t);
            return [
                beta_rad + ch[0].bias + ch[0].sigma * z0,
                x_vs_m + ch[1].bias + ch[1].sigma * z1,
                p_a_pa + ch[2].bias + ch[2].sigma * z2,
                p_b_pa + ch[3].bias + ch[3].sigma * z3,
            ];
        }
        [
            self.read(b, 0, beta_rad),
            self.read(b, 1, x_vs_m),
            self.read(b, 2, p_a_pa),
            self.read(b, 3, p_b_pa),
        ]
    }
}

/// The valve voltage the pitch controller sends (V): the PI of eq 11 on the actuator's angle
/// and integrator, with the blade's fault-tolerant trim (`PiTrim`, neutral unless a reaction
/// set it), saturated. This is the controller's own output, not a fault-side value: under VCS
/// the solenoid gets 0 V, but the controller still sends this.
pub fn sent_voltage(p: &HydraulicParams, s: &BladeState, beta_cmd_rad: f64) -> f64 {
    let e = p.pi_error_of(s.beta_rad, beta_cmd_rad);
    voltage_of_error(p, s, e)
}

#[inline(always)]
fn voltage_of_error(p: &HydraulicParams, s: &BladeState, e: f64) -> f64 {
    let u = s
        .trim
        .apply(p, p.pi.kp * (e + s.pi_integral / p.pi.ti_s), s.x_vs_m);
    // `f64::clamp(-u_max, u_max)`'s two comparisons (NaN passes, as there), without its
    // check that the bounds are ordered (u_max > 0 is validated with the configuration).
    let (lo, hi) = (-p.u_max_v, p.u_max_v);
    let u = if u < lo { lo } else { u };
    if u > hi {
        hi
    } else {
        u
    }
}

/// [`sent_voltage`] with the piston positions x_p(β) from [`PistonAnchors`]: by angle addition
/// from an anchor near the blade's angle instead of a libm `cos` each, and each computed once
/// although every call needs x_p of the blade's angle twice (at the observation and at the new
/// command) and x_p of each command twice (when it is issued and at the end of its interval).
/// The voltage agrees with [`sent_voltage`]'s to a few ulp of x_p times k_p (test
/// `anchored_sent_voltage_is_sent_voltage_to_rounding`).
/// `linkage` is `Linkage::new(p)` (its products of the lengths, taken once per call).
#[inline(always)]
pub(super) fn sent_voltage_anchored(
    p: &HydraulicParams,
    linkage: &Linkage,
    s: &BladeState,
    beta_cmd_rad: f64,
    anchors: &mut PistonAnchors,
    blade: usize,
) -> f64 {
    let e = match p.pi.error {
        PiError::PistonM => {
            anchors.x_p_of_angle_m(p, linkage, blade, s.beta_rad)
                - anchors.x_p_of_command_m(p, linkage, blade, beta_cmd_rad)
        }
        PiError::PitchRad => p.pi_error_of(s.beta_rad, beta_cmd_rad),
    };
    voltage_of_error(p, s, e)
}

/// Per blade, an [`AngleAnchor`] (sin and cos of α_0 − β at a recent angle of the blade),
/// from which x_p of the blade's angle and of its command follow by the angle-addition
/// formulas ([`AngleAnchor::sin_cos`]), a few ulp from
/// [`crate::model::actuator::params::PlantParams::x_p_m`]'s libm `cos`; and the last angle's and the
/// last command's x_p, keyed on their bits. A new anchor is set (one libm `sincos`) at an
/// angle asked for more than half the anchor's span from the last one. A pure cache: it is not part of the checkpoint (a
/// restored monitor starts without it and computes the same values to rounding) and not of
/// the monitor's equality.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PistonAnchors {
    /// (anchor angle β_a, its anchor) per blade.
    anchors: [Option<(f64, AngleAnchor)>; 3],
    /// (angle bits, x_p) of the blade's last angle and of its last command.
    angle: [Option<(u64, f64)>; 3],
    command: [Option<(u64, f64)>; 3],
}

impl PistonAnchors {
    #[inline(always)]
    fn x_p_of_angle_m(
        &mut self,
        p: &HydraulicParams,
        lk: &Linkage,
        blade: usize,
        beta_rad: f64,
    ) -> f64 {
        self.x_p_keyed_m(p, lk, blade, beta_rad, false)
    }

    #[inline(always)]
    fn x_p_of_command_m(
        &mut self,
        p: &HydraulicParams,
        lk: &Linkage,
        blade: usize,
        beta_rad: f64,
    ) -> f64 {
        self.x_p_keyed_m(p, lk, blade, beta_rad, true)
    }

    /// x_p of the angle from the angle's or the command's slot, computed on a miss.
    #[inline(always)]
    fn x_p_keyed_m(
        &mut self,
        p: &HydraulicParams,
        lk: &Linkage,
        blade: usize,
        beta_rad: f64,
        cmd: bool,
    ) -> f64 {
        let key = beta_rad.to_bits();
        let slot = if cmd {
            self.command[blade]
        } else {
            self.angle[blade]
        };
        if let Some((k, x)) = slot {
            if k == key {
                return x;
            }
        }
        let x = self.x_p_m(p, lk, blade, beta_rad);
        let slot = if cmd {
            &mut self.command[blade]
        } else {
            &mut self.angle[blade]
        };
        *slot = Some((key, x));
        x
    }

    /// x_p(β) from the blade's anchor: `Linkage::x_p_and_slope_near_m`'s x_p, the operations
    /// of `(l·l + r·r − 2·l·r·cos θ).sqrt() − L/2` in their order (the slope, unused, is
    /// not computed once inlined).
    #[inline]
    fn x_p_m(&mut self, p: &HydraulicParams, lk: &Linkage, blade: usize, beta_rad: f64) -> f64 {
        let anchor = match self.anchors[blade] {
            Some((beta_a, a)) if (beta_rad - beta_a).abs() <= 0.5 * AngleAnchor::SPAN_RAD => a,
            _ => {
                let a = AngleAnchor::new(p, beta_rad);
                self.anchors[blade] = Some((beta_rad, a));
                a
            }
        };
        lk.x_p_and_slope_near_m(beta_rad, &anchor).0
    }
}

impl PartialEq for PistonAnchors {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The valve design data the detector may know.
pub fn valve_design(p: &HydraulicParams) -> ValveDesign {
    ValveDesign {
        omega_vs_radps: p.omega_vs_radps,
        zeta_vs: p.zeta_vs,
        k_u_m_per_v: p.k_u_m_per_v,
        x_vs_max_m: p.x_vs_max_m,
        u_max_v: p.u_max_v,
    }
}

/// Sensors and detector of one turbine, fed from a [`HydraulicPlant`] at each call: the glue
/// the session (and the tests) use. Call [`Monitor::observe`] after the plant has reached t_k
/// under the command held over the interval, then [`Monitor::command_issued`] with the new
/// command.
///
/// The detector uses no pressure reading but for its test that every reading is finite, so
/// the pressure transducers' readings of the last observation are drawn only when asked for
/// ([`Monitor::last_readings`], the checkpoint, the equality): until then `last_readings`
/// holds the true pressures (finite, as the readings are) and `pending_pressures` the
/// generator's state they are drawn from. Serialised and compared as the readings themselves
/// (`MonitorRepr`, the former derived form).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(into = "MonitorRepr", from = "MonitorRepr")]
pub struct Monitor {
    pub sensors: Sensors,
    pub detector: Detector,
    last_time_s: f64,
    /// Voltage sent at the start of the current interval (after the last command).
    u_start_v: [f64; 3],
    /// The last readings, with the true pressures in place of the readings while
    /// `pending_pressures` is set.
    last_readings: [BladeReading; 3],
    /// The probe generator (`detector.excitation`; None: off).
    pub excitation: Option<Excitation>,
    piston_anchors: PistonAnchors,
    /// The generator's state from which the pressure readings of `last_readings` are drawn
    /// ([`Sensors::pressures`]); None: `last_readings` holds them.
    pending_pressures: Option<u64>,
}

/// [`Monitor`]'s serialised form (its fields as they were derived before the pressure
/// readings were drawn on demand): the same checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename = "Monitor")]
struct MonitorRepr {
    sensors: Sensors,
    detector: Detector,
    last_time_s: f64,
    u_start_v: [f64; 3],
    last_readings: [BladeReading; 3],
    #[serde(default)]
    excitation: Option<Excitation>,
}

impl From<Monitor> for MonitorRepr {
    fn from(m: Monitor) -> Self {
        let last_readings = m.last_readings();
        MonitorRepr {
            sensors: m.sensors,
            detector: m.detector,
            last_time_s: m.last_time_s,
            u_start_v: m.u_start_v,
            last_readings,
            excitation: m.excitation,
        }
    }
}

impl From<MonitorRepr> for Monitor {
    fn from(r: MonitorRepr) -> Self {
        Monitor {
            sensors: r.sensors,
            detector: r.detector,
            last_time_s: r.last_time_s,
            u_start_v: r.u_start_v,
            last_readings: r.last_readings,
            excitation: r.excitation,
            piston_anchors: PistonAnchors::default(),
            pending_pressures: None,
        }
    }
}

impl PartialEq for Monitor {
    /// The derived equality of the fields, with the readings as drawn (the anchors are a
    /// cache and always equal).
    fn eq(&self, o: &Self) -> bool {
        self.sensors == o.sensors
            && self.detector == o.detector
            && self.last_time_s == o.last_time_s
            && self.u_start_v == o.u_start_v
            && self.last_readings() == o.last_readings()
            && self.excitation == o.excitation
    }
}

impl Monitor {
    pub fn new(
        cfg: &DetectorConfig,
        p: &HydraulicParams,
        plant: &HydraulicPlant,
        command_rad: [f64; 3],
    ) -> Self {
        let mut m = Monitor {
            sensors: Sensors::new(&cfg.sensors, cfg.seed),
            detector: Detector::new(cfg, valve_design(p), 0.0125),
            last_time_s: plant.time_s,
            u_start_v: [0.0; 3],
            last_readings: [BladeReading::default(); 3],
            excitation: Excitation::new(&cfg.excitation),
            piston_anchors: PistonAnchors::default(),
            pending_pressures: None,
        };
        m.command_issued(plant, command_rad);
        m
    }

    /// The controller has issued `command_rad` at the plant's current time: with the
    /// excitation on, set each blade's probe for the coming interval in its PI trim first
    /// (so that the voltage sent, and read, contains it); then [`Monitor::command_issued`].
    pub fn issue(&mut self, plant: &mut HydraulicPlant, command_rad: [f64; 3]) {
        if let Some(ex) = self.excitation.as_mut() {
            let d = &self.detector;
            let isolating = [0, 1, 2].map(|b| d.blades[b].isolating(&d.settings));
            for (blade, p) in plant.bank.blades.iter_mut().zip(ex.next(isolating)) {
                blade.trim.probe_v = p;
            }
        }
        self.command_issued(plant, command_rad);
    }

    /// The plant has reached its time under `held_cmd_rad`: read the sensors, run the detector.
    pub fn observe(
        &mut self,
        plant: &HydraulicPlant,
        held_cmd_rad: [f64; 3],
    ) -> [Option<super::Alarm>; 3] {
        let p = &plant.params;
        let blades = &plant.bank.blades;
        let truth = [0, 1, 2].map(|b| {
            let s = &blades[b];
            [s.beta_rad, s.x_vs_m, s.p_a_pa, s.p_b_pa]
        });
        let meas = match self.sensors.measure_pitch_spool(&truth) {
            Some((state0, m)) => {
                // The pressure readings drawn when asked for; their truths in their place.
                self.pending_pressures = Some(state0);
                let t = |b: usize| [m[b][0], m[b][1], truth[b][2], truth[b][3]];
                [t(0), t(1), t(2)]
            }
            None => {
                self.pending_pressures = None;
                self.sensors.measure_all(&truth)
            }
        };
        let lk = Linkage::new(p);
        for (b, rb) in self.last_readings.iter_mut().enumerate() {
            let s = &blades[b];
            let anchors = &mut self.piston_anchors;
            let u_end = sent_voltage_anchored(p, &lk, s, held_cmd_rad[b], anchors, b);
            let [beta, x, pa, pb] = meas[b];
            *rb = BladeReading::new(held_cmd_rad[b], self.u_start_v[b], u_end, beta, x, pa, pb);
        }
        let dt = plant.time_s - self.last_time_s;
        self.last_time_s = plant.time_s;
        if dt <= 0.0 {
            return [None; 3];
        }
        self.detector.update(plant.time_s, dt, &self.last_readings)
    }

    /// Whether the pressure readings of the last observation are still to be drawn.
    #[cfg(test)]
    pub(super) fn pressures_pending(&self) -> bool {
        self.pending_pressures.is_some()
    }

    /// The readings of the last observation, the pressure transducers' drawn now if they
    /// were left (the same values as drawn with the others).
    pub fn last_readings(&self) -> [BladeReading; 3] {
        let r = &self.last_readings;
        match self.pending_pressures {
            None => *r,
            Some(state0) => {
                let truth = [0, 1, 2].map(|b| [r[b].p_a_meas_pa(), r[b].p_b_meas_pa()]);
                let p = self.sensors.pressures(state0, truth);
                [0, 1, 2].map(|b| {
                    let q = &r[b];
                    BladeReading::new(
                        q.beta_cmd_rad(),
                        q.u_start_v(),
                        q.u_end_v(),
                        q.beta_meas_rad(),
                        q.x_vs_meas_m(),
                        p[b][0],
                        p[b][1],
                    )
                })
            }
        }
    }

    /// The controller has issued `command_rad` at the plant's current time.
    #[inline(always)]
    pub fn command_issued(&mut self, plant: &HydraulicPlant, command_rad: [f64; 3]) {
        let p = &plant.params;
        let lk = Linkage::new(p);
        for (b, &c) in command_rad.iter().enumerate() {
            let s = &plant.bank.blades[b];
            self.u_start_v[b] = sent_voltage_anchored(p, &lk, s, c, &mut self.piston_anchors, b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `measure`'s path for four noisy channels gives the generic path's readings bit for bit,
    /// and the two stay in step through a blade with an ideal channel (where the spare carries
    /// over to the next blade).
    #[test]
    fn paired_draws_are_the_sequential_draws() {
        let ideal_pitch = SensorConfig {
            pitch_noise_deg: 0.0,
            pitch_bias_deg: 0.0,
            ..SensorConfig::default()
        };
        for cfg in [SensorConfig::default(), ideal_pitch] {
            let mut fast = Sensors::new(&cfg, 7);
            // The ideal pitch channel on blade 2 only: an odd number of draws there.
            if cfg.pitch_noise_deg == 0.0 {
                let d = SensorConfig::default();
                for b in [0, 2] {
                    fast.ch[b][0] = Channel {
                        sigma: d.pitch_noise_deg.to_radians(),
                        bias: 1e-4,
                    };
                }
            }
            let mut slow = fast.clone();
            let mut fast_paths = 0;
            for k in 0..2000 {
                for b in 0..3 {
                    let t = [0.1 + 1e-3 * k as f64, 1e-3, 1.2e7, 3.4e6];
                    fast_paths += usize::from(fast.rng.spare.is_none());
                    let a = fast.measure(b, t[0], t[1], t[2], t[3]);
                    let s = [0, 1, 2, 3].map(|i| slow.read(b, i, t[i]));
                    assert_eq!(
                        a.map(f64::to_bits),
                        s.map(f64::to_bits),
                        "call {k}, blade {b}"
                    );
                }
            }
            assert!(fast_paths > 1000);
        }
    }

    /// `measure_pitch_spool` and then `pressures` give `measure_all`'s readings bit for bit and
    /// leave the generator where it does; it declines (drawing nothing) with a spare pending,
    /// an ideal channel, or a pressure truth beyond `MODERATE` or not finite.
    #[test]
    fn pitch_spool_then_pressures_is_measure_all() {
        let mut lazy = Sensors::new(&SensorConfig::default(), 13);
        let mut eager = lazy.clone();
        for k in 0..20_000 {
            let truth = [0, 1, 2].map(|b| {
                let x = k as f64 * 1e-3 + b as f64;
                [0.1 + x.sin(), 1e-3 * x.cos(), 1.2e7 + x, 3.4e6 - x]
            });
            let e = eager.measure_all(&truth);
            let (s0, m) = lazy
                .measure_pitch_spool(&truth)
                .expect("every channel noisy");
            let p = lazy.pressures(s0, truth.map(|t| [t[2], t[3]]));
            for b in 0..3 {
                assert_eq!(
                    [m[b][0], m[b][1], p[b][0], p[b][1]].map(f64::to_bits),
                    e[b].map(f64::to_bits),
                    "call {k}, blade {b}"
                );
            }
            assert_eq!(lazy, eager, "call {k}");
        }
        let truth = [[0.1, 1e-3, 1.2e7, 3.4e6]; 3];
        let mut spare = lazy.clone();
        spare.rng.normal();
        let before = spare.clone();
        assert!(spare.measure_pitch_spool(&truth).is_none());
        assert_eq!(spare, before);
        for bad in [2e300, f64::INFINITY, f64::NAN] {
            let mut t = truth;
            t[1][3] = bad;
            let mut s = lazy.clone();
            assert!(s.measure_pitch_spool(&t).is_none());
            assert_eq!(s, lazy);
        }
        let ideal = SensorConfig {
            pressure_noise_bar: 0.0,
            pressure_bias_bar: 0.0,
            ..SensorConfig::default()
        };
        assert!(Sensors::new(&ideal, 1)
            .measure_pitch_spool(&truth)
            .is_none());
    }

    /// `measure_all` gives the three blades' `measure` in turn bit for bit: with every channel
    /// noisy (its six pairs at once), with a spare left over (an odd draw before), and with an
    /// ideal channel.
    #[test]
    fn measure_all_is_measure_blade_by_blade() {
        for (case, cfg) in [
            SensorConfig::default(),
            SensorConfig::default(),
            SensorConfig {
                spool_bias_m: 0.0,
                spool_noise_m: 0.0,
                ..SensorConfig::default()
            },
        ]
        .into_iter()
        .enumerate()
        {
            let mut all = Sensors::new(&cfg, 11);
            if case == 1 {
                all.rng.normal();
            }
            let mut each = all.clone();
            for k in 0..3000 {
                let truth = [0, 1, 2].map(|b| {
                    let x = k as f64 * 1e-3 + b as f64;
                    [0.1 + x.sin(), 1e-3 * x.cos(), 1.2e7 + x, 3.4e6 - x]
                });
                let a = all.measure_all(&truth);
                for (b, t) in truth.iter().enumerate() {
                    let e = each.measure(b, t[0], t[1], t[2], t[3]);
                    assert_eq!(
                        a[b].map(f64::to_bits),
                        e.map(f64::to_bits),
                        "case {case}, call {k}, blade {b}"
                    );
                }
                assert_eq!(all, each);
            }
        }
    }
}
