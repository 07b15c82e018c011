//! `hydropitch simulate`: the closed loop on the built-in NREL 5-MW rotor (the main job).
//! Parses the wind options, runs `harness::simulate`, writes `DIR/simulate.out` (OpenFAST
//! text layout), `DIR/simulate.svg` and prints a summary. See `docs/guide/simulate.md`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::CliResult;
use hydropitch::config::{ActuatorSetup, Config};
use hydropitch::tools::harness::simulate::{self, SimJob, SimResult, WindSpec};
use hydropitch::output::outfile::OutFormat;
use hydropitch::tools::plot::{self, Panel, Series};
use hydropitch::model::sim::{TurbulenceClass, Wind};

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurbulenceArg {
    /// steady wind at --wind-mps
    None,
    #[value(name = "A")]
    A,
    #[value(name = "B")]
    B,
    #[value(name = "C")]
    C,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// JSON parameter file (default: built-in defaults, healthy hydraulic actuators)
    #[arg(long, value_name = "F")]
    pub config: Option<String>,
    /// Mean hub-height wind speed (m/s), between cut-in 3 and cut-out 25
    #[arg(long, value_name = "V", default_value_t = 17.0, value_parser = super::finite, allow_hyphen_values = true)]
    pub wind_mps: f64,
    /// IEC 61400-1 normal turbulence class (Kaimal), or `none` for steady wind [default: C,
    /// or none with --wind-file]
    #[arg(long, value_enum, ignore_case = true)]
    pub turbulence: Option<TurbulenceArg>,
    /// Turbulence seed
    #[arg(
        long,
        value_name = "N",
        default_value_t = 1,
        allow_hyphen_values = true
    )]
    pub seed: u64,
    /// Wind series instead (CSV with columns time_s, wind_mps); excludes --turbulence A|B|C
    #[arg(long, value_name = "F.csv")]
    pub wind_file: Option<PathBuf>,
    /// Simulated time (s)
    #[arg(long, value_name = "T", default_value_t = 600.0, value_parser = super::duration, allow_hyphen_values = true)]
    pub duration_s: f64,
    /// Output directory
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Layout of DIR/simulate.out (`text`) or DIR/simulate.outb (`binary`: OpenFAST's
    /// compressed binary output, about a sixth of the size); the DLL log follows the config's
    /// `log.format`
    #[arg(long, value_name = "FMT", default_value = "text", value_parser = parse_format)]
    pub format: OutFormat,
    /// Output interval of DIR/simulate.out (s): a whole multiple of the controller interval
    /// 0.0125 s [default: every call]
    #[arg(long, value_name = "DT", value_parser = super::positive, allow_hyphen_values = true)]
    pub dt_out: Option<f64>,
}

fn parse_format(s: &str) -> Result<OutFormat, String> {
    OutFormat::parse(s).ok_or_else(|| format!("\"{s}\": expected `text` or `binary`"))
}

fn wind_from_args(a: &SimulateArgs) -> CliResult<(Wind, String)> {
    let turbulence = match (a.turbulence, &a.wind_file) {
        (Some(TurbulenceArg::None), _) | (None, Some(_)) => None,
        (Some(TurbulenceArg::A), _) => Some(TurbulenceClass::A),
        (Some(TurbulenceArg::B), _) => Some(TurbulenceClass::B),
        (Some(TurbulenceArg::C), _) | (None, None) => Some(TurbulenceClass::C),
    };
    let spec = WindSpec {
        mean_mps: a.wind_mps,
        turbulence,
        seed: a.seed,
        file: a.wind_file.clone(),
    };
    simulate::make_wind(&spec, a.duration_s).map_err(|e| {
        // The command line's names for the inputs.
        let e = e
            .replacen("wind_mps =", "--wind-mps =", 1)
            .replacen("a wind file cannot", "--wind-file cannot", 1);
        // Options that exclude each other, or an option's value out of range, are usage
        // errors (exit 2), as clap's own are; a wind file's content is not.
        let usage = e.starts_with("--wind-mps =") || e.starts_with("--wind-file cannot");
        if usage {
            Box::new(crate::UsageError(e)) as Box<dyn std::error::Error>
        } else {
            e.into()
        }
    })
}

fn summary(res: &SimResult, hydraulic: bool) {
    let rpm = hydropitch::output::log::RPM_PER_RADPS;
    let st = |f: &dyn Fn(&simulate::SimRow) -> f64| simulate::stats(res.rows.iter().map(f));
    let line = |name: &str, unit: &str, (m, s, x): (f64, f64, f64)| {
        println!("  {name:<22} {m:>10.3} {s:>10.3} {x:>10.3}  {unit}");
    };
    println!("  {:<22} {:>10} {:>10} {:>10}", "", "mean", "std", "max");
    line("wind (hub height)", "m/s", st(&|r| r.wind_hub_mps));
    line("rotor speed", "rpm", st(&|r| r.rotor_speed_radps * rpm));
    line("generator speed", "rad/s", st(&|r| r.gen_speed_radps));
    line("electrical power", "kW", st(&|r| r.power_w * 1e-3));
    for b in 0..3 {
        line(
            &format!("pitch blade {}", b + 1),
            "deg",
            st(&|r| r.pitch_rad[b].to_degrees()),
        );
    }
    match (res.e_iebp_rad2s, hydraulic) {
        (Some(e), true) => println!(
            "  e_IEBP (eq 22): blade 1 {:.4e}, blade 2 {:.4e}, blade 3 {:.4e} rad^2-s",
            e[0], e[1], e[2]
        ),
        _ => println!("  e_IEBP: - (ideal actuator)"),
    }
}

fn plot_sim(
    path: &Path,
    title: &str,
    res: &SimResult,
    faulty: usize,
    onsets_s: &[f64],
) -> CliResult<()> {
    let rows = &res.rows;
    let rpm = hydropitch::output::log::RPM_PER_RADPS;
    let col = |f: &dyn Fn(&simulate::SimRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let t = col(&|r| r.time_s);
    let wh = col(&|r| r.wind_hub_mps);
    let wr = col(&|r| r.wind_rotor_mps);
    let om = col(&|r| r.rotor_speed_radps * rpm);
    let pw = col(&|r| r.power_w * 1e-3);
    let beta: Vec<Vec<f64>> = (0..3)
        .map(|b| col(&|r| r.pitch_rad[b].to_degrees()))
        .collect();
    let cmd: Vec<Vec<f64>> = (0..3)
        .map(|b| col(&|r| r.pitch_cmd_rad[b].to_degrees()))
        .collect();
    let pitch = plot::pitch_and_commands(&t, &beta, &cmd);
    let mut panels = vec![
        Panel {
            y_label: "wind (m/s)",
            series: vec![
                Series {
                    name: "hub height (Wind1VelX)",
                    x: &t,
                    y: &wh,
                },
                Series {
                    name: "rotor-effective (RtVAvgxh)",
                    x: &t,
                    y: &wr,
                },
            ],
        },
        Panel {
            y_label: "rotor speed (rpm)",
            series: vec![Series {
                name: "RotSpeed",
                x: &t,
                y: &om,
            }],
        },
        Panel {
            y_label: "power (kW)",
            series: vec![Series {
                name: "GenPwr",
                x: &t,
                y: &pw,
            }],
        },
        Panel {
            y_label: "pitch (deg)",
            series: pitch,
        },
    ];
    let hyd = rows.first().is_some_and(|r| r.blades.is_some());
    let (xvs, pa, pb);
    let labels = super::inputs::blade_labels(faulty + 1);
    if hyd {
        xvs = col(&|r| r.blades.unwrap()[faulty].x_vs_m * 1e3);
        pa = col(&|r| r.blades.unwrap()[faulty].p_a_pa * 1e-5);
        pb = col(&|r| r.blades.unwrap()[faulty].p_b_pa * 1e-5);
        panels.extend(super::inputs::blade_panels(&labels, &t, &xvs, &pa, &pb));
    }
    Ok(plot::panels_marked(path, title, "time (s)", &panels, onsets_s)?)
}

pub fn run(a: &SimulateArgs) -> CliResult<()> {
    let (cfg, cfg_path) = Config::load(a.config.as_deref().unwrap_or(""))?;
    let resolved = cfg.resolve(&cfg_path)?;
    let (wind, wind_desc) = wind_from_args(a)?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("{}: cannot create: {e}", a.out.display()))?;
    let hydraulic = matches!(resolved.actuator, ActuatorSetup::Hydraulic(_));
    let faulty = super::inputs::faulty_blade(&resolved);
    let onsets = super::inputs::onsets(&resolved.faults);
    let n_faults = resolved.faults.faults.len();
    let every = simulate::every_for(a.dt_out).map_err(|e| format!("--{e}"))?;
    println!(
        "simulate: built-in NREL 5-MW rotor, {wind_desc}, {} s; config {}; actuator {}, {} fault(s)",
        a.duration_s,
        cfg_path.display(),
        if hydraulic { "hydraulic" } else { "ideal" },
        n_faults
    );
    let bar = if std::io::stdout().is_terminal() {
        let b = indicatif::ProgressBar::new(a.duration_s.ceil() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "  {bar:40} {pos}/{len} s simulated, {elapsed} elapsed, ETA {eta}",
            )
            .map_err(|e| e.to_string())?,
        );
        Some(b)
    } else {
        None
    };
    let t0 = std::time::Instant::now();
    let mut last = 0u64;
    let res = simulate::run_job(
        SimJob {
            resolved,
            config_file: &cfg_path,
            wind: &wind,
            wind_desc: &wind_desc,
            duration_s: a.duration_s,
            every,
            out_dir: Some(&a.out),
            format: a.format,
        },
        &mut |t| {
            if let Some(b) = &bar {
                let s = t as u64;
                if s != last {
                    last = s;
                    b.set_position(s);
                }
            }
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let job = res.map_err(|e| e.to_string())?;
    let out = job.out_path.clone().expect("a folder was given");
    let res = job.sim;
    let wall = t0.elapsed().as_secs_f64();
    for (t, w) in &res.warnings {
        println!(
            "  DLL warning at t = {} s: {w}",
            simulate::call_time(*t, simulate::SIM_DT_S)
        );
    }
    let svg = a.out.join("simulate.svg");
    plot_sim(
        &svg,
        &format!("hydropitch simulate: {wind_desc}"),
        &res,
        faulty,
        &onsets,
    )?;
    println!(
        "{} s simulated in {wall:.1} s wall time, {} rows written",
        a.duration_s,
        res.rows.len()
    );
    summary(&res, hydraulic);
    println!(
        "wrote {}, {}{}",
        out.display(),
        svg.display(),
        res.log_path
            .as_ref()
            .map(|p| format!(", DLL log {}", p.display()))
            .unwrap_or_default()
    );
    Ok(())
}
