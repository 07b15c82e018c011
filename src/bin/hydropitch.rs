//! `hydropitch`: the command-line harness. It runs the library's own code paths (the exported
//! `DISCON` for controller replays, the session's hydraulic plant for actuator runs), writes
//! CSV results and SVG plots, and prints what it measured. See `docs/harness.md`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use hydropitch::analysis;
use hydropitch::config::{ActuatorModel, ActuatorSetup, Config, Resolved};
use hydropitch::harness::{self, Feedback, TrackRow};
use hydropitch::plot::{self, Panel, Series};

const USAGE: &str = "\
hydropitch — NREL 5-MW baseline controller with hydraulic pitch actuators (Cho et al. 2020)

USAGE:
  hydropitch run    [--config F] [--out-dir DIR]
        The main job: replay the built-in NREL above-rated trace (generator speed, 600 s)
        through DISCON with the configured actuator (built-in default: hydraulic) and with
        the ideal actuator; write DIR/run.csv, DIR/run-ideal.csv, the turbine log
        DIR/run.hydropitch.out and DIR/run.svg; print the pitch lag. DIR defaults to `out`.
  hydropitch replay --input F.csv[.gz] [--config F] [--feedback echo|trace] [--dt-s S]
                    --out F.csv [--plot F.svg]
        Replay recorded controller inputs (columns time_s, genspeed_radps, pitch1_rad,
        pitch2_rad, pitch3_rad[, wind_mps]) through DISCON. `echo` (default) feeds the
        returned pitch back as OpenFAST does; `trace` sends the file's pitch.
  hydropitch tune   [--config F]
        Print ω_p, ζ_p, critical gain and period over β and the resulting PI gains.
  hydropitch step   --to-deg D [--from-deg D0] [--config F] [--duration-s T]
                    [--sample-s S] [--m-a-nm M] --out F.csv [--plot F.svg]
        The paper's Figure 8 step test on all three actuators.
  hydropitch track  --command F.csv[.gz] [--config F] [--iebp-from-s T] --out F.csv
                    [--plot F.svg]
        Drive the three actuators with a command series (columns t [s], beta_cmd [rad],
        M_A [N·m]) under the config's faults; print e_IEBP per blade.
  hydropitch faults --command F.csv[.gz] [--config F] [--blade B] [--t-on-s T]
        Table 7 on the stand-alone actuators: e_IEBP fault-free and for every named preset
        (VEF-M1..M3, VWV-M1..M3, VSL+, VSL-, VCS) on blade B (default 3) from T (default
        100 s) to the end; the config's own `faults` list is ignored.
  hydropitch campaign plan|run|collect --matrix F.json --out DIR [--jobs N] [--slurm]
                    [--engine builtin|openfast]
        A fault campaign (docs/campaign.md): cases of a matrix, run on a worker pool or SLURM,
        resumable, summarised into DIR/summary.csv, summary.md and figures.
  hydropitch help
";

struct Args {
    flags: HashMap<String, String>,
}

impl Args {
    fn parse(args: &[String], allowed: &[&str]) -> Result<Args, String> {
        let mut flags = HashMap::new();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let Some(name) = a.strip_prefix("--") else {
                return Err(format!("unexpected argument `{a}`"));
            };
            if !allowed.contains(&name) {
                return Err(format!(
                    "unknown option `--{name}` (allowed: {})",
                    allowed
                        .iter()
                        .map(|s| format!("--{s}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            let v = it
                .next()
                .ok_or_else(|| format!("option `--{name}` needs a value"))?;
            flags.insert(name.to_string(), v.clone());
        }
        Ok(Args { flags })
    }
    fn get(&self, k: &str) -> Option<&str> {
        self.flags.get(k).map(String::as_str)
    }
    fn need(&self, k: &str) -> Result<&str, String> {
        self.get(k)
            .ok_or_else(|| format!("option `--{k}` is required"))
    }
    fn num(&self, k: &str, default: Option<f64>) -> Result<f64, String> {
        match self.get(k) {
            None => default.ok_or_else(|| format!("option `--{k}` is required")),
            Some(v) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("option `--{k}` = \"{v}\": not a finite number")),
        }
    }
}

fn load(config: Option<&str>) -> Result<(Config, PathBuf, Resolved), String> {
    let (cfg, path) = Config::load(config.unwrap_or("")).map_err(|e| e.to_string())?;
    let r = cfg.resolve(&path).map_err(|e| e.to_string())?;
    Ok((cfg, path, r))
}

fn hydraulic(
    r: &Resolved,
    what: &str,
) -> Result<Box<hydropitch::actuator::HydraulicParams>, String> {
    match &r.actuator {
        ActuatorSetup::Hydraulic(p) => Ok(p.clone()),
        ActuatorSetup::Ideal => Err(format!("`{what}` drives the hydraulic actuators: the config must not set actuator.model = \"ideal\"")),
    }
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

fn actuator_plot(path: &Path, title: &str, rows: &[TrackRow]) -> Result<(), String> {
    let t: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    let cmd = deg(&rows.iter().map(|r| r.beta_cmd_rad).collect::<Vec<_>>());
    let col = |f: &dyn Fn(&TrackRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let beta: Vec<Vec<f64>> = (0..3).map(|b| deg(&col(&|r| r.beta_rad[b]))).collect();
    let xvs: Vec<Vec<f64>> = (0..3).map(|b| col(&|r| r.x_vs_m[b] * 1e3)).collect();
    let u: Vec<Vec<f64>> = (0..3).map(|b| col(&|r| r.u_v[b])).collect();
    let pa: Vec<Vec<f64>> = (0..3).map(|b| col(&|r| r.p_a_pa[b] * 1e-5)).collect();
    let pb: Vec<Vec<f64>> = (0..3).map(|b| col(&|r| r.p_b_pa[b] * 1e-5)).collect();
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
    plot::panels(path, title, "time (s)", &panels)
}

fn cmd_run(a: &Args) -> Result<(), String> {
    let (cfg, path, r) = load(a.get("config"))?;
    let dir = PathBuf::from(a.get("out-dir").unwrap_or("out"));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let trace = harness::builtin_trace();
    let name = dir.join("run");
    let main_cfg = if a.get("config").is_some() {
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
        "wrote {0}/run.csv, {0}/run-ideal.csv, {0}/run.svg{1}",
        dir.display(),
        if r.log.enabled {
            format!(
                ", log {}",
                hydropitch::session::log_path(&r, name.to_str().unwrap()).display()
            )
        } else {
            String::new()
        }
    );
    Ok(())
}

fn cmd_replay(a: &Args) -> Result<(), String> {
    let input = PathBuf::from(a.need("input")?);
    let out = PathBuf::from(a.need("out")?);
    let (_, path, _) = load(a.get("config"))?;
    let feedback = match a.get("feedback").unwrap_or("echo") {
        "echo" => Feedback::Echo,
        "trace" => Feedback::Trace,
        v => {
            return Err(format!(
                "option `--feedback` = \"{v}\": expected `echo` or `trace`"
            ))
        }
    };
    let dt = a.num("dt-s", Some(0.0125))?;
    let t = harness::Table::read(&input)?;
    let trace = harness::trace_from_table(&t, &input.display().to_string())?;
    let name = out.with_extension("");
    let cfg = a
        .get("config")
        .map(|_| path.display().to_string())
        .unwrap_or_default();
    let r = harness::replay(&trace, &cfg, name.to_str().unwrap(), dt, feedback)?;
    harness::write_replay_csv(&out, &r)?;
    for (i, f, m) in r.messages.iter().filter(|(_, f, _)| *f != 0) {
        println!("call {i}: aviFAIL {f}: {m}");
    }
    if let Some(p) = a.get("plot") {
        let tt: Vec<f64> = r.rows.iter().map(|x| x.time_s).collect();
        let p_deg: Vec<Vec<f64>> = (0..3)
            .map(|b| r.rows.iter().map(|x| x.pitch_rad[b].to_degrees()).collect())
            .collect();
        let tq: Vec<f64> = r.rows.iter().map(|x| x.gen_torque_nm * 1e-3).collect();
        plot::panels(
            Path::new(p),
            &format!("replay of {}", input.display()),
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
        )?;
    }
    println!("{} calls; wrote {}", r.rows.len(), out.display());
    Ok(())
}

fn cmd_step(a: &Args) -> Result<(), String> {
    let (_, _, r) = load(a.get("config"))?;
    let p = hydraulic(&r, "step")?;
    let to = a.num("to-deg", None)?;
    let from = a.num("from-deg", Some(0.0))?;
    let dur = a.num("duration-s", Some(8.0))?;
    let dt = a.num("sample-s", Some(0.001))?;
    let m_a = a.num("m-a-nm", Some(0.0))?;
    if dur <= 0.0 || dt <= 0.0 || dt > dur {
        return Err("need 0 < --sample-s <= --duration-s".into());
    }
    let out = PathBuf::from(a.need("out")?);
    let u_max = p.u_max_v;
    let rows = harness::step(p, from.to_radians(), to.to_radians(), m_a, dur, dt);
    harness::write_track_csv(&out, &rows)?;
    let m = harness::step_metrics(&rows, 0, from.to_radians(), to.to_radians(), u_max, dt);
    println!("step {from}° -> {to}° (M_A = {m_a} N·m), blade 1:");
    println!("  rise time 10-90 %   {:.3} s", m.rise_time_s);
    println!("  overshoot           {:.1} %", m.overshoot_pct);
    println!("  settling (±2 %)     {:.3} s", m.settling_time_s);
    println!(
        "  final pitch         {:.4}°",
        rows.last().unwrap().beta_rad[0].to_degrees()
    );
    println!("  peak |spool|        {:.2} mm", m.peak_spool_m * 1e3);
    println!(
        "  peak |voltage|      {:.2} V (at the limit for {:.3} s)",
        m.peak_voltage_v, m.voltage_saturated_s
    );
    if let Some(pl) = a.get("plot") {
        actuator_plot(
            Path::new(pl),
            &format!("{from}° → {to}° pitch step (Cho et al. 2020 Figure 8 test)"),
            &rows,
        )?;
    }
    println!("wrote {}", out.display());
    Ok(())
}

fn cmd_track(a: &Args) -> Result<(), String> {
    let (_, _, r) = load(a.get("config"))?;
    let p = hydraulic(&r, "track")?;
    let cmds = harness::read_commands(Path::new(a.need("command")?))?;
    let out = PathBuf::from(a.need("out")?);
    let from = match a.get("iebp-from-s") {
        Some(_) => Some(a.num("iebp-from-s", None)?),
        None => r.log.iebp_from_s,
    };
    let (rows, e) = harness::track(p, r.faults.clone(), from, &cmds);
    harness::write_track_csv(&out, &rows)?;
    println!(
        "{} samples, {:.1} s; {} fault(s)",
        rows.len(),
        rows.last().unwrap().t_s - rows[0].t_s,
        r.faults.faults.len()
    );
    let plant_from =
        hydropitch::session::HydraulicPlant::iebp_window_starts(&r.faults, from, cmds[0].t_s);
    println!("e_IEBP (eq 22), rad²·s:");
    for b in 0..3 {
        println!(
            "  blade {}: {:.6} (from t = {} s)",
            b + 1,
            e[b],
            plant_from[b]
        );
    }
    if let Some(pl) = a.get("plot") {
        actuator_plot(Path::new(pl), "pitch command tracking", &rows)?;
    }
    println!("wrote {}", out.display());
    Ok(())
}

fn cmd_faults(a: &Args) -> Result<(), String> {
    let (_, path, r) = load(a.get("config"))?;
    let p = hydraulic(&r, "faults")?;
    let cmds = harness::read_commands(Path::new(a.need("command")?))?;
    let blade = a.num("blade", Some(3.0))?;
    if blade.fract() != 0.0 || !(1.0..=3.0).contains(&blade) {
        return Err(format!("option `--blade` = {blade}: must be 1, 2 or 3"));
    }
    let t_on = a.num("t-on-s", Some(100.0))?;
    let res = harness::preset_campaign(&p, &cmds, blade as i64, t_on)?;
    println!(
        "config: {}; command: {}; fault on blade {blade} from t = {t_on} s",
        path.display(),
        a.need("command")?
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

fn cmd_tune(a: &Args) -> Result<(), String> {
    let (_, path, r) = load(a.get("config"))?;
    let p = hydraulic(&r, "tune")?;
    println!("config: {}", path.display());
    print!("{}", hydropitch::actuator::tune(&p));
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = argv.first() else {
        eprint!("{USAGE}");
        return ExitCode::from(2);
    };
    let rest = &argv[1..];
    if cmd == "campaign" {
        return hydropitch::campaign::cli::main_from(rest);
    }
    let result = match cmd.as_str() {
        "run" => Args::parse(rest, &["config", "out-dir"]).and_then(|a| cmd_run(&a)),
        "replay" => Args::parse(
            rest,
            &["input", "config", "feedback", "dt-s", "out", "plot"],
        )
        .and_then(|a| cmd_replay(&a)),
        "tune" => Args::parse(rest, &["config"]).and_then(|a| cmd_tune(&a)),
        "step" => Args::parse(
            rest,
            &[
                "to-deg",
                "from-deg",
                "config",
                "duration-s",
                "sample-s",
                "m-a-nm",
                "out",
                "plot",
            ],
        )
        .and_then(|a| cmd_step(&a)),
        "track" => Args::parse(rest, &["command", "config", "iebp-from-s", "out", "plot"])
            .and_then(|a| cmd_track(&a)),
        "faults" => Args::parse(rest, &["command", "config", "blade", "t-on-s"])
            .and_then(|a| cmd_faults(&a)),
        "help" | "--help" | "-h" => {
            print!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        c => Err(format!("unknown command `{c}`\n\n{USAGE}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hydropitch: {e}");
            ExitCode::FAILURE
        }
    }
}
