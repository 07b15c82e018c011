//! The C boundary: `DISCON` itself, and the only module that touches raw pointers.
//!
//! Owns the Bladed calling contract: pointer checks, string lengths (records 49–51, with safe
//! fallbacks when a host leaves them unset), the panic boundary (`guard`) and the instance
//! registry (`registry`) that maps each `avcOUTNAME` to its own [`Session`](crate::turbine::session::Session). Everything
//! else in the crate is safe Rust and never sees a pointer.
//!
//! The contract in plain words (also in `docs/reference/abi.md`):
//! - `aviFAIL` null: the call returns at once and does nothing (there is nowhere to report).
//! - `avrSWAP` null: `aviFAIL = -1` and a message, if `avcMSG` is usable.
//! - `avcMSG` null or record 49 = 0: nothing is written there (errors and warnings go to
//!   stderr instead). Otherwise at most record 49 bytes (256 when record 49 is negative or
//!   absurd) are written, always NUL-terminated.
//! - `avrSWAP` holds at least 129 records; with record 129 set, nothing at or past its length
//!   is read or written.
//! - `accINFILE` is read up to record 50 bytes or its NUL, whichever comes first (up to 4096
//!   bytes to the NUL when record 50 is unset); null or empty means built-in defaults.
//! - `avcOUTNAME` likewise with record 51; it names the turbine instance and its log.
//! - A panic never crosses into the host: it is caught, reported as `aviFAIL = -1`, and only
//!   that turbine's instance is stopped (a later status-0 call restarts it).
#![allow(unsafe_code)]

pub mod dtu;
pub(crate) mod guard;
pub mod host;
pub(crate) mod registry;
pub(crate) mod strings;

use std::os::raw::{c_char, c_int};

use crate::swap::{rec, Swap, MIN_SWAP_LEN};

/// Message buffer size assumed when record 49 is unset (SIMA's wrapper does not fill it).
pub const FALLBACK_MSG_LEN: usize = 256;
/// Longest string read when records 50/51 are unset.
pub const FALLBACK_STR_LEN: usize = 4096;
/// Largest size believed from records 49–51 (anything larger is taken as unset).
pub const MAX_STR_LEN: usize = 1 << 20;

/// The Bladed-style controller entry point.
///
/// `avrSWAP`: the host's float32 swap array (record n is `avrSWAP[n-1]`), at least 129 records
/// long (plus any records named under `aero_moment.records`); nothing at or past the length in
/// record 129 is touched when it is set. `aviFAIL`: out, 0 ok, 1 warning
/// (message in `avcMSG`), -1 error. `accINFILE`: path of the JSON parameter file, empty for
/// built-in defaults. `avcOUTNAME`: the turbine's output root name, unique per turbine.
/// `avcMSG`: out, message buffer of record-49 bytes.
///
/// # Safety
/// Non-null pointers must point to buffers of the sizes the host announces in records 49–51
/// (or NUL-terminated strings when those are unset) and to an avrSWAP array of at least the
/// length above, valid for the duration of the call. The library keeps no pointer after it
/// returns.
#[no_mangle]
#[allow(non_snake_case)]
pub unsafe extern "C" fn DISCON(
    avrSWAP: *mut f32,
    aviFAIL: *mut c_int,
    accINFILE: *const c_char,
    avcOUTNAME: *mut c_char,
    avcMSG: *mut c_char,
) {
    if aviFAIL.is_null() {
        return;
    }
    // SAFETY: checked non-null above; the host owns a writable int for the call.
    unsafe { *aviFAIL = 0 };
    let mut msg = strings::MsgBuf::new(avcMSG, FALLBACK_MSG_LEN);
    if avrSWAP.is_null() {
        msg.write("hydropitch: avrSWAP is a null pointer");
        // SAFETY: as above.
        unsafe { *aviFAIL = -1 };
        return;
    }
    // Records 1–129 first, to learn the status, the string sizes and the array length.
    // SAFETY: the host guarantees at least MIN_SWAP_LEN records (documented contract).
    let head = unsafe { std::slice::from_raw_parts_mut(avrSWAP, MIN_SWAP_LEN) };
    let (lens, array_len, stepping) = {
        let s = Swap::new(head);
        (
            [
                s.get(rec::MSG_LEN),
                s.get(rec::INFILE_LEN),
                s.get(rec::OUTNAME_LEN),
            ],
            crate::swap::announced_array_len(s.get(rec::ARRAY_LEN)),
            matches!(s.status(), Ok(1)),
        )
    };
    if lens[0] == 0.0 {
        // Record 49 = 0: the host says avcMSG has no room at all.
        msg = strings::MsgBuf::new(avcMSG, 0);
    } else if let Some(n) = strings::announced_len(lens[0]) {
        msg = strings::MsgBuf::new(avcMSG, n);
    }
    // The parameter file is read at status 0 (and named for checkpoints), not by a step: a
    // step does not scan the host's path on every call.
    let infile: &[u8] = if stepping {
        &[]
    } else {
        // SAFETY: null is handled inside; otherwise a host string of the announced size.
        unsafe { strings::read_c_str(accINFILE, strings::announced_len(lens[1])) }
    };
    // SAFETY: as above.
    let outname =
        unsafe { strings::read_c_str(avcOUTNAME.cast_const(), strings::announced_len(lens[2])) };
    // Names are compared and opened as the host's bytes (not decoded), less Fortran padding.
    let name = outname.trim_ascii_end();
    let file = infile.trim_ascii();

    let fail = guard::catch(name, || {
        registry::call(name, file, &mut |needed| {
            // With record 129 set, the view is exactly the host's array: a record named in
            // the configuration past its end reads as "beyond the array" (an error), never as
            // memory. Unset: `needed` is the highest record the configuration names, and the
            // user who names it asserts the host's array holds it (documented).
            let len = array_len.unwrap_or(needed.max(MIN_SWAP_LEN));
            // SAFETY: the host's array holds `len` records, by record 129 or as just said.
            Swap::new(unsafe { std::slice::from_raw_parts_mut(avrSWAP, len) })
        })
    });
    let (code, text) = match fail {
        Ok(reply) => (reply.code, reply.message),
        Err(panicked) => (-1, Some(panicked.to_string())),
    };
    match text {
        Some(t) => {
            if code != 0 && !msg.has_room() {
                // Nowhere in the host to put it (avcMSG null or record 49 = 0): say it on
                // stderr rather than lose it.
                eprintln!("{t}");
            }
            msg.write(&t)
        }
        None => msg.write(""),
    }
    // SAFETY: as above.
    unsafe { *aviFAIL = code };
}

/// The library version as a static NUL-terminated string, for hosts and adapters that want
/// to log which build they loaded.
#[no_mangle]
pub extern "C" fn hydropitch_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

#[cfg(test)]
mod tests;
