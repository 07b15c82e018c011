//! Inputs and outputs of the harness: the one CSV/table reader (the harness and the tests
//! read every CSV file and fixture through [`Table`]), the controller-input traces and
//! pitch-command series built on it, and the CSV writers of the replay and actuator runs.

use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read};
use std::path::Path;

use crate::output::outfile::OutFileError;

/// The built-in controller input: NREL's above-rated 600-s trace (see `fixtures/README.md`).
pub const BUILTIN_TRACE_GZ: &[u8] =
    include_bytes!("../../../fixtures/nrel-baseline/above_rated_600s.in.csv.gz");

/// Why a table, trace or command series was rejected, or an output file not written. `what`
/// names the source (a path, or a name such as `built-in trace`); the messages are the ones
/// the harness prints, naming the file, line, column and value.
#[derive(Debug)]
pub enum DataError {
    /// The file could not be opened.
    Read { what: String, error: std::io::Error },
    /// The output file could not be created.
    Create { what: String, error: std::io::Error },
    /// Reading or writing failed midway.
    Io { what: String, error: std::io::Error },
    /// Writing failed midway (`.out` files: "cannot write").
    Write { what: String, error: std::io::Error },
    /// No header row.
    Empty { what: String },
    /// A value is not a number (1-based `line`).
    NotNumber {
        what: String,
        line: usize,
        column: String,
        value: String,
    },
    /// A row has `values` entries for `columns` header names.
    RowLength {
        what: String,
        line: usize,
        values: usize,
        columns: usize,
    },
    /// A value parses but is not finite.
    NotFinite {
        what: String,
        line: usize,
        column: String,
        value: f64,
    },
    /// A required column is missing; `columns` are the table's.
    NoColumn {
        what: String,
        name: String,
        columns: Vec<String>,
    },
    /// Some but not all of `m_a1_nm`, `m_a2_nm`, `m_a3_nm`.
    PartialMomentColumns { what: String, columns: Vec<String> },
    /// An `.out` channel's unit is not one of `expected`.
    Unit {
        what: String,
        channel: String,
        unit: String,
        expected: Vec<String>,
    },
    /// An `.out` has neither `GenSpeed` nor `RotSpeed`.
    NoSpeedChannel { what: String, channels: Vec<String> },
    /// Some but not all of `RootMzc1..3`.
    PartialMomentChannels { what: String },
    /// The `.out` itself was rejected.
    OutFile(OutFileError),
    /// A command series needs at least two rows.
    TooFewRows { what: String },
    /// A command series' time column `t` does not increase strictly.
    TimeNotIncreasing { what: String, t_s: f64, then_s: f64 },
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use DataError::*;
        match self {
            Read { what, error } => write!(f, "{what}: cannot read: {error}"),
            Create { what, error } => write!(f, "{what}: cannot create: {error}"),
            Io { what, error } => write!(f, "{what}: {error}"),
            Write { what, error } => write!(f, "{what}: cannot write: {error}"),
            Empty { what } => write!(f, "{what}: empty file"),
            NotNumber { what, line, column, value } => write!(
                f,
                "{what}: line {line}: column `{column}` = \"{value}\" is not a number"
            ),
            RowLength { what, line, values, columns } => {
                write!(f, "{what}: line {line}: {values} values for {columns} columns")
            }
            NotFinite { what, line, column, value } => {
                write!(f, "{what}: line {line}: column `{column}` = {value} is not finite")
            }
            NoColumn { what, name, columns } => write!(
                f,
                "{what}: no column `{name}` (columns: {})",
                columns.join(", ")
            ),
            PartialMomentColumns { what, columns } => write!(
                f,
                "{what}: per-blade M_A needs all three columns m_a1_nm, m_a2_nm, m_a3_nm (columns: {})",
                columns.join(", ")
            ),
            Unit { what, channel, unit, expected } => write!(
                f,
                "{what}: channel `{channel}` has unit ({unit}); expected one of {}",
                expected
                    .iter()
                    .map(|u| format!("({u})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            NoSpeedChannel { what, channels } => write!(
                f,
                "{what}: required channel `GenSpeed` (or `RotSpeed`) is missing (channels: {})",
                channels.join(", ")
            ),
            PartialMomentChannels { what } => write!(
                f,
                "{what}: per-blade M_A needs all three channels RootMzc1, RootMzc2, RootMzc3"
            ),
            OutFile(e) => fmt::Display::fmt(e, f),
            TooFewRows { what } => write!(f, "{what}: need at least two rows"),
            TimeNotIncreasing { what, t_s, then_s } => write!(
                f,
                "{what}: column `t` must increase strictly (t = {t_s} then {then_s})"
            ),
        }
    }
}

impl std::error::Error for DataError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DataError::Read { error, .. }
            | DataError::Create { error, .. }
            | DataError::Io { error, .. }
            | DataError::Write { error, .. } => Some(error),
            DataError::OutFile(e) => Some(e),
            _ => None,
        }
    }
}

impl From<OutFileError> for DataError {
    fn from(e: OutFileError) -> Self {
        DataError::OutFile(e)
    }
}

/// A CSV table: header names and numeric rows, every value finite.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// What the table was read from (a path, or a name such as `built-in trace`); errors
    /// name it.
    pub source: String,
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parse CSV text (comma separated, one header row). `what` names the source in errors.
    pub fn parse(reader: impl Read, what: &str) -> Result<Table, DataError> {
        let w = || what.to_string();
        let io = |error| DataError::Io { what: w(), error };
        let mut lines = BufReader::new(reader).lines();
        let header = lines
            .next()
            .ok_or_else(|| DataError::Empty { what: w() })?
            .map_err(io)?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            let l = l.map_err(io)?;
            if l.trim().is_empty() {
                continue;
            }
            let row: Vec<f64> = l
                .split(',')
                .enumerate()
                .map(|(j, v)| {
                    v.trim().parse::<f64>().map_err(|_| DataError::NotNumber {
                        what: w(),
                        line: i + 2,
                        column: names.get(j).map(String::as_str).unwrap_or("?").into(),
                        value: v.trim().into(),
                    })
                })
                .collect::<Result<_, _>>()?;
            if row.len() != names.len() {
                return Err(DataError::RowLength {
                    what: w(),
                    line: i + 2,
                    values: row.len(),
                    columns: names.len(),
                });
            }
            if let Some((j, &value)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(DataError::NotFinite {
                    what: w(),
                    line: i + 2,
                    column: names[j].clone(),
                    value,
                });
            }
            rows.push(row);
        }
        Ok(Table {
            source: what.to_string(),
            names,
            rows,
        })
    }

    /// Read a CSV file; `.gz` files are decompressed.
    pub fn read(path: impl AsRef<Path>) -> Result<Table, DataError> {
        let path = path.as_ref();
        let what = path.display().to_string();
        let f = File::open(path).map_err(|error| DataError::Read {
            what: what.clone(),
            error,
        })?;
        if path.extension().is_some_and(|e| e == "gz") {
            Table::parse(flate2::read::GzDecoder::new(f), &what)
        } else {
            Table::parse(f, &what)
        }
    }

    /// Index of the column called `name`.
    pub fn col(&self, name: &str) -> Result<usize, DataError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| DataError::NoColumn {
                what: self.source.clone(),
                name: name.into(),
                columns: self.names.clone(),
            })
    }

    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, DataError> {
        let c = self.col(name)?;
        Ok(self.rows.iter().map(|r| r[c]).collect())
    }
}

/// One row of controller input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceRow {
    pub time_s: f64,
    pub gen_speed_radps: f64,
    pub pitch_rad: [f64; 3],
    pub wind_mps: f64,
}

/// Read a controller-input trace: columns `time_s`, `genspeed_radps`, `pitch1_rad`,
/// `pitch2_rad`, `pitch3_rad`, and optionally `wind_mps`.
pub fn trace_from_table(t: &Table) -> Result<Vec<TraceRow>, DataError> {
    let c = [
        t.col("time_s")?,
        t.col("genspeed_radps")?,
        t.col("pitch1_rad")?,
        t.col("pitch2_rad")?,
        t.col("pitch3_rad")?,
    ];
    let w = t.col("wind_mps").ok();
    Ok(t.rows
        .iter()
        .map(|r| TraceRow {
            time_s: r[c[0]],
            gen_speed_radps: r[c[1]],
            pitch_rad: [r[c[2]], r[c[3]], r[c[4]]],
            wind_mps: w.map(|w| r[w]).unwrap_or(0.0),
        })
        .collect())
}

/// Per-blade M_A, one triple per trace row (N·m, positive toward feather).
pub type Moments = Vec<[f64; 3]>;

/// Optional per-blade M_A columns `m_a1_nm`, `m_a2_nm`, `m_a3_nm` (N·m, positive toward
/// feather): all three or none.
pub fn moments_from_table(t: &Table) -> Result<Option<Moments>, DataError> {
    let c: Vec<Option<usize>> = (1..=3).map(|b| t.col(&format!("m_a{b}_nm")).ok()).collect();
    match (c[0], c[1], c[2]) {
        (None, None, None) => Ok(None),
        (Some(a), Some(b), Some(d)) => {
            Ok(Some(t.rows.iter().map(|r| [r[a], r[b], r[d]]).collect()))
        }
        _ => Err(DataError::PartialMomentColumns {
            what: t.source.clone(),
            columns: t.names.clone(),
        }),
    }
}

/// A controller-input trace from an OpenFAST text `.out` ([`crate::output::outfile::OutFile`]):
/// `Time` (s), `GenSpeed` (rpm, or rad/s) or else `RotSpeed` (rpm, × 97), `BldPitch1..3`
/// (deg, or rad), `Wind1VelX` (m/s) when present, and per-blade M_A from `RootMzc1..3`
/// (kN-m, or N-m) when all three are present, with **M_A = −RootMzc**: ElastoDyn's
/// `RootMzc<b>` is the moment about the blade's pitch axis z_c (pointing to the tip), while
/// pitching toward feather — the positive sense of M_A and of `BldPitch` — is taken as a
/// rotation about −z_c (see `docs/reference/cli.md`). Units are read from the file's units row; an
/// unknown unit or a missing required channel is an error naming it.
pub fn trace_from_out(
    f: &crate::output::outfile::OutFile,
    what: &str,
) -> Result<(Vec<TraceRow>, Option<Moments>), DataError> {
    let unit_factor = |j: usize, allowed: &[(&str, f64)]| -> Result<f64, DataError> {
        let u = f.units[j].to_ascii_lowercase();
        allowed
            .iter()
            .find(|(n, _)| *n == u)
            .map(|x| x.1)
            .ok_or_else(|| DataError::Unit {
                what: what.into(),
                channel: f.names[j].clone(),
                unit: f.units[j].clone(),
                expected: allowed.iter().map(|x| x.0.to_string()).collect(),
            })
    };
    let rpm = std::f64::consts::PI / 30.0;
    let t = f.need("Time", what)?;
    let (gs, gk) = match (f.find("GenSpeed"), f.find("RotSpeed")) {
        (Some(j), _) => (j, unit_factor(j, &[("rpm", rpm), ("rad/s", 1.0)])?),
        (None, Some(j)) => (j, 97.0 * unit_factor(j, &[("rpm", rpm), ("rad/s", 1.0)])?),
        (None, None) => {
            return Err(DataError::NoSpeedChannel {
                what: what.into(),
                channels: f.names.clone(),
            })
        }
    };
    let mut p = [0usize; 3];
    let mut pk = [0.0; 3];
    for b in 0..3 {
        p[b] = f.need(&format!("BldPitch{}", b + 1), what)?;
        pk[b] = unit_factor(p[b], &[("deg", std::f64::consts::PI / 180.0), ("rad", 1.0)])?;
    }
    let w = match f.find("Wind1VelX") {
        Some(j) => Some((j, unit_factor(j, &[("m/s", 1.0)])?)),
        None => None,
    };
    let trace = f
        .rows
        .iter()
        .map(|r| TraceRow {
            time_s: r[t],
            gen_speed_radps: r[gs] * gk,
            pitch_rad: [r[p[0]] * pk[0], r[p[1]] * pk[1], r[p[2]] * pk[2]],
            wind_mps: w.map(|(j, k)| r[j] * k).unwrap_or(0.0),
        })
        .collect();
    let mz: Vec<Option<usize>> = (1..=3).map(|b| f.find(&format!("RootMzc{b}"))).collect();
    let moments = match (mz[0], mz[1], mz[2]) {
        (None, None, None) => None,
        (Some(a), Some(b), Some(c)) => {
            let k = [
                unit_factor(a, &[("kn-m", 1e3), ("n-m", 1.0)])?,
                unit_factor(b, &[("kn-m", 1e3), ("n-m", 1.0)])?,
                unit_factor(c, &[("kn-m", 1e3), ("n-m", 1.0)])?,
            ];
            Some(
                f.rows
                    .iter()
                    .map(|r| [-r[a] * k[0], -r[b] * k[1], -r[c] * k[2]])
                    .collect(),
            )
        }
        _ => return Err(DataError::PartialMomentChannels { what: what.into() }),
    };
    Ok((trace, moments))
}

/// The built-in trace.
pub fn builtin_trace() -> Vec<TraceRow> {
    let t = Table::parse(
        flate2::read::GzDecoder::new(BUILTIN_TRACE_GZ),
        "built-in trace",
    )
    .expect("built-in trace parses");
    trace_from_table(&t).expect("built-in trace has its columns")
}

/// One sample of a pitch command series: `t` (s), `beta_cmd` (rad), `M_A` (N·m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandRow {
    pub t_s: f64,
    pub beta_cmd_rad: f64,
    pub m_a_nm: f64,
}

/// Read a command series (CSV, header row, columns `t`, `beta_cmd`, `M_A`; `.gz` allowed).
pub fn read_commands(path: &Path) -> Result<Vec<CommandRow>, DataError> {
    let what = path.display().to_string();
    let t = Table::read(path)?;
    let (ct, cb, cm) = (t.col("t")?, t.col("beta_cmd")?, t.col("M_A")?);
    let rows: Vec<CommandRow> = t
        .rows
        .iter()
        .map(|r| CommandRow {
            t_s: r[ct],
            beta_cmd_rad: r[cb],
            m_a_nm: r[cm],
        })
        .collect();
    if rows.len() < 2 {
        return Err(DataError::TooFewRows { what });
    }
    for w in rows.windows(2) {
        if w[1].t_s <= w[0].t_s {
            return Err(DataError::TimeNotIncreasing {
                what,
                t_s: w[0].t_s,
                then_s: w[1].t_s,
            });
        }
    }
    Ok(rows)
}

/// A buffered new file at `path`, and the error a later write into it becomes (both name
/// the file).
pub(super) fn create(
    path: &Path,
) -> Result<
    (
        BufWriter<File>,
        impl Fn(std::io::Error) -> DataError + Copy + '_,
    ),
    DataError,
> {
    let what = move || path.display().to_string();
    let f = File::create(path).map_err(|error| DataError::Create {
        what: what(),
        error,
    })?;
    Ok((BufWriter::new(f), move |error| DataError::Io {
        what: what(),
        error,
    }))
}
