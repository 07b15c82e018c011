//! Helpers of the closed-loop tests on the built-in rotor (`harness::simulate`): a
//! configuration with the DLL's own log switched off, one run, and class-C turbulence.

#![allow(dead_code)]

use std::path::Path;

use hydropitch::config::{Config, Resolved};
use hydropitch::model::sim::{Turbulence, TurbulenceClass, Wind};
use hydropitch::tools::harness::simulate::{simulate, SimResult, SimSpec};

/// `json` resolved as the parameter file `t.json`, without the DLL's log.
pub fn resolved(json: &str) -> Resolved {
    let mut c = Config::from_json(json, Path::new("t.json")).unwrap();
    c.log.enabled = false;
    c.resolve(Path::new("t.json")).unwrap()
}

/// The closed loop on `json` for `duration_s` (turbine name `outname`).
pub fn run(json: &str, wind: &Wind, duration_s: f64, outname: &str) -> SimResult {
    simulate(
        resolved(json),
        &SimSpec {
            wind,
            duration_s,
            outname,
            config_file: Path::new("t.json"),
        },
        &mut |_| {},
    )
    .unwrap()
}

/// IEC class-C Kaimal turbulence of mean `v` (m/s), `seed`, `t` seconds, on the built-in
/// rotor (hub 90 m, radius 63 m).
pub fn turbulent(v: f64, seed: u64, t: f64) -> Wind {
    Wind::Turbulent(Box::new(Turbulence::generate(
        v,
        TurbulenceClass::C,
        seed,
        t,
        90.0,
        63.0,
    )))
}

/// First time blade `b` (0-based) alarmed in `r`, with the class it reported (`FaultClass<b>`).
pub fn first_alarm(r: &SimResult, b: usize) -> Option<(f64, u32)> {
    r.rows.iter().find_map(|x| {
        let d = x.detector.unwrap()[b];
        (d.alarm == 1).then_some((x.time_s, d.fault_class))
    })
}
