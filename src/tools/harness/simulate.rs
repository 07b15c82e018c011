//! `simulate`: the closed loop around the DLL's own [`Session`] on the built-in NREL 5-MW
//! rotor ([`crate::model::sim`]).
//!
//! Each controller interval (DT = 0.0125 s, OpenFAST's step for the OC3-Hywind deck) the
//! loop does what a host does with ElastoDyn `PitchDOF = False`:
//! 1. fill the avrSWAP records (status, time, DT, the pitch returned by the previous call in
//!    4/33/34, generator and rotor speed, hub-height wind, number of blades; the M_A records
//!    when the configured `aero_moment` source is `"records"`);
//! 2. call the session (status 0 on the first call, then 1) exactly as `DISCON` does;
//! 3. integrate the rotor over the next interval with the returned pitch (records 42–44) and
//!    generator torque (record 47) held.
//!
//! Owns no physics (that is `sim`) and no file formats (the CLI writes the `.out`).

/// Longest simulated time accepted (s): 10⁶ s (11.6 days; the paper's longest run is 1 h).
/// A run's series are held in memory (the turbulence field and the output rows grow in
/// proportion: `--duration-s 1e9` asked for 2^38 bytes and aborted); at this cap they need a
/// few hundred MB.
pub const MAX_DURATION_S: f64 = 1.0e6;

use std::path::Path;

use crate::config::{AeroMoment, Resolved};
use crate::ffi::host::SWAP_LEN;
use crate::model::actuator::BladeSnapshot;
use crate::model::detect::ReactionRow;
use crate::output::log::DetectorRow;
use crate::output::outfile::OutFormat;
use crate::turbine::session::{detector_rows, CallError, Plant, Session, StartError};

use super::io::DataError;
use crate::model::sim::floating::{
    Floating, FloatingError, FloatingModel, FloatingOutputs, FloatingSpec, Start,
};
use crate::model::sim::rotor::{aero_loads, electrical_power_w, operating_point};
use crate::model::sim::{Turbine, Wind};
use crate::swap::{rec, Swap};

/// Controller interval (s).
pub const SIM_DT_S: f64 = 0.0125;

/// A call's time `t_s` as printed: on the grid of the call interval `dt_s`, with as many
/// decimals as `dt_s` needs (0.0125 s: four), so `100.03750000000001` prints `100.0375`.
pub fn call_time(t_s: f64, dt_s: f64) -> String {
    let decimals = (0..=9usize)
        .find(|&d| {
            let x = dt_s * 10f64.powi(d as i32);
            (x - x.round()).abs() < 1e-9 * x.abs().max(1.0)
        })
        .unwrap_or(9);
    let t = if dt_s > 0.0 && dt_s.is_finite() {
        (t_s / dt_s).round() * dt_s
    } else {
        t_s
    };
    format!("{t:.decimals$}")
}

/// M_A the simulator writes into the records when `aero_moment.source` is `"records"` (N·m,
/// positive toward feather): −20 kN·m on every blade, the mean of the project's
/// `fixtures/hydraulic/cmd_500s.csv.gz` series (the built-in rotor has no blade-pitching-moment
/// model; `docs/design/simulator.md`).
pub const SIM_RECORDS_M_A_NM: f64 = -20_000.0;

/// What to simulate.
pub struct SimSpec<'a> {
    pub wind: &'a Wind,
    pub duration_s: f64,
    /// Turbine name (the session's log goes to `<outname>.hydropitch.out` unless the config
    /// moves or disables it).
    pub outname: &'a str,
    /// Config file, for the log header.
    pub config_file: &'a Path,
    /// The floating OC3-Hywind structure (`None`: the rigid one-DOF rotor on a fixed tower).
    pub floating: Option<&'a FloatingSpec>,
}

/// Blade pitch of a parked rotor (rad): feathered.
pub const PARKED_PITCH_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// One row per controller call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimRow {
    pub time_s: f64,
    /// Hub-height point wind (m/s).
    pub wind_hub_mps: f64,
    /// Rotor-effective wind (m/s).
    pub wind_rotor_mps: f64,
    pub rotor_speed_radps: f64,
    pub gen_speed_radps: f64,
    /// Generator torque demand, record 47 (N·m, HSS).
    pub gen_torque_nm: f64,
    /// Electrical power (W).
    pub power_w: f64,
    /// Aerodynamic torque (N·m, LSS) and thrust (N) at this time.
    pub aero_torque_nm: f64,
    pub thrust_n: f64,
    /// Pitch the DLL returned (records 42–44), rad.
    pub pitch_rad: [f64; 3],
    /// Pitch command issued by the controller at this call, rad.
    pub pitch_cmd_rad: [f64; 3],
    /// Hydraulic actuator values (None with the ideal actuator).
    pub blades: Option<[BladeSnapshot; 3]>,
    /// The fault detector's values (None when it is off or with the ideal actuator).
    pub detector: Option<[DetectorRow; 3]>,
    /// The reactions' values (None unless a reaction is switched on).
    pub reactions: Option<[ReactionRow; 3]>,
    /// The floating structure's channels (None with the rigid structure).
    pub floating: Option<FloatingOutputs>,
}

/// The result of a simulation.
pub struct SimResult {
    pub rows: Vec<SimRow>,
    /// e_IEBP per blade at the end (rad²·s); None with the ideal actuator.
    pub e_iebp_rad2s: Option<[f64; 3]>,
    /// Warnings the DLL gave (aviFAIL = 1), with the call time.
    pub warnings: Vec<(f64, String)>,
    /// Where the DLL's own log went (None when off).
    pub log_path: Option<std::path::PathBuf>,
}

fn fill(buf: &mut [f32], status: i32, t: f64, gen_speed: f64, pitch: [f64; 3], wind: f64) {
    buf[rec::STATUS - 1] = status as f32;
    buf[rec::TIME - 1] = t as f32;
    buf[rec::DT - 1] = SIM_DT_S as f32;
    buf[rec::PITCH1 - 1] = pitch[0] as f32;
    buf[rec::PITCH2 - 1] = pitch[1] as f32;
    buf[rec::PITCH3 - 1] = pitch[2] as f32;
    buf[rec::GEN_SPEED - 1] = gen_speed as f32;
    buf[rec::ROTOR_SPEED - 1] = (gen_speed / 97.0) as f32;
    buf[rec::WIND_SPEED - 1] = wind as f32;
}

/// Why a closed-loop simulation stopped.
#[derive(Debug)]
pub enum SimError {
    /// The duration is not finite and positive.
    Duration { duration_s: f64 },
    /// The DLL's status-0 call failed.
    Start(StartError),
    /// A later DLL call failed at `time_s`.
    Call { time_s: f64, error: CallError },
    /// The rotor speed or torque became non-finite at `time_s`.
    NonFinite { time_s: f64 },
    /// The DLL's log could not be written out at the end.
    LogFlush(std::io::Error),
    /// The floating structure could not continue.
    Floating(FloatingError),
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Duration { duration_s } => {
                write!(f, "duration = {duration_s} s: must be finite and > 0")
            }
            SimError::Start(e) => write!(f, "{e}"),
            SimError::Call { time_s, error } => {
                write!(f, "DLL call at t = {time_s} s failed: {error}")
            }
            SimError::NonFinite { time_s } => {
                write!(f, "t = {time_s} s: the simulation became non-finite")
            }
            SimError::LogFlush(e) => write!(f, "DLL log: cannot flush: {e}"),
            SimError::Floating(e) => write!(f, "floating structure: {e}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Start(e) => Some(e),
            SimError::Call { error, .. } => Some(error),
            SimError::LogFlush(e) => Some(e),
            _ => None,
        }
    }
}

/// Run the closed loop for `spec.duration_s` from the steady operating point of the initial
/// rotor-effective wind. `progress` is told the simulated time after each call.
pub fn simulate(
    resolved: Resolved,
    spec: &SimSpec,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    simulate_sampled(resolved, spec, 1, progress)
}

/// [`simulate`], keeping the row of every `every`-th call only (calls 0, `every`, 2 `every`, …)
/// and the last call's: the same rows as [`simulate`]'s at those calls, without assembling
/// the others (the campaign's `.out` is written every 0.05 s, every 4th call). `every` = 0
/// counts as 1.
pub fn simulate_sampled(
    resolved: Resolved,
    spec: &SimSpec,
    every: usize,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    let mut rows = Vec::new();
    let mut res = simulate_streamed(resolved, spec, every, progress, &mut |r| rows.push(r))?;
    res.rows = rows;
    Ok(res)
}

/// [`simulate_sampled`], handing each kept row to `sink` as it is made instead of keeping
/// them (the result's `rows` is empty): the campaign writes its `.out` on another thread
/// while the loop runs.
pub fn simulate_streamed(
    resolved: Resolved,
    spec: &SimSpec,
    every: usize,
    progress: &mut dyn FnMut(f64),
    sink: &mut dyn FnMut(SimRow),
) -> Result<SimResult, SimError> {
    let every = every.max(1);
    if !(spec.duration_s.is_finite() && spec.duration_s > 0.0) {
        return Err(SimError::Duration {
            duration_s: spec.duration_s,
        });
    }
    let m_a_records = match resolved.aero_moment {
        AeroMoment::Records(r, scale) => Some((r, scale)),
        _ => None,
    };
    let variant = resolved.variant;
    let mut buf = vec![0.0f32; SWAP_LEN];
    buf[rec::NUM_BLADES - 1] = 3.0;
    buf[rec::MSG_LEN - 1] = 1024.0;
    buf[129 - 1] = SWAP_LEN as f32;
    let write_m_a = |buf: &mut [f32]| {
        if let Some((r, scale)) = m_a_records {
            for rb in r {
                buf[rb - 1] = if scale != 0.0 {
                    (SIM_RECORDS_M_A_NM / scale) as f32
                } else {
                    0.0
                };
            }
        }
    };
    let (w0_hub, w0_rot) = spec.wind.at(0.0);
    let tb0 = Turbine::new(0.0, 0.0);
    let op = operating_point(tb0.table, &tb0.params, variant, w0_rot);
    let mut tb = Turbine::new(op.rotor_speed_radps, 0.0);
    // The floating structure starts at its static equilibrium under the operating point's
    // steady loads; the rigid turbine's rotor speed and time follow it.
    let parked = spec.floating.is_some_and(|f| f.parked);
    let mut fl = match spec.floating {
        None => None,
        Some(fs) => {
            let (p0, tq0) = if parked {
                ([PARKED_PITCH_RAD; 3], 0.0)
            } else {
                ([op.pitch_rad; 3], op.gen_torque_nm)
            };
            let f = Floating::new(
                std::sync::Arc::new(FloatingModel::oc3()),
                fs,
                spec.duration_s,
                &Start {
                    rotor_speed_radps: op.rotor_speed_radps,
                    wind_mps: w0_rot,
                    pitch_rad: p0,
                    gen_torque_nm: tq0,
                    t0_s: 0.0,
                },
            )
            .map_err(SimError::Floating)?;
            tb.rotor_speed_radps = f.rotor_speed_radps;
            Some(f)
        }
    };
    // What the plant applies: the DLL's demands, or feathered blades and no torque when parked.
    let applied = |pitch: [f64; 3], torque: f64| {
        if parked {
            ([PARKED_PITCH_RAD; 3], 0.0)
        } else {
            (pitch, torque)
        }
    };

    fill(
        &mut buf,
        0,
        0.0,
        tb.gen_speed_radps(),
        if parked {
            [PARKED_PITCH_RAD; 3]
        } else {
            [op.pitch_rad; 3]
        },
        w0_hub,
    );
    write_m_a(&mut buf);
    let (mut session, ok) = {
        let mut sw = Swap::new(&mut buf);
        Session::start(resolved, spec.outname.as_bytes(), spec.config_file, &mut sw)
            .map_err(SimError::Start)?
    };
    let steps = (spec.duration_s / SIM_DT_S).round() as usize;
    let mut warnings = Vec::new();
    let mut pitch = ok.outputs.pitch_rad;
    let mut torque = ok.outputs.gen_torque_nm;
    let record = |tb: &Turbine,
                  session: &Session,
                  pitch: [f64; 3],
                  torque: f64,
                  fo: Option<FloatingOutputs>| {
        let (wh, wr) = spec.wind.at(tb.time_s);
        // = tb.loads(spec.wind, pitch), with the wind just read.
        let mut loads = aero_loads(tb.table, &tb.params, wr, tb.rotor_speed_radps, pitch);
        if let Some(o) = &fo {
            // The floating rotor's loads act on the wind relative to the moving hub.
            loads.torque_nm = o.aero_torque_nm;
            loads.thrust_n = o.thrust_n;
        }
        let blades = match &session.plant {
            Plant::Ideal => None,
            Plant::Hydraulic(h) => {
                let m = match session.resolved.aero_moment {
                    AeroMoment::Zero => [0.0; 3],
                    AeroMoment::Constant(m) => [m; 3],
                    AeroMoment::Records(..) => [SIM_RECORDS_M_A_NM; 3],
                };
                Some(h.snapshot(m))
            }
        };
        SimRow {
            time_s: tb.time_s,
            wind_hub_mps: wh,
            wind_rotor_mps: wr,
            rotor_speed_radps: tb.rotor_speed_radps,
            gen_speed_radps: tb.gen_speed_radps(),
            gen_torque_nm: torque,
            power_w: electrical_power_w(&tb.params, torque, tb.gen_speed_radps()),
            aero_torque_nm: loads.torque_nm,
            thrust_n: loads.thrust_n,
            pitch_rad: pitch,
            pitch_cmd_rad: session.command_rad,
            blades,
            detector: session.monitor().map(detector_rows),
            reactions: session.reaction_rows(),
            floating: fo,
        }
    };
    let float_out = |fl: &mut Option<Floating>, pitch: [f64; 3], torque: f64| {
        fl.as_mut().map(|f| {
            let (p, q) = applied(pitch, torque);
            f.outputs(spec.wind.at(f.time_s).1, p, q)
        })
    };
    let shown = |pitch: [f64; 3]| if parked { [PARKED_PITCH_RAD; 3] } else { pitch };
    let fo = float_out(&mut fl, pitch, torque);
    sink(record(&tb, &session, shown(pitch), torque, fo));
    for k in 1..=steps {
        match &mut fl {
            None => tb.advance(SIM_DT_S, spec.wind, pitch, torque),
            Some(f) => {
                let (p, q) = applied(pitch, torque);
                f.advance(SIM_DT_S, spec.wind, p, q)
                    .map_err(SimError::Floating)?;
                f.time_s = k as f64 * SIM_DT_S;
                tb.rotor_speed_radps = f.rotor_speed_radps;
            }
        }
        // Keep the time on the grid (no drift from repeated addition).
        tb.time_s = k as f64 * SIM_DT_S;
        let (wh, _) = spec.wind.at(tb.time_s);
        fill(&mut buf, 1, tb.time_s, tb.gen_speed_radps(), pitch, wh);
        write_m_a(&mut buf);
        let res = {
            let mut sw = Swap::new(&mut buf);
            session.step(&mut sw)
        };
        let ok = res.map_err(|error| SimError::Call {
            time_s: tb.time_s,
            error,
        })?;
        if let Some(w) = ok.warning {
            warnings.push((tb.time_s, w));
        }
        pitch = ok.outputs.pitch_rad;
        torque = ok.outputs.gen_torque_nm;
        let structure_finite = fl
            .as_ref()
            .is_none_or(|f| f.q.iter().chain(f.qd.iter()).all(|v| v.is_finite()));
        if !(tb.rotor_speed_radps.is_finite() && torque.is_finite() && structure_finite) {
            return Err(SimError::NonFinite { time_s: tb.time_s });
        }
        if k % every == 0 || k == steps {
            let fo = float_out(&mut fl, pitch, torque);
            sink(record(&tb, &session, shown(pitch), torque, fo));
        }
        progress(tb.time_s);
    }
    let e = match &session.plant {
        Plant::Ideal => None,
        Plant::Hydraulic(h) => Some(h.e_iebp_rad2s()),
    };
    let log_path = session.log_path().map(|p| p.to_path_buf());
    session.finish().map_err(SimError::LogFlush)?;
    Ok(SimResult {
        rows: Vec::new(),
        e_iebp_rad2s: e,
        warnings,
        log_path,
    })
}

/// Mean, standard deviation and maximum.
pub fn stats(v: impl Iterator<Item = f64>) -> (f64, f64, f64) {
    let v: Vec<f64> = v.collect();
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, var.sqrt(), max)
}

/// Channels of `simulate.out` before the per-blade actuator channels (name, unit). OpenFAST's
/// names and units: InflowWind `Wind1VelX`, AeroDyn `RtVAvgxh`, `RtTSR`, `RtAeroMxh`,
/// ElastoDyn `RotSpeed`, `GenSpeed`, `RotThrust`, `BldPitch<b>`, ServoDyn `GenTq`, `GenPwr`,
/// `BlPitchC<b>`.
pub const SIM_CHANNELS: [(&str, &str); 15] = [
    ("Time", "s"),
    ("Wind1VelX", "m/s"),
    ("RtVAvgxh", "m/s"),
    ("RotSpeed", "rpm"),
    ("GenSpeed", "rpm"),
    ("GenTq", "kN-m"),
    ("GenPwr", "kW"),
    ("RotThrust", "kN"),
    ("RtAeroMxh", "N-m"),
    ("BldPitch1", "deg"),
    ("BldPitch2", "deg"),
    ("BldPitch3", "deg"),
    ("BlPitchC1", "deg"),
    ("BlPitchC2", "deg"),
    ("BlPitchC3", "deg"),
];

/// Channels of the floating structure, after [`SIM_CHANNELS`] (name, unit): ElastoDyn's
/// platform motions, tower-base (`t`: platform-fixed) and yaw-bearing (`p`: nacelle) moments,
/// tower-top deflections, azimuth and low-speed-shaft torque; MAP++'s fairlead tensions;
/// SeaState's wave elevation at the platform.
pub const FLOATING_CHANNELS: [(&str, &str); 20] = [
    ("PtfmSurge", "m"),
    ("PtfmSway", "m"),
    ("PtfmHeave", "m"),
    ("PtfmRoll", "deg"),
    ("PtfmPitch", "deg"),
    ("PtfmYaw", "deg"),
    ("TwrBsMxt", "kN-m"),
    ("TwrBsMyt", "kN-m"),
    ("TwrBsMzt", "kN-m"),
    ("YawBrMxp", "kN-m"),
    ("YawBrMyp", "kN-m"),
    ("YawBrMzp", "kN-m"),
    ("TTDspFA", "m"),
    ("TTDspSS", "m"),
    ("FAIRTEN1", "N"),
    ("FAIRTEN2", "N"),
    ("FAIRTEN3", "N"),
    ("Wave1Elev", "m"),
    ("Azimuth", "deg"),
    ("RotTorq", "kN-m"),
];

/// The values of [`FLOATING_CHANNELS`] in their units.
pub fn floating_values(o: &FloatingOutputs) -> [f64; 20] {
    let d = f64::to_degrees;
    let q = &o.q;
    [
        q[0],
        q[1],
        q[2],
        d(q[3]),
        d(q[4]),
        d(q[5]),
        o.twr_bs_m_nm[0] * 1e-3,
        o.twr_bs_m_nm[1] * 1e-3,
        o.twr_bs_m_nm[2] * 1e-3,
        o.yaw_br_m_nm[0] * 1e-3,
        o.yaw_br_m_nm[1] * 1e-3,
        o.yaw_br_m_nm[2] * 1e-3,
        q[6],
        q[7],
        o.fairten_n[0],
        o.fairten_n[1],
        o.fairten_n[2],
        o.wave1_elev_m,
        d(o.azimuth_rad),
        o.rot_torq_nm * 1e-3,
    ]
}

fn row_values(r: &SimRow) -> [f64; 15] {
    let rpm = crate::output::log::RPM_PER_RADPS;
    let d = f64::to_degrees;
    [
        r.time_s,
        r.wind_hub_mps,
        r.wind_rotor_mps,
        r.rotor_speed_radps * rpm,
        r.gen_speed_radps * rpm,
        r.gen_torque_nm * 1e-3,
        r.power_w * 1e-3,
        r.thrust_n * 1e-3,
        r.aero_torque_nm,
        d(r.pitch_rad[0]),
        d(r.pitch_rad[1]),
        d(r.pitch_rad[2]),
        d(r.pitch_cmd_rad[0]),
        d(r.pitch_cmd_rad[1]),
        d(r.pitch_cmd_rad[2]),
    ]
}

/// Write the rows as an OpenFAST text `.out` (`crate::output::outfile` layout): [`SIM_CHANNELS`],
/// then, with the hydraulic actuator, per blade the log's actuator channels
/// ([`crate::output::log::BLADE_CHANNELS`] less `BldPitch`, already written), then the detector's and
/// reactions' channels when the rows carry them, written by the DLL log's own
/// [`crate::output::log::DetectorColumns`] (the same names, units and number formats).
pub fn write_out(
    path: &Path,
    rows: &[SimRow],
    provenance: [&str; 2],
    description: &str,
) -> Result<(), DataError> {
    write_rows(path, rows, provenance, description, false).map(|_| ())
}

/// [`write_out`], returning what a reader of the file will find in it
/// ([`crate::output::outfile::Written`]): the [`crate::output::outfile::OutFile`] that `OutFile::read` of the
/// file returns — its channel rows parsed from the header written, every value the one
/// `str::parse` reads from the number printed, computed from the printed digits
/// (`output::cells::RowBuf`'s `*_read` cells) — with the file's length and digest, to be
/// checked against the file on disk ([`crate::output::outfile::Written::verify`]). `None` (the file
/// still written) when a reader would reject the file: a non-finite value.
pub fn write_out_written(
    path: &Path,
    rows: &[SimRow],
    provenance: [&str; 2],
    description: &str,
) -> Result<Option<crate::output::outfile::Written>, DataError> {
    write_rows(path, rows, provenance, description, true)
}

fn write_rows(
    path: &Path,
    rows: &[SimRow],
    provenance: [&str; 2],
    description: &str,
    read: bool,
) -> Result<Option<crate::output::outfile::Written>, DataError> {
    let mut w = OutWriter::create(path, rows.first(), provenance, description, read)?;
    for r in rows {
        w.write(r)?;
    }
    w.finish()
}

/// Room reserved for one `simulate.out` row ([`crate::output::cells::RowBuf::row`]; a usual row with
/// every channel is about 1.3 kB, a longer one is written again with more room).
const ROW_ROOM: usize = 4096;

/// [`write_out`] and [`write_out_written`] a row at a time: the header from the first row's
/// channels (hydraulic, detector, reactions), then each row as it comes.
pub struct OutWriter {
    path: std::path::PathBuf,
    w: std::io::BufWriter<crate::output::outfile::DigestWriter<std::fs::File>>,
    columns: crate::output::log::DetectorColumns,
    /// What a reader finds, while every row is one a reader accepts (with `read`).
    table: Option<crate::output::outfile::OutFile>,
    line: crate::output::cells::RowBuf,
    /// The binary layout's rows, kept until [`OutWriter::finish`] (its int16 scaling needs
    /// each channel's whole-run range); `None` for the text layout.
    binary: Option<BinaryRows>,
}

/// What a binary `simulate` file holds until it is written ([`OutWriter`]).
struct BinaryRows {
    description: String,
    names: Vec<String>,
    units: Vec<&'static str>,
    time_s: Vec<f64>,
    /// The rows' values after Time, one row after another.
    values: Vec<f64>,
    /// Whether [`OutWriter::finish`] returns what a reader finds.
    read: bool,
}

/// The values of a `simulate` row after Time, in the channel order of the header
/// ([`SIM_CHANNELS`], the floating structure's [`FLOATING_CHANNELS`], the actuator channels
/// per blade, the detector's and reactions').
pub fn row_numbers(r: &SimRow, columns: &crate::output::log::DetectorColumns, out: &mut Vec<f64>) {
    let v = row_values(r);
    out.extend_from_slice(&v[1..]);
    if let Some(o) = &r.floating {
        out.extend_from_slice(&floating_values(o));
    }
    if let Some(bl) = &r.blades {
        for b in bl {
            out.extend_from_slice(&crate::output::log::blade_values(b)[1..]);
        }
    }
    columns.push_numbers(r.detector.as_ref(), r.reactions.as_ref(), out);
}

/// The channel names and units of `simulate`'s file for rows like `first` (`None`: an
/// ideal-actuator run).
pub fn channels(
    first: Option<&SimRow>,
) -> (
    Vec<String>,
    Vec<&'static str>,
    crate::output::log::DetectorColumns,
) {
    let hydraulic = first.is_some_and(|r| r.blades.is_some());
    let mut names: Vec<String> = SIM_CHANNELS.iter().map(|c| c.0.to_string()).collect();
    let mut units: Vec<&'static str> = SIM_CHANNELS.iter().map(|c| c.1).collect();
    if first.is_some_and(|r| r.floating.is_some()) {
        for (n, u) in &FLOATING_CHANNELS {
            names.push(n.to_string());
            units.push(u);
        }
    }
    if hydraulic {
        for b in 1..=3 {
            for (n, u) in &crate::output::log::BLADE_CHANNELS[1..] {
                names.push(format!("{n}{b}"));
                units.push(u);
            }
        }
    }
    let columns = crate::output::log::DetectorColumns::new(
        first.is_some_and(|r| r.detector.is_some()),
        first.is_some_and(|r| r.reactions.is_some()),
    );
    columns.push_channels(&mut names, &mut units);
    (names, units, columns)
}

/// Time step of rows at `t` (the first two rows') and the rows on that grid: all of them, or
/// all but the last when it lies off the grid (the run's last call, kept by
/// [`simulate_sampled`] when the duration is not a multiple of the output interval). An
/// error when an earlier row is off the grid.
pub fn uniform_rows(t: &[f64]) -> Result<(f64, usize), String> {
    if t.len() < 2 {
        return Ok((SIM_DT_S, t.len()));
    }
    let (t0, dt) = (t[0], t[1] - t[0]);
    let on = |i: usize| (t[i] - (t0 + dt * i as f64)).abs() <= 1e-9 * (1.0 + t[i].abs());
    let n = t.len();
    if let Some(i) = (0..n - 1).find(|&i| !on(i)) {
        return Err(format!(
            "row {} at t = {} s is not on the grid of {dt} s from {t0} s",
            i + 1,
            t[i]
        ));
    }
    Ok((dt, if on(n - 1) { n } else { n - 1 }))
}

impl OutWriter {
    /// Create the file and write the header for rows like `first` (`None`: no rows, the
    /// header of an ideal-actuator run). With `read`, [`OutWriter::finish`] also returns what
    /// a reader finds in the file.
    pub fn create(
        path: &Path,
        first: Option<&SimRow>,
        provenance: [&str; 2],
        description: &str,
        read: bool,
    ) -> Result<OutWriter, DataError> {
        Self::create_as(path, first, provenance, description, read, OutFormat::Text)
    }

    /// [`OutWriter::create`] in either layout. Binary (`.outb`, FileFmtID 4): the rows are
    /// kept and the file is written by [`OutWriter::finish`] (with `read`, what a reader
    /// finds: each value as it unpacks); the description is the provenance's first line and
    /// `description`.
    pub fn create_as(
        path: &Path,
        first: Option<&SimRow>,
        provenance: [&str; 2],
        description: &str,
        read: bool,
        format: OutFormat,
    ) -> Result<OutWriter, DataError> {
        use crate::output::outfile::{DigestWriter, OutFile};
        use std::io::Write;
        let f = std::fs::File::create(path).map_err(|error| DataError::Create {
            what: path.display().to_string(),
            error,
        })?;
        let w = std::io::BufWriter::with_capacity(
            1 << 16,
            DigestWriter {
                inner: f,
                digest: Default::default(),
            },
        );
        let (names, units, columns) = channels(first);
        if format == OutFormat::Binary {
            return Ok(OutWriter {
                path: path.to_path_buf(),
                w,
                columns,
                table: None,
                line: crate::output::cells::RowBuf::with_capacity(0),
                binary: Some(BinaryRows {
                    description: format!("{}; {description}", provenance[0]),
                    names,
                    units,
                    time_s: Vec::new(),
                    values: Vec::new(),
                    read,
                }),
            });
        }
        let names_ref: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut header = Vec::new();
        crate::output::outfile::write_header(
            &mut header,
            provenance,
            description,
            &names_ref,
            &units,
        )
        .expect("a Vec takes every write");
        let mut out = OutWriter {
            path: path.to_path_buf(),
            w,
            columns,
            // What a reader finds: the header as it reads it, then the rows' values as read.
            table: if read {
                std::str::from_utf8(&header)
                    .ok()
                    .and_then(|h| OutFile::parse(h, &path.display().to_string()).ok())
            } else {
                None
            },
            // One row at a time into a kept buffer by `crate::output::numfmt`: the bytes of `{:.4}`,
            // `{:.6e}` and `{}` (as the DLL log), several times faster than `write!`.
            line: crate::output::cells::RowBuf::with_capacity(4096),
            binary: None,
        };
        out.w.write_all(&header).map_err(|e| out.io(e))?;
        Ok(out)
    }

    fn io(&self, error: std::io::Error) -> DataError {
        DataError::Write {
            what: self.path.display().to_string(),
            error,
        }
    }

    /// Append one row.
    pub fn write(&mut self, r: &SimRow) -> Result<(), DataError> {
        use std::io::Write;
        if let Some(b) = &mut self.binary {
            b.time_s.push(r.time_s);
            row_numbers(r, &self.columns, &mut b.values);
            return Ok(());
        }
        let l = &mut self.line;
        l.clear();
        let v = row_values(r);
        let columns = self.columns;
        match &mut self.table {
            None => l.row(ROW_ROOM, |l| {
                l.fixed(v[0], 4);
                for &x in &v[1..] {
                    l.tab_exp(x, 6);
                }
                if let Some(o) = &r.floating {
                    for x in floating_values(o) {
                        l.tab_exp(x, 6);
                    }
                }
                if let Some(bl) = &r.blades {
                    for b in bl {
                        for &x in &crate::output::log::blade_values(b)[1..] {
                            l.tab_exp(x, 6);
                        }
                    }
                }
                columns.push_values(l, r.detector.as_ref(), r.reactions.as_ref());
            }),
            Some(t) => {
                let mut got = Vec::with_capacity(t.names.len());
                l.row(ROW_ROOM, |l| {
                    // (Written again, from the start, when the row needs more room.)
                    got.clear();
                    got.push(l.fixed_read(v[0], 4));
                    for &x in &v[1..] {
                        got.push(l.tab_exp_read(x, 6));
                    }
                    if let Some(o) = &r.floating {
                        for x in floating_values(o) {
                            got.push(l.tab_exp_read(x, 6));
                        }
                    }
                    if let Some(bl) = &r.blades {
                        for b in bl {
                            for &x in &crate::output::log::blade_values(b)[1..] {
                                got.push(l.tab_exp_read(x, 6));
                            }
                        }
                    }
                    columns.push_values_read(
                        l,
                        r.detector.as_ref(),
                        r.reactions.as_ref(),
                        &mut got,
                    );
                });
                if got.len() == t.names.len() && !l.take_nonfinite() {
                    t.rows.push(got);
                } else {
                    // A reader would reject this row: let it, from the file.
                    self.table = None;
                }
            }
        }
        l.push(b'\n');
        let r = self.w.write_all(self.line.as_bytes());
        r.map_err(|e| self.io(e))
    }

    /// Flush the file; with `read`, what a reader finds in it (`None` when a reader would
    /// reject it: a non-finite value).
    pub fn finish(mut self) -> Result<Option<crate::output::outfile::Written>, DataError> {
        use std::io::Write;
        if let Some(b) = self.binary.take() {
            let bad = |m: String| DataError::Write {
                what: self.path.display().to_string(),
                error: std::io::Error::new(std::io::ErrorKind::InvalidData, m),
            };
            let (dt, n) = uniform_rows(&b.time_s).map_err(bad)?;
            let width = b.names.len() - 1;
            let names: Vec<&str> = b.names.iter().map(String::as_str).collect();
            let t0 = b.time_s.first().copied().unwrap_or(0.0);
            let values = &b.values[..n * width];
            let r = crate::output::outfile::binary::write(
                &mut self.w,
                &b.description,
                &names,
                &b.units,
                t0,
                dt,
                values,
            );
            let scl = r
                .and_then(|s| self.w.flush().map(|_| s))
                .map_err(|e| self.io(e))?;
            if !b.read {
                return Ok(None);
            }
            // What a reader finds: each value packed and unpacked as the reader does.
            use crate::output::outfile::binary::{pack, unpack};
            let rows = values
                .chunks_exact(width.max(1))
                .enumerate()
                .map(|(i, r)| {
                    let mut row = Vec::with_capacity(width + 1);
                    row.push(t0 + dt * i as f64);
                    row.extend(
                        r.iter()
                            .zip(&scl)
                            .map(|(&v, &(s, o))| unpack(f64::from(pack(v, s, o)), s, o)),
                    );
                    row
                })
                .collect();
            let file = crate::output::outfile::OutFile {
                names: b.names.clone(),
                units: b.units.iter().map(|u| u.to_string()).collect(),
                rows,
            };
            let digest = self.w.get_ref().digest;
            return Ok(Some(crate::output::outfile::Written { file, digest }));
        }
        let r = self.w.flush();
        r.map_err(|e| self.io(e))?;
        let digest = self.w.get_ref().digest;
        Ok(self
            .table
            .map(|file| crate::output::outfile::Written { file, digest }))
    }
}

/// Where `simulate`'s wind comes from (the command line's `--wind-mps`, `--turbulence`,
/// `--seed`, `--wind-file`; the Python package's `wind=`, `turbulence=`, `seed=`).
#[derive(Clone, Debug, PartialEq)]
pub struct WindSpec {
    /// Mean hub-height wind (m/s), between cut-in and cut-out.
    pub mean_mps: f64,
    /// IEC 61400-1 normal turbulence class (Kaimal); `None`: steady wind.
    pub turbulence: Option<crate::model::sim::TurbulenceClass>,
    pub seed: u64,
    /// A CSV series (columns `time_s`, `wind_mps`) instead; excludes `turbulence`.
    pub file: Option<std::path::PathBuf>,
}

/// The wind of `spec` for a run of `duration_s`, and its description for the file headers;
/// an error naming the input when a wind speed lies outside cut-in..cut-out.
pub fn make_wind(spec: &WindSpec, duration_s: f64) -> Result<(Wind, String), String> {
    use crate::model::sim::{RotorParams, Turbulence};
    let p = RotorParams::NREL5MW;
    let in_range = |v: f64, what: &str| -> Result<(), String> {
        if v < p.cut_in_mps {
            Err(format!("{what} = {v} m/s is below the cut-in wind speed {} m/s: the NREL 5-MW turbine would not operate", p.cut_in_mps))
        } else if v > p.cut_out_mps {
            Err(format!("{what} = {v} m/s is above the cut-out wind speed {} m/s: the NREL 5-MW turbine would be parked", p.cut_out_mps))
        } else {
            Ok(())
        }
    };
    if let Some(f) = &spec.file {
        if spec.turbulence.is_some() {
            return Err("a wind file cannot be combined with turbulence A|B|C".into());
        }
        let what = f.display().to_string();
        let t = super::Table::read(f).map_err(|e| e.to_string())?;
        let (ct, cw) = (
            t.col("time_s").map_err(|e| e.to_string())?,
            t.col("wind_mps").map_err(|e| e.to_string())?,
        );
        let samples: Vec<(f64, f64)> = t.rows.iter().map(|r| (r[ct], r[cw])).collect();
        let w = Wind::series(samples, &what).map_err(|e| e.to_string())?;
        let mean = t.rows.iter().map(|r| r[cw]).sum::<f64>() / t.rows.len() as f64;
        in_range(mean, &format!("{what}: mean wind_mps"))?;
        in_range(w.at(0.0).0, &format!("{what}: wind_mps at t = 0"))?;
        return Ok((w, format!("wind from {what}")));
    }
    in_range(spec.mean_mps, "wind_mps")?;
    Ok(match spec.turbulence {
        None => (
            Wind::Steady(spec.mean_mps),
            format!("steady {} m/s", spec.mean_mps),
        ),
        Some(class) => {
            let t = Turbulence::generate(
                spec.mean_mps,
                class,
                spec.seed,
                duration_s,
                p.hub_height_m,
                p.radius_m,
            );
            let d = format!(
                "IEC 61400-1 NTM class {class:?} (Kaimal), mean {} m/s, sigma1 {:.3} m/s, seed {}",
                spec.mean_mps, t.sigma_target_mps, spec.seed
            );
            (Wind::Turbulent(Box::new(t)), d)
        }
    })
}

/// Calls per output row for an output interval `dt_out_s` (`None`: every call): a whole
/// multiple of the controller interval [`SIM_DT_S`], or an error.
pub fn every_for(dt_out_s: Option<f64>) -> Result<usize, String> {
    let Some(dt) = dt_out_s else { return Ok(1) };
    let k = (dt / SIM_DT_S).round();
    if !(dt.is_finite() && k >= 1.0 && (k * SIM_DT_S - dt).abs() <= 1e-9 * dt.max(1.0)) {
        return Err(format!(
            "dt-out = {dt} s: must be a whole multiple of the controller interval {SIM_DT_S} s"
        ));
    }
    Ok(k as usize)
}

/// One `simulate` job as the command line and the Python package run it.
pub struct SimJob<'a> {
    pub resolved: Resolved,
    pub config_file: &'a Path,
    pub wind: &'a Wind,
    pub wind_desc: &'a str,
    pub duration_s: f64,
    /// Calls per output row ([`every_for`]).
    pub every: usize,
    /// Folder for `simulate.out`/`.outb` and the DLL log; `None`: no files (the DLL log is
    /// switched off).
    pub out_dir: Option<&'a Path>,
    pub format: OutFormat,
    /// The floating OC3-Hywind structure and its description for the file header (`None`:
    /// the rigid one-DOF rotor).
    pub floating: Option<(&'a FloatingSpec, &'a str)>,
}

/// The result of [`run_job`]: the simulation and the file written.
pub struct JobResult {
    pub sim: SimResult,
    /// `DIR/simulate.out` or `.outb` (None without a folder).
    pub out_path: Option<std::path::PathBuf>,
}

/// Run a job: the closed loop ([`simulate_sampled`]), then (with a folder) its rows written
/// as `simulate.out` or `simulate.outb` ([`OutWriter`]). The DLL log follows the config's
/// `log` section.
pub fn run_job(
    mut job: SimJob,
    progress: &mut dyn FnMut(f64),
) -> Result<JobResult, Box<dyn std::error::Error + Send + Sync>> {
    let outname = match job.out_dir {
        Some(d) => {
            std::fs::create_dir_all(d)
                .map_err(|e| format!("{}: cannot create: {e}", d.display()))?;
            d.join("simulate")
                .to_str()
                .ok_or("output directory is not valid UTF-8")?
                .to_string()
        }
        None => {
            job.resolved.log.enabled = false;
            String::new()
        }
    };
    let sim = simulate_sampled(
        job.resolved,
        &SimSpec {
            wind: job.wind,
            duration_s: job.duration_s,
            outname: &outname,
            config_file: job.config_file,
            floating: job.floating.map(|f| f.0),
        },
        job.every,
        progress,
    )?;
    let out_path = match job.out_dir {
        None => None,
        Some(d) => {
            let out = d.join(format!("simulate.{}", job.format.extension()));
            let provenance = match job.floating {
                None => [
                    format!("Predictions were generated by hydropitch {} simulate (built-in NREL 5-MW rotor, one rotational DOF)", crate::VERSION),
                    format!("config: {}; wind: {}", job.config_file.display(), job.wind_desc),
                ],
                Some((_, d)) => [
                    format!("Predictions were generated by hydropitch {} simulate (built-in OC3-Hywind floating turbine)", crate::VERSION),
                    format!("config: {}; wind: {}; waves: {d}", job.config_file.display(), job.wind_desc),
                ],
            };
            let mut w = OutWriter::create_as(
                &out,
                sim.rows.first(),
                [&provenance[0], &provenance[1]],
                SIM_DESCRIPTION,
                false,
                job.format,
            )?;
            for r in &sim.rows {
                w.write(r)?;
            }
            w.finish()?;
            Some(out)
        }
    };
    Ok(JobResult { sim, out_path })
}

/// The description line of `simulate`'s file.
pub const SIM_DESCRIPTION: &str = "Closed loop around the hydropitch DLL session; per-blade actuator channels: Fault<b> bitmask 1 VEF, 2 VSL, 4 VWV, 8 VCS; EIEBP<b> e_IEBP so far.";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn call_times_print_on_the_call_grid() {
        // 8003 calls of 0.0125 s accumulate to 100.03750000000001 in f64.
        assert_eq!(call_time(100.03750000000001, SIM_DT_S), "100.0375");
        assert_eq!(call_time(8003.0 * SIM_DT_S, SIM_DT_S), "100.0375");
        assert_eq!(call_time(100.0, SIM_DT_S), "100.0000");
        assert_eq!(call_time(0.30000000000000004, 0.1), "0.3");
        assert_eq!(call_time(2.0, 1.0), "2");
    }
}
