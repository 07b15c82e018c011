//! The built-in engine: the closed loop of `hydropitch simulate` (the built-in NREL 5-MW rotor
//! around the DLL's own session) run for one case.

use std::path::Path;

use super::engine::{CaseOutputs, Engine};
use super::matrix::{Case, MatrixFile};

pub struct Builtin {
    cost: f64,
}

/// CPU seconds per simulated second of the built-in rotor on the development machine.
pub const MEASURED_COST_S_PER_SIM_S: f64 = 0.01;

impl Builtin {
    pub fn new(m: &MatrixFile) -> Result<Builtin, String> {
        Ok(Builtin {
            cost: m
                .builtin_cost_s_per_sim_s
                .unwrap_or(MEASURED_COST_S_PER_SIM_S),
        })
    }
}

impl Engine for Builtin {
    fn name(&self) -> &'static str {
        "builtin"
    }
    fn cost_s_per_sim_s(&self) -> f64 {
        self.cost
    }
    fn prepare(&self) -> Result<(), String> {
        Err(
            "the built-in engine needs `hydropitch simulate`, which this build does not have yet"
                .into(),
        )
    }
    fn run(&self, _case: &Case, _dir: &Path) -> Result<CaseOutputs, String> {
        Err(
            "the built-in engine needs `hydropitch simulate`, which this build does not have yet"
                .into(),
        )
    }
}
