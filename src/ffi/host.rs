//! The one in-process host: owns the buffers a simulator would own (an avrSWAP array kept
//! across calls, the file and turbine names, a message buffer) and calls the exported
//! [`DISCON`](super::DISCON) through its C signature. The harness replays through this, so
//! it runs exactly the code a simulator runs; the integration tests drive the C boundary
//! through the same type (`tests/common` wraps it thinly), setting odd records and buffer
//! sizes through its public buffers.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};

use super::{FALLBACK_MSG_LEN, FALLBACK_STR_LEN};
use crate::swap::{announced_array_len, MIN_SWAP_LEN};

/// Size of the avrSWAP array, as OpenFAST allocates it.
pub const SWAP_LEN: usize = 3300;

/// Size of the message buffer the host owns (and announces in record 49 as OpenFAST does).
pub const MSG_LEN: usize = 8197;

/// What [`Host::raw_call`] puts in aviFAIL before the call, so a call that does not write it
/// shows (DISCON writes it on every call with a non-null aviFAIL).
pub const FAIL_UNWRITTEN: c_int = 12345;

/// Which records the host fills before the first call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Records {
    /// Records 28, 49–51, 61 and 129, as OpenFAST fills them.
    OpenFast,
    /// Only record 61 (number of blades), as SIMA's wrapper: string sizes and the array
    /// length are left 0, so the DLL uses its documented fallbacks.
    Sima,
}

/// One turbine as a host drives it. The buffers are public so that tests can give the DLL
/// odd sizes; [`Host::raw_call`] checks before every call that what the records announce
/// fits the buffers actually owned, so no safe use lets DISCON touch memory it does not own.
pub struct Host {
    /// avrSWAP; record n is `swap[n - 1]`.
    pub swap: Vec<f32>,
    /// accINFILE (always NUL-terminated).
    pub infile: CString,
    /// avcOUTNAME bytes (normally with a trailing NUL).
    pub outname: Vec<u8>,
    /// avcMSG.
    pub msg: Vec<c_char>,
}

/// A host that cannot pass its strings to `DISCON` (C strings end at the first NUL).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HostError {
    NulInConfigPath,
    NulInTurbineName,
}

impl std::fmt::Display for HostError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            HostError::NulInConfigPath => "config path contains a NUL byte",
            HostError::NulInTurbineName => "turbine name contains a NUL byte",
        })
    }
}

impl std::error::Error for HostError {}

impl Host {
    /// A host that fills records 28, 49–51, 61 and 129 as OpenFAST does.
    pub fn new(config: &str, outname: &str) -> Result<Host, HostError> {
        Host::with_records(config, outname, Records::OpenFast)
    }

    /// A host that fills the records of `records` before the first call.
    pub fn with_records(config: &str, outname: &str, records: Records) -> Result<Host, HostError> {
        let infile = CString::new(config).map_err(|_| HostError::NulInConfigPath)?;
        let outname = CString::new(outname)
            .map_err(|_| HostError::NulInTurbineName)?
            .into_bytes_with_nul();
        let mut h = Host {
            swap: vec![0.0; SWAP_LEN],
            infile,
            outname,
            msg: vec![0; MSG_LEN],
        };
        h.set(61, 3.0);
        if records == Records::OpenFast {
            h.set(28, 1.0);
            h.set(49, h.msg.len() as f32);
            h.set(50, (config.len() + 1) as f32);
            h.set(51, h.outname.len() as f32);
            h.set(129, SWAP_LEN as f32);
        }
        Ok(h)
    }

    /// Record `n` (1-based).
    pub fn get(&self, n: usize) -> f32 {
        self.swap[n - 1]
    }

    /// Set record `n` (1-based).
    pub fn set(&mut self, n: usize, v: f32) {
        self.swap[n - 1] = v;
    }

    /// Set the status, time, DT, generator speed (records 20 and 21, the rotor speed at the
    /// 5-MW gearbox ratio 97) and the three measured pitch angles (records 4, 33, 34).
    pub fn set_inputs(
        &mut self,
        status: i32,
        time_s: f32,
        dt_s: f32,
        gen_speed_radps: f32,
        pitch_rad: [f32; 3],
    ) {
        self.set(1, status as f32);
        self.set(2, time_s);
        self.set(3, dt_s);
        self.set(4, pitch_rad[0]);
        self.set(33, pitch_rad[1]);
        self.set(34, pitch_rad[2]);
        self.set(20, gen_speed_radps);
        self.set(21, gen_speed_radps / 97.0);
    }

    /// The pitch demands, records 42–44 (rad).
    pub fn pitch_demands_rad(&self) -> [f32; 3] {
        [self.get(42), self.get(43), self.get(44)]
    }

    /// Why the buffers do not hold what the records announce (`None`: they do). DISCON reads
    /// records 1–129 always, then up to record 129 (or, unset, the records the configuration
    /// names: a host without record 129 asserts its array holds them, as the ABI says; this
    /// host asks for at least [`SWAP_LEN`]); it writes up to record 49 bytes of message (unset:
    /// [`FALLBACK_MSG_LEN`]) and reads the names up to records 50/51 or their NUL.
    pub fn buffer_mismatch(&self) -> Option<String> {
        let n = self.swap.len();
        let need = announced_array_len(self.swap.get(128).copied().unwrap_or(0.0))
            .unwrap_or(SWAP_LEN)
            .max(MIN_SWAP_LEN);
        if n < need {
            return Some(format!("avrSWAP holds {n} records, the call needs {need}"));
        }
        let msg = self.get(49);
        let msg_need = if msg == 0.0 {
            0
        } else {
            super::strings::announced_len(msg).unwrap_or(FALLBACK_MSG_LEN)
        };
        if self.msg.len() < msg_need {
            return Some(format!(
                "avcMSG holds {} bytes, record 49 lets DISCON write {msg_need}",
                self.msg.len()
            ));
        }
        let name_need = super::strings::announced_len(self.get(51)).unwrap_or(FALLBACK_STR_LEN);
        if !self.outname.contains(&0) && self.outname.len() < name_need {
            return Some(format!(
                "avcOUTNAME holds {} bytes without a NUL, record 51 lets DISCON read {name_need}",
                self.outname.len()
            ));
        }
        None
    }

    /// Call DISCON with aviFAIL preset to [`FAIL_UNWRITTEN`]; returns aviFAIL as DISCON left it.
    ///
    /// # Panics
    /// When the buffers do not hold what the records announce ([`Host::buffer_mismatch`]):
    /// that is a mistake of the caller, never sent to DISCON.
    pub fn raw_call(&mut self) -> c_int {
        if let Some(why) = self.buffer_mismatch() {
            panic!("in-process host: {why}");
        }
        let mut fail: c_int = FAIL_UNWRITTEN;
        self.msg[0] = 0;
        // SAFETY: every buffer is owned here and holds what records 49–51 and 129 announce
        // (checked just above; infile is a CString, so NUL-terminated); DISCON keeps no
        // pointer after it returns.
        unsafe {
            super::DISCON(
                self.swap.as_mut_ptr(),
                &mut fail,
                self.infile.as_ptr(),
                self.outname.as_mut_ptr().cast(),
                self.msg.as_mut_ptr(),
            );
        }
        fail
    }

    /// The message DISCON left (up to its NUL).
    pub fn message(&self) -> String {
        let end = self.msg.iter().position(|&c| c == 0);
        match end {
            // SAFETY: a NUL lies inside the buffer at `end`.
            Some(_) => unsafe { CStr::from_ptr(self.msg.as_ptr()) }
                .to_string_lossy()
                .into_owned(),
            None => String::from_utf8_lossy(&self.msg.iter().map(|&c| c as u8).collect::<Vec<_>>())
                .into_owned(),
        }
    }

    /// Call DISCON; returns aviFAIL and the message.
    pub fn call(&mut self) -> (i32, String) {
        let fail = self.raw_call();
        (fail, self.message())
    }
}
