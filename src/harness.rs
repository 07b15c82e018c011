//! The command-line harness's engine, in the library so that tests run exactly what the
//! `hydropitch` binary runs.
//!
//! - [`replay`] drives recorded or synthetic controller inputs through the exported `DISCON`
//!   symbol itself, with an avrSWAP array kept across calls as OpenFAST does.
//! - [`track`] and [`step`] drive the three hydraulic actuators through
//!   [`HydraulicPlant`], the same type the DLL's session advances.
//!
//! Owns input parsing (CSV, optionally gzipped) and CSV output; no physics of its own.

pub mod simulate;
pub mod synth;

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

use crate::actuator::HydraulicParams;
use crate::faults::FaultSet;
use crate::ffi::host::Host;
use crate::session::HydraulicPlant;

/// The built-in controller input: NREL's above-rated 600-s trace (see `fixtures/README.md`).
pub const BUILTIN_TRACE_GZ: &[u8] =
    include_bytes!("../fixtures/nrel-baseline/above_rated_600s.in.csv.gz");

/// A CSV table: header names and numeric rows.
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parse CSV text (comma separated, one header row). `what` names the source in errors.
    pub fn parse(reader: impl Read, what: &str) -> Result<Table, String> {
        let mut lines = BufReader::new(reader).lines();
        let header = lines
            .next()
            .ok_or_else(|| format!("{what}: empty file"))?
            .map_err(|e| format!("{what}: {e}"))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            let l = l.map_err(|e| format!("{what}: {e}"))?;
            if l.trim().is_empty() {
                continue;
            }
            let row: Result<Vec<f64>, String> = l
                .split(',')
                .enumerate()
                .map(|(j, v)| {
                    v.trim().parse::<f64>().map_err(|_| {
                        format!(
                            "{what}: line {}: column `{}` = \"{}\" is not a number",
                            i + 2,
                            names.get(j).map(String::as_str).unwrap_or("?"),
                            v.trim()
                        )
                    })
                })
                .collect();
            let row = row?;
            if row.len() != names.len() {
                return Err(format!(
                    "{what}: line {}: {} values for {} columns",
                    i + 2,
                    row.len(),
                    names.len()
                ));
            }
            if let Some((j, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(format!(
                    "{what}: line {}: column `{}` = {v} is not finite",
                    i + 2,
                    names[j]
                ));
            }
            rows.push(row);
        }
        Ok(Table { names, rows })
    }

    /// Read a CSV file; `.gz` files are decompressed.
    pub fn read(path: &Path) -> Result<Table, String> {
        let what = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|e| format!("{what}: cannot read: {e}"))?;
        if path.extension().is_some_and(|e| e == "gz") {
            Table::parse(flate2::read::GzDecoder::new(f), &what)
        } else {
            Table::parse(f, &what)
        }
    }

    pub fn col(&self, name: &str, what: &str) -> Result<usize, String> {
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            format!(
                "{what}: no column `{name}` (columns: {})",
                self.names.join(", ")
            )
        })
    }
}

/// One row of controller input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceRow {
    pub time_s: f64,
    pub gen_speed_radps: f64,
    pub pitch_rad: [f64; 3],
    pub wind_mps: f64,
}

/// Read a controller-input trace: columns `time_s`, `genspeed_radps`, `pitch1_rad`,
/// `pitch2_rad`, `pitch3_rad`, and optionally `wind_mps`.
pub fn trace_from_table(t: &Table, what: &str) -> Result<Vec<TraceRow>, String> {
    let c = [
        t.col("time_s", what)?,
        t.col("genspeed_radps", what)?,
        t.col("pitch1_rad", what)?,
        t.col("pitch2_rad", what)?,
        t.col("pitch3_rad", what)?,
    ];
    let w = t.col("wind_mps", what).ok();
    Ok(t.rows
        .iter()
        .map(|r| TraceRow {
            time_s: r[c[0]],
            gen_speed_radps: r[c[1]],
            pitch_rad: [r[c[2]], r[c[3]], r[c[4]]],
            wind_mps: w.map(|w| r[w]).unwrap_or(0.0),
        })
        .collect())
}

/// The built-in trace.
pub fn builtin_trace() -> Vec<TraceRow> {
    let t = Table::parse(
        flate2::read::GzDecoder::new(BUILTIN_TRACE_GZ),
        "built-in trace",
    )
    .expect("built-in trace parses");
    trace_from_table(&t, "built-in trace").expect("built-in trace has its columns")
}

/// What the host feeds back in records 4/33/34.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedback {
    /// The previous call's records 42–44, as OpenFAST does with ElastoDyn `PitchDOF = False`.
    Echo,
    /// The trace's own pitch columns.
    Trace,
}

/// One DISCON call's results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayRow {
    pub time_s: f64,
    pub status: i32,
    pub avi_fail: i32,
    pub pitch_rad: [f64; 3],
    pub gen_torque_nm: f64,
}

/// The result of a replay: every call's outputs and every non-empty message.
pub struct Replay {
    pub rows: Vec<ReplayRow>,
    pub messages: Vec<(usize, i32, String)>,
}

/// Replay `trace` through the exported `DISCON`, with one avrSWAP array kept for the whole
/// run (records filled as OpenFAST fills them), status 0 on the first call, 1 after, and a
/// final −1 call. `config` is the parameter file ("" for built-in defaults); `outname` the
/// turbine name (the log goes to `<outname>.hydropitch.out` unless the config says otherwise).
/// Stops at the first call that returns aviFAIL < 0, as OpenFAST does.
pub fn replay(
    trace: &[TraceRow],
    config: &str,
    outname: &str,
    dt_s: f64,
    feedback: Feedback,
) -> Result<Replay, String> {
    let mut h = Host::new(config, outname)?;
    let mut out = Replay {
        rows: Vec::with_capacity(trace.len()),
        messages: Vec::new(),
    };
    for (i, r) in trace.iter().enumerate() {
        let status = if i == 0 { 0 } else { 1 };
        h.set(1, status as f32);
        h.set(2, r.time_s as f32);
        h.set(3, dt_s as f32);
        let pitch = match feedback {
            Feedback::Echo if i > 0 => [h.get(42), h.get(43), h.get(44)],
            _ => [
                r.pitch_rad[0] as f32,
                r.pitch_rad[1] as f32,
                r.pitch_rad[2] as f32,
            ],
        };
        h.set(4, pitch[0]);
        h.set(33, pitch[1]);
        h.set(34, pitch[2]);
        h.set(20, r.gen_speed_radps as f32);
        h.set(21, (r.gen_speed_radps / 97.0) as f32);
        h.set(27, r.wind_mps as f32);
        let (fail, text) = h.call();
        if !text.is_empty() {
            out.messages.push((i, fail, text.clone()));
        }
        if fail < 0 {
            h.set(1, -1.0);
            h.call();
            return Err(format!(
                "call {i} at t = {} s: aviFAIL = {fail}: {text}",
                r.time_s
            ));
        }
        out.rows.push(ReplayRow {
            time_s: r.time_s,
            status,
            avi_fail: fail,
            pitch_rad: [h.get(42) as f64, h.get(43) as f64, h.get(44) as f64],
            gen_torque_nm: h.get(47) as f64,
        });
    }
    h.set(1, -1.0);
    let (fail, text) = h.call();
    if fail < 0 {
        return Err(format!("final call: aviFAIL = {fail}: {text}"));
    }
    Ok(out)
}

/// Write replay results as CSV: `time_s,status,aviFAIL,pitch1_rad,pitch2_rad,pitch3_rad,gen_torque_Nm`.
pub fn write_replay_csv(path: &Path, r: &Replay) -> Result<(), String> {
    let f = std::fs::File::create(path)
        .map_err(|e| format!("{}: cannot create: {e}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    writeln!(
        w,
        "time_s,status,aviFAIL,pitch1_rad,pitch2_rad,pitch3_rad,gen_torque_Nm"
    )
    .map_err(io)?;
    for x in &r.rows {
        writeln!(
            w,
            "{},{},{},{:.9e},{:.9e},{:.9e},{:.6}",
            x.time_s,
            x.status,
            x.avi_fail,
            x.pitch_rad[0],
            x.pitch_rad[1],
            x.pitch_rad[2],
            x.gen_torque_nm
        )
        .map_err(io)?;
    }
    w.flush().map_err(io)
}

/// One sample of a pitch command series: `t` (s), `beta_cmd` (rad), `M_A` (N·m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandRow {
    pub t_s: f64,
    pub beta_cmd_rad: f64,
    pub m_a_nm: f64,
}

/// Read a command series (CSV, header row, columns `t`, `beta_cmd`, `M_A`; `.gz` allowed).
pub fn read_commands(path: &Path) -> Result<Vec<CommandRow>, String> {
    let what = path.display().to_string();
    let t = Table::read(path)?;
    let (ct, cb, cm) = (
        t.col("t", &what)?,
        t.col("beta_cmd", &what)?,
        t.col("M_A", &what)?,
    );
    let rows: Vec<CommandRow> = t
        .rows
        .iter()
        .map(|r| CommandRow {
            t_s: r[ct],
            beta_cmd_rad: r[cb],
            m_a_nm: r[cm],
        })
        .collect();
    if rows.len() < 2 {
        return Err(format!("{what}: need at least two rows"));
    }
    for w in rows.windows(2) {
        if w[1].t_s <= w[0].t_s {
            return Err(format!(
                "{what}: column `t` must increase strictly (t = {} then {})",
                w[0].t_s, w[1].t_s
            ));
        }
    }
    Ok(rows)
}

/// One output sample of the actuator runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackRow {
    pub t_s: f64,
    pub beta_cmd_rad: f64,
    pub m_a_nm: f64,
    pub beta_rad: [f64; 3],
    pub x_vs_m: [f64; 3],
    pub u_v: [f64; 3],
    pub p_a_pa: [f64; 3],
    pub p_b_pa: [f64; 3],
    pub fault: [u32; 3],
    pub e_iebp_rad2s: [f64; 3],
}

fn sample(p: &HydraulicPlant, beta_cmd_rad: f64, m_a_nm: f64) -> TrackRow {
    let b = &p.bank.blades;
    TrackRow {
        t_s: p.time_s,
        beta_cmd_rad,
        m_a_nm,
        beta_rad: [b[0].beta_rad, b[1].beta_rad, b[2].beta_rad],
        x_vs_m: [b[0].x_vs_m, b[1].x_vs_m, b[2].x_vs_m],
        u_v: [b[0].u_v, b[1].u_v, b[2].u_v],
        p_a_pa: [b[0].p_a_pa, b[1].p_a_pa, b[2].p_a_pa],
        p_b_pa: [b[0].p_b_pa, b[1].p_b_pa, b[2].p_b_pa],
        fault: p.fault_codes,
        e_iebp_rad2s: p.e_iebp_rad2s(),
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

fn drive(mut plant: HydraulicPlant, cmds: &[CommandRow]) -> (Vec<TrackRow>, [f64; 3]) {
    let mut rows = Vec::with_capacity(cmds.len());
    rows.push(sample(&plant, cmds[0].beta_cmd_rad, cmds[0].m_a_nm));
    for w in cmds.windows(2) {
        let (held, next) = (w[0], w[1]);
        plant.advance_to(next.t_s, [held.beta_cmd_rad; 3], [held.m_a_nm; 3]);
        rows.push(sample(&plant, next.beta_cmd_rad, next.m_a_nm));
    }
    let e = plant.e_iebp_rad2s();
    (rows, e)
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
) -> crate::actuator::StepMetrics {
    let samples: Vec<crate::actuator::StepSample> = rows
        .iter()
        .map(|r| crate::actuator::StepSample {
            t_s: r.t_s,
            beta_cmd_rad: r.beta_cmd_rad,
            beta_rad: r.beta_rad[blade],
            x_vs_m: r.x_vs_m[blade],
            u_v: r.u_v[blade],
            p_a_pa: r.p_a_pa[blade],
            p_b_pa: r.p_b_pa[blade],
        })
        .collect();
    crate::actuator::step_metrics(&samples, from_rad, to_rad, u_max_v, sample_s)
}

/// Write actuator results as CSV, SI units. Columns: `t`, then per blade `beta{b}`,
/// `x_vs{b}`, `u{b}`, `p_A{b}`, `p_B{b}` (the documented contract), then `beta_cmd`, `M_A`,
/// `fault{b}` and `e_iebp{b}` (additions, documented in `docs/harness.md`).
pub fn write_track_csv(path: &Path, rows: &[TrackRow]) -> Result<(), String> {
    let f = std::fs::File::create(path)
        .map_err(|e| format!("{}: cannot create: {e}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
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
        for a in [&r.beta_rad, &r.x_vs_m, &r.u_v, &r.p_a_pa, &r.p_b_pa] {
            for v in a {
                write!(w, ",{v:.9e}").map_err(io)?;
            }
        }
        write!(w, ",{:.9e},{:.6e}", r.beta_cmd_rad, r.m_a_nm).map_err(io)?;
        for v in r.fault {
            write!(w, ",{v}").map_err(io)?;
        }
        for v in r.e_iebp_rad2s {
            write!(w, ",{v:.6e}").map_err(io)?;
        }
        writeln!(w).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// e_IEBP of one fault case in a preset campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// `fault-free` or the preset name.
    pub name: String,
    /// e_IEBP per blade (rad²·s) from `t_on_s` to the end.
    pub e_iebp_rad2s: [f64; 3],
}

/// The paper's Table 7 experiment on a stand-alone actuator: the command series run fault-free
/// and with each named preset on `blade` (1–3) from `t_on_s`, e_IEBP from `t_on_s` to the end.
/// Cases run on parallel threads; each is an independent plant.
pub fn preset_campaign(
    params: &HydraulicParams,
    cmds: &[CommandRow],
    blade: i64,
    t_on_s: f64,
) -> Result<Vec<CaseResult>, String> {
    let limits = crate::config::fault_limits(params);
    let mut cases: Vec<(String, FaultSet)> = vec![("fault-free".to_string(), FaultSet::default())];
    for (name, _, _) in crate::faults::PRESETS {
        let e = crate::faults::FaultEntry {
            blade,
            kind: None,
            preset: Some(name.to_string()),
            t_on_s,
            t_off_s: None,
            friction_mps2: None,
            spool_m: None,
            k_u_m_per_v: None,
        };
        let set = FaultSet::from_entries(&[e], &limits).map_err(|e| e.to_string())?;
        cases.push((name.to_string(), set));
    }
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
