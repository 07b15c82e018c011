//! The three hydraulic actuators driven by a pitch-command series ([`track`]) or a step
//! ([`step`], the paper's Figure 8 test), through [`HydraulicPlant`], the same type the DLL's
//! session advances.

use crate::model::actuator::{BladeSnapshot, HydraulicParams, HydraulicPlant, StepSample};
use crate::model::faults::FaultSet;
use crate::model::integrate::Stats;

use std::io::Write;
use std::path::Path;

use super::io::{create, CommandRow, DataError};

/// One output sample of the actuator runs: the command at this time and the three blades.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackRow {
    pub t_s: f64,
    pub beta_cmd_rad: f64,
    /// The command row's M_A (N·m); the moment each blade is under is in `blades`.
    pub m_a_nm: f64,
    pub blades: [BladeSnapshot; 3],
}

fn sample(p: &HydraulicPlant, beta_cmd_rad: f64, m_a_nm: f64, blade_m_a_nm: [f64; 3]) -> TrackRow {
    TrackRow {
        t_s: p.time_s,
        beta_cmd_rad,
        m_a_nm,
        blades: p.snapshot(blade_m_a_nm),
    }
}

/// Drive all three actuators with a command series. Each sample is held until the next
/// (zero-order hold, as the DLL holds the controller's command over a call interval); the
/// actuators start at rest at the first command under the first M_A.
pub fn track(
    params: Box<HydraulicParams>,
    faults: FaultSet,
    iebp_from_s: Option<f64>,
    cmds: &[CommandRow],
) -> (Vec<TrackRow>, [f64; 3]) {
    let (rows, e, _) = track_with_stats(params, faults, iebp_from_s, cmds);
    (rows, e)
}

/// [`track`], also returning the integrator counters summed over the three blades.
pub fn track_with_stats(
    params: Box<HydraulicParams>,
    faults: FaultSet,
    iebp_from_s: Option<f64>,
    cmds: &[CommandRow],
) -> (Vec<TrackRow>, [f64; 3], Stats) {
    let c0 = cmds[0];
    let plant = HydraulicPlant::new(
        params,
        faults,
        iebp_from_s,
        c0.t_s,
        [c0.beta_cmd_rad; 3],
        [c0.m_a_nm; 3],
    );
    drive(plant, cmds)
}

/// [`track`] with a different M_A on each blade: `m_a_nm[k]` is held with `cmds[k]` (the
/// commands' own `m_a_nm` is then only reported). Synthetic inputs (`harness::synth`) use it.
pub fn track_with_moments(
    params: Box<HydraulicParams>,
    faults: FaultSet,
    iebp_from_s: Option<f64>,
    cmds: &[CommandRow],
    m_a_nm: &[[f64; 3]],
) -> (Vec<TrackRow>, [f64; 3]) {
    assert_eq!(cmds.len(), m_a_nm.len(), "one M_A triple per command row");
    let c0 = cmds[0];
    let mut plant = HydraulicPlant::new(
        params,
        faults,
        iebp_from_s,
        c0.t_s,
        [c0.beta_cmd_rad; 3],
        m_a_nm[0],
    );
    let mut rows = Vec::with_capacity(cmds.len());
    rows.push(sample(
        &plant,
        cmds[0].beta_cmd_rad,
        cmds[0].m_a_nm,
        m_a_nm[0],
    ));
    for k in 1..cmds.len() {
        let (held, next) = (cmds[k - 1], cmds[k]);
        plant.advance_to(next.t_s, [held.beta_cmd_rad; 3], m_a_nm[k - 1]);
        rows.push(sample(&plant, next.beta_cmd_rad, next.m_a_nm, m_a_nm[k]));
    }
    let e = plant.e_iebp_rad2s();
    (rows, e)
}

fn drive(mut plant: HydraulicPlant, cmds: &[CommandRow]) -> (Vec<TrackRow>, [f64; 3], Stats) {
    let mut rows = Vec::with_capacity(cmds.len());
    let c0 = cmds[0];
    rows.push(sample(&plant, c0.beta_cmd_rad, c0.m_a_nm, [c0.m_a_nm; 3]));
    for w in cmds.windows(2) {
        let (held, next) = (w[0], w[1]);
        plant.advance_to(next.t_s, [held.beta_cmd_rad; 3], [held.m_a_nm; 3]);
        rows.push(sample(
            &plant,
            next.beta_cmd_rad,
            next.m_a_nm,
            [next.m_a_nm; 3],
        ));
    }
    let e = plant.e_iebp_rad2s();
    let mut s = Stats::default();
    for b in &plant.bank.blades {
        s.add(&b.stats);
    }
    (rows, e, s)
}

/// A step of the pitch command from `from_rad` to `to_rad` at t = 0 with M_A = `m_a_nm`:
/// the actuators start at rest at `from_rad` and see `to_rad` from t = 0; sampled every
/// `sample_s` for `duration_s` (the paper's Figure 8 test).
pub fn step(
    params: Box<HydraulicParams>,
    from_rad: f64,
    to_rad: f64,
    m_a_nm: f64,
    duration_s: f64,
    sample_s: f64,
) -> Vec<TrackRow> {
    let n = (duration_s / sample_s).round() as usize;
    let cmds: Vec<CommandRow> = (0..=n)
        .map(|k| CommandRow {
            t_s: k as f64 * sample_s,
            beta_cmd_rad: to_rad,
            m_a_nm,
        })
        .collect();
    let plant = HydraulicPlant::new(
        params,
        FaultSet::default(),
        None,
        0.0,
        [from_rad; 3],
        [m_a_nm; 3],
    );
    drive(plant, &cmds).0
}

/// Step-response metrics of one blade of a [`step`] run (samples every `sample_s`).
pub fn step_metrics(
    rows: &[TrackRow],
    blade: usize,
    from_rad: f64,
    to_rad: f64,
    u_max_v: f64,
    sample_s: f64,
) -> crate::model::actuator::StepMetrics {
    let samples: Vec<StepSample> = rows
        .iter()
        .map(|r| StepSample {
            t_s: r.t_s,
            beta_cmd_rad: r.beta_cmd_rad,
            blade: r.blades[blade],
        })
        .collect();
    crate::model::actuator::step_metrics(&samples, from_rad, to_rad, u_max_v, sample_s)
}

/// Write actuator results as CSV, SI units. Columns: `t`, then per blade `beta{b}`,
/// `x_vs{b}`, `u{b}`, `p_A{b}`, `p_B{b}` (the documented contract), then `beta_cmd`, `M_A`,
/// `fault{b}` and `e_iebp{b}` (additions, documented in `docs/reference/cli.md`).
pub fn write_track_csv(path: &Path, rows: &[TrackRow]) -> Result<(), DataError> {
    let (mut w, io) = create(path)?;
    let mut h = vec!["t".to_string()];
    for n in ["beta", "x_vs", "u", "p_A", "p_B"] {
        for b in 1..=3 {
            h.push(format!("{n}{b}"));
        }
    }
    h.push("beta_cmd".into());
    h.push("M_A".into());
    for n in ["fault", "e_iebp"] {
        for b in 1..=3 {
            h.push(format!("{n}{b}"));
        }
    }
    writeln!(w, "{}", h.join(",")).map_err(io)?;
    for r in rows {
        write!(w, "{:.6}", r.t_s).map_err(io)?;
        let b = &r.blades;
        let per_blade: [fn(&BladeSnapshot) -> f64; 5] = [
            |s| s.beta_rad,
            |s| s.x_vs_m,
            |s| s.u_v,
            |s| s.p_a_pa,
            |s| s.p_b_pa,
        ];
        for f in per_blade {
            for s in b {
                write!(w, ",{:.9e}", f(s)).map_err(io)?;
            }
        }
        write!(w, ",{:.9e},{:.6e}", r.beta_cmd_rad, r.m_a_nm).map_err(io)?;
        for s in b {
            write!(w, ",{}", s.fault_code).map_err(io)?;
        }
        for s in b {
            write!(w, ",{:.6e}", s.e_iebp_rad2s).map_err(io)?;
        }
        writeln!(w).map_err(io)?;
    }
    w.flush().map_err(io)
}
