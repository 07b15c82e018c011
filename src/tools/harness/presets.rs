//! The preset campaign: the paper's Table 7 experiment on the stand-alone actuators, every
//! named fault preset run on one blade against the fault-free case.

use crate::model::actuator::HydraulicParams;
use crate::model::faults::FaultSet;
use crate::util::error::ConfigError;

use super::io::CommandRow;
use super::track::track;

/// e_IEBP of one fault case in a preset campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// `fault-free` or the preset name.
    pub name: String,
    /// e_IEBP per blade (rad²·s) from `t_on_s` to the end.
    pub e_iebp_rad2s: [f64; 3],
}

/// The cases of the Table 7 experiment: fault-free, then every named preset on `blade` (1–3)
/// from `t_on_s`, each resolved against the plant's fault limits.
pub fn fault_cases(
    params: &HydraulicParams,
    blade: i64,
    t_on_s: f64,
) -> Result<Vec<(String, FaultSet)>, ConfigError> {
    let limits = crate::config::fault_limits(params);
    let mut cases: Vec<(String, FaultSet)> = vec![("fault-free".to_string(), FaultSet::default())];
    for (name, _, _) in crate::model::faults::PRESETS {
        let e = crate::model::faults::FaultEntry {
            blade,
            kind: None,
            preset: Some(name.to_string()),
            t_on_s,
            t_off_s: None,
            friction_mps2: None,
            spool_m: None,
            k_u_m_per_v: None,
        };
        let set = FaultSet::from_entries(&[e], &limits)?;
        cases.push((name.to_string(), set));
    }
    Ok(cases)
}

/// The paper's Table 7 experiment on a stand-alone actuator: the command series run fault-free
/// and with each named preset on `blade` (1–3) from `t_on_s`, e_IEBP from `t_on_s` to the end.
/// Cases run on parallel threads; each is an independent plant.
pub fn preset_campaign(
    params: &HydraulicParams,
    cmds: &[CommandRow],
    blade: i64,
    t_on_s: f64,
) -> Result<Vec<CaseResult>, ConfigError> {
    let cases = fault_cases(params, blade, t_on_s)?;
    let results: Vec<CaseResult> = std::thread::scope(|s| {
        let handles: Vec<_> = cases
            .into_iter()
            .map(|(name, set)| {
                let p = Box::new(params.clone());
                s.spawn(move || CaseResult {
                    name,
                    e_iebp_rad2s: track(p, set, Some(t_on_s), cmds).1,
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("campaign case panicked"))
            .collect()
    });
    Ok(results)
}
