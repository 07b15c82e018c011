//! `hydropitch._native`: the Python package's bridge to the hydropitch library (PyO3). Every
//! function runs the library's own code, the code of the command line: `simulate` is
//! `harness::harness_sim::run_job` (what `hydropitch simulate` runs), the campaign functions are
//! `campaign::runner` and `campaign::summary` (what `hydropitch campaign` runs), `read_out` is
//! `outfile::OutFile::read`. The Python modules in `hydropitch/` wrap these in NumPy and
//! pandas; see `docs/guide/python.md`.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use hydropitch::tools::campaign::{figures, runner, summary, EngineKind, Matrix};
use hydropitch::config::Config;
use hydropitch::tools::harness::simulate::{self as harness_sim, SimJob, WindSpec};
use hydropitch::output::outfile::{OutFile, OutFormat};
use hydropitch::model::sim::TurbulenceClass;

fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn format_of(s: &str) -> PyResult<OutFormat> {
    OutFormat::parse(s).ok_or_else(|| value_err(format!("format = {s:?}: expected \"text\" or \"binary\"")))
}

/// Names, units and the rows (little-endian float64, one row after another) as a dict.
fn table<'py>(
    py: Python<'py>,
    names: &[String],
    units: &[String],
    data: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("names", PyList::new(py, names)?)?;
    d.set_item("units", PyList::new(py, units)?)?;
    let mut bytes = Vec::with_capacity(data.len() * 8);
    for v in data {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    d.set_item("data", PyBytes::new(py, &bytes))?;
    Ok(d)
}

/// Run the closed loop on the built-in rotor in this process (`hydropitch simulate`'s code).
#[pyfunction]
#[pyo3(signature = (config_path=None, config_json=None, wind_mps=17.0, turbulence=None, seed=1, wind_file=None, duration_s=600.0, dt_out_s=None, out=None, format="text", progress=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    config_path: Option<PathBuf>,
    config_json: Option<String>,
    wind_mps: f64,
    turbulence: Option<String>,
    seed: u64,
    wind_file: Option<PathBuf>,
    duration_s: f64,
    dt_out_s: Option<f64>,
    out: Option<PathBuf>,
    format: &str,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let format = format_of(format)?;
    let (cfg, cfg_path) = match (&config_path, &config_json) {
        (Some(_), Some(_)) => return Err(value_err("give config as a file or as a dict, not both")),
        (_, Some(text)) => {
            let p = PathBuf::from("<config dict>");
            (Config::from_json(text, &p).map_err(value_err)?, p)
        }
        (Some(p), None) => {
            let s = p.to_str().ok_or_else(|| value_err("config path is not valid UTF-8"))?;
            Config::load(s).map_err(value_err)?
        }
        (None, None) => Config::load("").map_err(value_err)?,
    };
    let resolved = cfg.resolve(&cfg_path).map_err(value_err)?;
    let turbulence = match turbulence.as_deref().map(str::to_ascii_lowercase).as_deref() {
        None if wind_file.is_some() => None,
        None | Some("c") => Some(TurbulenceClass::C),
        Some("none") => None,
        Some("a") => Some(TurbulenceClass::A),
        Some("b") => Some(TurbulenceClass::B),
        Some(t) => return Err(value_err(format!("turbulence = {t:?}: expected \"A\", \"B\", \"C\" or \"none\""))),
    };
    let spec = WindSpec {
        mean_mps: wind_mps,
        turbulence,
        seed,
        file: wind_file,
    };
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(value_err(format!("duration_s = {duration_s}: must be finite and > 0")));
    }
    let (wind, wind_desc) = harness_sim::make_wind(&spec, duration_s).map_err(value_err)?;
    let every = harness_sim::every_for(dt_out_s).map_err(value_err)?;
    // Progress: the callable gets (simulated s, duration s) once per simulated second; an
    // exception it raises (Ctrl-C) is raised after the run.
    let mut cb_err: Option<PyErr> = None;
    let mut last = 0i64;
    let res = harness_sim::run_job(
        SimJob {
            resolved,
            config_file: &cfg_path,
            wind: &wind,
            wind_desc: &wind_desc,
            duration_s,
            every,
            out_dir: out.as_deref(),
            format,
        },
        &mut |t| {
            let s = t as i64;
            if s == last || cb_err.is_some() {
                return;
            }
            last = s;
            if let Err(e) = py.check_signals() {
                cb_err = Some(e);
                return;
            }
            if let Some(cb) = &progress {
                if let Err(e) = cb.call1(py, (t, duration_s)) {
                    cb_err = Some(e);
                }
            }
        },
    );
    if let Some(e) = cb_err {
        if e.is_instance_of::<PyKeyboardInterrupt>(py) {
            return Err(e);
        }
        return Err(e);
    }
    let job = res.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let sim = &job.sim;
    let (names, units, columns) = harness_sim::channels(sim.rows.first());
    let width = names.len();
    let mut data = Vec::with_capacity(sim.rows.len() * width);
    for r in &sim.rows {
        data.push(r.time_s);
        harness_sim::row_numbers(r, &columns, &mut data);
    }
    let units: Vec<String> = units.iter().map(|u| u.to_string()).collect();
    let d = table(py, &names, &units, &data)?;
    d.set_item("wind", wind_desc)?;
    d.set_item("config", cfg_path.display().to_string())?;
    d.set_item("e_iebp_rad2s", sim.e_iebp_rad2s.map(|e| e.to_vec()))?;
    d.set_item("warnings", sim.warnings.clone())?;
    d.set_item("log_path", sim.log_path.as_ref().map(|p| p.display().to_string()))?;
    d.set_item("out_path", job.out_path.as_ref().map(|p| p.display().to_string()))?;
    Ok(d)
}

/// Read an OpenFAST `.out` (text) or `.outb` (binary) file.
#[pyfunction]
fn read_out<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let f = OutFile::read(&path).map_err(value_err)?;
    let data: Vec<f64> = f.rows.iter().flatten().copied().collect();
    table(py, &f.names, &f.units, &data)
}

/// A matrix from a file or from a JSON text (a Python dict; `name` in messages).
fn matrix(path: Option<PathBuf>, json: Option<String>, format: Option<&str>) -> PyResult<Matrix> {
    let mut m = match (path, json) {
        (Some(p), None) => Matrix::load(&p).map_err(value_err)?,
        (None, Some(t)) => Matrix::from_json(&t, Path::new("<matrix dict>")).map_err(value_err)?,
        _ => return Err(value_err("give the matrix as a file or as a dict")),
    };
    if let Some(f) = format {
        m.spec.output_format = Some(format_of(f)?);
    }
    Ok(m)
}

fn engine_kind(e: &str) -> PyResult<EngineKind> {
    match e {
        "builtin" => Ok(EngineKind::Builtin),
        "openfast" => Ok(EngineKind::Openfast),
        _ => Err(value_err(format!("engine = {e:?}: expected \"builtin\" or \"openfast\""))),
    }
}

fn case_dict<'py>(py: Python<'py>, c: &hydropitch::tools::campaign::Case, done: bool) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("case", &c.id)?;
    d.set_item("load_case", c.load_case)?;
    d.set_item("wind_mps", c.wind_mps)?;
    d.set_item("turbulence", c.turbulence.name())?;
    d.set_item("hs_m", c.hs_m)?;
    d.set_item("tp_s", c.tp_s)?;
    d.set_item("fault", &c.fault)?;
    d.set_item("blade", c.blade)?;
    d.set_item("seed", c.seed)?;
    d.set_item("duration_s", c.duration_s)?;
    d.set_item("done", done)?;
    Ok(d)
}

/// The cases of a matrix, which are finished under `out`, and the estimated cost.
#[pyfunction]
#[pyo3(signature = (matrix_path=None, matrix_json=None, out=None, engine="builtin", format=None))]
fn campaign_plan<'py>(
    py: Python<'py>,
    matrix_path: Option<PathBuf>,
    matrix_json: Option<String>,
    out: Option<PathBuf>,
    engine: &str,
    format: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = matrix(matrix_path, matrix_json, format)?;
    let e = runner::engine_for(engine_kind(engine)?, &m.spec).map_err(value_err)?;
    let cases = PyList::empty(py);
    let mut sim_s = 0.0;
    for c in &m.cases {
        let done = out.as_deref().is_some_and(|o| runner::finished(o, c, e.name()).is_some());
        if !done {
            sim_s += c.duration_s;
        }
        cases.append(case_dict(py, c, done)?)?;
    }
    let d = PyDict::new(py);
    d.set_item("cases", cases)?;
    d.set_item("engine", e.name())?;
    d.set_item("cost_s_per_sim_s", e.cost_s_per_sim_s())?;
    d.set_item("simulated_s_to_run", sim_s)?;
    d.set_item("cpu_s_to_run", sim_s * e.cost_s_per_sim_s())?;
    Ok(d)
}

fn summarise<'py>(py: Python<'py>, m: &Matrix, out: &Path, engine: &str) -> PyResult<Bound<'py, PyDict>> {
    let s = summary::collect(m, out, engine);
    let err = |e: hydropitch::tools::campaign::CampaignError| PyRuntimeError::new_err(e.to_string());
    let groups = s.write(m, out).map_err(err)?;
    let figures = figures::write_all(&groups, out).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("summary_csv", out.join("summary.csv").display().to_string())?;
    d.set_item("summary_units_csv", out.join(summary::UNITS_FILE).display().to_string())?;
    d.set_item("summary_md", out.join("summary.md").display().to_string())?;
    d.set_item("figures", figures)?;
    d.set_item("missing", s.missing.clone())?;
    d.set_item("cases", s.rows.len())?;
    Ok(d)
}

/// Run every unfinished case (as `hydropitch campaign run`), then collect.
#[pyfunction]
#[pyo3(signature = (matrix_path=None, matrix_json=None, out=None, engine="builtin", jobs=None, format=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn campaign_run<'py>(
    py: Python<'py>,
    matrix_path: Option<PathBuf>,
    matrix_json: Option<String>,
    out: Option<PathBuf>,
    engine: &str,
    jobs: Option<usize>,
    format: Option<&str>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = matrix(matrix_path, matrix_json, format)?;
    let out = out.ok_or_else(|| value_err("campaign.run needs out= (the campaign folder)"))?;
    let out = std::path::absolute(&out).map_err(value_err)?;
    let e = runner::engine_for(engine_kind(engine)?, &m.spec).map_err(value_err)?;
    e.prepare().map_err(value_err)?;
    std::fs::create_dir_all(&out).map_err(|er| value_err(format!("cannot create '{}': {er}", out.display())))?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let mut cb_err: Option<PyErr> = None;
    let r = runner::run_all_reporting(e.as_ref(), &m.cases, &out, jobs, &mut |c| {
        if cb_err.is_some() {
            return;
        }
        if let Some(cb) = &progress {
            let err = c.error.map(|e| e.to_string());
            if let Err(e) = cb.call1(py, (c.done, c.total, c.id, err)) {
                cb_err = Some(e);
            }
        }
    });
    if let Some(e) = cb_err {
        return Err(e);
    }
    let d = summarise(py, &m, &out, e.name())?;
    d.set_item("done", r.done.clone())?;
    d.set_item("skipped", r.skipped.clone())?;
    let failed: Vec<(String, String)> = r.failed.iter().map(|(id, e)| (id.clone(), e.to_string())).collect();
    d.set_item("failed", failed)?;
    d.set_item("wall_s", r.wall.as_secs_f64())?;
    Ok(d)
}

/// Summarise the finished cases (as `hydropitch campaign collect`).
#[pyfunction]
#[pyo3(signature = (matrix_path=None, matrix_json=None, out=None, engine="builtin"))]
fn campaign_collect<'py>(
    py: Python<'py>,
    matrix_path: Option<PathBuf>,
    matrix_json: Option<String>,
    out: Option<PathBuf>,
    engine: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let m = matrix(matrix_path, matrix_json, None)?;
    let out = out.ok_or_else(|| value_err("campaign.collect needs out= (the campaign folder)"))?;
    let out = std::path::absolute(&out).map_err(value_err)?;
    if !out.is_dir() {
        return Err(value_err(format!("no campaign folder '{}'", out.display())));
    }
    summarise(py, &m, &out, engine_kind(engine)?.name())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("VERSION", hydropitch::VERSION)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(read_out, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_plan, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_collect, m)?)?;
    Ok(())
}
