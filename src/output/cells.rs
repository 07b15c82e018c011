//! The log's row cache: rows formatted straight into one buffer ([`RowBuf`], [`Cells`]),
//! and the cells kept from the previous row ([`Kept`], [`CellRun`]) so that a value that did
//! not change is copied, not formatted again. The digits come from [`super::numfmt`]; this
//! module owns only where they go. No allocation unless the buffer grows.

use std::io::Write;

use super::numfmt::*;

/// A row (or many) being formatted, each cell written straight into the buffer. A row is
/// written by [`RowBuf::row`] through [`Cells`] into room reserved for it once: each cell gets
/// a fixed 40-byte window at its position (the capacity is checked once per row, per cell
/// only that the window lies in the room; no copy of a stack chunk). The bytes are those of the `push_*` functions (the standard library's); the
/// `*_read` forms also return the value that `str::parse` reads back from the cell, computed
/// from the printed digits.
///
/// The buffer is kept initialised up to its size (zeros at first, old bytes later), so the
/// room is always there; it grows (allocates) only when full.
#[derive(Clone, Debug, Default)]
pub struct RowBuf {
    bytes: Vec<u8>,
    len: usize,
    /// A `*_read` cell read back as a non-finite value since [`RowBuf::take_nonfinite`].
    nonfinite: bool,
}

/// One row's cells being written into the room [`RowBuf::row`] reserved for them. Each cell
/// needs a 40-byte window at its start (more only for the standard library's rare long
/// forms); a cell that does not fit marks the row short, and [`RowBuf::row`] writes the row
/// again with more room, so a row is never cut and nothing is written past the room.
///
/// Lives in registers while a row is written: the cells and the rare paths take and return
/// plain values, never the writer itself.
#[derive(Debug)]
pub struct Cells<'a> {
    /// The room not written yet.
    rest: &'a mut [u8],
    /// A cell did not fit: the row is written again with more room.
    short: bool,
    /// A `*_read` cell read back as a non-finite value.
    nonfinite: bool,
}

impl RowBuf {
    /// An empty buffer with room for `capacity` bytes.
    pub fn with_capacity(capacity: usize) -> RowBuf {
        RowBuf {
            bytes: vec![0; capacity.max(CHUNK)],
            len: 0,
            nonfinite: false,
        }
    }

    /// What it holds.
    #[inline]
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    #[inline]
    #[cfg(test)] // used by the formatter's tests only
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Empty it (the room stays).
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    #[cold]
    #[inline(never)]
    fn grow(&mut self, extra: usize) {
        let want = (self.len + extra).max(2 * self.bytes.len());
        self.bytes.resize(want, 0);
    }

    /// Append one row (or any run of cells): `cells` writes them through [`Cells`] into room
    /// for at least `room` bytes, reserved once (the buffer grows first if it has less).
    /// When a cell does not fit (a row longer than `room`, or the standard library's long
    /// form of a huge value), `cells` runs again with four times the room, so it must write
    /// the same cells each time (it may run more than once; what it returns the last time
    /// is returned). Only a run that fits is kept.
    #[inline(always)]
    pub fn row<T>(&mut self, room: usize, mut cells: impl FnMut(&mut Cells<'_>) -> T) -> T {
        // The first run in line and without a loop (whose invariants the compiler would
        // compute ahead of the cells and keep on the stack); the rare runs again out of line.
        let room = room.max(CHUNK);
        match self.try_row(room, &mut cells) {
            Some(t) => t,
            None => self.row_again(room.saturating_mul(4), cells),
        }
    }

    /// One run of `cells` into room for at least `room` bytes: what it returns, or None
    /// (nothing kept) when a cell did not fit.
    #[inline(always)]
    fn try_row<T>(
        &mut self,
        room: usize,
        cells: &mut impl FnMut(&mut Cells<'_>) -> T,
    ) -> Option<T> {
        if self.bytes.len() - self.len < room {
            self.grow(room);
        }
        let rest = &mut self.bytes[self.len..];
        let total = rest.len();
        let mut c = Cells {
            rest,
            short: false,
            nonfinite: false,
        };
        let t = cells(&mut c);
        if c.short {
            return None;
        }
        let (pos, nonfinite) = (total - c.rest.len(), c.nonfinite);
        self.len += pos;
        self.nonfinite |= nonfinite;
        Some(t)
    }

    /// [`RowBuf::row`] after a run that did not fit: again with `room`, four times more
    /// each time, until the cells fit.
    #[cold]
    #[inline(never)]
    fn row_again<T>(&mut self, mut room: usize, mut cells: impl FnMut(&mut Cells<'_>) -> T) -> T {
        loop {
            if let Some(t) = self.try_row(room, &mut cells) {
                return t;
            }
            room = room.saturating_mul(4);
        }
    }

    /// Append one byte.
    #[inline]
    #[cfg_attr(not(feature = "tools"), allow(dead_code))] // the harness's
    pub fn push(&mut self, b: u8) {
        self.row(CHUNK, |c| c.push(b))
    }

    /// Append bytes.
    pub fn extend_from_slice(&mut self, b: &[u8]) {
        if self.bytes.len() - self.len < b.len() {
            self.grow(b.len());
        }
        self.bytes[self.len..self.len + b.len()].copy_from_slice(b);
        self.len += b.len();
    }

    /// Whether a `*_read` cell since the last call read back as a non-finite value (which a
    /// reader rejects); clears it. The digits' values are always finite (below 2⁵³·10²²).
    #[cfg_attr(not(feature = "tools"), allow(dead_code))] // the harness's
    pub fn take_nonfinite(&mut self) -> bool {
        std::mem::take(&mut self.nonfinite)
    }

    /// A tab, then `v` as `format!("{v:.prec$e}")` would.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn tab_exp(&mut self, v: f64, prec: usize) {
        self.row(CHUNK, |c| c.tab_exp(v, prec))
    }

    /// [`RowBuf::tab_exp`], returning the value `str::parse` reads from the number written.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn tab_exp_read(&mut self, v: f64, prec: usize) -> f64 {
        self.row(CHUNK, |c| c.tab_exp_read(v, prec))
    }

    /// `v` as `format!("{v:.prec$}")` would.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn fixed(&mut self, v: f64, prec: usize) {
        self.row(CHUNK, |c| c.fixed(v, prec))
    }

    /// A tab, then `v` as `format!("{v:.prec$}")` would.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn tab_fixed(&mut self, v: f64, prec: usize) {
        self.row(CHUNK, |c| c.tab_fixed(v, prec))
    }

    /// [`RowBuf::fixed`], returning the value `str::parse` reads from the number written.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn fixed_read(&mut self, v: f64, prec: usize) -> f64 {
        self.row(CHUNK, |c| c.fixed_read(v, prec))
    }

    /// [`RowBuf::tab_fixed`], returning the value `str::parse` reads from the number written.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn tab_fixed_read(&mut self, v: f64, prec: usize) -> f64 {
        self.row(CHUNK, |c| c.tab_fixed_read(v, prec))
    }

    /// A tab, then `n` as `{}` prints it.
    #[cfg(test)] // used by the formatter's tests only
    #[inline(always)]
    pub fn tab_u64(&mut self, n: u64) {
        self.row(CHUNK, |c| c.tab_u64(n))
    }
}

/// A run of cells whose bytes are known before the row (at most one 40-byte window), written
/// by [`Cells::run`] as one copy: e.g. cells whose values are constants in the usual state.
/// Made by [`CellRun::of`] through the cells' own code, so its bytes are by construction the
/// ones those cells print.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellRun {
    bytes: [u8; CHUNK],
    len: u8,
}

impl CellRun {
    /// The bytes `cells` writes (through [`Cells`], as a row's cells are), when they fit one
    /// window of 40 bytes; None when longer.
    pub fn of(cells: impl FnMut(&mut Cells<'_>)) -> Option<CellRun> {
        let mut b = RowBuf::with_capacity(4 * CHUNK);
        b.row(CHUNK, cells);
        let s = b.as_bytes();
        let mut bytes = [0; CHUNK];
        bytes.get_mut(..s.len())?.copy_from_slice(s);
        Some(CellRun {
            bytes,
            len: s.len() as u8,
        })
    }

    /// Its bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }
}

/// Bytes a [`Kept`] holds at most: a `{:.8e}` cell after a tab with a sign and a two-digit
/// exponent ("\t-1.23456789e-10").
pub const KEPT_BYTES: usize = 16;

/// A cell's bytes kept from one row to the next ([`Cells::tab_exp_kept`]): the bits of the
/// value last written through it and that cell's bytes. A cell's bytes are a function of its
/// value's bits alone (−0 and +0 differ, as their bits do), so a value with the same bits
/// is written as a copy of them. Always a pair of bits and the bytes the cells print for them:
/// made from +0 by the cells' own code, replaced only by a value written on the common path
/// (a longer cell, or one the standard library writes, leaves the pair as it was).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kept {
    bits: u64,
    bytes: [u8; KEPT_BYTES],
    len: u8,
}

impl Kept {
    /// For `{:.prec$e}` after a tab (prec ≤ 10), holding +0.
    pub fn exp(prec: usize) -> Kept {
        assert!(prec <= 10, "a kept cell holds at most {KEPT_BYTES} bytes");
        let zero = CellRun::of(|l| l.tab_exp(0.0, prec)).expect("+0 fits a window");
        let b = zero.as_bytes();
        let mut bytes = [0; KEPT_BYTES];
        bytes[..b.len()].copy_from_slice(b);
        Kept {
            bits: 0,
            bytes,
            len: b.len() as u8,
        }
    }

    /// The bits of the value it holds and that value's bytes.
    pub fn held(&self) -> (u64, &[u8]) {
        (self.bits, &self.bytes[..usize::from(self.len)])
    }
}

/// The cells' common part: `$w`, the 40-byte window at the next cell, for `$put`, which
/// writes the cell there and gives its length (≤ 40), or None for `$rare` to write it into
/// the rest of the room, giving its length (None: it does not fit).
macro_rules! cell {
    ($c:expr, |$w:ident| $put:expr, |$room:ident| $rare:expr) => {{
        let c: &mut Cells = $c;
        let rest = std::mem::take(&mut c.rest);
        match rest.first_chunk_mut::<CHUNK>() {
            None => {
                c.rest = rest;
                c.short = true;
            }
            Some($w) => match $put {
                Some(n) => c.rest = &mut rest[n..],
                None => {
                    let $room = &mut *rest;
                    match $rare {
                        Some(n) => c.rest = &mut rest[n..],
                        None => {
                            c.rest = rest;
                            c.short = true;
                        }
                    }
                }
            },
        }
    }};
}

impl Cells<'_> {
    /// Append one byte.
    #[inline(always)]
    pub fn push(&mut self, b: u8) {
        cell!(
            self,
            |w| {
                w[0] = b;
                Some(1)
            },
            |_r| None
        );
    }

    /// Append `v` as `format!("{v:.prec$e}")` would, after a tab when `tab`; the two
    /// precisions the outputs use through their [`Scale`] tables. With `read`, returns the
    /// value `str::parse` reads from the bytes (NaN when not `read`).
    ///
    /// With `kept` (not with `read`): a value with the bits of the one it holds is written as
    /// one copy of its bytes, and a value it does not hold, once written on the common path
    /// in at most [`KEPT_BYTES`], replaces it.
    #[inline(always)]
    fn exp_cell(
        &mut self,
        v: f64,
        prec: usize,
        tab: bool,
        read: bool,
        kept: Option<&mut Kept>,
    ) -> f64 {
        let mut got = f64::NAN;
        cell!(
            self,
            |w| {
                let bits = v.to_bits();
                if let Some(k) = kept.as_deref().filter(|k| k.bits == bits) {
                    w[..KEPT_BYTES].copy_from_slice(&k.bytes);
                    Some(usize::from(k.len))
                } else {
                    let fast = match prec {
                        6 => exp_scaled::<6>(w, bits, &SCALE6, tab),
                        8 => exp_scaled::<8>(w, bits, &SCALE8, tab),
                        _ => None,
                    };
                    let parts = match fast {
                        Some(x) => Some(x),
                        // +0 (unset estimates, fault codes, moments of a run without them): its
                        // whole cell is a constant.
                        None if bits == 0 && tab && prec <= MAX_PREC => {
                            w[..TAB_ZERO_EXP[0].len()].copy_from_slice(&TAB_ZERO_EXP[prec]);
                            Some((if prec > 0 { prec + 5 } else { 4 }, 0, 0))
                        }
                        // (Its bytes are within the window: a bound the row's code can use.)
                        None => exp_other(w, v, prec, tab).filter(|p| p.0 <= CHUNK),
                    };
                    match parts {
                        Some((n, m, e)) if read => {
                            got = match read_value(m, e - prec as i32, v.is_sign_negative()) {
                                Some(x) => x,
                                None => parse_cell(&w[..n]),
                            };
                            Some(n)
                        }
                        Some((n, _, _)) => {
                            if let Some(k) = kept.filter(|_| n <= KEPT_BYTES) {
                                k.bits = bits;
                                k.bytes.copy_from_slice(&w[..KEPT_BYTES]);
                                k.len = n as u8;
                            }
                            Some(n)
                        }
                        None => None,
                    }
                }
            },
            |room| {
                let n = std_value(room, tab, v, prec, true);
                if let (Some(n), true) = (n, read) {
                    got = parse_cell(&room[..n]);
                }
                n
            }
        );
        if read && !got.is_finite() {
            self.nonfinite = true;
        }
        got
    }

    /// Append `v` as `format!("{v:.prec$}")` would, after a tab when `tab`. With `read`,
    /// returns the value `str::parse` reads from the bytes (NaN when not `read`).
    #[inline(always)]
    fn fixed_cell(&mut self, v: f64, prec: usize, tab: bool, read: bool) -> f64 {
        let mut got = f64::NAN;
        cell!(
            self,
            |w| {
                let fast = match prec {
                    4 => fixed_small::<4>(w, v, tab),
                    6 => fixed_small::<6>(w, v, tab),
                    _ => None,
                };
                let parts = match fast {
                    Some(x) => Some(x),
                    None => fixed_other(w, v, prec, tab),
                };
                match parts {
                    Some((n, m)) if read => {
                        got = match read_value(m, -(prec as i32), v.is_sign_negative()) {
                            Some(x) => x,
                            None => parse_cell(&w[..n]),
                        };
                        Some(n)
                    }
                    Some((n, _)) => Some(n),
                    None => None,
                }
            },
            |room| {
                let n = std_value(room, tab, v, prec, false);
                if let (Some(n), true) = (n, read) {
                    got = parse_cell(&room[..n]);
                }
                n
            }
        );
        if read && !got.is_finite() {
            self.nonfinite = true;
        }
        got
    }

    /// A tab, then `v` as `format!("{v:.prec$e}")` would.
    #[inline(always)]
    pub fn tab_exp(&mut self, v: f64, prec: usize) {
        self.exp_cell(v, prec, true, false, None);
    }

    /// [`Cells::tab_exp`] through `kept`, the bytes of the value last written through it: a
    /// value with its bits is one copy of them (a channel that keeps its value from row to
    /// row: the torque above rated, a fault bitmask, a moment the host does not send).
    #[inline(always)]
    pub fn tab_exp_kept(&mut self, v: f64, prec: usize, kept: &mut Kept) {
        self.exp_cell(v, prec, true, false, Some(kept));
    }

    /// [`Cells::tab_exp`], returning the value `str::parse` reads from the number written.
    #[inline(always)]
    pub fn tab_exp_read(&mut self, v: f64, prec: usize) -> f64 {
        self.exp_cell(v, prec, true, true, None)
    }

    /// `v` as `format!("{v:.prec$}")` would.
    #[inline(always)]
    pub fn fixed(&mut self, v: f64, prec: usize) {
        self.fixed_cell(v, prec, false, false);
    }

    /// A tab, then `v` as `format!("{v:.prec$}")` would.
    #[inline(always)]
    pub fn tab_fixed(&mut self, v: f64, prec: usize) {
        self.fixed_cell(v, prec, true, false);
    }

    /// [`Cells::fixed`], returning the value `str::parse` reads from the number written.
    #[inline(always)]
    pub fn fixed_read(&mut self, v: f64, prec: usize) -> f64 {
        self.fixed_cell(v, prec, false, true)
    }

    /// [`Cells::tab_fixed`], returning the value `str::parse` reads from the number written.
    #[inline(always)]
    pub fn tab_fixed_read(&mut self, v: f64, prec: usize) -> f64 {
        self.fixed_cell(v, prec, true, true)
    }

    /// The cells `cells` writes, `times` times over (at least once): written once, then
    /// copied `times − 1` times (a cell's bytes are a function of its value alone, so the
    /// copies are the bytes the cells would print again).
    #[inline(always)]
    pub fn repeated(&mut self, times: usize, cells: impl FnOnce(&mut Cells<'_>)) {
        let rest = std::mem::take(&mut self.rest);
        let total = rest.len();
        let mut once = Cells {
            rest: &mut *rest,
            short: self.short,
            nonfinite: false,
        };
        cells(&mut once);
        let (n, short) = (total - once.rest.len(), once.short);
        self.nonfinite |= once.nonfinite;
        let copies = (times - 1) * n;
        if short || total - n < copies {
            self.rest = rest;
            self.short = true;
            return;
        }
        let (first, after) = rest.split_at_mut(n);
        let (copied, next) = after.split_at_mut(copies);
        // (A loop by offsets: `chunks_exact_mut(n)` divides by n.)
        let mut at = 0;
        while at < copies {
            copy_bytes(&mut copied[at..], first);
            at += n;
        }
        self.rest = next;
    }

    /// The bytes of `run` (its whole window copied, the cell's length advanced).
    #[inline(always)]
    pub fn run(&mut self, run: &CellRun) {
        cell!(
            self,
            |w| {
                *w = run.bytes;
                Some(usize::from(run.len))
            },
            |_r| None
        );
    }

    /// A tab, then `n` as `{}` prints it (a flag or a bitmask: one digit is the usual case).
    #[inline(always)]
    pub fn tab_u64(&mut self, n: u64) {
        cell!(
            self,
            |w| {
                w[0] = b'\t';
                if n < 10 {
                    w[1] = b'0' + n as u8;
                    Some(2)
                } else {
                    let mut k = 2;
                    while k < 20 && n >= POW10_INT_20[k] {
                        k += 1;
                    }
                    put_digits_rtl(w, 1 + k, n, k);
                    Some(1 + k)
                }
            },
            |_r| None
        );
    }
}

impl Write for RowBuf {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
