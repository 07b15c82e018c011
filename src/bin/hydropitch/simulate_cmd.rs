//! `hydropitch simulate`: the closed loop on the built-in NREL 5-MW rotor (the main job).
//! Parses the wind options, runs `harness::simulate`, writes `DIR/simulate.out` (OpenFAST
//! text layout), `DIR/simulate.svg` and prints a summary. See `docs/guide/simulate.md`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::CliResult;
use hydropitch::config::{ActuatorSetup, Config};
use hydropitch::model::sim::floating::waves::SeaState;
use hydropitch::model::sim::floating::{parse_initial, FloatingSpec};
use hydropitch::model::sim::{TurbulenceClass, Wind};
use hydropitch::output::outfile::OutFormat;
use hydropitch::tools::harness::simulate::{self, SimJob, SimResult, WindSpec};
use hydropitch::tools::plot::{self, Panel, Series};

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
    /// Structure: the OC3-Hywind floating turbine, or the one-DOF rotor on a rigid tower
    #[arg(long, value_enum, default_value_t = StructureArg::Rigid)]
    pub structure: StructureArg,
    /// Significant wave height of the JONSWAP sea (m) [floating; default 4.2, the paper's LC3]
    #[arg(long, value_name = "H", value_parser = super::finite)]
    pub wave_hs_m: Option<f64>,
    /// Peak spectral period (s) [floating; default 10.5, the paper's LC3]
    #[arg(long, value_name = "T", value_parser = super::positive)]
    pub wave_tp_s: Option<f64>,
    /// JONSWAP peak-shape parameter [default: IEC 61400-3's from Tp/sqrt(Hs)]
    #[arg(long, value_name = "G", value_parser = super::positive)]
    pub wave_gamma: Option<f64>,
    /// Wave seed
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub wave_seed: u64,
    /// No waves [floating]
    #[arg(long, conflicts_with_all = ["wave_hs_m", "wave_tp_s", "wave_gamma"])]
    pub still_water: bool,
    /// Parked [floating]: blades at 90 deg, no generator torque, rotor braked, no rotor
    /// aerodynamics (use --wind-mps 0); for free-decay and static tests
    #[arg(long)]
    pub parked: bool,
    /// Initial displacement NAME=VALUE in ElastoDyn's names and units (PtfmSurge m, PtfmSway
    /// m, PtfmHeave m, PtfmRoll deg, PtfmPitch deg, PtfmYaw deg, TTDspFA m, TTDspSS m);
    /// repeatable [floating]
    #[arg(long, value_name = "NAME=VALUE")]
    pub initial: Vec<String>,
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

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum StructureArg {
    Floating,
    Rigid,
}

/// The paper's LC3 sea state (Table 6): H_s 4.2 m, T_p 10.5 s.
pub const DEFAULT_WAVE_HS_M: f64 = 4.2;
pub const DEFAULT_WAVE_TP_S: f64 = 10.5;

fn floating_from_args(a: &SimulateArgs) -> CliResult<Option<(FloatingSpec, String)>> {
    let any_float = a.wave_hs_m.is_some()
        || a.wave_tp_s.is_some()
        || a.wave_gamma.is_some()
        || a.still_water
        || a.parked
        || !a.initial.is_empty();
    if a.structure == StructureArg::Rigid {
        if any_float {
            return Err(
                "--wave-*, --still-water, --parked and --initial need --structure floating".into(),
            );
        }
        return Ok(None);
    }
    let sea = if a.still_water {
        None
    } else {
        let hs_m = a.wave_hs_m.unwrap_or(DEFAULT_WAVE_HS_M);
        if !(0.0..=30.0).contains(&hs_m) {
            return Err(format!("--wave-hs-m {hs_m}: must be in 0..=30 m").into());
        }
        let tp_s = a.wave_tp_s.unwrap_or(DEFAULT_WAVE_TP_S);
        if !(1.0..=30.0).contains(&tp_s) {
            return Err(format!("--wave-tp-s {tp_s}: must be in 1..=30 s").into());
        }
        if let Some(g) = a.wave_gamma {
            if !(1.0..=10.0).contains(&g) {
                return Err(format!("--wave-gamma {g}: must be in 1..=10").into());
            }
        }
        (hs_m > 0.0).then_some(SeaState {
            hs_m,
            tp_s,
            gamma: a.wave_gamma,
            seed: a.wave_seed,
        })
    };
    let mut initial = Vec::new();
    for s in &a.initial {
        initial.push(parse_initial(s)?);
    }
    let desc = match &sea {
        None => "still water".to_string(),
        Some(s) => format!(
            "JONSWAP Hs {} m, Tp {} s, gamma {}, seed {}",
            s.hs_m,
            s.tp_s,
            s.gamma
                .map(|g| g.to_string())
                .unwrap_or_else(|| "IEC default".into()),
            s.seed
        ),
    };
    let desc = format!(
        "{desc}{}{}",
        if a.parked { ", parked" } else { "" },
        if a.initial.is_empty() {
            String::new()
        } else {
            format!(", initial {}", a.initial.join(" "))
        }
    );
    Ok(Some((
        FloatingSpec {
            sea,
            parked: a.parked,
            initial,
        },
        desc,
    )))
}

fn wind_from_args(a: &SimulateArgs) -> CliResult<(Wind, String)> {
    let turbulence = match (a.turbulence, &a.wind_file) {
        (Some(TurbulenceArg::None), _) | (None, Some(_)) => None,
        (Some(TurbulenceArg::A), _) => Some(TurbulenceClass::A),
        (Some(TurbulenceArg::B), _) => Some(TurbulenceClass::B),
        (Some(TurbulenceArg::C), _) | (None, None) => Some(TurbulenceClass::C),
    };
    if a.parked {
        if a.wind_mps != 0.0
            || a.wind_file.is_some()
            || matches!(a.turbulence, Some(t) if t != TurbulenceArg::None)
        {
            return Err("--parked models no rotor aerodynamics: use --wind-mps 0 (steady, no --wind-file, no --turbulence)".into());
        }
        return Ok((Wind::Steady(0.0), "no wind (parked)".into()));
    }
    let spec = WindSpec {
        mean_mps: a.wind_mps,
        turbulence,
        seed: a.seed,
        file: a.wind_file.clone(),
    };
    simulate::make_wind(&spec, a.duration_s).map_err(|e| {
        // The command line's names for the inputs.
        let e = e.replacen("wind_mps =", "--wind-mps =", 1).replacen(
            "a wind file cannot",
            "--wind-file cannot",
            1,
        );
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
    if res.rows.first().is_some_and(|r| r.floating.is_some()) {
        let names = simulate::FLOATING_CHANNELS;
        for k in [0, 2, 3, 4, 5, 7, 8, 12, 14] {
            line(
                names[k].0,
                names[k].1,
                st(&|r| simulate::floating_values(&r.floating.unwrap())[k]),
            );
        }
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
    Ok(plot::panels_marked(
        path, title, "time (s)", &panels, onsets_s,
    )?)
}

pub fn run(a: &SimulateArgs) -> CliResult<()> {
    let (cfg, cfg_path) = Config::load(a.config.as_deref().unwrap_or(""))?;
    let resolved = cfg.resolve(&cfg_path)?;
    let floating = floating_from_args(a)?;
    let (wind, wind_desc) = wind_from_args(a)?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("{}: cannot create: {e}", a.out.display()))?;
    let hydraulic = matches!(resolved.actuator, ActuatorSetup::Hydraulic(_));
    let faulty = super::inputs::faulty_blade(&resolved);
    let onsets = super::inputs::onsets(&resolved.faults);
    let n_faults = resolved.faults.faults.len();
    let every = simulate::every_for(a.dt_out).map_err(|e| format!("--{e}"))?;
    let structure_desc = match &floating {
        None => "built-in NREL 5-MW rotor".to_string(),
        Some((_, d)) => format!("built-in OC3-Hywind floating turbine, {d}"),
    };
    println!(
        "simulate: {structure_desc}, {wind_desc}, {} s; config {}; actuator {}, {} fault(s)",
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
            floating: floating.as_ref().map(|(f, d)| (f, d.as_str())),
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
