//! `campaign run --slurm` on a real (one-node) SLURM: the small matrix as a job array
//! with a dependent collect job; the collected summary must equal a local run's byte for byte.
//!
//! Uses a running cluster when `sinfo` answers; otherwise, as root with Debian's slurm-wlm and
//! munge installed, starts one with `.ci/slurm.sh up` and stops it afterwards. Without SLURM it
//! prints that it skipped, except under CI (env `CI` set), where it fails.

#[path = "common/campaign.rs"]
mod cc;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use cc::*;

struct Cluster {
    dir: Option<PathBuf>,
    conf: Option<PathBuf>,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if let Some(d) = &self.dir {
            let script = Path::new(env!("CARGO_MANIFEST_DIR")).join(".ci/slurm.sh");
            let _ = Command::new("bash").arg(script).arg("down").arg(d).status();
        }
    }
}

fn sinfo_ok(conf: Option<&Path>) -> bool {
    let mut c = Command::new("sinfo");
    c.args(["-h", "-o", "%t"]);
    if let Some(p) = conf {
        c.env("SLURM_CONF", p);
    }
    c.output()
        .map(|o| o.status.success() && !o.stdout.is_empty())
        .unwrap_or(false)
}

fn cluster() -> Result<Cluster, String> {
    if sinfo_ok(None) {
        return Ok(Cluster {
            dir: None,
            conf: None,
        });
    }
    if !Path::new("/usr/sbin/slurmctld").exists() || !Path::new("/usr/sbin/munged").exists() {
        return Err("SLURM is not installed (Debian: apt-get install slurm-wlm munge)".into());
    }
    let dir = std::env::temp_dir().join(format!("hp-slurm-{}", std::process::id()));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join(".ci/slurm.sh");
    let c = Cluster {
        dir: Some(dir.clone()),
        conf: Some(dir.join("slurm.conf")),
    };
    let o = Command::new("bash")
        .arg(script)
        .arg("up")
        .arg(&dir)
        .output()
        .map_err(|e| e.to_string())?;
    if !o.status.success() {
        return Err(format!(
            "could not start SLURM: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    Ok(c)
}

/// Wait until job `id` has left the queue.
fn wait_for(id: &str, conf: Option<&Path>) {
    let t0 = Instant::now();
    loop {
        let mut q = Command::new("squeue");
        q.args(["-h", "-j", id]);
        if let Some(p) = conf {
            q.env("SLURM_CONF", p);
        }
        let o = q.output().unwrap();
        if String::from_utf8_lossy(&o.stdout).trim().is_empty() {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(900),
            "SLURM job {id} did not finish in 15 min"
        );
        std::thread::sleep(Duration::from_secs(2));
    }
}

#[test]
fn slurm_job_array_gives_the_local_summary() {
    let cl = match cluster() {
        Ok(c) => c,
        Err(e) => {
            if std::env::var_os("CI").is_some() {
                panic!("CI must run the SLURM test: {e}");
            }
            println!("skipped: {e}");
            return;
        }
    };
    let d = tmp("slurm");
    let m = write_matrix(&d, SMALL_MATRIX);
    let local = d.join("local");
    run_local(&m, &local, 2);

    let out = d.join("slurm");
    let mut c = Command::new(exe());
    c.args(["campaign", "run", "--slurm", "--matrix"])
        .arg(&m)
        .arg("--out")
        .arg(&out);
    if let Some(p) = &cl.conf {
        c.env("SLURM_CONF", p);
    }
    let o = c.output().unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("12 of 12 cases"), "{t}");
    let script = std::fs::read_to_string(out.join("slurm/array.sh")).unwrap();
    assert!(
        script.contains("#SBATCH --array=0,1,2,3,4,5,6,7,8,9,10,11\n"),
        "{script}"
    );
    assert!(script.contains("#SBATCH --cpus-per-task=1"), "{script}");
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.txt")).unwrap();
    let collect = jobs
        .lines()
        .find_map(|l| l.strip_prefix("collect "))
        .unwrap()
        .to_string();
    wait_for(&collect, cl.conf.as_deref());
    let clog = std::fs::read_to_string(out.join("slurm/logs/collect.log")).unwrap_or_default();
    let s = std::fs::read_to_string(out.join("summary.csv"))
        .unwrap_or_else(|e| panic!("no summary from the collect job ({e}): {clog}"));
    let l = std::fs::read_to_string(local.join("summary.csv")).unwrap();
    assert_eq!(s, l, "collect log: {clog}");
    assert!(!out.join("unfinished.txt").exists());
    // Every case ran in its own folder as its own array task.
    for i in 0..12 {
        assert!(
            out.join(format!("slurm/logs/case-{i}.log")).is_file(),
            "task {i}"
        );
    }
    // Submitting again finds everything finished: no array, only the collect job.
    let mut c = Command::new(exe());
    c.args(["campaign", "run", "--slurm", "--matrix"])
        .arg(&m)
        .arg("--out")
        .arg(&out);
    if let Some(p) = &cl.conf {
        c.env("SLURM_CONF", p);
    }
    let o = c.output().unwrap();
    let t = text(&o);
    assert!(
        o.status.success() && t.contains("array job - (0 of 12 cases; 12 finished earlier)"),
        "{t}"
    );
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.txt")).unwrap();
    let again = jobs
        .lines()
        .find_map(|l| l.strip_prefix("collect "))
        .unwrap()
        .to_string();
    wait_for(&again, cl.conf.as_deref());
    assert_eq!(std::fs::read_to_string(out.join("summary.csv")).unwrap(), l);
    drop(cl);
    let _ = std::fs::remove_dir_all(&d);
}
