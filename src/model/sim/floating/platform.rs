//! The structure's eight degrees of freedom and its inertia and gravity: the spar's six
//! rigid-body motions, the tower's first fore-aft and side-side modes, the tower-top nacelle
//! and rotor. Linear small-rotation kinematics (every point's displacement is a fixed matrix
//! times the DOFs), gravity to second order (the P-Δ terms).
//!
//! Owns the bodies and their kinematic matrices; computes no hydrodynamic, mooring or
//! aerodynamic load (those are in `hydro`, `mooring`, `rotor_loads`).
//!
//! Axes as OpenFAST's: x downwind, y to the left looking downwind, z up, origin at the SWL on
//! the undisplaced spar axis. q = [surge, sway, heave (m), roll, pitch, yaw (rad), tower-top
//! fore-aft, side-side deflection (m)]. A point r of the platform moves by u + θ × r; a tower
//! point at height h above the base moves further by φ(h) q_FA along x and φ(h) q_SS along y;
//! the nacelle and rotor move with the tower top and its slope.
//!
//! Data: platform mass 7 466 330 kg, CM 89.9155 m below SWL, roll and pitch inertia 4.22923e9
//! kg·m², yaw 1.6423e8 kg·m² about the CM (Jonkman 2010, NREL/TP-500-47535, Table 3-1); the
//! nacelle 240 000 kg at 1.9 m downwind and 1.75 m above the tower top, yaw inertia
//! 2 607 890 kg·m²; hub 56 780 kg and three blades of 17 740 kg (rotor 110 000 kg) at the rotor
//! apex, 5.0191 m upwind of the yaw axis along a shaft tilted 5° and 1.96256 m above the
//! tower top (hub height 90 m); rotor inertia about the shaft 38 759 228 kg·m² (Jonkman et al.
//! 2009, NREL/TP-500-38060, Tables 2-1, 3-1, 4-1).

use super::tower::{phi_extended, shortening_per_m, Tower, TOWER_BASE_Z_M, TOWER_TOP_Z_M};

/// Standard gravity (m/s²), as OpenFAST's default.
pub const G_MPS2: f64 = 9.80665;

/// Number of structural DOFs.
pub const N: usize = 8;
pub const SURGE: usize = 0;
pub const SWAY: usize = 1;
pub const HEAVE: usize = 2;
pub const ROLL: usize = 3;
pub const PITCH: usize = 4;
pub const YAW: usize = 5;
pub const TWR_FA: usize = 6;
pub const TWR_SS: usize = 7;

pub type Vec8 = [f64; N];
pub type Mat8 = [[f64; N]; N];
/// The matrix of a point's displacement (3 rows) per DOF.
pub type Jac = [[f64; N]; 3];

/// Platform (spar with ballast) rigid-body data.
pub const PTFM_MASS_KG: f64 = 7_466_330.0;
pub const PTFM_CM_Z_M: f64 = -89.9155;
pub const PTFM_I_ROLL_KGM2: f64 = 4.22923e9;
pub const PTFM_I_PITCH_KGM2: f64 = 4.22923e9;
pub const PTFM_I_YAW_KGM2: f64 = 1.6423e8;

/// Nacelle and rotor.
pub const NAC_MASS_KG: f64 = 240_000.0;
pub const NAC_CM_M: [f64; 3] = [1.9, 0.0, TOWER_TOP_Z_M + 1.75];
pub const NAC_YAW_INERTIA_KGM2: f64 = 2_607_890.0;
pub const ROTOR_MASS_KG: f64 = 56_780.0 + 3.0 * 17_740.0;
pub const OVERHANG_M: f64 = -5.0191;
pub const TWR2SHFT_M: f64 = 1.96256;
/// Shaft tilt (rad), the rotor's upwind end raised 5°.
pub const SHAFT_TILT_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// The rotor apex (hub centre) in the undisplaced structure (m).
pub fn apex_m() -> [f64; 3] {
    [
        OVERHANG_M * SHAFT_TILT_RAD.cos(),
        0.0,
        TOWER_TOP_Z_M + TWR2SHFT_M - OVERHANG_M * SHAFT_TILT_RAD.sin(),
    ]
}

/// What a body is attached to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attach {
    Platform,
    /// A tower station at this height above the base (m).
    Tower(f64),
    /// The nacelle (rigid with the tower top).
    TowerTop,
}

/// A rigid body: a point mass with a diagonal inertia about its CM in the structure's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub mass_kg: f64,
    pub pos_m: [f64; 3],
    pub inertia_kgm2: [f64; 3],
    pub attach: Attach,
}

/// The kinematics of the structure: displacement and rotation of any attached point per DOF.
#[derive(Clone, Debug, PartialEq)]
pub struct Kinematics {
    pub tower: Tower,
}

impl Kinematics {
    /// Displacement matrix of a point at `p` attached to `a`.
    pub fn translation(&self, p: [f64; 3], a: Attach) -> Jac {
        let [x, y, z] = p;
        let mut j = [[0.0; N]; 3];
        // u + θ × r
        j[0][SURGE] = 1.0;
        j[0][PITCH] = z;
        j[0][YAW] = -y;
        j[1][SWAY] = 1.0;
        j[1][ROLL] = -z;
        j[1][YAW] = x;
        j[2][HEAVE] = 1.0;
        j[2][ROLL] = y;
        j[2][PITCH] = -x;
        let t = &self.tower;
        match a {
            Attach::Platform => {}
            Attach::Tower(h) => {
                j[0][TWR_FA] = t.fa.phi(h);
                j[1][TWR_SS] = t.ss.phi(h);
            }
            Attach::TowerTop => {
                let l = t.length_m;
                let (sfa, sss) = (t.fa.slope_per_m(l), t.ss.slope_per_m(l));
                let (dx, dy, dz) = (x, y, z - TOWER_TOP_Z_M);
                // tower-top translation + (θ_bend × d), θ_bend = (−φ'_SS q_SS, φ'_FA q_FA, 0)
                j[0][TWR_FA] = 1.0 + sfa * dz;
                j[1][TWR_SS] = 1.0 + sss * dz;
                j[2][TWR_FA] = -sfa * dx;
                j[2][TWR_SS] = -sss * dy;
            }
        }
        j
    }

    /// Rotation matrix (small angles) of a body attached to `a`, per DOF.
    pub fn rotation(&self, a: Attach) -> Jac {
        let mut j = [[0.0; N]; 3];
        j[0][ROLL] = 1.0;
        j[1][PITCH] = 1.0;
        j[2][YAW] = 1.0;
        let t = &self.tower;
        let slopes = match a {
            Attach::Platform => None,
            Attach::Tower(h) => Some((t.fa.slope_per_m(h), t.ss.slope_per_m(h))),
            Attach::TowerTop => Some((t.fa.slope_per_m(t.length_m), t.ss.slope_per_m(t.length_m))),
        };
        if let Some((sfa, sss)) = slopes {
            j[1][TWR_FA] = sfa;
            j[0][TWR_SS] = -sss;
        }
        j
    }

    /// Height above the tower base along the structure's undeformed axis (m), for the
    /// bending integrals: 0 below the base.
    fn height_above_base(p: [f64; 3], a: Attach) -> f64 {
        match a {
            Attach::Platform => 0.0,
            Attach::Tower(h) => h,
            Attach::TowerTop => p[2] - TOWER_BASE_Z_M,
        }
    }
}

/// Apply a matrix to the DOFs.
#[inline]
pub fn apply(j: &Jac, q: &Vec8) -> [f64; 3] {
    let mut r = [0.0; 3];
    for (k, row) in j.iter().enumerate() {
        r[k] = row.iter().zip(q).map(|(a, b)| a * b).sum();
    }
    r
}

/// Add jᵀ f to the generalised forces.
#[inline]
pub fn add_transposed(g: &mut Vec8, j: &Jac, f: [f64; 3]) {
    for (k, row) in j.iter().enumerate() {
        if f[k] != 0.0 {
            for i in 0..N {
                g[i] += row[i] * f[k];
            }
        }
    }
}

/// a × b.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The structure: its bodies, kinematics and the mass, gravity-load and gravity-stiffness
/// matrices they make.
#[derive(Clone, Debug, PartialEq)]
pub struct Structure {
    pub kin: Kinematics,
    pub bodies: Vec<Body>,
    /// Indices in `bodies` of the tower stations and the tower-top bodies (nacelle, rotor).
    pub rotor_body: usize,
    /// Structural mass matrix (kg, kg·m, kg·m²).
    pub mass: Mat8,
    /// Gravity's generalised force in the undisplaced structure (N, N·m).
    pub gravity_n: Vec8,
    /// Gravity's stiffness (second-order potential): tilting and P-Δ (N/m, N·m/rad, N).
    pub gravity_stiffness: Mat8,
    /// Tower elastic stiffness on the two tower DOFs (N/m).
    pub tower_stiffness: Mat8,
}

/// The rotor's diametral inertia: for three or more blades in the rotor plane the inertia
/// about any in-plane axis is half the polar one.
pub fn rotor_inertia_kgm2() -> [f64; 3] {
    let j = crate::model::sim::RotorParams::NREL5MW.rotor_inertia_kgm2;
    // The rotor's spin about the shaft is its own DOF (the azimuth): not in the structure.
    [0.0, 0.5 * j, 0.5 * j]
}

impl Structure {
    pub fn oc3() -> Structure {
        let tower = Tower::oc3();
        let mut bodies = vec![Body {
            mass_kg: PTFM_MASS_KG,
            pos_m: [0.0, 0.0, PTFM_CM_Z_M],
            inertia_kgm2: [PTFM_I_ROLL_KGM2, PTFM_I_PITCH_KGM2, PTFM_I_YAW_KGM2],
            attach: Attach::Platform,
        }];
        for s in &tower.stations {
            bodies.push(Body {
                mass_kg: s.mass_kg,
                pos_m: [0.0, 0.0, TOWER_BASE_Z_M + s.h_m],
                inertia_kgm2: [0.0; 3],
                attach: Attach::Tower(s.h_m),
            });
        }
        bodies.push(Body {
            mass_kg: NAC_MASS_KG,
            pos_m: NAC_CM_M,
            inertia_kgm2: [0.0, 0.0, NAC_YAW_INERTIA_KGM2],
            attach: Attach::TowerTop,
        });
        let rotor_body = bodies.len();
        bodies.push(Body {
            mass_kg: ROTOR_MASS_KG,
            pos_m: apex_m(),
            inertia_kgm2: rotor_inertia_kgm2(),
            attach: Attach::TowerTop,
        });
        let kin = Kinematics { tower };
        let mut mass = [[0.0; N]; N];
        let mut gravity_n = [0.0; N];
        let mut kg = [[0.0; N]; N];
        for b in &bodies {
            let jt = kin.translation(b.pos_m, b.attach);
            let jr = kin.rotation(b.attach);
            for i in 0..N {
                for k in 0..N {
                    let mut s = 0.0;
                    for r in 0..3 {
                        s += b.mass_kg * jt[r][i] * jt[r][k]
                            + b.inertia_kgm2[r] * jr[r][i] * jr[r][k];
                    }
                    mass[i][k] += s;
                }
            }
            let w = b.mass_kg * G_MPS2;
            add_transposed(&mut gravity_n, &jt, [0.0, 0.0, -w]);
            // Second-order drop of the point: ½ z |θ_tilt|² + θy q_FA Φ_FA + ½ q_FA² Ψ_FA
            // − θx q_SS Φ_SS + ½ q_SS² Ψ_SS, the tower slope (θy + φ'_FA q_FA, −θx + φ'_SS q_SS)
            // integrated up the axis to the point (Φ = ∫φ', Ψ = ∫φ'²).
            let z = b.pos_m[2];
            let h = Kinematics::height_above_base(b.pos_m, b.attach);
            let t = &kin.tower;
            let (pfa, pss) = (phi_extended(&t.fa, h), phi_extended(&t.ss, h));
            let (sfa, sss) = (shortening_per_m(&t.fa, h), shortening_per_m(&t.ss, h));
            kg[ROLL][ROLL] -= w * z;
            kg[PITCH][PITCH] -= w * z;
            kg[PITCH][TWR_FA] -= w * pfa;
            kg[TWR_FA][PITCH] -= w * pfa;
            kg[TWR_FA][TWR_FA] -= w * sfa;
            kg[ROLL][TWR_SS] += w * pss;
            kg[TWR_SS][ROLL] += w * pss;
            kg[TWR_SS][TWR_SS] -= w * sss;
        }
        let mut tower_stiffness = [[0.0; N]; N];
        tower_stiffness[TWR_FA][TWR_FA] = kin.tower.k_fa_npm;
        tower_stiffness[TWR_SS][TWR_SS] = kin.tower.k_ss_npm;
        Structure {
            kin,
            bodies,
            rotor_body,
            mass,
            gravity_n,
            gravity_stiffness: kg,
            tower_stiffness,
        }
    }

    pub fn total_mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass_kg).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_system_mass_and_hub_height_are_the_published_ones() {
        let s = Structure::oc3();
        // ElastoDyn's summary of the OC3 system: 8 065 438 kg (platform + tower + RNA).
        let m = s.total_mass_kg();
        assert!((m - 8_065_438.0).abs() < 0.001 * 8_065_438.0, "{m}");
        assert!((apex_m()[2] - 90.0).abs() < 0.01, "{:?}", apex_m());
        // The surge mass is the total mass; the heave force of gravity the total weight.
        assert!((s.mass[SURGE][SURGE] - m).abs() < 1e-6 * m);
        assert!((s.gravity_n[HEAVE] + m * G_MPS2).abs() < 1e-6 * m * G_MPS2);
        // Mass matrix symmetric and positive on its diagonal.
        for i in 0..N {
            assert!(s.mass[i][i] > 0.0);
            for k in 0..N {
                assert!((s.mass[i][k] - s.mass[k][i]).abs() <= 1e-9 * s.mass[i][i].max(1.0));
            }
        }
    }
}
