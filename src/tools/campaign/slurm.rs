//! `--slurm`: a SLURM job array with one task per unfinished case (each runs `hydropitch
//! campaign run-case` into the case's own folder) and a collect job that depends on it
//! (`afterany`, so that failed cases are reported rather than the summary silently skipped).
//! Scripts go to `DIR/slurm/`, task logs to `DIR/slurm/logs/`, job ids to `DIR/slurm/jobs.txt`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::engine::EngineKind;
use super::error::{CampaignError, FsOp};
use super::matrix::{Matrix, SlurmConfig};

/// Shell-quote a path or word for a bash script.
pub fn sh(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The scripts of one submission.
#[derive(Clone, Debug, PartialEq)]
pub struct Scripts {
    pub array: PathBuf,
    pub collect: PathBuf,
    /// Array indices (0-based positions in the matrix's case list) to run.
    pub indices: Vec<usize>,
}

fn header(s: &mut String, c: &SlurmConfig, name: &str, log: &Path, time_min: u64) {
    writeln!(s, "#!/bin/bash").unwrap();
    writeln!(s, "#SBATCH --job-name={name}").unwrap();
    writeln!(s, "#SBATCH --output={}", log.display()).unwrap();
    writeln!(s, "#SBATCH --ntasks=1").unwrap();
    writeln!(
        s,
        "#SBATCH --cpus-per-task={}",
        c.cpus_per_task.unwrap_or(1)
    )
    .unwrap();
    writeln!(s, "#SBATCH --mem={}M", c.mem_mb.unwrap_or(1000)).unwrap();
    writeln!(s, "#SBATCH --time={time_min}").unwrap();
    if let Some(p) = &c.partition {
        writeln!(s, "#SBATCH --partition={p}").unwrap();
    }
    if let Some(a) = &c.account {
        writeln!(s, "#SBATCH --account={a}").unwrap();
    }
    if let Some(q) = &c.qos {
        writeln!(s, "#SBATCH --qos={q}").unwrap();
    }
    for e in &c.extra {
        writeln!(s, "#SBATCH {e}").unwrap();
    }
}

/// Write `DIR/slurm/array.sh` and `collect.sh` for the cases at `indices`.
#[allow(clippy::too_many_arguments)]
pub fn write_scripts(
    m: &Matrix,
    matrix_abs: &Path,
    out_abs: &Path,
    engine: EngineKind,
    exe: &Path,
    indices: &[usize],
    est_case_s: f64,
) -> Result<Scripts, CampaignError> {
    let dir = out_abs.join("slurm");
    std::fs::create_dir_all(dir.join("logs")).map_err(CampaignError::fs(FsOp::Create, &dir))?;
    let c = &m.spec.slurm;
    let time_min = c
        .time_min
        .unwrap_or_else(|| (2.0 * est_case_s / 60.0).ceil() as u64 + 5);
    let base = out_abs
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "campaign".into());
    let list: Vec<String> = indices.iter().map(|i| i.to_string()).collect();
    let mut a = String::new();
    header(
        &mut a,
        c,
        &format!("hp-{base}"),
        &dir.join("logs/case-%a.log"),
        time_min,
    );
    let limit = c.max_parallel.map(|n| format!("%{n}")).unwrap_or_default();
    writeln!(a, "#SBATCH --array={}{limit}", list.join(",")).unwrap();
    writeln!(
        a,
        "# One task per case; case i is the i-th (0-based) case of the matrix."
    )
    .unwrap();
    writeln!(a, "set -euo pipefail").unwrap();
    writeln!(
        a,
        "exec {} campaign run-case --matrix {} --out {} --engine {}{} --index \"$SLURM_ARRAY_TASK_ID\"",
        sh(&exe.to_string_lossy()),
        sh(&matrix_abs.to_string_lossy()),
        sh(&out_abs.to_string_lossy()),
        engine.name(),
        // The layout given on the command line (the matrix file may say otherwise).
        m.spec
            .output_format
            .map(|f| format!(" --format {}", f.name()))
            .unwrap_or_default()
    )
    .unwrap();
    let mut k = String::new();
    header(
        &mut k,
        c,
        &format!("hp-{base}-collect"),
        &dir.join("logs/collect.log"),
        30,
    );
    writeln!(k, "set -euo pipefail").unwrap();
    writeln!(
        k,
        "exec {} campaign collect --matrix {} --out {} --engine {}",
        sh(&exe.to_string_lossy()),
        sh(&matrix_abs.to_string_lossy()),
        sh(&out_abs.to_string_lossy()),
        engine.name()
    )
    .unwrap();
    let array = dir.join("array.sh");
    let collect = dir.join("collect.sh");
    for (p, t) in [(&array, a), (&collect, k)] {
        std::fs::write(p, t).map_err(CampaignError::fs(FsOp::Write, p))?;
    }
    Ok(Scripts {
        array,
        collect,
        indices: indices.to_vec(),
    })
}

fn sbatch(args: &[&str]) -> Result<String, CampaignError> {
    let o = Command::new("sbatch")
        .args(args)
        .output()
        .map_err(CampaignError::SbatchStart)?;
    if !o.status.success() {
        return Err(CampaignError::SbatchFailed {
            args: args.join(" "),
            status: o.status,
            stderr: String::from_utf8_lossy(&o.stderr).trim().to_string(),
        });
    }
    let s = String::from_utf8_lossy(&o.stdout);
    // --parsable prints "jobid" or "jobid;cluster".
    let id = s.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(CampaignError::SbatchNoId {
            stdout: s.trim().to_string(),
        });
    }
    Ok(id)
}

/// Submit the array (if it has tasks) and the dependent collect job; returns (array id,
/// collect id) and records them in `DIR/slurm/jobs.txt`.
pub fn submit(s: &Scripts, out_abs: &Path) -> Result<(Option<String>, String), CampaignError> {
    let array = if s.indices.is_empty() {
        None
    } else {
        Some(sbatch(&["--parsable", &s.array.to_string_lossy()])?)
    };
    let collect = match &array {
        Some(id) => sbatch(&[
            "--parsable",
            &format!("--dependency=afterany:{id}"),
            &s.collect.to_string_lossy(),
        ])?,
        None => sbatch(&["--parsable", &s.collect.to_string_lossy()])?,
    };
    let text = format!(
        "array {}\ncollect {collect}\n",
        array.as_deref().unwrap_or("-")
    );
    std::fs::write(out_abs.join("slurm/jobs.txt"), text).map_err(CampaignError::Io)?;
    Ok((array, collect))
}
