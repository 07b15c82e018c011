//! The rotor's state and its integration over one controller interval, with the blade pitch
//! and generator torque held (zero-order hold, as a host holds a DLL's demands between calls).

use super::aero::RotorTable;
use super::rotor::{
    aero_loads, aero_torque_nm, pitch_cells, rotor_accel_radps2, AeroLoads, RotorParams,
};
use super::wind::Wind;

/// The built-in turbine: parameters, table and the rotor speed state.
#[derive(Clone, Debug)]
pub struct Turbine {
    pub params: RotorParams,
    pub table: &'static RotorTable,
    /// Low-speed-shaft speed Ω (rad/s).
    pub rotor_speed_radps: f64,
    /// Time reached (s).
    pub time_s: f64,
}

impl Turbine {
    pub fn new(rotor_speed_radps: f64, t0_s: f64) -> Self {
        Turbine {
            params: RotorParams::NREL5MW,
            table: RotorTable::nrel5mw(),
            rotor_speed_radps,
            time_s: t0_s,
        }
    }

    /// Generator (high-speed-shaft) speed N Ω (rad/s).
    pub fn gen_speed_radps(&self) -> f64 {
        self.params.gearbox_ratio * self.rotor_speed_radps
    }

    /// Loads at the current state, for the rotor-effective wind at the current time.
    pub fn loads(&self, wind: &Wind, pitch_rad: [f64; 3]) -> AeroLoads {
        let v = wind.at(self.time_s).1;
        aero_loads(
            self.table,
            &self.params,
            v,
            self.rotor_speed_radps,
            pitch_rad,
        )
    }

    /// Advance by `dt_s` with classical RK4, pitch and generator torque held. The rotor speed
    /// is kept ≥ 0 (the rotor cannot turn backwards against its brake-free drivetrain in
    /// this model; a stalled rotor stays at rest until the wind drives it again).
    pub fn advance(&mut self, dt_s: f64, wind: &Wind, pitch_rad: [f64; 3], gen_torque_nm: f64) {
        let p = self.params;
        let t = self.table;
        // The pitch is held: its cells on the table's grid are the same at every stage.
        let cells = pitch_cells(t, pitch_rad);
        let f = |v: f64, om: f64| {
            let q = aero_torque_nm(t, &p, v, om.max(0.0), &cells);
            let tq = if om > 0.0 { gen_torque_nm } else { 0.0 };
            rotor_accel_radps2(&p, q, tq)
        };
        let (t0, om) = (self.time_s, self.rotor_speed_radps);
        // The rotor-effective wind at the stage times (the two midpoint stages share one).
        let v_mid = wind.at(t0 + 0.5 * dt_s).1;
        let k1 = f(wind.at(t0).1, om);
        let k2 = f(v_mid, om + 0.5 * dt_s * k1);
        let k3 = f(v_mid, om + 0.5 * dt_s * k2);
        let k4 = f(wind.at(t0 + dt_s).1, om + dt_s * k3);
        self.rotor_speed_radps = (om + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)).max(0.0);
        self.time_s = t0 + dt_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::controller::Variant;
    use crate::model::sim::rotor::{operating_point, OperatingPoint};

    /// The OC3-Hywind controller's steady operating point at 17 m/s on the built-in rotor.
    fn steady_17mps() -> OperatingPoint {
        operating_point(
            RotorTable::nrel5mw(),
            &RotorParams::NREL5MW,
            Variant::Oc3Hywind,
            17.0,
        )
    }

    #[test]
    fn the_operating_point_is_an_equilibrium() {
        let wind = Wind::Steady(17.0);
        let op = steady_17mps();
        let mut tb = Turbine::new(op.rotor_speed_radps, 0.0);
        for _ in 0..8000 {
            tb.advance(0.0125, &wind, [op.pitch_rad; 3], op.gen_torque_nm);
        }
        let d = tb.rotor_speed_radps - op.rotor_speed_radps;
        println!("after 100 s held: ΔΩ = {d:e} rad/s");
        assert!(d.abs() < 1e-6);
    }

    #[test]
    fn rk4_matches_the_exact_spin_down_with_no_wind() {
        // No wind, constant generator torque: Ω(t) = Ω0 − N τ t / J exactly.
        let wind = Wind::Steady(0.0);
        let mut tb = Turbine::new(1.2, 0.0);
        let tq = 20_000.0;
        for _ in 0..400 {
            tb.advance(0.0125, &wind, [0.0; 3], tq);
        }
        let want = 1.2 - 97.0 * tq * 5.0 / tb.params.inertia_lss_kgm2();
        assert!(
            (tb.rotor_speed_radps - want).abs() < 1e-12,
            "{} vs {want}",
            tb.rotor_speed_radps
        );
    }

    #[test]
    fn more_pitch_on_one_blade_decelerates_the_rotor() {
        let wind = Wind::Steady(17.0);
        let op = steady_17mps();
        let mut a = Turbine::new(op.rotor_speed_radps, 0.0);
        let mut b = a.clone();
        for _ in 0..80 {
            a.advance(0.0125, &wind, [op.pitch_rad; 3], op.gen_torque_nm);
            b.advance(
                0.0125,
                &wind,
                [op.pitch_rad, op.pitch_rad, op.pitch_rad + 0.2],
                op.gen_torque_nm,
            );
        }
        assert!(b.rotor_speed_radps < a.rotor_speed_radps - 1e-3);
    }
}
