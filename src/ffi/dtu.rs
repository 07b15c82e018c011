//! DTU-style entry points for HAWC2 (`type2_dll`) and QBlade: `init_regulation` and
//! `update_regulation`, arrays of doubles in and out, over the same [`Session`] as `DISCON`.
//!
//! Layout (1-based, as HAWC2's htc file counts; C index = n − 1), documented in
//! `docs/reference/abi.md` and checked by `tests/dtu.rs`:
//!
//! `init_regulation(array1, array2)`, called once:
//! - `array1[1]` (in): turbine number k ≥ 1 (an integer). The turbine is named `dtu-<k>`
//!   (its log: `dtu-<k>.hydropitch.out`); several turbines in one process use distinct k.
//! - The parameter file is named by the environment variable `HYDROPITCH_CONFIG_<k>`, else
//!   `HYDROPITCH_CONFIG`, else built-in defaults (an array of doubles cannot carry a name).
//! - `array2[1]` (out): 0 ok, −1 error (the message goes to stderr).
//!
//! `update_regulation(array1, array2)`, every step:
//! - `array1[1]` time (s), `[2]` generator speed (rad/s, high-speed shaft), `[3..=5]` measured
//!   pitch of blades 1–3 (rad), `[6..=8]` M_A of blades 1–3 (N·m), used when the parameter file
//!   says `"aero_moment": {"source": "records", ...}` (the record numbers are then ignored).
//! - `array2[1]` generator torque demand (N·m, HSS), `[2..=4]` pitch demands of blades 1–3
//!   (rad), `[5]` status: 0 ok, 1 warning, −1 error (message on stderr; on an error the other
//!   outputs are the last good ones, and never a non-finite value).
//!
//! State is per loaded library: `update_regulation` drives the turbine most recently
//! initialised. For several turbines in one process load one copy of the library file each.
//!
//! The first `update_regulation` call initialises the turbine (as DISCON's status 0 does) with
//! its time and measurements. Time is f64 here, so no float32 reconstruction is needed. A call
//! whose time does not advance (HAWC2 may call twice at one time) returns the previous outputs
//! and changes no state.
#![allow(unsafe_code)]

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Mutex;

use std::sync::LazyLock;

use crate::config::{AeroMoment, Config, Resolved};
use crate::swap::CallInputs;
use crate::turbine::session::Session;

/// Entries of `update_regulation`'s array1 that are read.
pub const UPDATE_IN_LEN: usize = 8;
/// Entries of `update_regulation`'s array2 that are written.
pub const UPDATE_OUT_LEN: usize = 5;

struct Turbine {
    config: Option<(Resolved, PathBuf)>,
    session: Option<Session>,
    last_out: [f64; 4],
}

static TURBINES: LazyLock<Mutex<HashMap<u32, Turbine>>> =
    LazyLock::new(|| Mutex::new(HashMap::new()));

/// The turbine used by `update_regulation` (the last one initialised).
static CURRENT: LazyLock<Mutex<Option<u32>>> = LazyLock::new(|| Mutex::new(None));

fn name(k: u32) -> Vec<u8> {
    format!("dtu-{k}").into_bytes()
}

/// Why `init_regulation` failed (printed as the message, prefixed `hydropitch: `).
#[derive(Debug)]
enum InitError {
    /// array1[1] is not a turbine number.
    TurbineNumber(f64),
    /// The parameter file does not load or resolve.
    Config(crate::config::LoadError),
}

impl std::fmt::Display for InitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InitError::TurbineNumber(k) => write!(
                f,
                "hydropitch: init_regulation array1[1] (turbine number) = {k:?}: must be an integer >= 1"
            ),
            InitError::Config(e) => write!(f, "hydropitch: {e}"),
        }
    }
}

impl std::error::Error for InitError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            InitError::Config(e) => Some(e),
            InitError::TurbineNumber(_) => None,
        }
    }
}

fn init(k_raw: f64) -> Result<(), InitError> {
    if !((1.0..=1.0e6).contains(&k_raw) && k_raw.fract() == 0.0) {
        return Err(InitError::TurbineNumber(k_raw));
    }
    let k = k_raw as u32;
    let var = std::env::var_os(format!("HYDROPITCH_CONFIG_{k}"))
        .or_else(|| std::env::var_os("HYDROPITCH_CONFIG"))
        .unwrap_or_default();
    #[cfg(unix)]
    let bytes = {
        use std::os::unix::ffi::OsStrExt;
        var.as_bytes().to_vec()
    };
    #[cfg(not(unix))]
    let bytes = var.to_string_lossy().into_owned().into_bytes();
    let (cfg, path) = Config::load_bytes(&bytes).map_err(InitError::Config)?;
    let resolved = cfg.resolve(&path).map_err(InitError::Config)?;
    let mut map = TURBINES.lock().unwrap_or_else(|e| e.into_inner());
    map.insert(
        k,
        Turbine {
            config: Some((resolved, path)),
            session: None,
            last_out: [0.0; 4],
        },
    );
    *CURRENT.lock().unwrap_or_else(|e| e.into_inner()) = Some(k);
    Ok(())
}

/// One `update_regulation` call on f64 inputs; returns the outputs and status.
fn update(input: &[f64; UPDATE_IN_LEN]) -> ([f64; 4], f64, Option<String>) {
    let Some(k) = *CURRENT.lock().unwrap_or_else(|e| e.into_inner()) else {
        return (
            [0.0; 4],
            -1.0,
            Some("hydropitch: update_regulation before init_regulation".into()),
        );
    };
    let mut map = TURBINES.lock().unwrap_or_else(|e| e.into_inner());
    let Some(t) = map.get_mut(&k) else {
        return (
            [0.0; 4],
            -1.0,
            Some("hydropitch: turbine not initialised".into()),
        );
    };
    let bad = |i: usize, what: &str| {
        format!(
            "hydropitch: turbine 'dtu-{k}': update_regulation array1[{i}] ({what}) = {:?}: not a finite number",
            input[i - 1]
        )
    };
    for (i, what) in [
        (1, "time"),
        (2, "generator speed"),
        (3, "pitch 1"),
        (4, "pitch 2"),
        (5, "pitch 3"),
    ] {
        if !input[i - 1].is_finite() {
            return (t.last_out, -1.0, Some(bad(i, what)));
        }
    }
    let time_s = input[0];
    let inp = |dt_s: f64| CallInputs {
        status: 1,
        time_s,
        dt_s,
        gen_speed_radps: input[1],
        pitch_rad: [input[2], input[3], input[4]],
    };
    let m_a = |r: &Resolved| -> Result<[f64; 3], String> {
        Ok(match r.aero_moment {
            AeroMoment::Zero => [0.0; 3],
            AeroMoment::Constant(m) => [m; 3],
            AeroMoment::Records(_, scale) => {
                let mut m = [0.0; 3];
                for b in 0..3 {
                    let v = scale * input[5 + b];
                    if !v.is_finite() || v.abs() > crate::config::MAX_AERO_MOMENT_NM {
                        return Err(format!(
                            "hydropitch: turbine 'dtu-{k}': update_regulation array1[{}] (M_A blade {}) = {:?}: must be finite with |M_A| <= 1e8 N·m",
                            6 + b,
                            b + 1,
                            input[5 + b]
                        ));
                    }
                    m[b] = v;
                }
                m
            }
        })
    };
    let pack = |o: &crate::swap::CallOutputs| {
        [
            o.gen_torque_nm,
            o.pitch_rad[0],
            o.pitch_rad[1],
            o.pitch_rad[2],
        ]
    };
    match &mut t.session {
        None => {
            let Some((resolved, path)) = t.config.take() else {
                return (
                    t.last_out,
                    -1.0,
                    Some(format!(
                        "hydropitch: turbine 'dtu-{k}' failed to start; call init_regulation again"
                    )),
                );
            };
            let m = match m_a(&resolved) {
                Ok(m) => m,
                Err(e) => {
                    t.config = Some((resolved, path));
                    return (t.last_out, -1.0, Some(e));
                }
            };
            let mut i0 = inp(1.0);
            i0.status = 0;
            // Checks as for DISCON's records (ranges of speed and pitch).
            if let Some(e) = range_error(&i0) {
                t.config = Some((resolved, path));
                return (
                    t.last_out,
                    -1.0,
                    Some(format!("hydropitch: turbine 'dtu-{k}': {e}")),
                );
            }
            match Session::start_with(resolved.clone(), &name(k), &path, &i0, m) {
                Ok((s, ok)) => {
                    t.last_out = pack(&ok.outputs);
                    t.session = Some(s);
                    (t.last_out, 0.0, None)
                }
                Err(e) => {
                    t.config = Some((resolved, path));
                    (
                        t.last_out,
                        -1.0,
                        Some(format!("hydropitch: turbine 'dtu-{k}': {e}")),
                    )
                }
            }
        }
        Some(s) => {
            if time_s <= s.last_time_s {
                // HAWC2 may call again at the same time: no state advances.
                return (t.last_out, 0.0, None);
            }
            let i1 = inp(time_s - s.last_time_s);
            if let Some(e) = range_error(&i1) {
                return (
                    t.last_out,
                    -1.0,
                    Some(format!("hydropitch: turbine 'dtu-{k}': {e}")),
                );
            }
            let m = match m_a(&s.resolved) {
                Ok(m) => m,
                Err(e) => return (t.last_out, -1.0, Some(e)),
            };
            match s.step_with(&i1, m) {
                Ok(ok) => {
                    t.last_out = pack(&ok.outputs);
                    match ok.warning {
                        Some(w) => (t.last_out, 1.0, Some(w)),
                        None => (t.last_out, 0.0, None),
                    }
                }
                Err(e) => (
                    t.last_out,
                    -1.0,
                    Some(format!("hydropitch: turbine 'dtu-{k}': {e}")),
                ),
            }
        }
    }
}

/// The range checks DISCON applies to its records, on f64 inputs.
fn range_error(i: &CallInputs) -> Option<String> {
    if i.time_s.abs() > crate::swap::clock::MAX_TIME_S {
        return Some(format!("array1[1] (time) = {:?}: beyond ±1e9 s", i.time_s));
    }
    if i.gen_speed_radps.abs() > crate::swap::MAX_GEN_SPEED_RADPS {
        return Some(format!(
            "array1[2] (generator speed) = {:?}: outside ±10 000 rad/s (rpm sent instead of rad/s?)",
            i.gen_speed_radps
        ));
    }
    for (b, p) in i.pitch_rad.iter().enumerate() {
        if p.abs() > 2.0 * std::f64::consts::PI {
            return Some(format!(
                "array1[{}] (pitch {}) = {p:?}: outside ±2π rad (degrees sent instead of radians?)",
                b + 3,
                b + 1
            ));
        }
    }
    None
}

/// DTU-style initialisation (HAWC2 `type2_dll`, QBlade). `array1[0]`: turbine number k ≥ 1;
/// `array2[0]` out: 0 ok, −1 error (message on stderr). The parameter file is named by the
/// environment variable `HYDROPITCH_CONFIG_<k>` or `HYDROPITCH_CONFIG` (else built-in
/// defaults). See `docs/reference/abi.md`.
///
/// # Safety
/// `array1` points to at least 1 readable double and `array2` to at least 1 writable one (or
/// either is null: then nothing happens). No pointer is kept.
#[no_mangle]
pub unsafe extern "C" fn init_regulation(array1: *const f64, array2: *mut f64) {
    if array1.is_null() || array2.is_null() {
        return;
    }
    // SAFETY: non-null, at least one element each (documented contract).
    let k = unsafe { *array1 };
    let r = super::guard::catch(b"dtu", || init(k));
    let code = match r {
        Ok(Ok(())) => 0.0,
        Ok(Err(m)) => {
            eprintln!("{m}");
            -1.0
        }
        Err(panicked) => {
            eprintln!("{panicked}");
            -1.0
        }
    };
    // SAFETY: as above.
    unsafe { *array2 = code };
}

/// DTU-style step. `array1` (in, 8 doubles): time (s), generator speed (rad/s), pitch of
/// blades 1–3 (rad), M_A of blades 1–3 (N·m). `array2` (out, 5 doubles): generator torque
/// demand (N·m), pitch demands of blades 1–3 (rad), status (0 ok, 1 warning, −1 error; message
/// on stderr). A call whose time does not advance returns the previous outputs and advances no
/// state. See `docs/reference/abi.md`.
///
/// # Safety
/// `array1` points to at least 8 readable doubles and `array2` to at least 5 writable ones (or
/// either is null: then nothing happens). No pointer is kept.
#[no_mangle]
pub unsafe extern "C" fn update_regulation(array1: *const f64, array2: *mut f64) {
    if array1.is_null() || array2.is_null() {
        return;
    }
    let mut input = [0.0f64; UPDATE_IN_LEN];
    // SAFETY: the host's array1 holds UPDATE_IN_LEN doubles (documented contract).
    unsafe { std::ptr::copy_nonoverlapping(array1, input.as_mut_ptr(), UPDATE_IN_LEN) };
    let r = super::guard::catch(b"dtu", || update(&input));
    let (out, mut code, mut msg) = match r {
        Ok(v) => v,
        Err(m) => {
            // The turbine's state may be half-updated: drop it (init_regulation restarts it).
            if let Some(k) = *CURRENT.lock().unwrap_or_else(|e| e.into_inner()) {
                TURBINES
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .remove(&k);
            }
            ([f64::NAN; 4], -1.0, Some(m.to_string()))
        }
    };
    let finite = out.iter().all(|v| v.is_finite());
    if !finite && code >= 0.0 {
        code = -1.0;
        msg = Some("hydropitch: internal error: a non-finite demand was not sent".into());
    }
    if let Some(m) = msg {
        eprintln!("{m}");
    }
    if finite {
        // SAFETY: the host's array2 holds UPDATE_OUT_LEN doubles (documented contract).
        unsafe { std::ptr::copy_nonoverlapping(out.as_ptr(), array2, 4) };
    }
    // SAFETY: as above; the status is element 5.
    unsafe { *array2.add(4) = code };
}
