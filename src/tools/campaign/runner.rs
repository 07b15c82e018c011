//! Running cases: one folder per case under `DIR/cases/<id>/`, a worker pool of threads, and
//! resuming. A case is finished only when its `result.json` exists, records this very case and
//! engine, and names an output whose size still matches; `result.json` is written (atomically,
//! by rename) only after the `.out` was read back and checked complete: parsed, or, when the
//! engine wrote the file itself and says what a reader finds in it (the built-in engine,
//! [`crate::output::outfile::Written`]), read whole and checked to hold exactly the bytes written.
//! Anything else in a case folder is an unfinished run: it is deleted and run again.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::engine::{Engine, EngineKind, CONFIG_FILE};
use super::error::{CampaignError, FsOp};
use super::matrix::{Case, MatrixFile};
use super::metrics::{case_metrics, CaseMetrics};
use crate::output::outfile::OutFile;

/// The record of a finished, checked case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    pub case: Case,
    pub engine: String,
    /// Response `.out`, relative to the case folder.
    pub out_file: String,
    pub out_bytes: u64,
    pub metrics: CaseMetrics,
    /// Wall time of the run (s); informative only, never compared.
    pub wall_s: f64,
}

pub const RESULT_FILE: &str = "result.json";

pub fn case_dir(out: &Path, c: &Case) -> PathBuf {
    out.join("cases").join(&c.id)
}

/// The case's result if it is finished (see the module docs), else `None`.
pub fn finished(out: &Path, c: &Case, engine: &str) -> Option<CaseResult> {
    let dir = case_dir(out, c);
    let text = std::fs::read_to_string(dir.join(RESULT_FILE)).ok()?;
    let r: CaseResult = serde_json::from_str(&text).ok()?;
    if r.case != *c || r.engine != engine {
        return None;
    }
    let len = std::fs::metadata(dir.join(&r.out_file)).ok()?.len();
    (len == r.out_bytes).then_some(r)
}

/// Write `text` to `path` so that a reader sees the old file or the whole new one.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), CampaignError> {
    let tmp = path.with_extension("tmp~");
    std::fs::write(&tmp, text).map_err(CampaignError::fs(FsOp::Write, &tmp))?;
    std::fs::rename(&tmp, path).map_err(CampaignError::fs(FsOp::Write, path))
}

fn rel(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir)
        .unwrap_or(p)
        .to_string_lossy()
        .into_owned()
}

/// Run one case from scratch in its folder and record it. Errors name the case.
pub fn run_case(engine: &dyn Engine, out: &Path, c: &Case) -> Result<CaseResult, CampaignError> {
    run_case_in(engine, out, c).map_err(|e| e.in_case(&c.id))
}

fn run_case_in(engine: &dyn Engine, out: &Path, c: &Case) -> Result<CaseResult, CampaignError> {
    let dir = case_dir(out, c);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(CampaignError::fs(FsOp::Clear, &dir))?;
    }
    std::fs::create_dir_all(&dir).map_err(CampaignError::fs(FsOp::Create, &dir))?;
    let cfg = serde_json::to_string_pretty(&c.config).expect("config serialises");
    std::fs::write(dir.join(CONFIG_FILE), cfg).map_err(CampaignError::Io)?;
    let t0 = Instant::now();
    let outputs = engine.run(c, &dir)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let what = outputs.out.display().to_string();
    // The file as a reader finds it: parsed, or (an engine that wrote it and knows what it
    // wrote) checked to hold exactly those bytes.
    let o = match outputs.written {
        Some(w) => w.verify(&outputs.out, &what),
        None => OutFile::read(&outputs.out),
    }
    .map_err(CampaignError::OutFile)?;
    o.check_complete(
        c.duration_s,
        engine.end_tolerance_s(),
        &engine.required_channels(),
        &what,
    )
    .map_err(CampaignError::OutFile)?;
    let other;
    let pitch = if outputs.pitch == outputs.out {
        &o
    } else {
        let p = OutFile::read(&outputs.pitch).map_err(CampaignError::OutFile)?;
        p.check_complete(
            c.duration_s,
            engine.end_tolerance_s(),
            &[],
            &outputs.pitch.display().to_string(),
        )
        .map_err(CampaignError::OutFile)?;
        other = p;
        &other
    };
    let mut metrics = case_metrics(&o, pitch, c.t_fault_s);
    let mut onset = [None::<f64>; 3];
    for f in &c.faults {
        if let Some(slot) = usize::try_from(f.blade - 1)
            .ok()
            .and_then(|b| onset.get_mut(b))
        {
            *slot = Some(slot.map_or(f.t_on_s, |t: f64| t.min(f.t_on_s)));
        }
    }
    // The built-in engine's `.out` has the detector channels; under OpenFAST the DLL's log does.
    metrics.detection = super::metrics::detection_from(&o, onset)
        .or_else(|| super::metrics::detection_from(pitch, onset));
    if let Some(e) = outputs.e_iebp_rad2s {
        metrics.e_iebp_rad2s = e.map(Some);
    }
    let b = (c.blade - 1) as usize;
    if metrics.e_iebp_rad2s[b].is_none() {
        return Err(CampaignError::NoPitch {
            file: outputs.pitch.clone(),
            blade: c.blade,
        });
    }
    let out_bytes = std::fs::metadata(&outputs.out)
        .map_err(CampaignError::Io)?
        .len();
    let r = CaseResult {
        case: c.clone(),
        engine: engine.name().to_string(),
        out_file: rel(&dir, &outputs.out),
        out_bytes,
        metrics,
        wall_s,
    };
    let text = serde_json::to_string_pretty(&r).expect("result serialises");
    write_atomic(&dir.join(RESULT_FILE), &text)?;
    Ok(r)
}

/// What a run did.
#[derive(Debug, Default)]
pub struct RunReport {
    /// Cases found finished and not run again.
    pub skipped: Vec<String>,
    /// Cases run now and finished.
    pub done: Vec<String>,
    /// Cases that failed, with the error (naming the case).
    pub failed: Vec<(String, CampaignError)>,
    pub wall: Duration,
}

/// Run every unfinished case of `cases` on `jobs` worker threads, with a progress bar on a
/// terminal (nothing when stderr is not a terminal; failures are always printed).
pub fn run_all(engine: &dyn Engine, cases: &[Case], out: &Path, jobs: usize) -> RunReport {
    run_all_reporting(engine, cases, out, jobs, &mut |_| {})
}

/// One case of [`run_all_reporting`] just ended.
pub struct CaseDone<'a> {
    /// Cases ended so far (this one included) and cases to run.
    pub done: usize,
    pub total: usize,
    pub id: &'a str,
    /// Its error, when it failed.
    pub error: Option<&'a CampaignError>,
}

/// [`run_all`], telling `on_case` (on the calling thread) each time a case ends.
pub fn run_all_reporting(
    engine: &dyn Engine,
    cases: &[Case],
    out: &Path,
    jobs: usize,
    on_case: &mut dyn FnMut(CaseDone),
) -> RunReport {
    let t0 = Instant::now();
    let mut report = RunReport::default();
    let mut todo = Vec::new();
    for c in cases {
        if finished(out, c, engine.name()).is_some() {
            report.skipped.push(c.id.clone());
        } else {
            todo.push(c);
        }
    }
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(todo.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} cases done, {msg}, {eta} left",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message("0 failed");
    bar.enable_steady_tick(Duration::from_millis(500));
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, Result<CaseResult, CampaignError>)>();
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1).min(todo.len().max(1)) {
            let tx = tx.clone();
            let (todo, next) = (&todo, &next);
            s.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(c) = todo.get(i) else { break };
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_case(engine, out, c)
                }))
                .unwrap_or_else(|p| {
                    let m = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default();
                    Err(CampaignError::Panicked(m).in_case(&c.id))
                });
                if tx.send((i, r)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for (n, (i, r)) in rx.into_iter().enumerate() {
            let error = r.as_ref().err();
            on_case(CaseDone {
                done: n + 1,
                total: todo.len(),
                id: &todo[i].id,
                error,
            });
            match r {
                Ok(_) => report.done.push(todo[i].id.clone()),
                Err(e) => {
                    bar.suspend(|| eprintln!("error: {e}"));
                    report.failed.push((todo[i].id.clone(), e));
                    bar.set_message(format!("{} failed", report.failed.len()));
                }
            }
            bar.inc(1);
        }
    });
    bar.finish_and_clear();
    report.wall = t0.elapsed();
    report
}

/// Build the engine for a matrix.
pub fn engine_for(kind: EngineKind, m: &MatrixFile) -> Result<Box<dyn Engine>, CampaignError> {
    Ok(match kind {
        EngineKind::Builtin => Box::new(super::builtin::Builtin::new(m)?),
        EngineKind::Openfast => {
            let mut o = super::openfast::OpenFast::new(&m.openfast)?;
            o.log_format = m
                .output_format
                .unwrap_or(crate::output::outfile::OutFormat::Binary);
            Box::new(o)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::campaign::builtin::Builtin;
    use crate::tools::campaign::engine::CaseOutputs;
    use crate::tools::campaign::matrix::Matrix;

    /// The built-in engine, with its `.out` damaged by `spoil` after it was written (a disk
    /// that lost a write, another process cutting or changing the file).
    struct Spoiled<F> {
        inner: Builtin,
        spoil: F,
    }

    impl<F: Fn(&Path) + Sync> Engine for Spoiled<F> {
        fn name(&self) -> &'static str {
            "builtin"
        }
        fn cost_s_per_sim_s(&self) -> f64 {
            self.inner.cost_s_per_sim_s()
        }
        fn run(&self, case: &Case, dir: &Path) -> Result<CaseOutputs, CampaignError> {
            let o = self.inner.run(case, dir)?;
            assert!(
                o.written.is_some(),
                "the built-in engine says what it wrote"
            );
            (self.spoil)(&o.out);
            Ok(o)
        }
    }

    #[test]
    fn a_case_whose_out_is_not_what_was_written_fails_and_is_not_recorded() {
        for format in ["text", "binary"] {
            spoiled_case_fails(format);
        }
    }

    fn spoiled_case_fails(format: &str) {
        let m = Matrix::from_json(
            &format!(r#"{{"load_cases": [{{"wind_mps": 17}}], "faults": ["none"], "seeds": [1], "duration_s": 8, "t_fault_s": 2, "output_format": "{format}"}}"#),
            Path::new("m.json"),
        )
        .unwrap();
        let c = &m.cases[0];
        let out = std::env::temp_dir().join(format!("hp-runner-spoil-{}", std::process::id()));
        let rewrite = |p: &Path, f: &dyn Fn(&mut Vec<u8>)| {
            let mut b = std::fs::read(p).unwrap();
            f(&mut b);
            std::fs::write(p, b).unwrap();
        };
        let binary = format == "binary";
        let cut = |p: &Path| {
            rewrite(p, &|b| {
                if binary {
                    // The last row lost (a reader would take it for a shorter file only if
                    // NT said so).
                    b.truncate(b.len() - 2 * 62);
                    return;
                }
                // The last row's end lost: still complete rows up to t = 7.95 s.
                let n = b[..b.len() - 1].iter().rposition(|&c| c == b'\n').unwrap();
                b.truncate(n + 1);
            })
        };
        let flip = |p: &Path| rewrite(p, &|b| *b.iter_mut().rev().nth(200).unwrap() ^= 0x02);
        let spoils: [&(dyn Fn(&Path) + Sync); 3] = [&cut, &flip, &|_| {}];
        for (k, spoil) in spoils.into_iter().enumerate() {
            let e = Spoiled {
                inner: Builtin::new(&m.spec).unwrap(),
                spoil,
            };
            let r = run_case(&e, &out, c);
            let recorded = case_dir(&out, c).join(RESULT_FILE).exists();
            if k < 2 {
                let msg = r
                    .expect_err("a spoiled .out must fail the case")
                    .to_string();
                assert!(msg.contains(&c.id) && msg.contains(".out"), "{msg}");
                assert!(!recorded, "{msg}");
                assert!(finished(&out, c, "builtin").is_none());
            } else {
                // Unspoiled: the same case finishes, with the file's own statistics.
                let r = r.unwrap();
                assert!(recorded);
                let o = OutFile::read(&case_dir(&out, c).join(&r.out_file)).unwrap();
                let again = case_metrics(&o, &o, c.t_fault_s);
                assert_eq!(r.metrics.rms, again.rms);
                assert_eq!(r.metrics.max_abs, again.max_abs);
                assert_eq!(finished(&out, c, "builtin"), Some(r));
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
