//! `hydropitch campaign plan|run|collect|run-case`: the command line (clap derive).
//!
//! Exit status: 0 when everything asked for finished; 1 when a case failed or is unfinished
//! (the summary then holds only the checked cases and lists the others); 2 for bad input (the
//! matrix, the engine's setup, usage).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::abs;
use super::engine::{Engine, EngineKind};
use super::figures;
use super::matrix::{fmt_num, Matrix};
use super::runner;
use super::slurm;
use super::summary;
use super::turbsim::BoxState;
use crate::output::outfile::OutFormat;

/// The matrix and the engine: every campaign command takes them.
#[derive(clap::Args, Debug, Clone)]
pub struct MatrixArgs {
    /// The matrix file (JSON; every key optional, see docs/guide/campaigns.md).
    #[arg(long, value_name = "F.json")]
    pub matrix: PathBuf,
    /// The engine: the built-in rotor or OpenFAST.
    #[arg(long, value_enum, default_value = "builtin")]
    pub engine: EngineKind,
    /// Layout of each case's files: `binary` (OpenFAST's `.outb`) or `text` (`.out`)
    /// [default: the matrix's `output_format`, else binary]
    #[arg(long, value_name = "FMT", value_parser = parse_format)]
    pub format: Option<OutFormat>,
}

fn parse_format(s: &str) -> Result<OutFormat, String> {
    OutFormat::parse(s).ok_or_else(|| format!("\"{s}\": expected `text` or `binary`"))
}

/// Options of `plan`.
#[derive(clap::Args, Debug, Clone)]
pub struct PlanArgs {
    #[command(flatten)]
    pub matrix: MatrixArgs,
    /// The campaign folder, to count the finished cases (and, with --slurm, where the scripts
    /// go).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads the wall-time estimate assumes (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Write DIR/slurm/array.sh and collect.sh without submitting them (needs --out).
    #[arg(long, requires = "out")]
    pub slurm: bool,
}

/// Options of `run`.
#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    #[command(flatten)]
    pub matrix: MatrixArgs,
    /// The campaign folder: `cases/<id>/` per case, summary.csv, summary.md, figures.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Worker threads for local runs (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Run on SLURM: write DIR/slurm/array.sh and collect.sh, and submit them.
    #[arg(long)]
    pub slurm: bool,
}

/// Options of `collect`.
#[derive(clap::Args, Debug, Clone)]
pub struct CollectArgs {
    #[command(flatten)]
    pub matrix: MatrixArgs,
    /// The campaign folder to summarise.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// What `plan`, `run` and `collect` were given, in one shape.
#[derive(Debug, Clone)]
struct Common {
    matrix: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<u32>,
    slurm: bool,
    engine: EngineKind,
    format: Option<OutFormat>,
}

impl From<PlanArgs> for Common {
    fn from(a: PlanArgs) -> Self {
        let (matrix, engine, format) = (a.matrix.matrix, a.matrix.engine, a.matrix.format);
        Common {
            matrix,
            out: a.out,
            jobs: a.jobs,
            slurm: a.slurm,
            engine,
            format,
        }
    }
}

impl From<RunArgs> for Common {
    fn from(a: RunArgs) -> Self {
        let (matrix, engine, format) = (a.matrix.matrix, a.matrix.engine, a.matrix.format);
        Common {
            matrix,
            out: Some(a.out),
            jobs: a.jobs,
            slurm: a.slurm,
            engine,
            format,
        }
    }
}

impl From<CollectArgs> for Common {
    fn from(a: CollectArgs) -> Self {
        let (matrix, engine, format) = (a.matrix.matrix, a.matrix.engine, a.matrix.format);
        Common {
            matrix,
            out: Some(a.out),
            jobs: None,
            slurm: false,
            engine,
            format,
        }
    }
}

/// Options of `run-case`.
#[derive(clap::Args, Debug, Clone)]
pub struct RunCaseArgs {
    #[command(flatten)]
    pub matrix: MatrixArgs,
    /// The campaign folder the case's results go to (`DIR/cases/<id>/`).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The case's 0-based position in the matrix (as a SLURM array index).
    #[arg(
        long,
        value_name = "I",
        conflicts_with = "case",
        required_unless_present = "case"
    )]
    pub index: Option<usize>,
    /// The case's id (as `plan` prints it), instead of --index.
    #[arg(long, value_name = "ID")]
    pub case: Option<String>,
}

#[derive(clap::Subcommand, Debug, Clone)]
pub enum Action {
    /// Print the cases, their count and the estimated cost; run nothing.
    Plan(PlanArgs),
    /// Run every unfinished case (skipping finished ones), then collect.
    Run(RunArgs),
    /// Summarise the finished cases into summary.csv, summary.md and figures.
    Collect(CollectArgs),
    /// Run one case (what each SLURM array task does); skips it when finished.
    RunCase(RunCaseArgs),
}

/// `hydropitch campaign`.
#[derive(clap::Args, Debug, Clone)]
pub struct CampaignArgs {
    #[command(subcommand)]
    pub action: Action,
}

enum Fail {
    Input(String),
    Cases(String),
}

pub fn run(a: CampaignArgs) -> ExitCode {
    let r = match a.action {
        Action::Plan(c) => plan(&c.into()),
        Action::Run(c) => run_cmd(&c.into()),
        Action::Collect(c) => collect(&c.into()),
        Action::RunCase(c) => run_case(&c),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Fail::Cases(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

fn load(p: &Path, format: Option<OutFormat>) -> Result<Matrix, Fail> {
    let mut m = Matrix::load(p).map_err(|e| Fail::Input(e.to_string()))?;
    if format.is_some() {
        m.spec.output_format = format;
    }
    Ok(m)
}

fn need_out(c: &Common, what: &str) -> Result<PathBuf, Fail> {
    c.out
        .clone()
        .ok_or_else(|| Fail::Input(format!("`campaign {what}` needs `--out DIR`")))
}

fn jobs(c: &Common) -> usize {
    c.jobs.map(|j| j as usize).unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    })
}

fn hms(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

fn make_engine(kind: EngineKind, m: &Matrix) -> Result<Box<dyn Engine>, Fail> {
    runner::engine_for(kind, &m.spec).map_err(|e| Fail::Input(e.to_string()))
}

fn plan(c: &Common) -> Result<(), Fail> {
    let m = load(&c.matrix, c.format)?;
    let e = make_engine(c.engine, &m)?;
    let j = jobs(c);
    println!(
        "{:<28} {:>3} {:>6} {:>4} {:>5} {:>6} {:<10} {:>5} {:>7}  done",
        "case", "LC", "U(m/s)", "turb", "Hs(m)", "Tp(s)", "fault", "seed", "T(s)"
    );
    let mut finished = 0;
    let mut todo = Vec::new();
    for (i, k) in m.cases.iter().enumerate() {
        let done = c
            .out
            .as_ref()
            .is_some_and(|o| runner::finished(o, k, e.name()).is_some());
        if done {
            finished += 1;
        } else {
            todo.push(i);
        }
        let opt = |x: Option<f64>| x.map(fmt_num).unwrap_or_else(|| "-".into());
        println!(
            "{:<28} {:>3} {:>6} {:>4} {:>5} {:>6} {:<10} {:>5} {:>7}  {}",
            k.id,
            k.load_case,
            fmt_num(k.wind_mps),
            k.turbulence.name(),
            opt(k.hs_m),
            opt(k.tp_s),
            k.fault,
            k.seed,
            fmt_num(k.duration_s),
            if done { "yes" } else { "no" }
        );
    }
    let sim_s: f64 = todo.iter().map(|&i| m.cases[i].duration_s).sum();
    let cpu_s = sim_s * e.cost_s_per_sim_s();
    println!(
        "{} cases ({} load cases x {} faults x {} seeds), {} finished, {} to run",
        m.cases.len(),
        m.spec.load_cases.len(),
        m.spec.faults.len(),
        m.spec.seeds.list().len(),
        finished,
        todo.len()
    );
    println!(
        "estimated cost ({} engine, {} CPU-s per simulated s): {:.1} simulated hours, {} CPU time, about {} wall on {} workers",
        e.name(),
        e.cost_s_per_sim_s(),
        sim_s / 3600.0,
        hms(cpu_s),
        hms(cpu_s / j.min(todo.len().max(1)) as f64),
        j
    );
    let todo_cases: Vec<_> = todo.iter().map(|&i| &m.cases[i]).collect();
    if let Some(w) = e.wind_boxes(c.out.as_deref(), &todo_cases) {
        let make = w
            .boxes
            .iter()
            .filter(|b| matches!(b.state, BoxState::Make(_)))
            .count();
        let fail = w
            .boxes
            .iter()
            .filter(|b| matches!(b.state, BoxState::Fails(_)))
            .count();
        println!(
            "wind boxes for the cases to run: {} ({} to make, {} failing), from {}",
            w.boxes.len(),
            make,
            fail,
            w.source
        );
        for b in &w.boxes {
            println!("  {:<26} {:>4} case(s)  {}", b.name, b.cases, b.state);
        }
    }
    if c.slurm {
        let out = abs(&need_out(c, "plan --slurm")?);
        let est = m.cases.first().map(|k| k.duration_s).unwrap_or(0.0) * e.cost_s_per_sim_s();
        let exe = std::env::current_exe().map_err(|e| Fail::Input(e.to_string()))?;
        let s = slurm::write_scripts(&m, &abs(&c.matrix), &out, c.engine, &exe, &todo, est)
            .map_err(|e| Fail::Input(e.to_string()))?;
        println!(
            "SLURM scripts written (not submitted): {} ({} tasks), {}",
            s.array.display(),
            s.indices.len(),
            s.collect.display()
        );
    }
    Ok(())
}

fn write_summary(m: &Matrix, out: &Path, engine: &str) -> Result<summary::Summary, Fail> {
    let s = summary::collect(m, out, engine);
    let groups = s.write(m, out).map_err(|e| Fail::Input(e.to_string()))?;
    let figs = figures::write_all(&groups, out).map_err(|e| Fail::Input(e.to_string()))?;
    println!(
        "summary: {} of {} cases in {} (and summary_by_fault.csv, summary.md; figures: {})",
        s.rows.len(),
        m.cases.len(),
        out.join("summary.csv").display(),
        if figs.is_empty() {
            "none".to_string()
        } else {
            figs.join(", ")
        }
    );
    Ok(s)
}

fn run_cmd(c: &Common) -> Result<(), Fail> {
    let m = load(&c.matrix, c.format)?;
    let out = abs(&need_out(c, "run")?);
    let e = make_engine(c.engine, &m)?;
    e.prepare().map_err(|e| Fail::Input(e.to_string()))?;
    std::fs::create_dir_all(&out)
        .map_err(|er| Fail::Input(format!("cannot create '{}': {er}", out.display())))?;
    if c.slurm {
        let todo: Vec<usize> = m
            .cases
            .iter()
            .enumerate()
            .filter(|(_, k)| runner::finished(&out, k, e.name()).is_none())
            .map(|(i, _)| i)
            .collect();
        let est = m.cases.first().map(|k| k.duration_s).unwrap_or(0.0) * e.cost_s_per_sim_s();
        let exe = std::env::current_exe().map_err(|er| Fail::Input(er.to_string()))?;
        let s = slurm::write_scripts(&m, &abs(&c.matrix), &out, c.engine, &exe, &todo, est)
            .map_err(|e| Fail::Input(e.to_string()))?;
        let (array, collect) = slurm::submit(&s, &out).map_err(|e| Fail::Input(e.to_string()))?;
        println!(
            "submitted: array job {} ({} of {} cases; {} finished earlier), collect job {collect} after it; results in {}",
            array.as_deref().unwrap_or("-"),
            todo.len(),
            m.cases.len(),
            m.cases.len() - todo.len(),
            out.display()
        );
        return Ok(());
    }
    let r = runner::run_all(e.as_ref(), &m.cases, &out, jobs(c));
    println!(
        "{} cases: {} run now, {} finished earlier (skipped), {} failed; wall {:.1} s",
        m.cases.len(),
        r.done.len(),
        r.skipped.len(),
        r.failed.len(),
        r.wall.as_secs_f64()
    );
    let s = write_summary(&m, &out, e.name())?;
    if !r.failed.is_empty() || !s.missing.is_empty() {
        let ids: Vec<&str> = r.failed.iter().map(|f| f.0.as_str()).collect();
        return Err(Fail::Cases(format!(
            "{} case(s) failed: {} (the summary holds only the finished cases; rerun to retry)",
            ids.len(),
            ids.join(", ")
        )));
    }
    Ok(())
}

fn collect(c: &Common) -> Result<(), Fail> {
    let m = load(&c.matrix, c.format)?;
    let out = abs(&need_out(c, "collect")?);
    if !out.is_dir() {
        return Err(Fail::Input(format!(
            "no campaign folder '{}'",
            out.display()
        )));
    }
    let s = write_summary(&m, &out, c.engine.name())?;
    if !s.missing.is_empty() {
        return Err(Fail::Cases(format!(
            "{} of {} cases not finished: {} (listed in {})",
            s.missing.len(),
            m.cases.len(),
            s.missing.join(", "),
            out.join("unfinished.txt").display()
        )));
    }
    Ok(())
}

fn run_case(a: &RunCaseArgs) -> Result<(), Fail> {
    let m = load(&a.matrix.matrix, a.matrix.format)?;
    let k = match (&a.index, &a.case) {
        (Some(i), _) => m.cases.get(*i).ok_or_else(|| {
            Fail::Input(format!(
                "--index {i}: the matrix has {} cases (0..{})",
                m.cases.len(),
                m.cases.len().saturating_sub(1)
            ))
        })?,
        (None, Some(id)) => m
            .case(id)
            .ok_or_else(|| Fail::Input(format!("--case {id}: no such case in the matrix")))?,
        (None, None) => return Err(Fail::Input("give --index or --case".into())),
    };
    let out = abs(&a.out);
    let e = make_engine(a.matrix.engine, &m)?;
    if runner::finished(&out, k, e.name()).is_some() {
        println!("case {}: finished earlier, skipped", k.id);
        return Ok(());
    }
    e.prepare().map_err(|e| Fail::Input(e.to_string()))?;
    let r = runner::run_case(e.as_ref(), &out, k).map_err(|e| Fail::Cases(e.to_string()))?;
    println!("case {}: finished in {:.1} s", k.id, r.wall_s);
    Ok(())
}
