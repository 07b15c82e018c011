//! The spar's hydrodynamics: linear hydrostatics of its displaced volume and waterplane,
//! Morison strip theory (added mass, wave inertia, quadratic drag) on the undisplaced strips,
//! the keel's axial added mass and Froude–Krylov pressure, and the OC3 additional linear
//! damping and yaw stiffness.
//!
//! Owns the spar's geometry and strip loads; takes the wave kinematics from `waves` (already
//! sampled at the strips) and the body motion as DOFs; knows nothing of mooring or rotor.
//!
//! Geometry (Jonkman 2010, NREL/TP-500-47535, §3): diameter 6.5 m from +10 to −4 m, a linear
//! taper to 9.4 m at −12 m, 9.4 m down to the 120-m draft. Coefficients: transverse added mass
//! C_a = 0.969954 and drag C_d = 0.6 (the OC3 definition's Morison values); the keel's axial
//! added mass is that of a hemisphere of the keel's radius (HydroDyn's member-end form with
//! the deck's axial C_a = 1). Additional linear damping B (surge, sway 1.0e5 N/(m/s); heave
//! 1.3e5 N/(m/s); yaw 1.3e7 N·m/(rad/s)) and yaw stiffness 9.834e7 N·m/rad: Jonkman 2010, §3.

use super::platform::{Mat8, Vec8, G_MPS2, HEAVE, PITCH, ROLL, SURGE, SWAY, YAW};

/// Sea water density (kg/m³).
pub const RHO_WATER_KGPM3: f64 = 1025.0;
/// Water depth (m).
pub const WATER_DEPTH_M: f64 = 320.0;
pub const DRAFT_M: f64 = 120.0;
pub const D_UPPER_M: f64 = 6.5;
pub const D_LOWER_M: f64 = 9.4;
pub const TAPER_TOP_Z_M: f64 = -4.0;
pub const TAPER_BOTTOM_Z_M: f64 = -12.0;
pub const CA_TRANSVERSE: f64 = 0.969954;
pub const CD_TRANSVERSE: f64 = 0.6;
pub const CA_AXIAL_KEEL: f64 = 1.0;
/// Additional linear damping: surge, sway, heave (N/(m/s)), yaw (N·m/(rad/s)).
pub const ADD_B_LIN: [f64; 4] = [1.0e5, 1.0e5, 1.3e5, 1.3e7];
/// Additional yaw stiffness (N·m/rad), standing in for the delta connection of the lines.
pub const ADD_C_YAW_NMPRAD: f64 = 9.834e7;

/// Spar diameter at height z (m), z ≤ 10.
pub fn diameter_m(z: f64) -> f64 {
    if z >= TAPER_TOP_Z_M {
        D_UPPER_M
    } else if z <= TAPER_BOTTOM_Z_M {
        D_LOWER_M
    } else {
        let f = (TAPER_TOP_Z_M - z) / (TAPER_TOP_Z_M - TAPER_BOTTOM_Z_M);
        D_UPPER_M + f * (D_LOWER_M - D_UPPER_M)
    }
}

fn area(d: f64) -> f64 {
    std::f64::consts::PI * d * d / 4.0
}

/// Closed-form hydrostatics of the spar: two cylinders and a frustum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hydrostatics {
    /// Displaced volume (m³) and centre of buoyancy height (m).
    pub volume_m3: f64,
    pub z_b_m: f64,
    /// Waterplane area (m²) and its second moment (m⁴).
    pub waterplane_m2: f64,
    pub waterplane_i_m4: f64,
}

impl Hydrostatics {
    pub fn oc3() -> Hydrostatics {
        let pi = std::f64::consts::PI;
        // Lower cylinder, −120 to −12.
        let a1 = area(D_LOWER_M);
        let (l1, zc1) = (
            DRAFT_M + TAPER_BOTTOM_Z_M,
            0.5 * (-DRAFT_M + TAPER_BOTTOM_Z_M),
        );
        // Frustum, −12 to −4: radius r(s) = r0 + (r1 − r0) s/h, s from its bottom.
        let h = TAPER_TOP_Z_M - TAPER_BOTTOM_Z_M;
        let (r0, r1) = (D_LOWER_M / 2.0, D_UPPER_M / 2.0);
        let v2 = pi * h / 3.0 * (r0 * r0 + r0 * r1 + r1 * r1);
        // centroid above its bottom: h (r0² + 2 r0 r1 + 3 r1²) / (4 (r0² + r0 r1 + r1²))
        let s2 =
            h * (r0 * r0 + 2.0 * r0 * r1 + 3.0 * r1 * r1) / (4.0 * (r0 * r0 + r0 * r1 + r1 * r1));
        let zc2 = TAPER_BOTTOM_Z_M + s2;
        // Upper cylinder, −4 to 0.
        let a3 = area(D_UPPER_M);
        let (l3, zc3) = (-TAPER_TOP_Z_M, 0.5 * TAPER_TOP_Z_M);
        let v = a1 * l1 + v2 + a3 * l3;
        let zb = (a1 * l1 * zc1 + v2 * zc2 + a3 * l3 * zc3) / v;
        Hydrostatics {
            volume_m3: v,
            z_b_m: zb,
            waterplane_m2: a3,
            waterplane_i_m4: pi * D_UPPER_M.powi(4) / 64.0,
        }
    }

    /// Buoyancy at rest (N).
    pub fn buoyancy_n(&self) -> f64 {
        RHO_WATER_KGPM3 * G_MPS2 * self.volume_m3
    }

    /// The linear hydrostatic restoring matrix about the SWL origin: C33 = ρ g A_wp,
    /// C44 = C55 = ρ g (I_wp + V z_B) (buoyancy's own part; gravity's is the structure's).
    pub fn restoring(&self) -> Mat8 {
        let rg = RHO_WATER_KGPM3 * G_MPS2;
        let mut c = [[0.0; 8]; 8];
        c[HEAVE][HEAVE] = rg * self.waterplane_m2;
        c[ROLL][ROLL] = rg * (self.waterplane_i_m4 + self.volume_m3 * self.z_b_m);
        c[PITCH][PITCH] = c[ROLL][ROLL];
        c
    }
}

/// A Morison strip of the submerged spar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strip {
    /// Mid-height (m, negative below SWL), length (m), diameter (m).
    pub z_m: f64,
    pub dz_m: f64,
    pub d_m: f64,
    /// Added mass of the strip per direction (kg): ρ C_a A dz.
    pub added_mass_kg: f64,
    /// Wave-inertia coefficient ρ (1 + C_a) A dz (kg) and drag coefficient ½ ρ C_d D dz (kg/m).
    pub inertia_kg: f64,
    pub drag_kgpm: f64,
}

/// Strip length (m) near the surface and in the deep part.
pub const STRIP_UPPER_M: f64 = 2.0;
pub const STRIP_LOWER_M: f64 = 6.0;
/// Depth where the strips change from the upper to the lower length (m).
pub const STRIP_SPLIT_Z_M: f64 = -24.0;

/// The strips: 2 m from the SWL to −24 m (the taper inside), 6 m below, each with its
/// diameter at its midpoint.
pub fn strips() -> Vec<Strip> {
    let mut v = Vec::new();
    let mut push = |z_top: f64, z_bot: f64, n: usize| {
        let dz = (z_top - z_bot) / n as f64;
        for i in 0..n {
            let z = z_top - (i as f64 + 0.5) * dz;
            // The strip's mean area (exact over the taper: the strips' ends are on the
            // taper's ends).
            let a =
                super::tower::simpson(z - 0.5 * dz, z + 0.5 * dz, 8, |s| area(diameter_m(s))) / dz;
            let d = (4.0 * a / std::f64::consts::PI).sqrt();
            v.push(Strip {
                z_m: z,
                dz_m: dz,
                d_m: d,
                added_mass_kg: RHO_WATER_KGPM3 * CA_TRANSVERSE * a * dz,
                inertia_kg: RHO_WATER_KGPM3 * (1.0 + CA_TRANSVERSE) * a * dz,
                drag_kgpm: 0.5 * RHO_WATER_KGPM3 * CD_TRANSVERSE * d * dz,
            });
        }
    };
    let n_up = (-STRIP_SPLIT_Z_M / STRIP_UPPER_M).round() as usize;
    let n_lo = ((DRAFT_M + STRIP_SPLIT_Z_M) / STRIP_LOWER_M).round() as usize;
    push(0.0, STRIP_SPLIT_Z_M, n_up);
    push(STRIP_SPLIT_Z_M, -DRAFT_M, n_lo);
    v
}

/// Axial added mass of the keel (kg): ρ C_a,ax (2/3) π r³.
pub fn keel_added_mass_kg() -> f64 {
    let r = D_LOWER_M / 2.0;
    RHO_WATER_KGPM3 * CA_AXIAL_KEEL * 2.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// The hydrodynamic added-mass matrix of the strips and the keel about the SWL origin.
pub fn added_mass(strips: &[Strip]) -> Mat8 {
    let mut m = [[0.0; 8]; 8];
    for s in strips {
        let (a, z) = (s.added_mass_kg, s.z_m);
        m[SURGE][SURGE] += a;
        m[SURGE][PITCH] += a * z;
        m[PITCH][SURGE] += a * z;
        m[PITCH][PITCH] += a * z * z;
        m[SWAY][SWAY] += a;
        m[SWAY][ROLL] -= a * z;
        m[ROLL][SWAY] -= a * z;
        m[ROLL][ROLL] += a * z * z;
    }
    m[HEAVE][HEAVE] += keel_added_mass_kg();
    m
}

/// Additional linear damping matrix.
pub fn linear_damping() -> Mat8 {
    let mut b = [[0.0; 8]; 8];
    b[SURGE][SURGE] = ADD_B_LIN[0];
    b[SWAY][SWAY] = ADD_B_LIN[1];
    b[HEAVE][HEAVE] = ADD_B_LIN[2];
    b[YAW][YAW] = ADD_B_LIN[3];
    b
}

/// Wave kinematics at one instant, sampled at the strips (undisplaced positions).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WaveSample {
    pub elevation_m: f64,
    /// Horizontal (x) particle velocity and acceleration at each strip's midpoint.
    pub u_mps: Vec<f64>,
    pub du_mps2: Vec<f64>,
    /// Dynamic pressure at the keel and at the taper's mid-height (Pa); vertical particle
    /// acceleration at the keel (m/s²).
    pub p_keel_pa: f64,
    pub p_taper_pa: f64,
    pub dw_keel_mps2: f64,
}

impl WaveSample {
    pub fn still(n_strips: usize) -> Self {
        WaveSample {
            u_mps: vec![0.0; n_strips],
            du_mps2: vec![0.0; n_strips],
            ..Default::default()
        }
    }
}

/// Morison and Froude–Krylov loads on the spar for the platform velocities `qd` and the waves
/// `w`, added to `g`. Strips at their undisplaced positions (as HydroDyn's default); drag on
/// the horizontal relative velocity.
pub fn add_wave_loads(g: &mut Vec8, strips: &[Strip], w: &WaveSample, qd: &Vec8) {
    for (k, s) in strips.iter().enumerate() {
        let z = s.z_m;
        // Strip velocity: u + θ̇ × r on the axis.
        let vx = qd[SURGE] + z * qd[PITCH];
        let vy = qd[SWAY] - z * qd[ROLL];
        let (rx, ry) = (w.u_mps[k] - vx, -vy);
        let speed = (rx * rx + ry * ry).sqrt();
        let fx = s.inertia_kg * w.du_mps2[k] + s.drag_kgpm * speed * rx;
        let fy = s.drag_kgpm * speed * ry;
        g[SURGE] += fx;
        g[PITCH] += z * fx;
        g[SWAY] += fy;
        g[ROLL] -= z * fy;
    }
    // Heave: dynamic pressure under the keel (up) and on the taper's upward-facing ring
    // (down), and the keel's axial wave inertia.
    let ring = area(D_LOWER_M) - area(D_UPPER_M);
    g[HEAVE] +=
        w.p_keel_pa * area(D_LOWER_M) - w.p_taper_pa * ring + keel_added_mass_kg() * w.dw_keel_mps2;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydrostatic_restoring_matches_the_closed_form() {
        let h = Hydrostatics::oc3();
        // Displaced volume 8 029 m³ (Jonkman 2010; HydroDyn's PtfmVol0 8 029.21 in the deck).
        assert!((h.volume_m3 - 8029.21).abs() < 0.5, "{}", h.volume_m3);
        let c = h.restoring();
        let rg = RHO_WATER_KGPM3 * G_MPS2;
        // Heave: ρ g π D²/4 of the 6.5-m waterline section = 333.6 kN/m; the deck's WAMIT .hst
        // (panel model) gives 33.12247 × ρ g = 332.941 kN/m.
        let c33 = rg * std::f64::consts::PI * 6.5f64.powi(2) / 4.0;
        assert!((c[HEAVE][HEAVE] - c33).abs() < 1e-6 * c33);
        assert!((c[HEAVE][HEAVE] - 332.941e3).abs() < 0.005 * 332.941e3);
        // Roll/pitch, buoyancy's part: ρ g (π D⁴/64 + V z_B); the WAMIT .hst of the deck gives
        // −4.9734e5 m⁴ (nondimensional, ×ρ g).
        let want = -4.9734e5 * rg;
        assert!(
            (c[PITCH][PITCH] - want).abs() < 0.01 * want.abs(),
            "{}",
            c[PITCH][PITCH]
        );
    }

    #[test]
    fn strip_added_mass_is_the_slender_body_value() {
        let s = strips();
        let len: f64 = s.iter().map(|s| s.dz_m).sum();
        assert!((len - 120.0).abs() < 1e-9);
        let m = added_mass(&s);
        // ρ C_a × (submerged volume) in surge; the deck's WAMIT infinite-frequency A11 is
        // 7 787.97 × ρ (its .1 file).
        let want = RHO_WATER_KGPM3 * CA_TRANSVERSE * Hydrostatics::oc3().volume_m3;
        assert!((m[SURGE][SURGE] - want).abs() < 1e-3 * want);
        assert!((m[SURGE][SURGE] - 7787.97 * 1025.0).abs() < 0.01 * 7787.97 * 1025.0);
    }
}
