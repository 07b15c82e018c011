//! Inputs of `replay` and `track` beyond the plain CSV: OpenFAST text `.out` files, per-blade
//! M_A columns handed to the DLL through its `"records"` source, and synthetic inputs
//! (`harness::synth`). Also the richer `--plot` of a replay, drawn from the DLL's own log.

use std::path::{Path, PathBuf};

use crate::CliResult;
use hydropitch::config::{AeroMomentConfig, Config, Resolved};
use hydropitch::output::outfile::OutFile;
use hydropitch::tools::harness::synth::SynthSpec;
use hydropitch::tools::harness::{self, CommandRow, Moments, TraceRow};
use hydropitch::tools::plot::{self, Panel, Series};

/// Records the harness uses for M_A when the config does not name any (1-based).
pub const DEFAULT_MA_RECORDS: [usize; 3] = [130, 131, 132];

/// A replay's inputs: the trace, per-blade M_A if the input has them, and a description.
pub fn replay_inputs(
    input: Option<&Path>,
    synthetic: Option<&str>,
) -> CliResult<(Vec<TraceRow>, Option<Moments>, String)> {
    if let Some(s) = synthetic {
        let spec = SynthSpec::load(s)?;
        let g = spec.generate();
        let trace = (0..g.time_s.len())
            .map(|k| TraceRow {
                time_s: g.time_s[k],
                gen_speed_radps: g.gen_speed_radps[k],
                pitch_rad: [g.pitch_rad[k]; 3],
                wind_mps: g.wind_mps[k],
            })
            .collect();
        let m = spec.m_a_nm.is_some().then(|| {
            (0..g.time_s.len())
                .map(|k| [g.m_a_nm[0][k], g.m_a_nm[1][k], g.m_a_nm[2][k]])
                .collect()
        });
        return Ok((trace, m, "synthetic input".into()));
    }
    let input = input.ok_or("give --input F or --synthetic SPEC")?;
    let what = input.display().to_string();
    if input.extension().is_some_and(|e| e == "out") {
        let f = OutFile::read(input)?;
        let (trace, m) = harness::trace_from_out(&f, &what)?;
        check_trace(&trace, &what)?;
        return Ok((trace, m, what));
    }
    let t = harness::Table::read(input)?;
    let trace = harness::trace_from_table(&t)?;
    let m = harness::moments_from_table(&t)?;
    check_trace(&trace, &what)?;
    Ok((trace, m, what))
}

fn check_trace(trace: &[TraceRow], what: &str) -> CliResult<()> {
    if trace.is_empty() {
        return Err(format!("{what}: no data rows").into());
    }
    for (i, w) in trace.windows(2).enumerate() {
        if w[1].time_s <= w[0].time_s {
            return Err(format!(
                "{what}: data row {}: time must increase strictly ({} then {})",
                i + 2,
                w[0].time_s,
                w[1].time_s
            )
            .into());
        }
    }
    Ok(())
}

/// A track run's inputs: commands and, from a synthetic spec, per-blade M_A.
pub fn track_inputs(
    command: Option<&Path>,
    synthetic: Option<&str>,
) -> CliResult<(Vec<CommandRow>, Option<Moments>)> {
    if let Some(s) = synthetic {
        let spec = SynthSpec::load(s)?;
        let g = spec.generate();
        if g.time_s.len() < 2 {
            return Err("synthetic input: need at least two samples (duration_s >= dt_s)".into());
        }
        let cmds = (0..g.time_s.len())
            .map(|k| CommandRow {
                t_s: g.time_s[k],
                beta_cmd_rad: g.pitch_rad[k],
                m_a_nm: g.m_a_nm[0][k],
            })
            .collect();
        let m = (0..g.time_s.len())
            .map(|k| [g.m_a_nm[0][k], g.m_a_nm[1][k], g.m_a_nm[2][k]])
            .collect();
        return Ok((cmds, Some(m)));
    }
    let c = command.ok_or("give --command F or --synthetic SPEC")?;
    Ok((harness::read_commands(c)?, None))
}

/// The config a replay with M_A runs under: the given one if its `aero_moment` source is
/// `"records"`; otherwise the same config with `aero_moment` = records 130–132 (scale 1),
/// written to `derived` (the DLL reads a file). Returns (config path for DISCON, records,
/// scale, note for the user).
pub fn records_config(
    cfg: &Config,
    cfg_path: &str,
    derived: &Path,
) -> CliResult<(String, [usize; 3], f64, Option<String>)> {
    if let AeroMomentConfig::Records { records, scale } = cfg.aero_moment {
        return Ok((cfg_path.to_string(), records, scale, None));
    }
    let mut c = cfg.clone();
    c.aero_moment = AeroMomentConfig::Records {
        records: DEFAULT_MA_RECORDS,
        scale: 1.0,
    };
    let text = serde_json::to_string_pretty(&c).map_err(|e| e.to_string())?;
    std::fs::write(derived, text)
        .map_err(|e| format!("{}: cannot write: {e}", derived.display()))?;
    Ok((
        derived.display().to_string(),
        DEFAULT_MA_RECORDS,
        1.0,
        Some(format!(
            "the input has per-blade M_A: running with aero_moment = records {DEFAULT_MA_RECORDS:?} (config written to {})",
            derived.display()
        )),
    ))
}

/// Plot a replay from the DLL's log (hydraulic): wind, generator speed, pitch command and
/// actual per blade, spool and pressures of `faulty` (0-based). Returns false when the log
/// lacks the actuator channels (ideal actuator), so the caller draws its plain plot.
pub fn plot_from_log(
    plot_path: &Path,
    title: &str,
    log: &Path,
    trace: &[TraceRow],
    faulty: usize,
    onsets_s: &[f64],
) -> CliResult<bool> {
    let f = OutFile::read(log)?;
    let what = log.display().to_string();
    if f.find(&format!("Xvs{}", faulty + 1)).is_none() {
        return Ok(false);
    }
    let col = |n: &str| -> CliResult<Vec<f64>> { Ok(f.column(f.need(n, &what)?)) };
    let t = col("Time")?;
    let gs = col("GenSpeed")?;
    let mut beta = Vec::new();
    let mut cmd = Vec::new();
    for b in 1..=3 {
        beta.push(col(&format!("BldPitch{b}"))?);
        cmd.push(col(&format!("BlPitchC{b}"))?);
    }
    let (fb, xvs, pa, pb) = (
        faulty + 1,
        col(&format!("Xvs{}", faulty + 1))?,
        col(&format!("PA{}", faulty + 1))?,
        col(&format!("PB{}", faulty + 1))?,
    );
    let tw: Vec<f64> = trace.iter().map(|r| r.time_s).collect();
    let w: Vec<f64> = trace.iter().map(|r| r.wind_mps).collect();
    let pitch = plot::pitch_and_commands(&t, &beta, &cmd);
    let labels = blade_labels(fb);
    let mut panels = Vec::new();
    if w.iter().any(|&v| v != 0.0) {
        panels.push(Panel {
            y_label: "wind (m/s)",
            series: vec![Series {
                name: "input",
                x: &tw,
                y: &w,
            }],
        });
    }
    panels.push(Panel {
        y_label: "generator speed (rpm)",
        series: vec![Series {
            name: "GenSpeed",
            x: &t,
            y: &gs,
        }],
    });
    panels.push(Panel {
        y_label: "pitch (deg)",
        series: pitch,
    });
    panels.extend(blade_panels(&labels, &t, &xvs, &pa, &pb));
    plot::panels_marked(plot_path, title, "time (s)", &panels, onsets_s)?;
    Ok(true)
}

/// The y labels of [`blade_panels`] for blade `blade` (1-based).
pub fn blade_labels(blade: usize) -> [String; 2] {
    [
        format!("spool blade {blade} (mm)"),
        format!("pressure blade {blade} (bar)"),
    ]
}

/// One blade's actuator panels of the replay and simulate plots: spool position x_vs (mm),
/// then the chamber pressures p_A and p_B (bar), over the times `t`.
pub fn blade_panels<'a>(
    labels: &'a [String; 2],
    t: &'a [f64],
    x_vs_mm: &'a [f64],
    p_a_bar: &'a [f64],
    p_b_bar: &'a [f64],
) -> [Panel<'a>; 2] {
    [
        Panel {
            y_label: &labels[0],
            series: vec![Series {
                name: "x_vs",
                x: t,
                y: x_vs_mm,
            }],
        },
        Panel {
            y_label: &labels[1],
            series: vec![
                Series {
                    name: "p_A",
                    x: t,
                    y: p_a_bar,
                },
                Series {
                    name: "p_B",
                    x: t,
                    y: p_b_bar,
                },
            ],
        },
    ]
}

/// The blade the plots show the actuator of (0-based): the first configured fault's, else
/// blade 1.
pub fn faulty_blade(resolved: &Resolved) -> usize {
    resolved
        .faults
        .faults
        .first()
        .map(|f| f.blade)
        .unwrap_or(0)
        .min(2)
}

/// The fault onsets (s) the plots mark, in time order without repeats.
pub fn onsets(faults: &hydropitch::model::faults::FaultSet) -> Vec<f64> {
    let mut t: Vec<f64> = faults.faults.iter().map(|f| f.t_on_s).collect();
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

/// `<out>` with `.records.json` in place of its extension.
pub fn derived_config_path(out: &Path) -> PathBuf {
    out.with_extension("records.json")
}
