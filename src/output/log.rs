//! The per-turbine log: one row per call in the OpenFAST text `.out` layout
//! ([`crate::output::outfile`]: channel names on line 7, units on line 8, tab separated) and OpenFAST's
//! units (rpm, kN-m, deg; bar and mm for the actuator), so that the readers engineers already
//! use for OpenFAST output read it unchanged. SI inside; converted here, at the edge.
//!
//! Owns the file and its buffer. Rows are formatted straight into the buffer (no allocation
//! per row) and handed to the file whole, each simulated second ([`FLUSH_INTERVAL_S`]), on
//! [`Log::finish`] (the host's final call) and on drop: a host that dies without the final call
//! loses at most a second of rows and the file ends in a complete row. A failed write is
//! returned (and every later one fails with it), never swallowed. It knows the column layout,
//! not the physics.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::model::actuator::BladeSnapshot;
use crate::model::detect::ReactionRow;
use crate::output::cells::{CellRun, Cells, Kept, RowBuf};

/// The detector's values of one blade for one row (SI), `docs/design/detector.md`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DetectorRow {
    /// Spool residual x_vs,measured − bias − x̂_vs (m).
    pub residual_m: f64,
    /// CUSUM statistic as a fraction of its threshold.
    pub stat_fraction: f64,
    pub alarm: u32,
    /// Isolated class, the bits of `Fault<b>`.
    pub fault_class: u32,
    pub est_spool_m: f64,
    pub est_k_u_m_per_v: f64,
    pub est_friction_mps2: f64,
}

/// How a detector or reaction channel's value is printed: the bytes of std's formatting,
/// written by `output::numfmt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// `{:.6e}`.
    Exp6(f64),
    /// `{:.4}`.
    Fixed4(f64),
    /// `{}` of a flag or a bitmask.
    Count(u32),
}

impl Cell {
    /// The value the cell prints.
    pub fn value(self) -> f64 {
        match self {
            Cell::Exp6(v) | Cell::Fixed4(v) => v,
            Cell::Count(n) => f64::from(n),
        }
    }

    /// The value's bytes, appended to `out`.
    pub fn push(self, out: &mut Vec<u8>) {
        use crate::output::numfmt::{push_exp, push_fixed, push_u64};
        match self {
            Cell::Exp6(v) => push_exp(out, v, 6),
            Cell::Fixed4(v) => push_fixed(out, v, 4),
            Cell::Count(n) => push_u64(out, u64::from(n)),
        }
    }

    /// A tab, then the value's bytes (a row's next cell), appended to `out`.
    #[inline(always)]
    pub fn push_after_tab(self, out: &mut Cells) {
        match self {
            Cell::Exp6(v) => out.tab_exp(v, 6),
            Cell::Fixed4(v) => out.tab_fixed(v, 4),
            Cell::Count(n) => out.tab_u64(u64::from(n)),
        }
    }

    /// Whether `self` prints `other`'s bytes by construction: the same kind of cell and the
    /// same bits (−0 and +0 differ).
    #[inline(always)]
    fn same_bits(self, other: Cell) -> bool {
        match (self, other) {
            (Cell::Exp6(a), Cell::Exp6(b)) | (Cell::Fixed4(a), Cell::Fixed4(b)) => {
                a.to_bits() == b.to_bits()
            }
            (Cell::Count(a), Cell::Count(b)) => a == b,
            _ => false,
        }
    }

    /// [`Cell::push_after_tab`], returning the value `str::parse` reads from the bytes.
    #[inline(always)]
    pub fn push_after_tab_read(self, out: &mut Cells) -> f64 {
        match self {
            Cell::Exp6(v) => out.tab_exp_read(v, 6),
            Cell::Fixed4(v) => out.tab_fixed_read(v, 4),
            Cell::Count(n) => {
                out.tab_u64(u64::from(n));
                f64::from(n)
            }
        }
    }
}

/// One per-blade channel of a row type `R`: the name prefix (the blade number follows it), the
/// unit (ASCII, without parentheses) and the value as printed.
pub struct Column<R> {
    pub name: &'static str,
    pub unit: &'static str,
    pub cell: fn(&R) -> Cell,
}

/// The detector's channels per blade (`docs/design/detector.md`, `docs/guide/outputs.md`), appended after
/// all blade channels when the detector runs. A new detector channel is one entry here (and
/// its field in [`DetectorRow`]); [`DetectorColumns`] writes it in the DLL log and in
/// `simulate.out`.
pub const DETECTOR_COLUMNS: [Column<DetectorRow>; 7] = [
    Column {
        name: "ResXvs",
        unit: "mm",
        cell: |d| Cell::Exp6(d.residual_m * 1e3),
    },
    Column {
        name: "DetStat",
        unit: "-",
        cell: |d| Cell::Fixed4(d.stat_fraction),
    },
    Column {
        name: "Alarm",
        unit: "-",
        cell: |d| Cell::Count(d.alarm),
    },
    Column {
        name: "FaultClass",
        unit: "-",
        cell: |d| Cell::Count(d.fault_class),
    },
    Column {
        name: "EstXvs",
        unit: "mm",
        cell: |d| Cell::Exp6(d.est_spool_m * 1e3),
    },
    Column {
        name: "EstKu",
        unit: "m/V",
        cell: |d| Cell::Exp6(d.est_k_u_m_per_v),
    },
    Column {
        name: "EstFc",
        unit: "m/s^2",
        cell: |d| Cell::Exp6(d.est_friction_mps2),
    },
];

/// Where the run of [`DETECTOR_COLUMNS`] starts that is zero in the detector's normal state
/// (Alarm, FaultClass and the three estimates, which are set only once a fault is isolated):
/// a blade whose cells from here on have the bits of [`DetectorRow::default`]'s prints them as
/// one copy of those constant bytes ([`DetectorColumns`]).
pub const DETECTOR_ZERO_TAIL: usize = 2;

/// The reaction channels per blade (`docs/design/detector.md` §8), appended after the detector's
/// channels when a reaction is switched on in `detector.reactions`: the factor on the spool
/// PI's output, the friction compensated, and 1 on the blade whose alarm started a shutdown.
pub const REACTION_COLUMNS: [Column<ReactionRow>; 3] = [
    Column {
        name: "RctGain",
        unit: "-",
        cell: |r| Cell::Fixed4(r.pi_gain),
    },
    Column {
        name: "RctFc",
        unit: "m/s^2",
        cell: |r| Cell::Exp6(r.friction_mps2),
    },
    Column {
        name: "RctStop",
        unit: "-",
        cell: |r| Cell::Count(r.shutdown),
    },
];

/// Which of the detector's and reactions' channels a file's rows carry. The one owner of
/// those columns' names, units, order and number formats: the DLL log ([`Log`]) and
/// `simulate.out` (`harness::simulate::write_out`) both write them through
/// [`DetectorColumns::push_channels`] and [`DetectorColumns::push_values`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DetectorColumns {
    detector: bool,
    reactions: bool,
    /// The bytes of [`DetectorRow::default`]'s cells from [`DETECTOR_ZERO_TAIL`] on, printed
    /// by the cells' own code (None if they were longer than one window).
    zero_tail: Option<CellRun>,
}

impl Default for DetectorColumns {
    fn default() -> DetectorColumns {
        DetectorColumns::new(false, false)
    }
}

impl DetectorColumns {
    /// The detector's channels when `detector`; the reactions' after them when `reactions`
    /// too (never without the detector's).
    pub fn new(detector: bool, reactions: bool) -> DetectorColumns {
        let zero = DetectorRow::default();
        DetectorColumns {
            detector,
            reactions: reactions && detector,
            zero_tail: CellRun::of(|l| {
                for c in &DETECTOR_COLUMNS[DETECTOR_ZERO_TAIL..] {
                    (c.cell)(&zero).push_after_tab(l);
                }
            }),
        }
    }

    /// Whether rows carry the detector's channels.
    pub fn detector(&self) -> bool {
        self.detector
    }

    /// Whether rows carry the reaction channels.
    pub fn reactions(&self) -> bool {
        self.reactions
    }

    /// Append the channel names and units in column order: the detector's for blades 1–3,
    /// then the reactions' for blades 1–3.
    pub fn push_channels(&self, names: &mut Vec<String>, units: &mut Vec<&'static str>) {
        fn push<R>(cols: &[Column<R>], names: &mut Vec<String>, units: &mut Vec<&'static str>) {
            for b in 1..=3 {
                for c in cols {
                    names.push(format!("{}{b}", c.name));
                    units.push(c.unit);
                }
            }
        }
        if self.detector {
            push(&DETECTOR_COLUMNS, names, units);
        }
        if self.reactions {
            push(&REACTION_COLUMNS, names, units);
        }
    }

    /// Append one row's values, each after a tab, in the order of
    /// [`DetectorColumns::push_channels`]. A row without the values (`None`) prints the
    /// defaults (zeros), so every row has every column. Does not allocate. A blade whose
    /// detector cells from [`DETECTOR_ZERO_TAIL`] on have the default's bits gets them as
    /// one copy of their bytes.
    #[inline(always)]
    pub fn push_values(
        &self,
        out: &mut Cells,
        detector: Option<&[DetectorRow; 3]>,
        reactions: Option<&[ReactionRow; 3]>,
    ) {
        if self.detector {
            push_cells::<_, 7, DETECTOR_ZERO_TAIL>(
                &DETECTOR_COLUMNS,
                detector,
                out,
                None,
                self.zero_tail.as_ref(),
            );
        }
        if self.reactions {
            push_cells::<_, 3, 3>(&REACTION_COLUMNS, reactions, out, None, None);
        }
    }

    /// The values of [`DetectorColumns::push_values`]'s cells as numbers, appended to `out`
    /// (the binary layout's rows).
    pub fn push_numbers(
        &self,
        detector: Option<&[DetectorRow; 3]>,
        reactions: Option<&[ReactionRow; 3]>,
        out: &mut Vec<f64>,
    ) {
        fn push<R: Copy + Default>(cols: &[Column<R>], rows: Option<&[R; 3]>, out: &mut Vec<f64>) {
            let rows = rows.copied().unwrap_or([R::default(); 3]);
            for r in &rows {
                out.extend(cols.iter().map(|c| (c.cell)(r).value()));
            }
        }
        if self.detector {
            push(&DETECTOR_COLUMNS, detector, out);
        }
        if self.reactions {
            push(&REACTION_COLUMNS, reactions, out);
        }
    }

    /// [`DetectorColumns::push_values`], appending to `read` the value `str::parse` reads
    /// from each cell.
    #[inline(always)]
    pub fn push_values_read(
        &self,
        out: &mut Cells,
        detector: Option<&[DetectorRow; 3]>,
        reactions: Option<&[ReactionRow; 3]>,
        read: &mut Vec<f64>,
    ) {
        if self.detector {
            push_cells::<_, 7, 7>(&DETECTOR_COLUMNS, detector, out, Some(&mut *read), None);
        }
        if self.reactions {
            push_cells::<_, 3, 3>(&REACTION_COLUMNS, reactions, out, Some(read), None);
        }
    }
}

/// Every blade's cells of a column table (a blade without values: the defaults), in column
/// order, each value read back into `read` when given. Inlined with the constant table and
/// unrolled over its columns, so that each column's function is a known call that inlines to
/// its field read and its cell kind is known where the cell is written (no `Cell` tag tested
/// per cell at run time).
///
/// `tail` (not with `read`): the bytes of the default row's cells from column `Z` on
/// ([`CellRun::of`]); a blade whose cells from `Z` on have the same kinds and bits as the
/// default's (so print the same bytes) gets that copy instead (the comparison with the
/// default's cells folds to constants once inlined: one test of the fields' bits).
#[inline(always)]
fn push_cells<R: Copy + Default, const N: usize, const Z: usize>(
    cols: &[Column<R>; N],
    rows: Option<&[R; 3]>,
    out: &mut Cells,
    mut read: Option<&mut Vec<f64>>,
    tail: Option<&CellRun>,
) {
    const { assert!(N <= 8 && Z <= N, "push_cells unrolls up to 8 columns") };
    // The defaults are built only for a row without values.
    let none;
    let rows = match rows {
        Some(r) => r,
        None => {
            none = [R::default(); 3];
            &none
        }
    };
    let zero = R::default();
    let tail = tail.filter(|_| read.is_none() && Z < N);
    for r in rows {
        // Whether the cells from Z on print the default's bytes (`&`: no branch per field).
        macro_rules! at_default {
            ($($i:literal)*) => {
                true $(& ($i < Z || cols.get($i).is_none_or(|c| (c.cell)(r).same_bits((c.cell)(&zero)))))*
            };
        }
        let run = tail.filter(|_| at_default!(0 1 2 3 4 5 6 7));
        macro_rules! each {
            ($($i:literal)*) => {$(
                if let Some(col) = cols.get($i) {
                    if $i == Z {
                        if let Some(t) = run {
                            out.run(t);
                        }
                    }
                    if $i < Z || run.is_none() {
                        let cell = (col.cell)(r);
                        match read.as_deref_mut() {
                            None => cell.push_after_tab(out),
                            Some(v) => v.push(cell.push_after_tab_read(out)),
                        }
                    }
                }
            )*};
        }
        each!(0 1 2 3 4 5 6 7);
    }
}

/// One row. The per-blade arrays are borrowed from the caller (a row is written once, from
/// values the call has at hand: no copy of them into the row).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Row<'a> {
    pub time_s: f64,
    pub gen_speed_radps: f64,
    pub gen_torque_nm: f64,
    pub beta_cmd_rad: [f64; 3],
    /// Ideal actuator: the measured pitch; hydraulic: unused (see `blades`).
    pub beta_meas_rad: [f64; 3],
    /// `Some` for the hydraulic actuator: the blades at the start of the call's interval.
    pub blades: Option<&'a [BladeSnapshot; 3]>,
    /// `Some` when the detector runs (hydraulic only).
    pub detector: Option<&'a [DetectorRow; 3]>,
    /// `Some` when a reaction is switched on (with the detector).
    pub reactions: Option<&'a [ReactionRow; 3]>,
}

/// Channel names and units (ASCII, without parentheses), in column order. Names and units
/// follow OpenFAST where OpenFAST has the quantity (`GenSpeed` rpm, `GenTq` kN-m,
/// `BlPitchC<b>` and `BldPitch<b>` deg); the actuator channels use deg, mm, bar and kN-m.
pub fn channels(hydraulic: bool) -> Vec<(String, &'static str)> {
    let mut c: Vec<(String, &'static str)> = vec![
        ("Time".into(), "s"),
        ("GenSpeed".into(), "rpm"),
        ("GenTq".into(), "kN-m"),
    ];
    for b in 1..=3 {
        c.push((format!("BlPitchC{b}"), "deg"));
    }
    if hydraulic {
        for b in 1..=3 {
            for (n, u) in BLADE_CHANNELS {
                c.push((format!("{n}{b}"), u));
            }
        }
    } else {
        for b in 1..=3 {
            c.push((format!("BldPitch{b}"), "deg"));
        }
    }
    c
}

/// The per-blade channels of the hydraulic actuator (name prefix, unit), in the order of
/// [`blade_values`]; the blade number follows the prefix.
pub const BLADE_CHANNELS: [(&str, &str); 10] = [
    ("BldPitch", "deg"),
    ("BetaDot", "deg/s"),
    ("Xvs", "mm"),
    ("U", "V"),
    ("PA", "bar"),
    ("PB", "bar"),
    ("Xp", "mm"),
    ("MA", "kN-m"),
    ("Fault", "-"),
    ("EIEBP", "rad^2-s"),
];

/// One blade's values in the units of [`BLADE_CHANNELS`].
pub fn blade_values(b: &BladeSnapshot) -> [f64; 10] {
    let deg = f64::to_degrees;
    [
        deg(b.beta_rad),
        deg(b.beta_dot_radps),
        b.x_vs_m * 1e3,
        b.u_v,
        b.p_a_pa * 1e-5,
        b.p_b_pa * 1e-5,
        b.x_p_m * 1e3,
        b.m_a_nm * 1e-3,
        b.fault_code as f64,
        b.e_iebp_rad2s,
    ]
}

/// Whether two blades' snapshots hold the same bits in every field, so that their groups of
/// cells ([`blade_values`], a function of those bits) print the same bytes: −0 and +0 differ,
/// a NaN equals only its own bits. Branch-free (the fields' bits xor-ed and or-ed).
#[inline(always)]
fn same_snapshot(a: &BladeSnapshot, b: &BladeSnapshot) -> bool {
    // Every field, named (no `..`): a field added to the snapshot does not compile here until
    // it is compared too.
    let BladeSnapshot {
        beta_rad,
        beta_dot_radps,
        x_vs_m,
        u_v,
        p_a_pa,
        p_b_pa,
        x_p_m,
        m_a_nm,
        fault_code,
        e_iebp_rad2s,
    } = *a;
    let x = |p: f64, q: f64| p.to_bits() ^ q.to_bits();
    (x(beta_rad, b.beta_rad)
        | x(beta_dot_radps, b.beta_dot_radps)
        | x(x_vs_m, b.x_vs_m)
        | x(u_v, b.u_v)
        | x(p_a_pa, b.p_a_pa)
        | x(p_b_pa, b.p_b_pa)
        | x(x_p_m, b.x_p_m)
        | x(m_a_nm, b.m_a_nm)
        | u64::from(fault_code ^ b.fault_code)
        | x(e_iebp_rad2s, b.e_iebp_rad2s))
        == 0
}

/// The cells of [`blade_values`] kept from row to row per blade ([`Kept`]): `MA` and `Fault`,
/// whose values usually stay (a host that sends no moment, a healthy blade or a fault that
/// stays on).
const BLADE_KEPT_FROM: usize = 7;

/// The row's cells kept from the row before ([`Kept`]): channels whose values usually stay
/// from one call to the next.
#[derive(Clone, Copy, Debug)]
struct RowKept {
    /// `GenTq` (constant above rated).
    torque: Kept,
    /// Each blade's `MA` and `Fault` (from [`BLADE_KEPT_FROM`]).
    blade: [[Kept; 2]; 3],
}

impl Default for RowKept {
    fn default() -> RowKept {
        RowKept {
            torque: Kept::exp(6),
            blade: [[Kept::exp(8); 2]; 3],
        }
    }
}

/// The three blades' groups of `{:.8e}` cells, each after a tab: blade b's values are
/// `values(&src[b])`. A blade whose source has the bits of the one before it (`same`) prints
/// the same bytes, so a run of such groups is written once and copied ([`Cells::repeated`]);
/// only the groups written are converted, each value at its cell. With `kept`, each blade's
/// cells from [`BLADE_KEPT_FROM`] on go through its [`Kept`]s.
#[inline(always)]
fn blade_groups<S, const N: usize>(
    l: &mut Cells,
    src: [&S; 3],
    same: impl Fn(&S, &S) -> bool,
    values: impl Fn(&S) -> [f64; N],
    mut kept: Option<&mut [[Kept; 2]; 3]>,
) {
    const { assert!(N <= 10, "blade_groups unrolls up to 10 cells") };
    // Both comparisons first (no loop of them between the groups).
    let (same1, same2) = (same(src[1], src[0]), same(src[2], src[1]));
    let mut b = 0;
    while b < 3 {
        let times = match b {
            0 => 1 + usize::from(same1) + usize::from(same1 & same2),
            1 => 1 + usize::from(same2),
            _ => 1,
        };
        let s = src[b];
        let mut kept_b = kept.as_deref_mut().map(|k| &mut k[b]);
        l.repeated(
            times,
            #[inline(always)]
            |l| {
                // Unrolled: each cell's code in line, without a loop's counter.
                macro_rules! each {
                    ($($i:literal)*) => {$(
                        // Each value converted at its cell (none held across the cells).
                        if let Some(&v) = values(s).get($i) {
                            match kept_b
                                .as_deref_mut()
                                .and_then(|k| k.get_mut(($i as usize).wrapping_sub(BLADE_KEPT_FROM)))
                            {
                                Some(k) => l.tab_exp_kept(v, 8, k),
                                None => l.tab_exp(v, 8),
                            }
                        }
                    )*};
                }
                each!(0 1 2 3 4 5 6 7 8 9);
            },
        );
        b += times;
    }
}

/// rad/s → rpm.
pub const RPM_PER_RADPS: f64 = 30.0 / std::f64::consts::PI;

/// Simulated time between two writes of the buffered rows to the file (s): a host that dies
/// without the final call loses at most this much of the log, and the file always ends in a
/// complete row.
pub const FLUSH_INTERVAL_S: f64 = 1.0;

/// Rows are also written out once this many bytes are buffered (before [`FLUSH_INTERVAL_S`]
/// when rows are long or the step is short). Large enough that at the steps hosts use
/// (DT ≥ 5 ms, rows of about 625 bytes) the flush interval sets the writes: fewer, longer
/// writes cost the file system less per byte (`docs/design/performance.md` §16).
const BUF_BYTES: usize = 256 * 1024;

/// The log's file is allocated this many bytes at a time ahead of the rows ([`Sink::reserve`]),
/// and what is left over is freed when the log is finished or dropped.
pub const RESERVE_BYTES: u64 = 1 << 20;

/// Room reserved for one row ([`RowBuf::row`]): a usual row (the detector's and reactions'
/// channels included) is about 1 kB; a longer one (the standard library's long forms of huge
/// values) is written again with more room.
const ROW_ROOM: usize = 2048;

/// Where the rows go: a file, or (in tests) a stand-in. After a failed write the sink is cut
/// back to the last complete row, so that a full disk does not leave a cut line either.
pub trait Sink: Write + Send {
    /// Cut the sink back to `len` bytes (on a file, this also frees what [`Sink::reserve`]
    /// set aside past them).
    fn truncate(&mut self, len: u64) -> io::Result<()>;

    /// Set aside room for bytes `from..from + len` before they are written, without changing
    /// the length (a hint: a sink that cannot ignores it; the write that follows reports any
    /// real failure). Whether the sink can: false stops further calls.
    fn reserve(&mut self, _from: u64, _len: u64) -> bool {
        false
    }

    /// Why rows written to this sink no longer reach the file named `path` (it was deleted,
    /// or replaced by another file), or `None`. Asked at each write-out (each simulated
    /// second, [`FLUSH_INTERVAL_S`]): two `stat` calls, not one per row.
    fn lost(&self, _path: &Path) -> Option<String> {
        None
    }
}

/// Open `path` for writing (`create`: created or truncated; else an existing file), only if
/// it is a regular file: a FIFO would block the open until a reader comes (forever, in a
/// host), and a device or socket is no log. Opened non-blocking, so even a FIFO created
/// between the check and the open cannot block; the type is checked again on the open file.
fn open_regular(path: &Path, create: bool) -> io::Result<File> {
    let refuse = || {
        io::Error::other(
            "not a regular file (a FIFO, device or socket); a log must be a regular file",
        )
    };
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => return Err(refuse()),
        _ => {}
    }
    let mut o = std::fs::OpenOptions::new();
    o.write(true);
    if create {
        o.create(true).truncate(true);
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NONBLOCK);
    }
    let f = o.open(path)?;
    if !f.metadata()?.is_file() {
        return Err(refuse());
    }
    Ok(f)
}

impl Sink for File {
    fn truncate(&mut self, len: u64) -> io::Result<()> {
        self.set_len(len)
    }

    /// Linux: `fallocate(FALLOC_FL_KEEP_SIZE)`, so that the file system allocates the blocks
    /// of [`RESERVE_BYTES`] at once instead of write by write (`docs/design/performance.md` §16).
    /// Any error (a file system without it, a pipe, `/dev/null`, a full disk) ends the
    /// reserving: the writes then go on as without it.
    #[cfg(target_os = "linux")]
    fn reserve(&mut self, from: u64, len: u64) -> bool {
        crate::util::sys::fallocate_keep_size(self, from, len)
    }

    #[cfg(unix)]
    fn lost(&self, path: &Path) -> Option<String> {
        use std::os::unix::fs::MetadataExt;
        let open = self.metadata().ok()?;
        if open.nlink() == 0 {
            return Some("the file was deleted during the run".into());
        }
        match std::fs::metadata(path) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                Some("the file was deleted (or renamed away) during the run".into())
            }
            Ok(m) if (m.dev(), m.ino()) != (open.dev(), open.ino()) => {
                Some("the file was replaced by another one during the run".into())
            }
            _ => None,
        }
    }
}

pub struct Log {
    path: PathBuf,
    /// The file's canonical path at opening, for [`Sink::lost`]: the host may change its
    /// working folder during the run, so a relative `path` would name another file later.
    identity_path: PathBuf,
    file: Box<dyn Sink>,
    /// Complete rows not yet handed to the file (never a partial row).
    buf: RowBuf,
    hydraulic: bool,
    /// The detector's and reactions' channels the rows carry.
    columns: DetectorColumns,
    /// Time of the last row written out (s).
    flushed_at_s: f64,
    /// Bytes handed to the file so far.
    written_bytes: u64,
    /// The file's room set aside so far ([`Sink::reserve`]): bytes `..reserved_to`.
    reserved_to: u64,
    /// Whether the sink takes [`Sink::reserve`] (until it first refuses).
    reserving: bool,
    /// Set by the first failed write; every later write reports it again.
    broken: Option<String>,
    /// Cells kept from the row before ([`RowKept`]).
    kept: RowKept,
    /// The binary layout (`log.format = "binary"`): `file` is then `<path>.rows`.
    bin: Option<Box<Binary>>,
}

/// A binary log's state. Its rows go, as the text log's do, to a file each simulated second:
/// `<path>.rows`, the rows' values as float64 ([`ROWS_MAGIC`], a JSON line with the
/// description, names and units, then the rows). OpenFAST's compressed `.outb` needs each
/// channel's whole-run range, so `path` is written from that file by [`Log::finish`] (the
/// host's final call, a checkpoint) and on drop ([`outb_from_rows`]); the `.rows` file is
/// removed once the `.outb` holds every row. A host that dies without the final call leaves
/// `<path>.rows` with every row written out so far: `outb_from_rows` (the command line's
/// `hydropitch log-outb`) turns it into the `.outb`.
struct Binary {
    rows_path: PathBuf,
    /// Values of the row being written (kept: rows do not allocate).
    values: Vec<f64>,
    /// Rows handed to the `.rows` file or buffered, and rows in the `.outb` last written.
    rows: u64,
    outb_rows: Option<u64>,
}

/// The first bytes of a binary log's `.rows` file.
pub const ROWS_MAGIC: &[u8] = b"hydropitch rows 1\n";

/// The `.rows` file beside a binary log `path`.
pub fn rows_path(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".rows");
    PathBuf::from(p)
}

/// A `.rows` file's header: description, names and units.
#[derive(serde::Serialize, serde::Deserialize)]
struct RowsHeader {
    description: String,
    names: Vec<String>,
    units: Vec<String>,
}

fn read_rows_header(b: &[u8], what: &Path) -> io::Result<(RowsHeader, usize)> {
    let bad = |m: String| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {m}", what.display()),
        )
    };
    if !b.starts_with(ROWS_MAGIC) {
        return Err(bad("not a hydropitch .rows file".into()));
    }
    let rest = &b[ROWS_MAGIC.len()..];
    let end = rest
        .iter()
        .position(|&c| c == b'\n')
        .ok_or_else(|| bad("header line cut short".into()))?;
    let h: RowsHeader =
        serde_json::from_slice(&rest[..end]).map_err(|e| bad(format!("header: {e}")))?;
    if h.names.is_empty() || h.names.len() != h.units.len() {
        return Err(bad("header: names and units differ in number".into()));
    }
    Ok((h, ROWS_MAGIC.len() + end + 1))
}

/// Write OpenFAST's compressed `.outb` (FileFmtID 4, [`crate::output::outfile::binary`]) at `outb`
/// from a binary log's `.rows` file, atomically (a reader sees the old file or the whole new
/// one); the rows written. The rows' times must lie on one step (the host's DT): an error
/// names the first that does not. A last row cut short (a host that died mid-write) is left
/// out.
pub fn outb_from_rows(rows: &Path, outb: &Path) -> io::Result<u64> {
    use crate::output::outfile::binary;
    use std::io::{BufReader, Read, Seek, SeekFrom};
    let mut f = File::open(rows)?;
    let len = f.metadata()?.len();
    let mut head = vec![0u8; (len as usize).min(1 << 20)];
    f.read_exact(&mut head)?;
    let (h, start) = read_rows_header(&head, rows)?;
    let n = h.names.len();
    let row_bytes = 8 * n as u64;
    let nt = (len - start as u64) / row_bytes;
    // Two passes over the rows, a block at a time: the ranges and the time step, then the
    // packed values.
    let mut pass = |each: &mut dyn FnMut(u64, &[f64]) -> io::Result<()>| -> io::Result<()> {
        f.seek(SeekFrom::Start(start as u64))?;
        let mut r = BufReader::with_capacity(1 << 20, &mut f);
        let mut raw = vec![0u8; row_bytes as usize];
        let mut row = vec![0.0f64; n];
        for i in 0..nt {
            r.read_exact(&mut raw)?;
            for (v, b) in row.iter_mut().zip(raw.chunks_exact(8)) {
                *v = f64::from_le_bytes(b.try_into().unwrap());
            }
            each(i, &row)?;
        }
        Ok(())
    };
    let mut ranges = binary::Ranges::new(n - 1);
    let (mut t0, mut t_last) = (0.0, 0.0);
    pass(&mut |i, r| {
        if i == 0 {
            t0 = r[0];
        }
        t_last = r[0];
        ranges.add(&r[1..]);
        Ok(())
    })?;
    let dt = if nt > 1 {
        (t_last - t0) / (nt - 1) as f64
    } else {
        0.0
    };
    let names: Vec<&str> = h.names.iter().map(String::as_str).collect();
    let units: Vec<&str> = h.units.iter().map(String::as_str).collect();
    let scl = ranges.scaling(&names[1..])?;
    let mut tmp = outb.as_os_str().to_owned();
    tmp.push(".tmp~");
    let tmp = PathBuf::from(tmp);
    let mut w = io::BufWriter::with_capacity(1 << 16, File::create(&tmp)?);
    w.write_all(&binary::header(
        &h.description,
        &names,
        &units,
        nt as usize,
        t0,
        dt,
        &scl,
    )?)?;
    let written = pass(&mut |i, r| {
        // Host times come through single-precision records: a hundredth of a step is slack.
        let on = t0 + dt * i as f64;
        if (r[0] - on).abs() > 0.01 * dt.abs().max(1e-9) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{}: row {} at t = {} s is off the time step {dt} s from {t0} s: OpenFAST's binary layout needs one step (write this log as text)",
                    rows.display(),
                    i + 1,
                    r[0]
                ),
            ));
        }
        binary::write_packed(&mut w, &r[1..], &scl)
    })
    .and_then(|_| w.flush());
    drop(w);
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, outb)?;
    Ok(nt)
}

/// One log row's values in column order ([`channels`], then the detector's and reactions'),
/// in the text layout's units, appended to `out`.
fn row_numbers(r: &Row, hydraulic: bool, columns: &DetectorColumns, out: &mut Vec<f64>) {
    out.push(r.time_s);
    out.push(r.gen_speed_radps * RPM_PER_RADPS);
    out.push(r.gen_torque_nm * 1e-3);
    out.extend(r.beta_cmd_rad.iter().map(|b| b.to_degrees()));
    if hydraulic {
        let none = [BladeSnapshot::default(); 3];
        for b in r.blades.unwrap_or(&none) {
            out.extend_from_slice(&blade_values(b));
        }
    } else {
        out.extend(r.beta_meas_rad.iter().map(|b| b.to_degrees()));
    }
    columns.push_numbers(r.detector, r.reactions, out);
}

impl std::fmt::Debug for Log {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Log").field("path", &self.path).finish()
    }
}

impl Log {
    /// Create (truncate) the file and write the header. The header is written out at once, so
    /// a file that cannot be written (a full disk, `/dev/full`) is an error here.
    pub fn create(path: &Path, hydraulic: bool, header: &[String]) -> io::Result<Log> {
        Self::create_with_detector(path, hydraulic, false, header)
    }

    /// As [`Log::create`], with the detector's channels ([`DETECTOR_COLUMNS`]) appended per
    /// blade when `detector` (hydraulic only).
    pub fn create_with_detector(
        path: &Path,
        hydraulic: bool,
        detector: bool,
        header: &[String],
    ) -> io::Result<Log> {
        Self::create_with_reactions(path, hydraulic, detector, false, header)
    }

    /// As [`Log::create_with_detector`], with the reaction channels ([`REACTION_COLUMNS`])
    /// appended per blade after the detector's when `reactions` (with the detector only).
    pub fn create_with_reactions(
        path: &Path,
        hydraulic: bool,
        detector: bool,
        reactions: bool,
        header: &[String],
    ) -> io::Result<Log> {
        let f = open_regular(path, true)?;
        let mut log =
            Log::with_writer(path, Box::new(f), hydraulic, detector).with_reactions(reactions);
        log.write_header(header)?;
        Ok(log)
    }

    /// [`Log::create_with_reactions`] in either layout: binary writes the rows to
    /// `<path>.rows` and `path` (OpenFAST's `.outb`) from them when the log finishes
    /// (`docs/guide/outputs.md`, "The DLL's binary log").
    pub fn create_as(
        path: &Path,
        hydraulic: bool,
        detector: bool,
        reactions: bool,
        header: &[String],
        format: crate::output::outfile::OutFormat,
    ) -> io::Result<Log> {
        if format == crate::output::outfile::OutFormat::Text {
            return Self::create_with_reactions(path, hydraulic, detector, reactions, header);
        }
        let rows = rows_path(path);
        let f = open_regular(&rows, true)?;
        let mut log =
            Log::with_writer(path, Box::new(f), hydraulic, detector).with_reactions(reactions);
        // The rows go to `<path>.rows`: that is the file whose loss is watched.
        log.identity_path = std::fs::canonicalize(&rows).unwrap_or_else(|_| rows.clone());
        log.bin = Some(Box::new(Binary {
            rows_path: rows,
            values: Vec::with_capacity(256),
            rows: 0,
            outb_rows: None,
        }));
        log.write_header(header)?;
        Ok(log)
    }

    /// Whether the log is written in OpenFAST's binary layout.
    pub fn is_binary(&self) -> bool {
        self.bin.is_some()
    }

    /// This log with (or without) the reaction channels in its rows (a restart sets what the
    /// checkpoint recorded). Write the header after this.
    pub fn with_reactions(mut self, reactions: bool) -> Log {
        self.columns = DetectorColumns::new(self.columns.detector(), reactions);
        self
    }

    /// Whether rows carry the reaction channels.
    pub fn has_reactions(&self) -> bool {
        self.columns.reactions()
    }

    /// Reopen an existing log to go on appending at byte `position` (a restart): anything the
    /// file holds past it is cut, so the log reads as if the run had never stopped.
    pub fn reopen(path: &Path, hydraulic: bool, detector: bool, position: u64) -> io::Result<Log> {
        let binary = crate::output::outfile::OutFormat::of_path(path)
            == crate::output::outfile::OutFormat::Binary;
        // A binary log goes on in its `.rows` file (`position` counts its bytes).
        let file_path = if binary {
            rows_path(path)
        } else {
            path.to_path_buf()
        };
        let f = open_regular(&file_path, false)?;
        let len = f.metadata()?.len();
        if len < position {
            return Err(io::Error::other(format!(
                "the file has {len} bytes, fewer than the {position} written before the checkpoint (was it replaced?)"
            )));
        }
        f.set_len(position)?;
        let mut f = f;
        use std::io::Seek;
        f.seek(io::SeekFrom::End(0))?;
        let mut log = Log::with_writer(path, Box::new(f), hydraulic, detector);
        // The file written is the `.rows` one for a binary log.
        log.identity_path = std::fs::canonicalize(&file_path).unwrap_or_else(|_| file_path.clone());
        log.written_bytes = position;
        log.reserved_to = position;
        if binary {
            let b = std::fs::read(&file_path)?;
            let (h, start) = read_rows_header(&b, &file_path)?;
            let rows = (position.saturating_sub(start as u64)) / (8 * h.names.len() as u64);
            log.bin = Some(Box::new(Binary {
                rows_path: file_path,
                values: Vec::with_capacity(256),
                rows,
                outb_rows: None,
            }));
        }
        Ok(log)
    }

    /// A log on any writer (`path` names it in messages), without the header. `detector`
    /// (hydraulic only) appends the detector's channels.
    pub fn with_writer(path: &Path, file: Box<dyn Sink>, hydraulic: bool, detector: bool) -> Log {
        Log {
            path: path.to_path_buf(),
            identity_path: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
            file,
            buf: RowBuf::with_capacity(BUF_BYTES + 16 * 1024),
            hydraulic,
            columns: DetectorColumns::new(detector && hydraulic, false),
            flushed_at_s: f64::NEG_INFINITY,
            written_bytes: 0,
            reserved_to: 0,
            reserving: true,
            broken: None,
            kept: RowKept::default(),
            bin: None,
        }
    }

    /// Write the header (OpenFAST's layout, [`crate::output::outfile::write_header`]) and hand it to
    /// the file.
    pub fn write_header(&mut self, header: &[String]) -> io::Result<()> {
        let hydraulic = self.hydraulic;
        let (mut names, mut units): (Vec<String>, Vec<&str>) =
            channels(hydraulic).into_iter().unzip();
        self.columns.push_channels(&mut names, &mut units);
        let line = |i: usize| header.get(i).map(String::as_str).unwrap_or("");
        // The legend only where its columns are (an ideal-actuator log has neither).
        let legend = if hydraulic {
            "Fault<b> is a bitmask: 1 VEF, 2 VSL, 4 VWV, 8 VCS; EIEBP<b> is e_IEBP of eq 22 so far (rad^2-s)."
        } else {
            "Ideal actuator: BldPitch<b> is the host's measured pitch."
        };
        if self.bin.is_some() {
            let h = RowsHeader {
                description: format!("{}; {legend}", line(0)),
                names,
                units: units.iter().map(|u| u.to_string()).collect(),
            };
            self.buf.extend_from_slice(ROWS_MAGIC);
            self.buf
                .extend_from_slice(&serde_json::to_vec(&h).expect("a header serialises"));
            self.buf.push(b'\n');
            return self.write_out();
        }
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        crate::output::outfile::write_header(
            &mut self.buf,
            [line(0), line(1)],
            legend,
            &names,
            &units,
        )?;
        self.write_out()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether rows carry the hydraulic channels.
    pub fn is_hydraulic(&self) -> bool {
        self.hydraulic
    }

    /// Whether rows carry the detector's channels.
    pub fn has_detector(&self) -> bool {
        self.columns.detector()
    }

    /// Bytes handed to the file so far (after [`Log::finish`]: the file's length).
    pub fn written_bytes(&self) -> u64 {
        self.written_bytes
    }

    /// Append one row. Rows are buffered and written out whole, at least every
    /// [`FLUSH_INTERVAL_S`] of simulated time; an error is that of the write that failed (or,
    /// after one failed, the same error again: the log is then stopped).
    pub fn write_row(&mut self, r: &Row) -> io::Result<()> {
        if let Some(e) = &self.broken {
            return Err(io::Error::other(e.clone()));
        }
        match &mut self.bin {
            None => self.format_row(r),
            Some(b) => {
                b.values.clear();
                row_numbers(r, self.hydraulic, &self.columns, &mut b.values);
                for v in &b.values {
                    self.buf.extend_from_slice(&v.to_le_bytes());
                }
                b.rows += 1;
            }
        }
        if self.buf.len() >= BUF_BYTES || r.time_s >= self.flushed_at_s + FLUSH_INTERVAL_S {
            self.flushed_at_s = r.time_s;
            self.write_out()?;
        }
        Ok(())
    }

    /// One row into the buffer. The numbers are formatted by [`crate::output::numfmt`], byte for byte
    /// what `{:.6}`, `{:.6e}`, `{:.8e}`, `{:.4}` and `{}` print, into the buffer's kept
    /// capacity (rows do not allocate).
    ///
    /// A blade's group of cells (its commanded pitch; its actuator channels) whose values
    /// have the same bits as the previous blade's is the same bytes, since a cell is a
    /// function of its value's bits alone: those bytes are copied instead of formatted again
    /// ([`Cells::repeated`]). Identical actuators under a collective command stay
    /// identical bit for bit unless a fault, a per-blade moment or individual pitch sets one
    /// apart (`docs/design/performance.md` §15).
    fn format_row(&mut self, r: &Row) {
        let deg = |v: &f64| [v.to_degrees()];
        let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
        let (hydraulic, columns) = (self.hydraulic, self.columns);
        let kept = &mut self.kept;
        self.buf.row(ROW_ROOM, |l| {
            l.fixed(r.time_s, 6);
            l.tab_exp(r.gen_speed_radps * RPM_PER_RADPS, 6);
            l.tab_exp_kept(r.gen_torque_nm * 1e-3, 6, &mut kept.torque);
            blade_groups(l, r.beta_cmd_rad.each_ref(), same, deg, None);
            match (r.blades, hydraulic) {
                (Some(bl), true) => blade_groups(
                    l,
                    bl.each_ref(),
                    same_snapshot,
                    blade_values,
                    Some(&mut kept.blade),
                ),
                _ => blade_groups(l, r.beta_meas_rad.each_ref(), same, deg, None),
            }
            columns.push_values(l, r.detector, r.reactions);
            l.push(b'\n');
        });
    }

    /// Hand the buffered rows to the file and flush it.
    fn write_out(&mut self) -> io::Result<()> {
        if let Some(e) = &self.broken {
            return Err(io::Error::other(e.clone()));
        }
        let end = self.written_bytes + self.buf.len() as u64;
        if self.reserving && end > self.reserved_to {
            // From what is set aside to the first RESERVE_BYTES boundary past these rows.
            let to = (end / RESERVE_BYTES + 1) * RESERVE_BYTES;
            self.reserving = self.file.reserve(self.reserved_to, to - self.reserved_to);
            self.reserved_to = to;
        }
        let r = self
            .file
            .write_all(self.buf.as_bytes())
            .and_then(|_| self.file.flush());
        match r {
            Ok(()) => {
                self.written_bytes += self.buf.len() as u64;
                self.buf.clear();
                if let Some(why) = self.file.lost(&self.identity_path) {
                    let e = format!("{why}: the rows written since then went to no file and every later row would too; the log is stopped");
                    self.broken = Some(e.clone());
                    return Err(io::Error::other(e));
                }
                Ok(())
            }
            Err(e) => {
                // A partial write would leave a cut row: cut back to the last whole one.
                let _ = self.file.truncate(self.written_bytes);
                self.broken = Some(e.to_string());
                Err(e)
            }
        }
    }

    /// Write out everything buffered (the host's final call, a checkpoint), and free the
    /// file's room set aside past the rows.
    pub fn finish(&mut self) -> io::Result<()> {
        self.write_out()?;
        self.release();
        self.write_outb()
    }

    /// A binary log: write the `.outb` from the `.rows` file when it lacks rows.
    fn write_outb(&mut self) -> io::Result<()> {
        let Some(b) = &mut self.bin else {
            return Ok(());
        };
        if b.outb_rows == Some(b.rows) {
            return Ok(());
        }
        let n = outb_from_rows(&b.rows_path, &self.path)?;
        b.outb_rows = Some(n);
        Ok(())
    }

    /// Free the room set aside past the bytes written ([`Sink::reserve`]): the file's length
    /// is already theirs, so cutting it there changes no byte. An error leaves only the
    /// unused room (at most [`RESERVE_BYTES`]), no row, so it is not reported.
    fn release(&mut self) {
        if self.reserved_to > self.written_bytes {
            let _ = self.file.truncate(self.written_bytes);
            self.reserved_to = self.written_bytes;
        }
    }
}

impl Drop for Log {
    fn drop(&mut self) {
        if self.broken.is_none() && self.write_out().is_ok() {
            self.release();
            // A binary log whose `.outb` now holds every row no longer needs its `.rows`.
            if self.write_outb().is_ok() {
                if let Some(b) = &self.bin {
                    let _ = std::fs::remove_file(&b.rows_path);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    /// A disk that fills up after `room` bytes, keeping what it took.
    struct Filling {
        room: usize,
        got: Arc<Mutex<Vec<u8>>>,
    }

    impl Write for Filling {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            let mut g = self.got.lock().unwrap();
            let n = b.len().min(self.room - g.len());
            if n == 0 {
                return Err(io::Error::new(
                    io::ErrorKind::StorageFull,
                    "No space left on device",
                ));
            }
            g.extend_from_slice(&b[..n]);
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    impl Sink for Filling {
        fn truncate(&mut self, len: u64) -> io::Result<()> {
            self.got.lock().unwrap().truncate(len as usize);
            Ok(())
        }
    }

    fn row(t: f64) -> Row<'static> {
        Row {
            time_s: t,
            gen_speed_radps: 122.9,
            gen_torque_nm: 43093.5,
            beta_cmd_rad: [0.1; 3],
            beta_meas_rad: [0.1; 3],
            blades: Some(
                &[BladeSnapshot {
                    beta_rad: 0.0,
                    beta_dot_radps: 0.0,
                    x_vs_m: 0.0,
                    u_v: 0.0,
                    p_a_pa: 0.0,
                    p_b_pa: 0.0,
                    x_p_m: 0.0,
                    m_a_nm: 0.0,
                    fault_code: 0,
                    e_iebp_rad2s: 0.0,
                }; 3],
            ),
            detector: None,
            reactions: None,
        }
    }

    #[test]
    fn a_disk_that_fills_up_is_reported_within_one_flush_interval_and_then_every_call() {
        // 64 KiB of room, as a tiny tmpfs.
        let got = Arc::new(Mutex::new(Vec::new()));
        let w = Filling {
            room: 64 * 1024,
            got: got.clone(),
        };
        let mut log = Log::with_writer(Path::new("tiny/x.out"), Box::new(w), true, false);
        log.write_header(&["test".into()]).unwrap();
        let dt = 0.0125;
        let mut first_err = None;
        for k in 0..8000 {
            let t = k as f64 * dt;
            if let Err(e) = log.write_row(&row(t)) {
                first_err.get_or_insert((t, e.to_string()));
                // Once failed, every later row fails too.
                assert!(log.write_row(&row(t + dt)).is_err());
                break;
            }
        }
        let (t_err, msg) = first_err.expect("the full disk was never reported");
        assert!(msg.contains("No space"), "{msg}");
        // The rows that reached the disk end where the room ended; the error came at most one
        // flush interval after the last row that fitted.
        let kept = got.lock().unwrap();
        // The "disk" ends in a complete row; the time of that row:
        let text = String::from_utf8_lossy(&kept);
        assert!(text.ends_with('\n'), "a cut row was left on the full disk");
        let whole = &text[..text.len() - 1];
        let t_kept: f64 = whole
            .rsplit('\n')
            .next()
            .unwrap()
            .split('\t')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            t_err - t_kept <= FLUSH_INTERVAL_S + 2.0 * dt,
            "error at {t_err} s, rows kept to {t_kept} s"
        );
    }

    #[test]
    fn rows_are_written_out_whole_each_simulated_second() {
        let got = Arc::new(Mutex::new(Vec::new()));
        let w = Filling {
            room: usize::MAX / 2,
            got: got.clone(),
        };
        let mut log = Log::with_writer(Path::new("x.out"), Box::new(w), false, false);
        log.write_header(&[]).unwrap();
        let dt = 0.0125;
        for k in 0..=1000 {
            let t = k as f64 * dt;
            log.write_row(&row(t)).unwrap();
            let g = got.lock().unwrap();
            assert_eq!(*g.last().unwrap(), b'\n', "a partial row reached the file");
            let last = g[..g.len() - 1].rsplit(|&c| c == b'\n').next().unwrap();
            let t_file: f64 = std::str::from_utf8(last)
                .unwrap()
                .split('\t')
                .next()
                .unwrap()
                .parse()
                .unwrap_or(-1.0);
            assert!(
                t - t_file < FLUSH_INTERVAL_S,
                "at t = {t} s the file ends at {t_file} s"
            );
        }
    }

    /// On a file system that allocates ahead (ext4, XFS, Btrfs, tmpfs), the log's file has
    /// room set aside past its rows while the log runs ([`Sink::reserve`]), its length is
    /// the rows' alone, and `finish` frees the room; on any file system the bytes are those
    /// of the same log on a sink that reserves nothing.
    #[cfg(target_os = "linux")]
    #[allow(unsafe_code)]
    #[test]
    fn the_file_is_reserved_ahead_while_the_log_runs_and_freed_when_it_finishes() {
        use std::os::unix::ffi::OsStrExt;
        use std::os::unix::fs::MetadataExt;
        let dir = std::env::temp_dir().join(format!("hydropitch-reserve-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("r.out");
        let magic = {
            let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).unwrap();
            // SAFETY: statfs is plain data (zero is a valid value of it); statfs(2) is given
            // a NUL-terminated path and that record to fill.
            let mut st: libc::statfs = unsafe { std::mem::zeroed() };
            assert_eq!(unsafe { libc::statfs(c.as_ptr(), &mut st) }, 0);
            st.f_type as i64
        };
        // ext4, XFS, tmpfs, Btrfs.
        let allocates_ahead = [0xEF53, 0x5846_5342, 0x0102_1994, 0x9123_683E].contains(&magic);

        let title = ["title".to_string()];
        let mut log = Log::create(&path, true, &title).unwrap();
        let got = Arc::new(Mutex::new(Vec::new()));
        let sink = Filling {
            room: usize::MAX,
            got: got.clone(),
        };
        let mut plain = Log::with_writer(&path, Box::new(sink), true, false);
        plain.write_header(&title).unwrap();
        for k in 0..700 {
            let r = row(k as f64 * 0.005);
            log.write_row(&r).unwrap();
            plain.write_row(&r).unwrap();
        }
        let m = std::fs::metadata(&path).unwrap();
        assert_eq!(m.len(), log.written_bytes, "the length is the rows' alone");
        assert!(
            m.len() > 0 && !log.buf.is_empty(),
            "rows written and rows buffered"
        );
        if allocates_ahead {
            assert!(
                m.blocks() * 512 >= RESERVE_BYTES,
                "{} bytes allocated for {} written: nothing set aside",
                m.blocks() * 512,
                m.len()
            );
        } else {
            eprintln!("file system {magic:#x}: not known to allocate ahead; bytes checked only");
        }
        log.finish().unwrap();
        plain.finish().unwrap();
        let m = std::fs::metadata(&path).unwrap();
        if allocates_ahead {
            assert!(
                m.blocks() * 512 < m.len() + 64 * 1024,
                "{} bytes allocated for {} written after finish",
                m.blocks() * 512,
                m.len()
            );
        }
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.len() as u64, log.written_bytes);
        assert!(
            bytes == *got.lock().unwrap(),
            "the bytes differ from the plain sink's"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn header_of(hydraulic: bool) -> String {
        let dir = std::env::temp_dir().join(format!("hydropitch-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("h{hydraulic}.out"));
        let mut log = Log::create(&path, hydraulic, &["title".to_string()]).unwrap();
        log.finish().unwrap();
        std::fs::read_to_string(&path).unwrap()
    }

    /// A binary log of `k` rows at DT = 12.5 ms whose generator speed ramps, in `dir`.
    fn binary_log(dir: &Path, k: usize) -> (PathBuf, Log) {
        std::fs::create_dir_all(dir).unwrap();
        let path = dir.join("b.hydropitch.outb");
        let mut log = Log::create_as(
            &path,
            true,
            false,
            false,
            &["title".into()],
            crate::output::outfile::OutFormat::Binary,
        )
        .unwrap();
        for i in 0..k {
            let mut r = row(i as f64 * 0.0125);
            r.gen_speed_radps = 100.0 + i as f64 * 0.01;
            log.write_row(&r).unwrap();
        }
        (path, log)
    }

    #[test]
    fn a_binary_log_is_openfasts_outb_after_the_final_call_and_its_rows_file_goes() {
        let dir = std::env::temp_dir().join(format!("hydropitch-binlog-{}", std::process::id()));
        let (path, mut log) = binary_log(&dir, 400);
        let rows = rows_path(&path);
        assert!(
            rows.is_file() && !path.exists(),
            "rows are kept aside until the end"
        );
        log.finish().unwrap();
        drop(log);
        assert!(
            !rows.exists(),
            "the .rows file is removed once the .outb holds every row"
        );
        let f = crate::output::outfile::OutFile::read(&path).unwrap();
        let (names, units): (Vec<String>, Vec<&str>) = channels(true).into_iter().unzip();
        assert_eq!(f.names, names);
        assert_eq!(f.units, units);
        assert_eq!(f.rows.len(), 400);
        let g = f.find("GenSpeed").unwrap();
        for (i, r) in f.rows.iter().enumerate() {
            assert!((r[0] - i as f64 * 0.0125).abs() < 1e-12);
            let want = (100.0 + i as f64 * 0.01) * RPM_PER_RADPS;
            // Half an int16 level of the 38-rpm range.
            assert!(
                (r[g] - want).abs() <= 0.5 * 4.0 * RPM_PER_RADPS / 65535.0 * 1.01,
                "{} {want}",
                r[g]
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_host_that_dies_leaves_every_row_written_out_and_log_outb_recovers_them() {
        let dir =
            std::env::temp_dir().join(format!("hydropitch-binlog-dead-{}", std::process::id()));
        // 2.5 simulated seconds: rows are written out each second, the last half second is
        // still buffered when the host dies (no final call, no drop).
        let (path, log) = binary_log(&dir, 201);
        std::mem::forget(log);
        assert!(!path.exists());
        let n = outb_from_rows(&rows_path(&path), &path).unwrap();
        assert_eq!(n, 161, "rows up to the last write-out, t = 2 s");
        let f = crate::output::outfile::OutFile::read(&path).unwrap();
        assert_eq!(f.rows.len(), 161);
        assert!((f.rows[160][0] - 2.0).abs() < 1e-12);
        // A host whose step changes cannot be written in OpenFAST's layout: the error says so.
        let p2 = dir.join("c.hydropitch.outb");
        let mut log = Log::create_as(
            &p2,
            true,
            false,
            false,
            &[],
            crate::output::outfile::OutFormat::Binary,
        )
        .unwrap();
        for t in [0.0, 0.0125, 0.025, 0.05] {
            log.write_row(&row(t)).unwrap();
        }
        let e = log.finish().unwrap_err().to_string();
        assert!(
            e.contains("row 2") && e.contains("off the time step"),
            "{e}"
        );
        drop(log);
        assert!(
            rows_path(&p2).exists(),
            "the rows stay when the .outb cannot be written"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_legend_explains_only_columns_the_log_has() {
        let ideal = header_of(false);
        assert!(
            !ideal.contains("Fault") && !ideal.contains("EIEBP"),
            "ideal-actuator log explains columns it does not have:\n{ideal}"
        );
        let hyd = header_of(true);
        assert!(hyd.contains("Fault<b> is a bitmask"), "{hyd}");
        let names = channels(true);
        for c in ["Fault1", "EIEBP3"] {
            assert!(names.iter().any(|(n, _)| n == c), "{c}");
        }
    }

    /// Every row's bytes are std's formatting of the documented formats: `{:.6}` time,
    /// `{:.6e}` generator speed and torque, `{:.8e}` commands and blade channels, and the
    /// detector's and reactions' cells as their [`Cell`] says (`{:.6e}`, `{:.4}`, `{}`),
    /// on random values of every magnitude and sign, zeros of both signs, and a few
    /// non-finite and huge values (the rare paths, and rows longer than their room).
    #[test]
    fn rows_are_the_standard_librarys_bytes_of_each_channels_format() {
        let mut next = crate::output::numfmt::xorshift64(0xC0FF_EE00_1234_5678);
        let mut value = move |k: usize| -> f64 {
            let r = next();
            match (r >> 56) % 16 {
                0 => 0.0,
                1 => -0.0,
                2 if k % 5 == 0 => [f64::NAN, f64::INFINITY, -1e300, f64::MAX][(r % 4) as usize],
                3 => f64::from_bits(r),
                _ => {
                    let m = 1.0 + (r >> 11) as f64 / (1u64 << 53) as f64 * 9.0;
                    let s = if r & 1 == 0 { 1.0 } else { -1.0 };
                    s * m * 10f64.powi(((r >> 3) % 40) as i32 - 20)
                }
            }
        };
        let got = Arc::new(Mutex::new(Vec::new()));
        let w = Filling {
            room: usize::MAX / 2,
            got: got.clone(),
        };
        let mut log =
            Log::with_writer(Path::new("x.out"), Box::new(w), true, true).with_reactions(true);
        let mut want = String::new();
        // The kept cells (GenTq; each blade's MA and Fault) see values with the bits of the
        // row before, and values that differ from them by the sign of a zero, one ulp, a
        // power of ten, or are longer than a kept cell (a three-digit exponent) or non-finite.
        let (mut torque, mut moment, mut fault) = (0.0f64, [0.0f64; 3], [0u32; 3]);
        let sticky = |j: usize, prev: f64, fresh: f64| match j % 7 {
            0 => [prev * 10.0, -1.234_567_89e-97, f64::NAN, 0.0, -0.0][(j / 7) % 5],
            1..=3 => prev,
            4 => -prev,
            5 => f64::from_bits(prev.to_bits() ^ 1),
            _ => fresh,
        };
        for k in 0..3000 {
            let mut f = || value(k);
            let mut blades: [BladeSnapshot; 3] = std::array::from_fn(|_| BladeSnapshot {
                beta_rad: f(),
                beta_dot_radps: f(),
                x_vs_m: f(),
                u_v: f(),
                p_a_pa: f(),
                p_b_pa: f(),
                x_p_m: f(),
                m_a_nm: f(),
                fault_code: (f().abs() * 1e3) as u32 % 16,
                e_iebp_rad2s: f(),
            });
            for (b, s) in blades.iter_mut().enumerate() {
                s.m_a_nm = sticky(k / 2 + b, moment[b], s.m_a_nm);
                if (k + b) % 3 != 0 {
                    s.fault_code = fault[b];
                }
            }
            // Blades alike (a collective command on healthy actuators) print as copies of
            // the previous blade's bytes: all three, the last two, and two that differ only by
            // the sign of a zero (which prints differently).
            match k % 4 {
                0 => blades = [blades[0]; 3],
                1 => blades[2] = blades[1],
                2 => {
                    blades[1] = blades[0];
                    blades[0].beta_rad = 0.0;
                    blades[1].beta_rad = -0.0;
                }
                _ => {}
            }
            let mut detector: [DetectorRow; 3] = std::array::from_fn(|_| DetectorRow {
                residual_m: f(),
                stat_fraction: f(),
                alarm: (f().abs() * 1e3) as u32 % 2,
                fault_class: (f().abs() * 1e3) as u32 % 20,
                est_spool_m: f(),
                est_k_u_m_per_v: f(),
                est_friction_mps2: f(),
            });
            // The detector's normal state: Alarm, FaultClass and the estimates all +0 (one
            // copy of their bytes), on half the blades; on half of those one of them differs
            // from +0 by a sign of zero, the least subnormal, a flag or a class (cells of
            // their own).
            for (b, d) in detector.iter_mut().enumerate() {
                let j = k + b;
                if j % 4 < 2 {
                    (d.alarm, d.fault_class) = (0, 0);
                    (d.est_spool_m, d.est_k_u_m_per_v, d.est_friction_mps2) = (0.0, 0.0, 0.0);
                }
                if j % 4 == 1 {
                    match (j / 4) % 7 {
                        0 => d.est_spool_m = -0.0,
                        1 => d.est_k_u_m_per_v = -0.0,
                        2 => d.est_friction_mps2 = -0.0,
                        3 => d.est_friction_mps2 = f64::from_bits(1),
                        4 => d.alarm = 1,
                        5 => d.fault_class = 8,
                        _ => d.est_spool_m = 1e-7,
                    }
                }
            }
            let reactions = std::array::from_fn(|_| ReactionRow {
                pi_gain: f(),
                friction_mps2: f(),
                shutdown: (f().abs() * 1e3) as u32 % 2,
            });
            let r = Row {
                time_s: f(),
                gen_speed_radps: f(),
                gen_torque_nm: sticky(k, torque, f()),
                beta_cmd_rad: match k % 3 {
                    0 => [f(); 3],
                    1 => {
                        let v = f();
                        [v, -v, -v]
                    }
                    _ => [f(), f(), f()],
                },
                beta_meas_rad: [f(), f(), f()],
                blades: Some(&blades),
                detector: (k % 7 != 3).then_some(&detector),
                reactions: (k % 5 != 2).then_some(&reactions),
            };
            log.write_row(&r).unwrap();
            torque = r.gen_torque_nm;
            moment = blades.map(|s| s.m_a_nm);
            fault = blades.map(|s| s.fault_code);
            let e8 = |v: f64| format!("\t{v:.8e}");
            let t = r.time_s;
            want.push_str(&format!(
                "{t:.6}\t{:.6e}\t{:.6e}",
                r.gen_speed_radps * RPM_PER_RADPS,
                r.gen_torque_nm * 1e-3
            ));
            for v in r.beta_cmd_rad {
                want.push_str(&e8(v.to_degrees()));
            }
            for b in &blades {
                for v in blade_values(b) {
                    want.push_str(&e8(v));
                }
            }
            let std_cell = |c: Cell| match c {
                Cell::Exp6(v) => format!("\t{v:.6e}"),
                Cell::Fixed4(v) => format!("\t{v:.4}"),
                Cell::Count(n) => format!("\t{n}"),
            };
            for d in r.detector.copied().unwrap_or_default() {
                for c in &DETECTOR_COLUMNS {
                    want.push_str(&std_cell((c.cell)(&d)));
                }
            }
            for d in r.reactions.copied().unwrap_or_default() {
                for c in &REACTION_COLUMNS {
                    want.push_str(&std_cell((c.cell)(&d)));
                }
            }
            want.push('\n');
        }
        log.finish().unwrap();
        let got = got.lock().unwrap();
        let got = std::str::from_utf8(&got).unwrap();
        for (n, (g, w)) in got.lines().zip(want.lines()).enumerate() {
            assert_eq!(g, w, "row {n}");
        }
        assert_eq!(got, want);
    }
}
