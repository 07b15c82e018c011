//! What the detector is given each call, per blade: the signals a real pitch system has —
//! the command β_C, the valve voltage the pitch controller sends, and four sensor readings.
//!
//! **By construction it cannot carry fault state or model internals.** The type is seven
//! `f64`s and nothing else (checked by `size_of` in the tests); its fields are private, and the
//! only constructor, [`BladeReading::new`], takes those seven numbers by name. There is no
//! field, generic parameter or reference through which a fault list, a `ValveCondition`, the
//! actuator's `BladeState` or the PI integrator could reach the detector. The detector core
//! (`spool.rs`, `blade.rs`, `mod.rs`) also does not import `crate::model::faults` or the actuator's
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
    /// All seven values finite: v − v is +0 for a finite v and NaN for ±∞ and NaN, so the sum
    /// of the seven differences is +0 exactly when all are finite (a NaN term makes it NaN;
    /// +0 + +0 = +0). The same answer as testing each with `f64::is_finite`, in fewer
    /// instructions (test `is_finite_is_every_value_finite`).
    pub fn is_finite(&self) -> bool {
        // v − v is the point (clippy's `eq_op`): +0 for a finite v, NaN otherwise.
        #[allow(clippy::eq_op)]
        let d = |v: f64| v - v;
        let sum = (d(self.beta_cmd_rad) + d(self.u_start_v))
            + (d(self.u_end_v) + d(self.beta_meas_rad))
            + (d(self.x_vs_meas_m) + d(self.p_a_meas_pa))
            + d(self.p_b_meas_pa);
        sum == 0.0
    }

    /// A quick test of the three readings of a call: true only if all 21 values are finite
    /// (then [`BladeReading::is_finite`] is true for each). Their sum s is finite when all
    /// are and no partial sum overflows, so s − s = +0; a NaN makes s NaN, and an infinity
    /// makes it ±∞ or NaN, s − s NaN. False may also come for finite values whose sum
    /// overflows: the caller then asks each reading (test
    /// `all_finite_quick_means_each_is_finite`). Two lanes at a time, ten additions for the
    /// three readings' 21 values where `is_finite` takes thirteen operations for each.
    #[inline(always)]
    pub fn all_finite_quick(r: &[BladeReading; 3]) -> bool {
        use super::lanes::F2;
        let pair = |a: f64, b: f64| F2::new(a, b);
        let [a, b, c] = r;
        let s = pair(a.beta_cmd_rad, a.u_start_v)
            .add(pair(a.u_end_v, a.beta_meas_rad))
            .add(pair(a.x_vs_meas_m, a.p_a_meas_pa))
            .add(pair(a.p_b_meas_pa, b.beta_cmd_rad))
            .add(pair(b.u_start_v, b.u_end_v))
            .add(pair(b.beta_meas_rad, b.x_vs_meas_m))
            .add(pair(b.p_a_meas_pa, b.p_b_meas_pa))
            .add(pair(c.beta_cmd_rad, c.u_start_v))
            .add(pair(c.u_end_v, c.beta_meas_rad))
            .add(pair(c.x_vs_meas_m, c.p_a_meas_pa))
            .lanes();
        let sum = (s[0] + s[1]) + c.p_b_meas_pa;
        // s − s is the point (clippy's `eq_op`): +0 for a finite s, NaN otherwise.
        #[allow(clippy::eq_op)]
        let d = sum - sum;
        d == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::BladeReading;

    /// `is_finite` is `f64::is_finite` of every one of the seven values: each value in turn set
    /// to each special and ordinary value, the others finite (including the extremes, whose
    /// differences and sums must not overflow), and pairs of non-finite values.
    #[test]
    fn is_finite_is_every_value_finite() {
        let values = [
            0.0,
            -0.0,
            1.5,
            -2.75e7,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        let make = |v: [f64; 7]| BladeReading::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
        let mut checked = 0;
        for base in [0.0, f64::MAX, -f64::MAX, 1e-300] {
            for i in 0..7 {
                for &x in &values {
                    for j in 0..7 {
                        for &y in &values {
                            let mut v = [base; 7];
                            v[i] = x;
                            v[j] = y;
                            let expect = v.iter().all(|a| a.is_finite());
                            assert_eq!(make(v).is_finite(), expect, "{v:?}");
                            checked += usize::from(!expect);
                        }
                    }
                }
            }
        }
        assert!(checked > 1000);
    }

    /// `all_finite_quick` is true only where every reading `is_finite`, and true for ordinary
    /// finite readings: each of the 21 values in turn set to each special and ordinary value,
    /// over bases of zeros, ordinary values and extremes (whose sum overflows: false there is
    /// allowed, as the caller then asks each reading).
    #[test]
    fn all_finite_quick_means_each_is_finite() {
        let values = [
            0.0,
            -0.0,
            1.5,
            -2.75e7,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        let make = |v: &[f64]| BladeReading::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
        let mut quick_true = 0;
        for base in [0.0, 1.0e-3, -3.4e6, f64::MAX, -f64::MAX] {
            for i in 0..21 {
                for &x in &values {
                    for j in [0, 6, 10, 20] {
                        for &y in &[1.0, f64::INFINITY, f64::NAN, f64::MAX] {
                            let mut v = [base; 21];
                            v[i] = x;
                            v[j] = y;
                            let r = [make(&v[0..7]), make(&v[7..14]), make(&v[14..21])];
                            let each = r.iter().all(|r| r.is_finite());
                            let quick = BladeReading::all_finite_quick(&r);
                            assert!(!quick || each, "{v:?}");
                            quick_true += usize::from(quick);
                        }
                    }
                }
            }
        }
        assert!(quick_true > 500);
        let ordinary: Vec<f64> = (0..21).map(|k| (k as f64 - 10.0) * 1.0e5 + 0.25).collect();
        let r = [
            make(&ordinary[0..7]),
            make(&ordinary[7..14]),
            make(&ordinary[14..21]),
        ];
        assert!(BladeReading::all_finite_quick(&r));
    }
}
