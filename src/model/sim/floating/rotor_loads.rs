//! The rotor's loads on the nacelle from each blade at its own azimuth and pitch: thrust and
//! in-plane force per blade from the C_t/C_q surfaces split by thirds (as the rigid rotor
//! does), their resultant force at the hub and the tilt and yaw moments of unequal blades.
//!
//! Owns the blade-to-hub mapping; takes the rotor-effective wind relative to the moving hub;
//! knows nothing of the structure's dynamics.
//!
//! Each blade b carries T_b = q C_t(λ, β_b)/3 along the shaft at radius r_T = 2R/3 and an
//! in-plane (tangential) force F_b = Q_b / r_Q with Q_b = q R C_q(λ, β_b)/3 and r_Q = R/2, q =
//! ½ρπR²V²: the thrust centroid and the mean tangential-force radius of a disc of uniform axial
//! induction (blade-element momentum with constant induction, dT ∝ r dr and dF_t ∝ dr). Blade 1
//! points up at azimuth 0; the rotor turns about +x (clockwise seen from upwind); blade b lies
//! at ψ + (b−1)·120°, at (0, −r sin ψ_b, r cos ψ_b) in the rotor plane. So the hub's
//! moments are M_y = Σ r_T T_b cos ψ_b (tilt), M_z = Σ r_T T_b sin ψ_b (yaw), and the
//! in-plane forces sum to Σ F_b (0, −cos ψ_b, −sin ψ_b).

use crate::model::sim::aero::{Coefficient, GridCell, RotorTable};
use crate::model::sim::RotorParams;

/// Thrust and tangential-force radii as fractions of R.
pub const THRUST_RADIUS_FRACTION: f64 = 2.0 / 3.0;
pub const TANGENTIAL_RADIUS_FRACTION: f64 = 0.5;

/// The rotor's loads in its own axes (x along the shaft downwind, y left, z up), at the hub.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HubLoads {
    /// Aerodynamic torque about the shaft (N·m) and thrust (N).
    pub torque_nm: f64,
    pub thrust_n: f64,
    /// In-plane resultant force (N): y, z.
    pub force_y_n: f64,
    pub force_z_n: f64,
    /// Moments of unequal thrust about y (tilt) and z (yaw) (N·m).
    pub moment_y_nm: f64,
    pub moment_z_nm: f64,
    /// Each blade's thrust (N).
    pub blade_thrust_n: [f64; 3],
}

/// Loads for wind `v_mps` relative to the hub (along the shaft), the nacelle's rotation rates
/// `tilt_yaw_radps` (about the rotor's y and z axes), rotor speed, azimuth of blade 1 and the
/// blades' pitch cells. Each blade sees the wind relative to its thrust point at r_T, which the
/// rotation moves downwind by r_T (ω_y cos ψ_b + ω_z sin ψ_b): the rotor's aerodynamic tilt
/// and yaw damping. A blade whose wind is at or below 0.1 m/s carries no load (as the rigid
/// rotor).
pub fn hub_loads(
    table: &RotorTable,
    p: &RotorParams,
    v_mps: f64,
    tilt_yaw_radps: [f64; 2],
    rotor_speed_radps: f64,
    azimuth_rad: f64,
    pitch: &[GridCell; 3],
) -> HubLoads {
    let r = p.radius_m;
    let r_t = THRUST_RADIUS_FRACTION * r;
    let mut out = HubLoads::default();
    let third = 2.0 * std::f64::consts::PI / 3.0;
    for (b, pc) in pitch.iter().enumerate() {
        let (s, c) = (azimuth_rad + b as f64 * third).sin_cos();
        let v_b = v_mps - r_t * (tilt_yaw_radps[0] * c + tilt_yaw_radps[1] * s);
        if v_b <= 0.1 {
            continue;
        }
        let q = 0.5 * p.air_density_kgpm3 * std::f64::consts::PI * r * r * v_b * v_b;
        let cell = table.tsr_cell(rotor_speed_radps.max(0.0) * r / v_b);
        let t_b = q * table.at(Coefficient::Thrust, cell, *pc) / 3.0;
        let q_b = q * r * table.at(Coefficient::Torque, cell, *pc) / 3.0;
        let f_b = q_b / (TANGENTIAL_RADIUS_FRACTION * r);
        out.thrust_n += t_b;
        out.torque_nm += q_b;
        out.moment_y_nm += THRUST_RADIUS_FRACTION * r * t_b * c;
        out.moment_z_nm += THRUST_RADIUS_FRACTION * r * t_b * s;
        out.force_y_n -= f_b * c;
        out.force_z_n -= f_b * s;
        out.blade_thrust_n[b] = t_b;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sim::rotor::pitch_cells;

    #[test]
    fn equal_blades_give_no_moment_and_the_rigid_rotors_totals() {
        let t = RotorTable::nrel5mw();
        let p = RotorParams::NREL5MW;
        let cells = pitch_cells(t, [0.2; 3]);
        let rigid = crate::model::sim::rotor::aero_loads(t, &p, 17.0, 1.2671, [0.2; 3]);
        for az in [0.0, 0.3, 1.0, 2.5] {
            let h = hub_loads(t, &p, 17.0, [0.0; 2], 1.2671, az, &cells);
            assert!((h.thrust_n - rigid.thrust_n).abs() < 1e-9 * rigid.thrust_n);
            assert!((h.torque_nm - rigid.torque_nm).abs() < 1e-9 * rigid.torque_nm);
            assert!(
                h.moment_y_nm.abs() < 1e-6 * rigid.thrust_n
                    && h.moment_z_nm.abs() < 1e-6 * rigid.thrust_n
            );
            assert!(
                h.force_y_n.abs() < 1e-6 * rigid.thrust_n
                    && h.force_z_n.abs() < 1e-6 * rigid.thrust_n
            );
        }
    }

    #[test]
    fn a_yawing_rotor_is_damped_by_its_thrust() {
        // Yaw rate ω_z moves blade b's thrust point downwind by r_T ω_z sin ψ_b: the thrust
        // changes by −(dT_b/dV) r_T ω_z sin ψ_b, and the yaw moment Σ r_T sin ψ_b ΔT_b
        // = −½ (dT/dV) r_T² ω_z, the same at every azimuth (Σ sin² ψ_b = 3/2).
        let t = RotorTable::nrel5mw();
        let p = RotorParams::NREL5MW;
        let (v, om, w) = (17.0, 1.2671, 0.01);
        let cells = pitch_cells(t, [0.23; 3]);
        let th = |v: f64| hub_loads(t, &p, v, [0.0; 2], om, 0.0, &cells).thrust_n;
        let dtdv = (th(v + 0.01) - th(v - 0.01)) / 0.02;
        let r_t = 42.0;
        let want = -0.5 * dtdv * r_t * r_t * w;
        for az in [0.0, 0.7, 2.0] {
            let h = hub_loads(t, &p, v, [0.0, w], om, az, &cells);
            println!("az {az}: M_z {:.0} N·m, hand {want:.0} N·m", h.moment_z_nm);
            assert!((h.moment_z_nm - want).abs() < 0.02 * want.abs());
        }
        assert!(want < 0.0);
    }

    #[test]
    fn stuck_blade_yaw_moment_matches_a_hand_calculation() {
        // Blades 1 and 2 at 12°, blade 3 stuck at 0°, 17 m/s, 12.1 rpm. By hand: blade 3
        // carries ΔT = q (C_t(λ, 0°) − C_t(λ, 12°))/3 more than the others, so the yaw moment is
        // r_T ΔT sin ψ_3 (the equal parts cancel), a 1P sinusoid of amplitude (2R/3) ΔT.
        let t = RotorTable::nrel5mw();
        let p = RotorParams::NREL5MW;
        let (v, om) = (17.0, 12.1 * std::f64::consts::PI / 30.0);
        let b12 = 12f64.to_radians();
        let cells = pitch_cells(t, [b12, b12, 0.0]);
        let q = 0.5 * 1.225 * std::f64::consts::PI * 63.0f64.powi(2) * v * v;
        let lam = om * 63.0 / v;
        let dt = q * (t.ct(lam, 0.0) - t.ct(lam, b12)) / 3.0;
        assert!(
            dt > 1e5,
            "a stuck blade at fine pitch carries ~ 100 kN more: {dt}"
        );
        for k in 0..12 {
            let az = k as f64 * 0.5;
            let h = hub_loads(t, &p, v, [0.0; 2], om, az, &cells);
            let psi3 = az + 4.0 * std::f64::consts::PI / 3.0;
            let want_z = 42.0 * dt * psi3.sin();
            let want_y = 42.0 * dt * psi3.cos();
            assert!(
                (h.moment_z_nm - want_z).abs() < 1e-6 * 42.0 * dt,
                "{} vs {want_z}",
                h.moment_z_nm
            );
            assert!((h.moment_y_nm - want_y).abs() < 1e-6 * 42.0 * dt);
        }
    }
}
