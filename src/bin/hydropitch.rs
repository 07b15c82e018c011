//! `hydropitch`: the command-line harness. It runs the library's own code paths (the exported
//! `DISCON` for controller replays, the session's hydraulic plant for actuator runs), writes
//! CSV results and SVG plots, and prints what it measured. See `docs/reference/cli.md`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use hydropitch::config::{ActuatorModel, ActuatorSetup, Config, Resolved};
use hydropitch::tools::analysis;
use hydropitch::tools::harness::{self, Feedback, TrackRow};
use hydropitch::tools::plot::{self, Panel, Series};

/// Any module's error, printed as `error: <message>` as clap prints its own (each error's
/// `Display` is the message; plain `String` messages of the command line itself convert too).
/// A [`UsageError`] exits with status 2, as clap's usage errors do; the others with 1.
pub(crate) type CliResult<T> = Result<T, Box<dyn std::error::Error>>;

/// A usage error found after parsing (options that exclude each other): reported like
/// clap's own, with exit code 2 (`docs/reference/cli.md`).
#[derive(Debug)]
pub(crate) struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A simulated duration: above zero and at most [`hydropitch::tools::harness::simulate::MAX_DURATION_S`].
pub(crate) fn duration(s: &str) -> Result<f64, String> {
    let x = positive(s)?;
    let max = hydropitch::tools::harness::simulate::MAX_DURATION_S;
    if x > max {
        return Err(format!(
            "{x}: at most {max:e} s (a run's series are held in memory)"
        ));
    }
    Ok(x)
}

#[path = "hydropitch/inputs.rs"]
mod inputs;
#[path = "hydropitch/simulate_cmd.rs"]
mod simulate_cmd;

/// NREL 5-MW baseline controller with hydraulic pitch actuators (Cho et al. 2020).
///
/// Every command runs the library's own code paths; see docs/reference/cli.md.
#[derive(Parser, Debug)]
#[command(name = "hydropitch", version, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The main job: a closed loop around the DLL on the built-in NREL 5-MW rotor (no
    /// arguments: the paper's load case 3, 17 m/s, IEC class C, seed 1, 600 s, healthy);
    /// writes DIR/simulate.out (OpenFAST text layout), DIR/simulate.svg and the DLL log, and
    /// prints a summary. See docs/guide/simulate.md.
    Simulate(simulate_cmd::SimulateArgs),
    /// The main job: replay the built-in NREL above-rated trace (generator speed, 600 s)
    /// through DISCON with the configured actuator (built-in default: hydraulic) and with the
    /// ideal actuator; write DIR/run.csv, DIR/run-ideal.csv, the turbine log
    /// DIR/run.hydropitch.out and DIR/run.svg; print the pitch lag.
    Run(RunArgs),
    /// Replay recorded controller inputs (columns time_s, genspeed_radps, pitch1_rad,
    /// pitch2_rad, pitch3_rad[, wind_mps]) through DISCON.
    Replay(ReplayArgs),
    /// Print ω_p, ζ_p, critical gain and period over β and the resulting PI gains.
    Tune(TuneArgs),
    /// The paper's Figure 8 step test on all three actuators.
    Step(StepArgs),
    /// Drive the three actuators with a command series (columns t [s], beta_cmd [rad],
    /// M_A [N·m]) under the config's faults; print e_IEBP per blade.
    Track(TrackArgs),
    /// Table 7 on the stand-alone actuators: e_IEBP fault-free and for every named preset
    /// (VEF-M1..M3, VWV-M1..M3, VSL+, VSL-, VCS) on one blade from a time to the end; the
    /// config's own `faults` list is ignored.
    Faults(FaultsArgs),
    /// A fault campaign (docs/guide/campaigns.md): the cases of a matrix, run on a worker pool or
    /// SLURM, resumable, summarised into DIR/summary.csv, summary.md and figures.
    Campaign(hydropitch::tools::campaign::cli::CampaignArgs),
    /// Write a binary DLL log's OpenFAST `.outb` from the `<log>.outb.rows` file a host that
    /// died without its final call left behind (docs/guide/outputs.md).
    LogOutb(LogOutbArgs),
    /// The paper's choice of fault magnitudes (Figure 10): sweep VEF friction and VWV gain per
    /// load case and seed on the built-in engine, find where the mean e_IEBP reaches the
    /// targets, write the presets VEF-C1..C3, VWV-C1..C3 (DIR/fault_presets.json) and the
    /// figure; resumable and parallel like a campaign. See docs/guide/campaigns.md.
    Calibrate(hydropitch::tools::campaign::calibrate::CalibrateArgs),
}

#[derive(Args, Debug)]
struct LogOutbArgs {
    /// The `.rows` file (`<log>.outb.rows`)
    #[arg(value_name = "F.rows")]
    rows: PathBuf,
    /// The `.outb` to write [default: the name without `.rows`]
    #[arg(long, value_name = "F.outb")]
    out: Option<PathBuf>,
}

fn cmd_log_outb(a: &LogOutbArgs) -> CliResult<()> {
    let out = match &a.out {
        Some(o) => o.clone(),
        None => {
            let s = a.rows.to_string_lossy();
            match s.strip_suffix(".rows") {
                Some(o) => PathBuf::from(o),
                None => {
                    return Err(format!("{s}: the name does not end in .rows; give --out").into())
                }
            }
        }
    };
    let n = hydropitch::output::log::outb_from_rows(&a.rows, &out)?;
    println!("wrote {} ({n} rows)", out.display());
    Ok(())
}

/// The parameter file (JSON); built-in defaults when absent.
#[derive(Args, Debug)]
struct ConfigArg {
    /// JSON parameter file (default: built-in defaults)
    #[arg(long, value_name = "F")]
    config: Option<String>,
}

#[derive(Args, Debug)]
struct RunArgs {
    #[command(flatten)]
    config: ConfigArg,
    /// Output directory
    #[arg(
        long = "out",
        alias = "out-dir",
        value_name = "DIR",
        default_value = "out"
    )]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct ReplayArgs {
    /// Controller inputs: CSV (optionally .gz; optional per-blade m_a1_nm..m_a3_nm columns)
    /// or an OpenFAST text .out (Time, GenSpeed or RotSpeed, BldPitch1..3, Wind1VelX and
    /// RootMzc1..3 when present)
    #[arg(
        long,
        value_name = "F.csv[.gz]|F.out",
        required_unless_present = "synthetic",
        conflicts_with = "synthetic"
    )]
    input: Option<PathBuf>,
    /// Synthetic inputs instead of a file: a JSON file, or the JSON itself (see docs/reference/cli.md)
    #[arg(long, value_name = "SPEC.json|JSON")]
    synthetic: Option<String>,
    #[command(flatten)]
    config: ConfigArg,
    /// `echo` feeds the returned pitch back as OpenFAST does; `trace` sends the file's pitch
    #[arg(long, value_enum, default_value_t = FeedbackArg::Echo)]
    feedback: FeedbackArg,
    /// Call interval (s)
    #[arg(long, value_name = "S", default_value_t = 0.0125, value_parser = positive)]
    dt_s: f64,
    /// Results CSV (the turbine log goes beside it)
    #[arg(long, value_name = "F.csv")]
    out: PathBuf,
    /// SVG plot
    #[arg(long, value_name = "F.svg")]
    plot: Option<PathBuf>,
}

#[derive(ValueEnum, Clone, Copy, Debug)]
enum FeedbackArg {
    Echo,
    Trace,
}

#[derive(Args, Debug)]
struct TuneArgs {
    #[command(flatten)]
    config: ConfigArg,
}

#[derive(Args, Debug)]
struct StepArgs {
    /// Target pitch (deg)
    #[arg(long, value_name = "D", value_parser = finite)]
    to_deg: f64,
    /// Initial pitch (deg)
    #[arg(long, value_name = "D0", default_value_t = 0.0, value_parser = finite)]
    from_deg: f64,
    #[command(flatten)]
    config: ConfigArg,
    /// Duration (s)
    #[arg(long, value_name = "T", default_value_t = 8.0, value_parser = positive)]
    duration_s: f64,
    /// Sample interval (s)
    #[arg(long, value_name = "S", default_value_t = 0.001, value_parser = positive)]
    sample_s: f64,
    /// Aerodynamic pitching moment M_A on every blade (N·m)
    #[arg(long, value_name = "M", default_value_t = 0.0, value_parser = finite)]
    m_a_nm: f64,
    /// Results CSV
    #[arg(long, value_name = "F.csv")]
    out: PathBuf,
    /// SVG plot
    #[arg(long, value_name = "F.svg")]
    plot: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct TrackArgs {
    /// Command series CSV (optionally .gz): columns t, beta_cmd, M_A
    #[arg(
        long,
        value_name = "F.csv[.gz]",
        required_unless_present = "synthetic",
        conflicts_with = "synthetic"
    )]
    command: Option<PathBuf>,
    /// Synthetic command and per-blade M_A instead of a file: a JSON file, or the JSON itself
    /// (`pitch_rad` is the command; see docs/reference/cli.md)
    #[arg(long, value_name = "SPEC.json|JSON")]
    synthetic: Option<String>,
    #[command(flatten)]
    config: ConfigArg,
    /// Start of the e_IEBP window (s; default: log.iebp_from_s, else the first fault onset)
    #[arg(long, value_name = "T", value_parser = finite)]
    iebp_from_s: Option<f64>,
    /// Results CSV
    #[arg(long, value_name = "F.csv")]
    out: PathBuf,
    /// SVG plot
    #[arg(long, value_name = "F.svg")]
    plot: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct FaultsArgs {
    /// Command series CSV (optionally .gz): columns t, beta_cmd, M_A
    #[arg(long, value_name = "F.csv[.gz]")]
    command: PathBuf,
    #[command(flatten)]
    config: ConfigArg,
    /// Faulty blade
    #[arg(long, value_name = "B", default_value_t = 3,
          value_parser = clap::value_parser!(u8).range(1..=3))]
    blade: u8,
    /// Fault onset, also the start of the e_IEBP window (s)
    #[arg(long, value_name = "T", default_value_t = 100.0, value_parser = finite)]
    t_on_s: f64,
}

/// A finite number.
pub(crate) fn finite(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("\"{s}\": not a finite number"))
}

/// A finite number above zero.
pub(crate) fn positive(s: &str) -> Result<f64, String> {
    let x = finite(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{x}: must be above zero"))
    }
}

fn load(config: Option<&str>) -> CliResult<(Config, PathBuf, Resolved)> {
    let (cfg, path) = Config::load(config.unwrap_or(""))?;
    let r = cfg.resolve(&path)?;
    Ok((cfg, path, r))
}

fn hydraulic(
    r: &Resolved,
    what: &str,
) -> CliResult<Box<hydropitch::model::actuator::HydraulicParams>> {
    match &r.actuator {
        ActuatorSetup::Hydraulic(p) => Ok(p.clone()),
        ActuatorSetup::Ideal => Err(format!("`{what}` drives the hydraulic actuators: the config must not set actuator.model = \"ideal\"").into()),
    }
}

/// The results file and, when one was asked for, the plot: what a command prints after
/// "wrote".
fn wrote(out: &Path, plot: Option<&Path>) -> String {
    match plot {
        Some(p) => format!("{}, {}", out.display(), p.display()),
        None => out.display().to_string(),
    }
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

fn actuator_plot(path: &Path, title: &str, rows: &[TrackRow], onsets_s: &[f64]) -> CliResult<()> {
    let t: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    let cmd = deg(&rows.iter().map(|r| r.beta_cmd_rad).collect::<Vec<_>>());
    let col = |f: &dyn Fn(&TrackRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let beta: Vec<Vec<f64>> = (0..3)
        .map(|b| deg(&col(&|r| r.blades[b].beta_rad)))
        .collect();
    let xvs: Vec<Vec<f64>> = (0..3).map(|b| col(&|r| r.blades[b].x_vs_m * 1e3)).collect();
    let u: Vec<Vec<f64>> = (0..3).map(|b| col(&|r| r.blades[b].u_v)).collect();
    let pa: Vec<Vec<f64>> = (0..3)
        .map(|b| col(&|r| r.blades[b].p_a_pa * 1e-5))
        .collect();
    let pb: Vec<Vec<f64>> = (0..3)
        .map(|b| col(&|r| r.blades[b].p_b_pa * 1e-5))
        .collect();
    let mut pitch = vec![Series {
        name: "command",
        x: &t,
        y: &cmd,
    }];
    pitch.extend(plot::per_blade(&t, &beta));
    let panels = vec![
        Panel {
            y_label: "pitch β (deg)",
            series: pitch,
        },
        Panel {
            y_label: "spool x_vs (mm)",
            series: plot::per_blade(&t, &xvs),
        },
        Panel {
            y_label: "valve voltage u (V)",
            series: plot::per_blade(&t, &u),
        },
        Panel {
            y_label: "pressure (bar)",
            series: vec![
                Series {
                    name: "p_A blade 1",
                    x: &t,
                    y: &pa[0],
                },
                Series {
                    name: "p_B blade 1",
                    x: &t,
                    y: &pb[0],
                },
                Series {
                    name: "p_A blade 3",
                    x: &t,
                    y: &pa[2],
                },
                Series {
                    name: "p_B blade 3",
                    x: &t,
                    y: &pb[2],
                },
            ],
        },
    ];
    Ok(plot::panels_marked(
        path, title, "time (s)", &panels, onsets_s,
    )?)
}

fn cmd_run(a: &RunArgs) -> CliResult<()> {
    let (cfg, path, r) = load(a.config.config.as_deref())?;
    let dir = a.out.clone();
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let trace = harness::builtin_trace();
    let name = dir.join("run");
    let main_cfg = if a.config.config.is_some() {
        path.display().to_string()
    } else {
        String::new()
    };
    println!("config: {}", path.display());
    let run = harness::replay(
        &trace,
        &main_cfg,
        name.to_str().unwrap(),
        0.0125,
        Feedback::Echo,
    )?;
    // The same controller with the ideal actuator, for comparison.
    let mut ideal = cfg.clone();
    ideal.actuator.model = ActuatorModel::Ideal;
    ideal.faults.clear();
    ideal.log.enabled = false;
    let ideal_path = dir.join("run-ideal.json");
    std::fs::write(&ideal_path, serde_json::to_string_pretty(&ideal).unwrap())
        .map_err(|e| format!("{}: {e}", ideal_path.display()))?;
    let base = harness::replay(
        &trace,
        ideal_path.to_str().unwrap(),
        dir.join("run-ideal").to_str().unwrap(),
        0.0125,
        Feedback::Echo,
    )?;
    harness::write_replay_csv(&dir.join("run.csv"), &run)?;
    harness::write_replay_csv(&dir.join("run-ideal.csv"), &base)?;
    for (i, f, m) in run.messages.iter().filter(|(_, f, _)| *f != 0) {
        println!("call {i}: aviFAIL {f}: {m}");
    }
    let t: Vec<f64> = run.rows.iter().map(|x| x.time_s).collect();
    let hyd: Vec<Vec<f64>> = (0..3)
        .map(|b| run.rows.iter().map(|x| x.pitch_rad[b]).collect())
        .collect();
    let idl: Vec<Vec<f64>> = (0..3)
        .map(|b| base.rows.iter().map(|x| x.pitch_rad[b]).collect())
        .collect();
    let hyd_model = matches!(r.actuator, ActuatorSetup::Hydraulic(_));
    println!(
        "{} calls over {:.1} s; actuator: {}",
        run.rows.len(),
        t.last().unwrap_or(&0.0),
        if hyd_model { "hydraulic" } else { "ideal" }
    );
    for b in 0..3 {
        let lag = analysis::lag_s(&idl[b], &hyd[b], 0.0125, 2.0);
        let rms = analysis::rms_diff(&idl[b], &hyd[b]).to_degrees();
        let max = idl[b]
            .iter()
            .zip(&hyd[b])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            .to_degrees();
        println!("blade {}: pitch follows the ideal-actuator run with lag {:.1} ms; RMS difference {:.4} deg, max {:.4} deg", b + 1, lag * 1e3, rms, max);
    }
    let tq_h: Vec<f64> = run.rows.iter().map(|x| x.gen_torque_nm * 1e-3).collect();
    let tq_i: Vec<f64> = base.rows.iter().map(|x| x.gen_torque_nm * 1e-3).collect();
    let (h1, i1) = (deg(&hyd[0]), deg(&idl[0]));
    let diff: Vec<Vec<f64>> = (0..3)
        .map(|b| {
            hyd[b]
                .iter()
                .zip(&idl[b])
                .map(|(h, i)| (h - i).to_degrees())
                .collect()
        })
        .collect();
    plot::panels(
        &dir.join("run.svg"),
        "Built-in NREL trace through DISCON: hydraulic vs ideal actuator",
        "time (s)",
        &[
            Panel {
                y_label: "pitch blade 1 (deg)",
                series: vec![
                    Series {
                        name: "ideal",
                        x: &t,
                        y: &i1,
                    },
                    Series {
                        name: "configured actuator",
                        x: &t,
                        y: &h1,
                    },
                ],
            },
            Panel {
                y_label: "configured − ideal (deg)",
                series: plot::per_blade(&t, &diff),
            },
            Panel {
                y_label: "generator torque (kN·m)",
                series: vec![
                    Series {
                        name: "ideal",
                        x: &t,
                        y: &tq_i,
                    },
                    Series {
                        name: "configured actuator",
                        x: &t,
                        y: &tq_h,
                    },
                ],
            },
        ],
    )?;
    println!(
        "wrote {0}/run.csv, {0}/run-ideal.csv, {0}/run-ideal.json, {0}/run.svg{1}",
        dir.display(),
        if r.log.enabled {
            format!(
                ", log {}",
                hydropitch::turbine::session::log_path(&r, name.to_str().unwrap()).display()
            )
        } else {
            String::new()
        }
    );
    Ok(())
}

fn cmd_replay(a: &ReplayArgs) -> CliResult<()> {
    let out = &a.out;
    let (cfg_full, path, resolved) = load(a.config.config.as_deref())?;
    let feedback = match a.feedback {
        FeedbackArg::Echo => Feedback::Echo,
        FeedbackArg::Trace => Feedback::Trace,
    };
    let dt = a.dt_s;
    let (trace, moments, what) = inputs::replay_inputs(a.input.as_deref(), a.synthetic.as_deref())?;
    let name = out.with_extension("");
    let cfg = a
        .config
        .config
        .as_ref()
        .map(|_| path.display().to_string())
        .unwrap_or_default();
    let r = match &moments {
        None => harness::replay(&trace, &cfg, name.to_str().unwrap(), dt, feedback)?,
        Some(m) => {
            let (cfg_m, records, scale, note) =
                inputs::records_config(&cfg_full, &cfg, &inputs::derived_config_path(out))?;
            if let Some(n) = note {
                println!("{n}");
            }
            harness::replay_with_moments(
                &trace,
                Some(harness::MomentInput {
                    m_a_nm: m,
                    records,
                    scale,
                }),
                &cfg_m,
                name.to_str().unwrap(),
                dt,
                feedback,
            )?
        }
    };
    harness::write_replay_csv(out, &r)?;
    for (i, f, m) in r.messages.iter().filter(|(_, f, _)| *f != 0) {
        println!("call {i}: aviFAIL {f}: {m}");
    }
    if let Some(p) = &a.plot {
        let log = resolved
            .log
            .enabled
            .then(|| hydropitch::turbine::session::log_path(&resolved, name.to_str().unwrap()));
        let faulty = inputs::faulty_blade(&resolved);
        let onsets = inputs::onsets(&resolved.faults);
        let title = format!("replay of {what}");
        let drawn = match &log {
            Some(l) if l.exists() => inputs::plot_from_log(p, &title, l, &trace, faulty, &onsets)?,
            _ => false,
        };
        if !drawn {
            let tt: Vec<f64> = r.rows.iter().map(|x| x.time_s).collect();
            let p_deg: Vec<Vec<f64>> = (0..3)
                .map(|b| r.rows.iter().map(|x| x.pitch_rad[b].to_degrees()).collect())
                .collect();
            let tq: Vec<f64> = r.rows.iter().map(|x| x.gen_torque_nm * 1e-3).collect();
            plot::panels_marked(
                Path::new(p),
                &title,
                "time (s)",
                &[
                    Panel {
                        y_label: "pitch (deg)",
                        series: plot::per_blade(&tt, &p_deg),
                    },
                    Panel {
                        y_label: "generator torque (kN·m)",
                        series: vec![Series {
                            name: "demand",
                            x: &tt,
                            y: &tq,
                        }],
                    },
                ],
                &onsets,
            )?;
        }
    }
    let log = resolved
        .log
        .enabled
        .then(|| hydropitch::turbine::session::log_path(&resolved, name.to_str().unwrap()));
    println!(
        "{} calls; wrote {}{}",
        r.rows.len(),
        wrote(out, a.plot.as_deref()),
        log.filter(|l| l.exists())
            .map(|l| format!(", log {}", l.display()))
            .unwrap_or_default()
    );
    Ok(())
}

fn cmd_step(a: &StepArgs) -> CliResult<()> {
    let (_, _, r) = load(a.config.config.as_deref())?;
    let p = hydraulic(&r, "step")?;
    let (to, from, dur, dt, m_a) = (a.to_deg, a.from_deg, a.duration_s, a.sample_s, a.m_a_nm);
    if dt > dur {
        return Err(Box::new(UsageError(
            "need 0 < --sample-s <= --duration-s".into(),
        )));
    }
    let out = &a.out;
    let u_max = p.u_max_v;
    let rows = harness::step(p, from.to_radians(), to.to_radians(), m_a, dur, dt);
    harness::write_track_csv(out, &rows)?;
    let m = harness::step_metrics(&rows, 0, from.to_radians(), to.to_radians(), u_max, dt);
    println!("step {from}° -> {to}° (M_A = {m_a} N·m), blade 1:");
    println!("  rise time 10-90 %   {:.3} s", m.rise_time_s);
    println!("  overshoot           {:.1} %", m.overshoot_pct);
    println!("  settling (±2 %)     {:.3} s", m.settling_time_s);
    println!(
        "  final pitch         {:.4}°",
        rows.last().unwrap().blades[0].beta_rad.to_degrees()
    );
    println!("  peak |spool|        {:.2} mm", m.peak_spool_m * 1e3);
    println!(
        "  peak |voltage|      {:.2} V (at the limit for {:.3} s)",
        m.peak_voltage_v, m.voltage_saturated_s
    );
    if let Some(pl) = &a.plot {
        actuator_plot(
            pl,
            &format!("{from}° → {to}° pitch step (Cho et al. 2020 Figure 8 test)"),
            &rows,
            &[],
        )?;
    }
    println!("wrote {}", wrote(out, a.plot.as_deref()));
    Ok(())
}

fn cmd_track(a: &TrackArgs) -> CliResult<()> {
    let (_, _, r) = load(a.config.config.as_deref())?;
    let p = hydraulic(&r, "track")?;
    let (cmds, moments) = inputs::track_inputs(a.command.as_deref(), a.synthetic.as_deref())?;
    let out = &a.out;
    let from = a.iebp_from_s.or(r.log.iebp_from_s);
    let (rows, e) = match &moments {
        None => harness::track(p, r.faults.clone(), from, &cmds),
        Some(m) => harness::track_with_moments(p, r.faults.clone(), from, &cmds, m),
    };
    harness::write_track_csv(out, &rows)?;
    println!(
        "{} samples, {:.1} s; {} fault(s)",
        rows.len(),
        rows.last().unwrap().t_s - rows[0].t_s,
        r.faults.faults.len()
    );
    let plant_from = hydropitch::model::actuator::HydraulicPlant::iebp_window_starts(
        &r.faults,
        from,
        cmds[0].t_s,
    );
    println!("e_IEBP (eq 22), rad²·s:");
    for b in 0..3 {
        println!(
            "  blade {}: {:.6} (from t = {} s)",
            b + 1,
            e[b],
            plant_from[b]
        );
    }
    if let Some(pl) = &a.plot {
        actuator_plot(
            pl,
            "pitch command tracking",
            &rows,
            &inputs::onsets(&r.faults),
        )?;
    }
    println!("wrote {}", wrote(out, a.plot.as_deref()));
    Ok(())
}

fn cmd_faults(a: &FaultsArgs) -> CliResult<()> {
    let (_, path, r) = load(a.config.config.as_deref())?;
    let p = hydraulic(&r, "faults")?;
    let cmds = harness::read_commands(&a.command)?;
    let (blade, t_on) = (a.blade, a.t_on_s);
    let res = harness::preset_campaign(&p, &cmds, i64::from(blade), t_on)?;
    println!(
        "config: {}; command: {}; fault on blade {blade} from t = {t_on} s",
        path.display(),
        a.command.display()
    );
    println!("e_IEBP (eq 22) from t = {t_on} s to the end, rad²·s:");
    println!(
        "{:<12} {:>12} {:>12} {:>12}",
        "case", "blade 1", "blade 2", "blade 3"
    );
    for c in &res {
        println!(
            "{:<12} {:>12.6} {:>12.6} {:>12.6}",
            c.name, c.e_iebp_rad2s[0], c.e_iebp_rad2s[1], c.e_iebp_rad2s[2]
        );
    }
    Ok(())
}

fn cmd_tune(a: &TuneArgs) -> CliResult<()> {
    let (_, path, r) = load(a.config.config.as_deref())?;
    let p = hydraulic(&r, "tune")?;
    println!("config: {}", path.display());
    print!("{}", hydropitch::model::actuator::tune(&p, p.pi.error));
    Ok(())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return usage_error(e),
    };
    let result = match cli.command {
        Command::Run(a) => cmd_run(&a),
        Command::Replay(a) => cmd_replay(&a),
        Command::Tune(a) => cmd_tune(&a),
        Command::Step(a) => cmd_step(&a),
        Command::Track(a) => cmd_track(&a),
        Command::Faults(a) => cmd_faults(&a),
        Command::Simulate(a) => simulate_cmd::run(&a),
        Command::LogOutb(a) => cmd_log_outb(&a),
        Command::Campaign(a) => return hydropitch::tools::campaign::cli::run(a),
        Command::Calibrate(a) => return hydropitch::tools::campaign::calibrate::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            if e.is::<UsageError>() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// Help and version go to stdout with success; usage errors to stderr with exit code 2.
fn usage_error(e: clap::Error) -> ExitCode {
    let _ = e.print();
    if e.use_stderr() {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    }
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    /// Every (sub)command under `cmd`, with its path from the top (`hydropitch campaign run`).
    fn walk(cmd: &clap::Command, path: &str, out: &mut Vec<(String, clap::Command)>) {
        let path = format!("{path} {}", cmd.get_name()).trim().to_string();
        out.push((path.clone(), cmd.clone()));
        for s in cmd.get_subcommands() {
            walk(s, &path, out);
        }
    }

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_command_and_flag_has_a_description() {
        let mut all = Vec::new();
        walk(&Cli::command(), "", &mut all);
        assert!(all.len() >= 12, "{} commands", all.len());
        for (path, c) in &all {
            if c.get_name() != "hydropitch" && c.get_name() != "help" {
                assert!(c.get_about().is_some(), "`{path}` has no description");
            }
            for a in c.get_arguments() {
                assert!(
                    a.get_help().is_some(),
                    "`{path} --{}` has no description",
                    a.get_id()
                );
            }
        }
    }

    #[test]
    fn required_flags_are_marked_required_in_help() {
        let mut all = Vec::new();
        walk(&Cli::command(), "", &mut all);
        let mut checked = 0;
        for (path, c) in &mut all {
            let required: Vec<String> = c
                .get_arguments()
                .filter(|a| a.is_required_set())
                .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
                .collect();
            let usage = c.render_usage().to_string();
            for f in &required {
                // clap writes required flags in the usage line without brackets.
                assert!(
                    usage.contains(&format!(" {f} ")) && !usage.contains(&format!("[{f}")),
                    "`{path}`: {f} is required but its usage line does not say so: {usage}"
                );
                checked += 1;
            }
        }
        // campaign run/collect/run-case --out, --matrix everywhere, step --to-deg, ...
        assert!(checked >= 10, "only {checked} required flags");
        let mut run = Cli::command();
        let run = run
            .find_subcommand_mut("campaign")
            .unwrap()
            .find_subcommand_mut("run")
            .unwrap();
        assert!(run
            .get_arguments()
            .any(|a| a.get_id() == "out" && a.is_required_set()));
    }

    #[test]
    fn commands_list_only_their_own_flags() {
        let mut c = Cli::command();
        let campaign = c.find_subcommand_mut("campaign").unwrap();
        let collect = campaign.find_subcommand("collect").unwrap();
        let ids: Vec<&str> = collect
            .get_arguments()
            .map(|a| a.get_id().as_str())
            .collect();
        assert!(!ids.contains(&"jobs") && !ids.contains(&"slurm"), "{ids:?}");
        assert!(ids.contains(&"out") && ids.contains(&"matrix"), "{ids:?}");
    }
}
