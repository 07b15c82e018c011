//! Helpers of the campaign tests: the issue's small matrix, running `hydropitch campaign`, and
//! reading `summary.csv`.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The issue's example: 2 load cases x 3 faults x 2 seeds x 200 s.
pub const SMALL_MATRIX: &str = r#"{"load_cases": [{"wind_mps": 14, "turbulence": "C"}, {"wind_mps": 17, "turbulence": "C"}],
 "faults": ["none", "VSL+", "VCS"], "blade": 3, "t_fault_s": 100, "seeds": [1, 2],
 "duration_s": 200}"#;

pub fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_hydropitch")
}

pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hp-campaign-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn write_matrix(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("matrix.json");
    std::fs::write(&p, text).unwrap();
    p
}

pub fn campaign(args: &[&str]) -> Output {
    Command::new(exe())
        .arg("campaign")
        .args(args)
        .output()
        .unwrap()
}

pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `campaign run` into `out`; panics with the output when it fails.
pub fn run_local(matrix: &Path, out: &Path, jobs: u32) -> String {
    let j = jobs.to_string();
    let o = campaign(&[
        "run",
        "--matrix",
        matrix.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        &j,
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    t
}

/// summary.csv as (header, rows keyed by case id).
pub struct Csv {
    pub head: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    pub fn read(path: &Path) -> Csv {
        let t = std::fs::read_to_string(path).unwrap();
        let mut it = t.lines();
        let head = it.next().unwrap().split(',').map(String::from).collect();
        let rows = it
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        Csv { head, rows }
    }
    pub fn get(&self, case: &str, col: &str) -> f64 {
        let j = self
            .head
            .iter()
            .position(|h| h == col)
            .unwrap_or_else(|| panic!("no column {col}"));
        let r = self
            .rows
            .iter()
            .find(|r| r[0] == case)
            .unwrap_or_else(|| panic!("no case {case}"));
        r[j].parse()
            .unwrap_or_else(|_| panic!("{case} {col} = `{}`", r[j]))
    }
}
