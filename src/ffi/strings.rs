//! C strings at the boundary: reading `accINFILE` / `avcOUTNAME` up to an announced length or
//! their NUL, and writing `avcMSG` truncated to its buffer and always NUL-terminated.
#![allow(unsafe_code)]

use std::os::raw::c_char;

use super::{FALLBACK_STR_LEN, MAX_STR_LEN};

/// A size announced in a float record (49–51), if it is a sane positive integer.
pub fn announced_len(v: f32) -> Option<usize> {
    if v.is_finite() && v >= 1.0 && (v as f64) <= MAX_STR_LEN as f64 {
        // v.round() for 1 ≤ v ≤ 2^20: v + 0.5 is exact in f64 and truncation is the floor
        // (without libm's roundf, a call on every DISCON call for three records).
        Some((f64::from(v) + 0.5) as usize)
    } else {
        None
    }
}

/// Read a host string: at most `len` bytes (or [`FALLBACK_STR_LEN`] when unset), stopping at
/// the first NUL. A null pointer reads as empty.
///
/// # Safety
/// `p` is null or points to at least `len` readable bytes, or (when `len` is `None`) to a
/// NUL-terminated string or at least `FALLBACK_STR_LEN` readable bytes.
pub unsafe fn read_c_str<'a>(p: *const c_char, len: Option<usize>) -> &'a [u8] {
    if p.is_null() {
        return &[];
    }
    let max = len.unwrap_or(FALLBACK_STR_LEN);
    let mut n = 0;
    // SAFETY: reads stay below `max`, which the caller guarantees readable, and stop at NUL.
    while n < max && unsafe { *p.add(n) } != 0 {
        n += 1;
    }
    // SAFETY: the first n bytes were just read.
    unsafe { std::slice::from_raw_parts(p.cast::<u8>(), n) }
}

/// The host's message buffer.
pub struct MsgBuf {
    p: *mut c_char,
    cap: usize,
}

impl MsgBuf {
    pub fn new(p: *mut c_char, cap: usize) -> Self {
        MsgBuf { p, cap }
    }

    /// Whether anything can be written at all.
    pub fn has_room(&self) -> bool {
        !self.p.is_null() && self.cap > 0
    }

    /// Write `s` truncated to `cap − 1` bytes (at a UTF-8 character boundary) and a NUL.
    pub fn write(&mut self, s: &str) {
        if self.p.is_null() || self.cap == 0 {
            return;
        }
        let mut n = s.len().min(self.cap - 1);
        while n > 0 && !s.is_char_boundary(n) {
            n -= 1;
        }
        // SAFETY: the buffer holds `cap` bytes (host contract, record 49 or the documented
        // fallback); n + 1 <= cap.
        unsafe {
            std::ptr::copy_nonoverlapping(s.as_ptr(), self.p.cast::<u8>(), n);
            *self.p.add(n) = 0;
        }
    }
}
