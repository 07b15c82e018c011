//! One blade's actuator quantities at one instant: the per-blade part of the DLL's log row
//! (`output::log::Row`), of the harness's `track`/`step` samples (`harness::TrackRow`)
//! and of the step-response samples (`StepSample`). SI throughout; the log converts
//! to its channel units at the edge.
//!
//! Owns nothing; [`HydraulicPlant::snapshot`] is the one place that reads it off the plant.

use super::HydraulicPlant;

/// One hydraulic blade at one instant (SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeSnapshot {
    /// Pitch angle β (rad).
    pub beta_rad: f64,
    /// Pitch rate β̇ (rad/s).
    pub beta_dot_radps: f64,
    /// Spool position x_vs (m).
    pub x_vs_m: f64,
    /// Valve voltage u (V).
    pub u_v: f64,
    /// Chamber A pressure p_A (Pa).
    pub p_a_pa: f64,
    /// Chamber B pressure p_B (Pa).
    pub p_b_pa: f64,
    /// Piston position x_p at β (m, eq 8).
    pub x_p_m: f64,
    /// Aerodynamic pitching moment M_A held over the interval that starts here (N·m).
    pub m_a_nm: f64,
    /// Fault bitmask over the last interval (`docs/design/faults.md`).
    pub fault_code: u32,
    /// e_IEBP (eq 22) so far (rad²·s); 0 before the blade's window opens.
    pub e_iebp_rad2s: f64,
}

impl HydraulicPlant {
    /// The three blades now, with `m_a_nm` the moment on each blade over the coming interval.
    #[inline(always)]
    pub fn snapshot(&self, m_a_nm: [f64; 3]) -> [BladeSnapshot; 3] {
        let e = self.e_iebp_rad2s();
        // x_p first (a kept value, computed out of line only on a miss), so that the blades'
        // fields are read after it, straight into the snapshot (none held across the miss).
        let x_p = |b: usize| {
            let s = &self.bank.blades[b];
            s.x_p_end.x_p_m(&self.params, s.beta_rad)
        };
        let x_p = [x_p(0), x_p(1), x_p(2)];
        // Each blade written in place (no array built through a closure per element).
        let blade = |b: usize| {
            let s = &self.bank.blades[b];
            BladeSnapshot {
                beta_rad: s.beta_rad,
                beta_dot_radps: s.beta_dot_radps,
                x_vs_m: s.x_vs_m,
                u_v: s.u_v,
                p_a_pa: s.p_a_pa,
                p_b_pa: s.p_b_pa,
                x_p_m: x_p[b],
                m_a_nm: m_a_nm[b],
                fault_code: self.fault_codes[b],
                e_iebp_rad2s: e[b],
            }
        };
        [blade(0), blade(1), blade(2)]
    }
}

#[cfg(test)]
mod tests {
    use crate::config::{ActuatorSetup, Config};
    use crate::model::actuator::HydraulicPlant;
    use std::path::Path;

    #[test]
    fn a_snapshot_reads_each_blade_its_fault_and_its_moment_off_the_plant() {
        let f = Path::new("s.json");
        let r = Config::from_json(
            r#"{"faults": [{"blade": 2, "preset": "VCS", "t_on_s": 0.0}]}"#,
            f,
        )
        .unwrap()
        .resolve(f)
        .unwrap();
        let ActuatorSetup::Hydraulic(p) = r.actuator else {
            panic!("hydraulic by default")
        };
        let beta0 = [0.05, 0.1, 0.15];
        let mut plant = HydraulicPlant::new(p, r.faults, Some(0.0), 0.0, beta0, [1e5; 3]);
        plant.advance_to(0.5, [0.2; 3], [1e5, 2e5, 3e5]);
        let s = plant.snapshot([4e5, 5e5, 6e5]);
        let e = plant.e_iebp_rad2s();
        for b in 0..3 {
            let st = &plant.bank.blades[b];
            assert_eq!(s[b].beta_rad, st.beta_rad);
            assert_eq!(s[b].beta_dot_radps, st.beta_dot_radps);
            assert_eq!((s[b].x_vs_m, s[b].u_v), (st.x_vs_m, st.u_v));
            assert_eq!((s[b].p_a_pa, s[b].p_b_pa), (st.p_a_pa, st.p_b_pa));
            assert_eq!(s[b].x_p_m, plant.params.x_p_m(st.beta_rad));
            assert_eq!(s[b].m_a_nm, [4e5, 5e5, 6e5][b]);
            assert_eq!(s[b].e_iebp_rad2s, e[b]);
            assert!(s[b].e_iebp_rad2s > 0.0, "blade {b} lags its command");
        }
        // Only blade 2 is short-circuited: its valve voltage is 0 and its fault code set.
        assert_eq!([s[0].fault_code, s[2].fault_code], [0, 0]);
        assert_ne!(s[1].fault_code, 0);
        assert_eq!(s[1].u_v, 0.0);
        assert_ne!(s[0].u_v, 0.0);
        // x_p is the end of the interval's own value only for that very angle: an angle set
        // any other way gets its own.
        plant.bank.blades[0].beta_rad += 0.01;
        let moved = plant.snapshot([0.0; 3]);
        assert_eq!(
            moved[0].x_p_m,
            plant.params.x_p_m(plant.bank.blades[0].beta_rad)
        );
        assert_ne!(moved[0].x_p_m, s[0].x_p_m);
    }
}
