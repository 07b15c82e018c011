//! The hydraulic actuators of one turbine advanced through time under a fault schedule: the
//! three-blade [`HydraulicBank`], the [`FaultSet`] that turns into a [`ValveCondition`] per
//! interval, and the e_IEBP windows (eq 22). The DLL's session and the harness's `track` and
//! `step` commands all advance the actuators through this one type.
//!
//! [`ValveCondition`]: super::ValveCondition

use serde::{Deserialize, Serialize};

use super::{HydraulicBank, HydraulicParams};
use crate::model::faults::FaultSet;

/// The hydraulic actuators of one turbine with their fault schedule and e_IEBP windows.
/// The DLL (through `Session`) and the harness's `track` and `step` commands all advance
/// the actuators through this one type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HydraulicPlant {
    pub params: Box<HydraulicParams>,
    pub bank: HydraulicBank,
    pub faults: FaultSet,
    /// Time the plant has reached (s).
    pub time_s: f64,
    /// Start of each blade's e_IEBP window (s).
    pub iebp_from_s: [f64; 3],
    /// ∫(β−β_C)² dt at the start of each window, once reached.
    iebp_base: [Option<f64>; 3],
    /// Fault bitmask per blade over the last interval.
    pub fault_codes: [u32; 3],
}

impl HydraulicPlant {
    /// Actuators at rest at `beta0_rad` at time `t0_s`. `iebp_from_s` overrides the default
    /// e_IEBP window start (first onset on the blade, else on any blade, else `t0_s`).
    pub fn new(
        params: Box<HydraulicParams>,
        faults: FaultSet,
        iebp_from_s: Option<f64>,
        t0_s: f64,
        beta0_rad: [f64; 3],
        m_a_nm: [f64; 3],
    ) -> Self {
        let bank = HydraulicBank::new(&params, beta0_rad, m_a_nm);
        let iebp_from_s = Self::iebp_window_starts(&faults, iebp_from_s, t0_s);
        let mut plant = HydraulicPlant {
            params,
            bank,
            faults,
            time_s: t0_s,
            iebp_from_s,
            iebp_base: [None; 3],
            fault_codes: [0; 3],
        };
        plant.mark_iebp();
        plant.fault_codes = plant.faults.conditions_at(t0_s).1;
        plant
    }

    /// Start of each blade's e_IEBP window (s): `iebp_from_s` if given, else the first fault
    /// onset on that blade, else on any blade, else `t0_s`.
    pub fn iebp_window_starts(faults: &FaultSet, iebp_from_s: Option<f64>, t0_s: f64) -> [f64; 3] {
        let any = faults.first_onset_any();
        let from = |b: usize| {
            iebp_from_s
                .or(faults.first_onset(b))
                .or(any)
                .unwrap_or(t0_s)
        };
        [from(0), from(1), from(2)]
    }

    fn mark_iebp(&mut self) {
        for b in 0..3 {
            if self.iebp_base[b].is_none() && self.time_s >= self.iebp_from_s[b] {
                self.iebp_base[b] = Some(self.bank.blades[b].sq_err_integral_rad2s);
            }
        }
    }

    /// Advance to `t1_s` holding the command and M_A; intervals are split at fault events and
    /// e_IEBP window starts so that each falls on a sub-step edge. Does not allocate.
    pub fn advance_to(&mut self, t1_s: f64, beta_cmd_rad: [f64; 3], m_a_nm: [f64; 3]) {
        let mut t = self.time_s;
        while t < t1_s {
            let mut seg_end = self.faults.next_event_in(t, t1_s).unwrap_or(t1_s);
            for &w in &self.iebp_from_s {
                if w > t && w < seg_end {
                    seg_end = w;
                }
            }
            let (cond, codes) = self.faults.conditions_at(t);
            self.fault_codes = codes;
            self.bank
                .advance(&self.params, seg_end - t, beta_cmd_rad, m_a_nm, &cond);
            t = seg_end;
            self.time_s = t;
            self.mark_iebp();
        }
        self.time_s = t1_s.max(self.time_s);
    }

    /// e_IEBP (eq 22) per blade so far (rad²·s); 0 before the window opens.
    pub fn e_iebp_rad2s(&self) -> [f64; 3] {
        let mut e = [0.0; 3];
        for (b, v) in e.iter_mut().enumerate() {
            if let Some(base) = self.iebp_base[b] {
                *v = self.bank.blades[b].sq_err_integral_rad2s - base;
            }
        }
        e
    }
}
