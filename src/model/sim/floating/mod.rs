//! The OC3-Hywind floating turbine: the glue of the structure, hydrodynamics, mooring, waves
//! and rotor loads, and its integration over one controller interval.
//!
//! - [`platform`]: the eight structural DOFs (platform surge … yaw, tower fore-aft and
//!   side-side), bodies, mass and gravity (P-Δ) matrices;
//! - [`tower`]: the tower's first bending modes;
//! - [`hydro`]: hydrostatics, Morison strips, additional damping and yaw stiffness;
//! - [`waves`]: JONSWAP irregular waves and their kinematics at the strips;
//! - [`mooring`]: the three quasi-static elastic catenaries;
//! - [`rotor_loads`]: per-blade thrust and in-plane force at each blade's azimuth and pitch.
//!
//! Only this module knows the order of a step: sample the waves, solve the lines, compute the
//! rotor loads on the wind relative to the moving hub, add gyroscopic and shaft-reaction
//! moments, solve M q̈ = F (M constant: structure plus added mass), and advance the rotor's
//! J Ω̇ = Q − N τ_g (the rigid rotor's equation) with it. Classical RK4, pitch and generator
//! torque held over the interval. The formulation and its limits are in `docs/simulator.md`.

pub mod hydro;
pub mod mooring;
pub mod platform;
pub mod rotor_loads;
pub mod tower;
pub mod waves;

use hydro::{Hydrostatics, Strip, WaveSample};
use mooring::Mooring;
use platform::{
    add_transposed, apply, cross, Attach, Jac, Mat8, Structure, Vec8, G_MPS2, HEAVE, N, PITCH,
    ROLL, SURGE, SWAY, TWR_FA, TWR_SS, YAW,
};
use rotor_loads::{hub_loads, HubLoads};
use waves::{SeaState, Waves};

use super::aero::{GridCell, RotorTable};
use super::rotor::{pitch_cells, RotorParams};
use super::wind::Wind;

/// Which structure the built-in engine simulates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StructureKind {
    /// The one-DOF rotor on a fixed tower.
    #[default]
    Rigid,
    /// The OC3-Hywind spar with its tower, mooring and waves.
    Floating,
}

/// What the floating model is asked to do.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingSpec {
    /// Irregular waves, or still water.
    pub sea: Option<SeaState>,
    /// Parked: blades at 90°, no generator torque, rotor braked at rest, no aerodynamic load.
    pub parked: bool,
    /// Initial displacements replacing the equilibrium's, in SI (DOF index, value).
    pub initial: Vec<(usize, f64)>,
}

/// Initial-condition names (ElastoDyn's) with their DOF and the factor from their unit to SI.
pub const INITIAL_NAMES: [(&str, usize, &str); 8] = [
    ("PtfmSurge", SURGE, "m"),
    ("PtfmSway", SWAY, "m"),
    ("PtfmHeave", HEAVE, "m"),
    ("PtfmRoll", ROLL, "deg"),
    ("PtfmPitch", PITCH, "deg"),
    ("PtfmYaw", YAW, "deg"),
    ("TTDspFA", TWR_FA, "m"),
    ("TTDspSS", TWR_SS, "m"),
];

/// Parse `NAME=VALUE` (ElastoDyn's name and unit) into (DOF, SI value).
pub fn parse_initial(s: &str) -> Result<(usize, f64), String> {
    let (name, val) = s
        .split_once('=')
        .ok_or_else(|| format!("--initial {s}: expected NAME=VALUE"))?;
    let v: f64 = val
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("--initial {s}: \"{val}\" is not a finite number"))?;
    let names: Vec<&str> = INITIAL_NAMES.iter().map(|n| n.0).collect();
    let (_, dof, unit) = INITIAL_NAMES
        .iter()
        .find(|n| n.0 == name.trim())
        .ok_or_else(|| {
            format!(
                "--initial {s}: unknown name \"{name}\" (one of {})",
                names.join(", ")
            )
        })?;
    let si = if *unit == "deg" { v.to_radians() } else { v };
    let limit = if *unit == "deg" {
        20f64.to_radians()
    } else if *dof == TWR_FA || *dof == TWR_SS {
        5.0
    } else {
        50.0
    };
    if si.abs() > limit {
        return Err(format!(
            "--initial {s}: beyond the small-displacement model's range (|{name}| <= {} {unit})",
            if *unit == "deg" { 20.0 } else { limit }
        ));
    }
    Ok((*dof, si))
}

/// Why the floating model stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum FloatingError {
    /// A mooring line has no catenary solution (the platform drifted beyond the lines' reach).
    Mooring { line: usize, time_s: f64 },
}

impl std::fmt::Display for FloatingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FloatingError::Mooring { line, time_s } => write!(
                f,
                "t = {time_s} s: mooring line {} has no catenary solution (platform beyond the lines' reach)",
                line + 1
            ),
        }
    }
}

impl std::error::Error for FloatingError {}

/// The model's constant parts.
#[derive(Clone, Debug)]
pub struct FloatingModel {
    pub structure: Structure,
    pub strips: Vec<Strip>,
    pub hydrostatics: Hydrostatics,
    /// Structure plus added mass, and its inverse.
    pub mass: Mat8,
    pub mass_inv: Mat8,
    /// Linear stiffness (hydrostatics, gravity, tower, additional yaw) and damping (additional
    /// linear, tower structural).
    pub stiffness: Mat8,
    pub damping: Mat8,
    /// Constant generalised force: gravity and buoyancy at rest.
    pub const_force: Vec8,
    pub rotor: RotorParams,
    pub table: &'static RotorTable,
    hub_t: Jac,
    hub_r: Jac,
    base_t: Jac,
    top_t: Jac,
    top_r: Jac,
    fairlead_t: [Jac; 3],
}

/// Invert a symmetric positive-definite 8×8 matrix by Gauss–Jordan with partial pivoting.
pub fn invert(a: &Mat8) -> Mat8 {
    let mut m = *a;
    let mut inv = [[0.0; N]; N];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..N {
        let p = (c..N)
            .max_by(|&i, &k| m[i][c].abs().total_cmp(&m[k][c].abs()))
            .unwrap();
        m.swap(c, p);
        inv.swap(c, p);
        let d = m[c][c];
        for k in 0..N {
            m[c][k] /= d;
            inv[c][k] /= d;
        }
        for r in 0..N {
            if r != c {
                let f = m[r][c];
                if f != 0.0 {
                    for k in 0..N {
                        m[r][k] -= f * m[c][k];
                        inv[r][k] -= f * inv[c][k];
                    }
                }
            }
        }
    }
    inv
}

fn mat_vec(m: &Mat8, v: &Vec8) -> Vec8 {
    let mut r = [0.0; N];
    for i in 0..N {
        r[i] = m[i].iter().zip(v).map(|(a, b)| a * b).sum();
    }
    r
}

fn add(a: &Mat8, b: &Mat8) -> Mat8 {
    let mut r = *a;
    for i in 0..N {
        for k in 0..N {
            r[i][k] += b[i][k];
        }
    }
    r
}

/// Rotor frame axes in the structure's axes: along the shaft (downwind, tilted), y, and the
/// rotor plane's "up".
fn shaft_axes() -> ([f64; 3], [f64; 3], [f64; 3]) {
    let (s, c) = platform::SHAFT_TILT_RAD.sin_cos();
    ([c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c])
}

impl FloatingModel {
    pub fn oc3() -> FloatingModel {
        let structure = Structure::oc3();
        let strips = hydro::strips();
        let hydrostatics = Hydrostatics::oc3();
        let mass = add(&structure.mass, &hydro::added_mass(&strips));
        let mut stiffness = add(
            &add(&hydrostatics.restoring(), &structure.gravity_stiffness),
            &structure.tower_stiffness,
        );
        stiffness[YAW][YAW] += hydro::ADD_C_YAW_NMPRAD;
        let mut damping = hydro::linear_damping();
        for (d, k) in [
            (TWR_FA, structure.tower_stiffness[TWR_FA][TWR_FA]),
            (TWR_SS, structure.tower_stiffness[TWR_SS][TWR_SS]),
        ] {
            damping[d][d] += 2.0 * tower::TOWER_DAMPING_RATIO * (k * mass[d][d]).sqrt();
        }
        let mut const_force = structure.gravity_n;
        const_force[HEAVE] += hydrostatics.buoyancy_n();
        let kin = &structure.kin;
        let apex = platform::apex_m();
        let hub_t = kin.translation(apex, Attach::TowerTop);
        let hub_r = kin.rotation(Attach::TowerTop);
        let base_t = kin.translation([0.0, 0.0, tower::TOWER_BASE_Z_M], Attach::Platform);
        let top_t = kin.translation([0.0, 0.0, tower::TOWER_TOP_Z_M], Attach::TowerTop);
        let top_r = kin.rotation(Attach::TowerTop);
        let m0 = Mooring::oc3();
        let fairlead_t = m0.fairleads_m.map(|f| kin.translation(f, Attach::Platform));
        FloatingModel {
            mass_inv: invert(&mass),
            mass,
            stiffness,
            damping,
            const_force,
            rotor: RotorParams::NREL5MW,
            table: RotorTable::nrel5mw(),
            hub_t,
            hub_r,
            base_t,
            top_t,
            top_r,
            fairlead_t,
            structure,
            strips,
            hydrostatics,
        }
    }
}

/// The generalised forces and what produced them, at one state.
#[derive(Clone, Copy, Debug, Default)]
struct Forces {
    g: Vec8,
    hub: HubLoads,
    /// Hub force and moment on the structure (structure axes) (N, N·m).
    hub_force_n: [f64; 3],
    hub_moment_nm: [f64; 3],
    fairten_n: [f64; 3],
    /// Rotor acceleration (rad/s²).
    rotor_accel_radps2: f64,
}

/// The integrated state: q, q̇, azimuth, rotor speed.
type State = ([f64; N], [f64; N], f64, f64);

/// The controller's demands held over a step: the blades' pitch cells, generator torque.
struct Held {
    cells: [GridCell; 3],
    gen_torque_nm: f64,
}

/// Where a simulation starts: the rotor's operating point and the time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    pub rotor_speed_radps: f64,
    /// Rotor-effective wind, pitch and generator torque whose steady loads the structure's
    /// equilibrium carries.
    pub wind_mps: f64,
    pub pitch_rad: [f64; 3],
    pub gen_torque_nm: f64,
    pub t0_s: f64,
}

/// The floating turbine's state and its inputs held over a step.
#[derive(Clone, Debug)]
pub struct Floating {
    pub model: std::sync::Arc<FloatingModel>,
    waves: Option<Waves>,
    mooring: Mooring,
    pub parked: bool,
    /// Structural DOFs and rates (SI).
    pub q: Vec8,
    pub qd: Vec8,
    /// Azimuth of blade 1 (rad, 0 up) and low-speed-shaft speed (rad/s).
    pub azimuth_rad: f64,
    pub rotor_speed_radps: f64,
    pub time_s: f64,
    wave: WaveSample,
    mooring_error: Option<FloatingError>,
}

/// Outputs at one instant (OpenFAST's channels, SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FloatingOutputs {
    pub q: Vec8,
    pub azimuth_rad: f64,
    pub thrust_n: f64,
    pub aero_torque_nm: f64,
    /// Low-speed-shaft torque Q − J_rotor Ω̇ (N·m).
    pub rot_torq_nm: f64,
    /// Tower-base moments in the platform-fixed tower-base axes (N·m): x, y, z.
    pub twr_bs_m_nm: [f64; 3],
    /// Tower-top (yaw-bearing) moments in the nacelle axes (N·m).
    pub yaw_br_m_nm: [f64; 3],
    pub fairten_n: [f64; 3],
    pub wave1_elev_m: f64,
    /// Hub speed along x (m/s) and the wind relative to it (m/s).
    pub hub_speed_mps: f64,
    pub wind_rel_mps: f64,
}

impl Floating {
    /// At `t0_s` with rotor speed `rotor_speed_radps`, the structure at its static
    /// equilibrium under the steady loads of `wind_mps`, `pitch_rad` and `gen_torque_nm`
    /// (still water), then `spec.initial` applied.
    pub fn new(
        model: std::sync::Arc<FloatingModel>,
        spec: &FloatingSpec,
        duration_s: f64,
        start: &Start,
    ) -> Result<Floating, FloatingError> {
        let Start {
            rotor_speed_radps,
            wind_mps,
            pitch_rad,
            gen_torque_nm,
            t0_s,
        } = *start;
        let waves = spec
            .sea
            .as_ref()
            .filter(|s| s.hs_m > 0.0)
            .map(|s| Waves::generate(s, &model.strips, duration_s + t0_s));
        let n = model.strips.len();
        let mut f = Floating {
            model,
            waves: None,
            mooring: Mooring::oc3(),
            parked: spec.parked,
            q: [0.0; N],
            qd: [0.0; N],
            azimuth_rad: 0.0,
            rotor_speed_radps: if spec.parked { 0.0 } else { rotor_speed_radps },
            time_s: t0_s,
            wave: WaveSample::still(n),
            mooring_error: None,
        };
        f.equilibrium(wind_mps, pitch_rad, gen_torque_nm)?;
        for &(dof, v) in &spec.initial {
            f.q[dof] = v;
        }
        f.waves = waves;
        Ok(f)
    }

    /// Generator speed N Ω (rad/s).
    pub fn gen_speed_radps(&self) -> f64 {
        self.model.rotor.gearbox_ratio * self.rotor_speed_radps
    }

    fn forces(&mut self, t: f64, y: &State, wind_mps: f64, held: &Held) -> Forces {
        let (q, qd, az, om) = (&y.0, &y.1, y.2, y.3);
        let (cells, gen_torque_nm) = (&held.cells, held.gen_torque_nm);
        let m = std::sync::Arc::clone(&self.model);
        let mut g = m.const_force;
        let kq = mat_vec(&m.stiffness, q);
        let cqd = mat_vec(&m.damping, qd);
        for i in 0..N {
            g[i] -= kq[i] + cqd[i];
        }
        // Mooring, with the lever arms of the displaced fairleads.
        let d: [[f64; 3]; 3] = m.fairlead_t.map(|j| apply(&j, q));
        let lines = match self.mooring.loads(&d) {
            Ok(l) => l,
            Err((line, _)) => {
                self.mooring_error
                    .get_or_insert(FloatingError::Mooring { line, time_s: t });
                self.mooring.loads(&d).unwrap_or_default()
            }
        };
        let th = [q[ROLL], q[PITCH], q[YAW]];
        for i in 0..3 {
            let f = lines.force_n[i];
            let r0 = self.mooring.fairleads_m[i];
            let tr = cross(th, r0);
            let lever = [r0[0] + tr[0], r0[1] + tr[1], r0[2] + tr[2]];
            let mm = cross(lever, f);
            g[SURGE] += f[0];
            g[SWAY] += f[1];
            g[HEAVE] += f[2];
            g[ROLL] += mm[0];
            g[PITCH] += mm[1];
            g[YAW] += mm[2];
        }
        // Waves and drag.
        if let Some(w) = &self.waves {
            w.sample(t, &mut self.wave);
        }
        hydro::add_wave_loads(&mut g, &m.strips, &self.wave, qd);
        // Rotor: relative wind, per-blade loads, shaft reaction and gyroscopic moment.
        let hub_v = apply(&m.hub_t, qd);
        let omega = apply(&m.hub_r, qd);
        let (ex, ey, ez) = shaft_axes();
        let hub = if self.parked {
            HubLoads::default()
        } else {
            // The nacelle's tilt and yaw rates in the rotor's axes (y and the plane's "up").
            let w_tilt = omega[1];
            let w_yaw = omega[0] * ez[0] + omega[2] * ez[2];
            hub_loads(
                m.table,
                &m.rotor,
                wind_mps - hub_v[0],
                [w_tilt, w_yaw],
                om,
                az,
                cells,
            )
        };
        let (tq, rotor_accel) = if self.parked {
            (0.0, 0.0)
        } else {
            let tq = if om > 0.0 { gen_torque_nm } else { 0.0 };
            (
                tq,
                (hub.torque_nm - m.rotor.gearbox_ratio * tq) / m.rotor.inertia_lss_kgm2(),
            )
        };
        let mut fh = [0.0; 3];
        let mut mh = [0.0; 3];
        let shaft_nm = m.rotor.gearbox_ratio * tq;
        let h_spin = m.rotor.rotor_inertia_kgm2 * om;
        let gyro = cross([h_spin * ex[0], h_spin * ex[1], h_spin * ex[2]], omega);
        for k in 0..3 {
            fh[k] = hub.thrust_n * ex[k] + hub.force_y_n * ey[k] + hub.force_z_n * ez[k];
            mh[k] = shaft_nm * ex[k] + hub.moment_y_nm * ey[k] + hub.moment_z_nm * ez[k] + gyro[k];
        }
        add_transposed(&mut g, &m.hub_t, fh);
        add_transposed(&mut g, &m.hub_r, mh);
        Forces {
            g,
            hub,
            hub_force_n: fh,
            hub_moment_nm: mh,
            fairten_n: lines.tension_n,
            rotor_accel_radps2: rotor_accel,
        }
    }

    /// Static equilibrium (no waves, no motion) under the steady rotor loads: Newton's method
    /// with a finite-difference Jacobian.
    fn equilibrium(
        &mut self,
        wind_mps: f64,
        pitch_rad: [f64; 3],
        gen_torque_nm: f64,
    ) -> Result<(), FloatingError> {
        let held = Held {
            cells: pitch_cells(self.model.table, pitch_rad),
            gen_torque_nm,
        };
        let om = self.rotor_speed_radps;
        let zero = [0.0; N];
        let mut q = [0.0; N];
        for _ in 0..20 {
            let f0 = self.forces(0.0, &(q, zero, 0.0, om), wind_mps, &held).g;
            let scale: f64 = f0.iter().map(|v| v.abs()).fold(0.0, f64::max);
            if scale < 1e-3 {
                break;
            }
            let mut jac = [[0.0; N]; N];
            for k in 0..N {
                let h = if (ROLL..=YAW).contains(&k) {
                    1e-5
                } else {
                    1e-3
                };
                let mut qp = q;
                qp[k] += h;
                let fp = self.forces(0.0, &(qp, zero, 0.0, om), wind_mps, &held).g;
                for i in 0..N {
                    // −∂F/∂q (the stiffness)
                    jac[i][k] = -(fp[i] - f0[i]) / h;
                }
            }
            let dq = mat_vec(&invert(&jac), &f0);
            for i in 0..N {
                q[i] += dq[i];
            }
        }
        self.q = q;
        match self.mooring_error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Advance by `dt_s` (classical RK4), blade pitch and generator torque held.
    pub fn advance(
        &mut self,
        dt_s: f64,
        wind: &Wind,
        pitch_rad: [f64; 3],
        gen_torque_nm: f64,
    ) -> Result<(), FloatingError> {
        let cells = pitch_cells(self.model.table, pitch_rad);
        let t0 = self.time_s;
        let minv = self.model.mass_inv;
        type S = State;
        let held = Held {
            cells,
            gen_torque_nm,
        };
        let deriv = |s: &mut Self, t: f64, y: &S, v: f64| -> S {
            let f = s.forces(t, y, v, &held);
            (y.1, mat_vec(&minv, &f.g), y.3, f.rotor_accel_radps2)
        };
        let axpy = |y: &S, h: f64, k: &S| -> S {
            let mut r = *y;
            for i in 0..N {
                r.0[i] += h * k.0[i];
                r.1[i] += h * k.1[i];
            }
            r.2 += h * k.2;
            r.3 += h * k.3;
            r
        };
        let y0: S = (self.q, self.qd, self.azimuth_rad, self.rotor_speed_radps);
        let v0 = wind.at(t0).1;
        let vm = wind.at(t0 + 0.5 * dt_s).1;
        let v1 = wind.at(t0 + dt_s).1;
        let k1 = deriv(self, t0, &y0, v0);
        let k2 = deriv(self, t0 + 0.5 * dt_s, &axpy(&y0, 0.5 * dt_s, &k1), vm);
        let k3 = deriv(self, t0 + 0.5 * dt_s, &axpy(&y0, 0.5 * dt_s, &k2), vm);
        let k4 = deriv(self, t0 + dt_s, &axpy(&y0, dt_s, &k3), v1);
        let h6 = dt_s / 6.0;
        for i in 0..N {
            self.q[i] += h6 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
            self.qd[i] += h6 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
        }
        self.azimuth_rad = (self.azimuth_rad + h6 * (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2))
            .rem_euclid(2.0 * std::f64::consts::PI);
        if !self.parked {
            self.rotor_speed_radps =
                (self.rotor_speed_radps + h6 * (k1.3 + 2.0 * k2.3 + 2.0 * k3.3 + k4.3)).max(0.0);
        }
        self.time_s = t0 + dt_s;
        match self.mooring_error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The outputs at the current state for rotor-effective wind `wind_mps` and the held
    /// pitch and generator torque: motions, rotor loads, tower-base and tower-top moments (by
    /// d'Alembert's principle over the bodies above each section), fairlead tensions, wave
    /// elevation.
    pub fn outputs(
        &mut self,
        wind_mps: f64,
        pitch_rad: [f64; 3],
        gen_torque_nm: f64,
    ) -> FloatingOutputs {
        let cells = pitch_cells(self.model.table, pitch_rad);
        let (q, qd) = (self.q, self.qd);
        let y = (q, qd, self.azimuth_rad, self.rotor_speed_radps);
        let held = Held {
            cells,
            gen_torque_nm,
        };
        let f = self.forces(self.time_s, &y, wind_mps, &held);
        let _ = self.mooring_error.take();
        let m = std::sync::Arc::clone(&self.model);
        let qdd = mat_vec(&m.mass_inv, &f.g);
        let pos = |p0: [f64; 3], j: &Jac| {
            let d = apply(j, &q);
            [p0[0] + d[0], p0[1] + d[1], p0[2] + d[2]]
        };
        let base = pos([0.0, 0.0, tower::TOWER_BASE_Z_M], &m.base_t);
        let top = pos([0.0, 0.0, tower::TOWER_TOP_Z_M], &m.top_t);
        let hub = pos(platform::apex_m(), &m.hub_t);
        let kin = &m.structure.kin;
        let mut mb = [0.0; 3];
        let mut mt = [0.0; 3];
        let add_to = |acc: &mut [f64; 3], about: [f64; 3], p: [f64; 3], force: [f64; 3]| {
            let r = [p[0] - about[0], p[1] - about[1], p[2] - about[2]];
            let c = cross(r, force);
            for k in 0..3 {
                acc[k] += c[k];
            }
        };
        for b in &m.structure.bodies {
            if matches!(b.attach, Attach::Platform) {
                continue;
            }
            let jt = kin.translation(b.pos_m, b.attach);
            let jr = kin.rotation(b.attach);
            let a = apply(&jt, &qdd);
            let alpha = apply(&jr, &qdd);
            let p = pos(b.pos_m, &jt);
            let fi = [
                -b.mass_kg * a[0],
                -b.mass_kg * a[1],
                -b.mass_kg * (a[2] + G_MPS2),
            ];
            let mi = [
                -b.inertia_kgm2[0] * alpha[0],
                -b.inertia_kgm2[1] * alpha[1],
                -b.inertia_kgm2[2] * alpha[2],
            ];
            add_to(&mut mb, base, p, fi);
            for k in 0..3 {
                mb[k] += mi[k];
            }
            if matches!(b.attach, Attach::TowerTop) {
                add_to(&mut mt, top, p, fi);
                for k in 0..3 {
                    mt[k] += mi[k];
                }
            }
        }
        for (acc, about) in [(&mut mb, base), (&mut mt, top)] {
            add_to(acc, about, hub, f.hub_force_n);
            for (a, m) in acc.iter_mut().zip(f.hub_moment_nm) {
                *a += m;
            }
        }
        // Into the platform's (tower base) and the nacelle's (tower top) axes: v − θ × v.
        let th_b = [q[ROLL], q[PITCH], q[YAW]];
        let th_t = apply(&m.top_r, &q);
        let local = |v: [f64; 3], th: [f64; 3]| {
            let c = cross(th, v);
            [v[0] - c[0], v[1] - c[1], v[2] - c[2]]
        };
        let wave1 = match &self.waves {
            Some(_) => self.wave.elevation_m,
            None => 0.0,
        };
        let hub_v = apply(&m.hub_t, &qd);
        FloatingOutputs {
            q,
            azimuth_rad: self.azimuth_rad,
            thrust_n: f.hub.thrust_n,
            aero_torque_nm: f.hub.torque_nm,
            rot_torq_nm: f.hub.torque_nm - m.rotor.rotor_inertia_kgm2 * f.rotor_accel_radps2,
            twr_bs_m_nm: local(mb, th_b),
            yaw_br_m_nm: local(mt, th_t),
            fairten_n: f.fairten_n,
            wave1_elev_m: wave1,
            hub_speed_mps: hub_v[0],
            wind_rel_mps: wind_mps - hub_v[0],
        }
    }
}

#[cfg(test)]
mod tests;
