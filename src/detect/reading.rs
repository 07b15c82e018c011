//! What the detector is given each call, per blade: the signals a real pitch system has —
//! the command β_C, the valve voltage the pitch controller sends, and four sensor readings.
//!
//! **By construction it cannot carry fault state or model internals.** The type is seven
//! `f64`s and nothing else (checked by `size_of` in the tests); its fields are private, and the
//! only constructor, [`BladeReading::new`], takes those seven numbers by name. There is no
//! field, generic parameter or reference through which a fault list, a `ValveCondition`, the
//! actuator's `BladeState` or the PI integrator could reach the detector. The detector core
//! (`spool.rs`, `blade.rs`, `mod.rs`) also does not import `crate::faults` or the actuator's
//! state types — a test reads those sources and fails if it does.

/// One blade's measurements for one call (SI).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BladeReading {
    beta_cmd_rad: f64,
    u_start_v: f64,
    u_end_v: f64,
    beta_meas_rad: f64,
    x_vs_meas_m: f64,
    p_a_meas_pa: f64,
    p_b_meas_pa: f64,
}

impl BladeReading {
    /// `beta_cmd_rad`: the pitch command held over the interval that just ended;
    /// `u_start_v`, `u_end_v`: the valve voltage the pitch controller sent at the start and at
    /// the end of that interval (the command changes at each call, so the voltage steps there);
    /// `beta_meas_rad`, `x_vs_meas_m`, `p_a_meas_pa`, `p_b_meas_pa`: the pitch encoder, the
    /// spool LVDT and the two chamber pressure transducers at the end of the interval.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        beta_cmd_rad: f64,
        u_start_v: f64,
        u_end_v: f64,
        beta_meas_rad: f64,
        x_vs_meas_m: f64,
        p_a_meas_pa: f64,
        p_b_meas_pa: f64,
    ) -> Self {
        BladeReading {
            beta_cmd_rad,
            u_start_v,
            u_end_v,
            beta_meas_rad,
            x_vs_meas_m,
            p_a_meas_pa,
            p_b_meas_pa,
        }
    }
    pub fn beta_cmd_rad(&self) -> f64 {
        self.beta_cmd_rad
    }
    pub fn u_start_v(&self) -> f64 {
        self.u_start_v
    }
    pub fn u_end_v(&self) -> f64 {
        self.u_end_v
    }
    pub fn beta_meas_rad(&self) -> f64 {
        self.beta_meas_rad
    }
    pub fn x_vs_meas_m(&self) -> f64 {
        self.x_vs_meas_m
    }
    pub fn p_a_meas_pa(&self) -> f64 {
        self.p_a_meas_pa
    }
    pub fn p_b_meas_pa(&self) -> f64 {
        self.p_b_meas_pa
    }
    /// All seven values finite.
    pub fn is_finite(&self) -> bool {
        [
            self.beta_cmd_rad,
            self.u_start_v,
            self.u_end_v,
            self.beta_meas_rad,
            self.x_vs_meas_m,
            self.p_a_meas_pa,
            self.p_b_meas_pa,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}
