//! The NREL 5-MW rotor performance surfaces C_p, C_t, C_q(λ, β) and their bilinear
//! interpolation.
//!
//! The table is ROSCO's `Cp_Ct_Cq.NREL5MW.txt` (see `fixtures/README.md`), embedded in the
//! binary so that `simulate` needs no file at run time. Pitch is read in degrees (the file's
//! unit) and kept in radians; tip-speed ratio λ = Ω R / V is dimensionless.
//!
//! Outside the tabulated range (β from −5° to 30°, λ from 2 to 14.5) the value at the nearest
//! edge is used (clamping, no extrapolation); `docs/design/simulator.md` says where this matters.

use std::sync::LazyLock;

/// The embedded NREL 5-MW table text.
pub const NREL5MW_TABLE_TEXT: &str = include_str!("../../../fixtures/rotor/Cp_Ct_Cq.NREL5MW.txt");

static NREL5MW: LazyLock<RotorTable> = LazyLock::new(|| {
    RotorTable::parse(NREL5MW_TABLE_TEXT, "built-in Cp_Ct_Cq.NREL5MW.txt")
        .expect("the embedded NREL 5-MW table parses")
});

/// One of the three coefficient surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coefficient {
    Power,
    Thrust,
    Torque,
}

/// Rotor coefficient surfaces on a (λ, β) grid.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorTable {
    /// Blade pitch grid (rad), increasing.
    pub pitch_rad: Vec<f64>,
    /// Tip-speed-ratio grid (–), increasing.
    pub tsr: Vec<f64>,
    /// Row-major [tsr][pitch].
    cp: Vec<f64>,
    ct: Vec<f64>,
    cq: Vec<f64>,
    /// Where to start looking for a value's cell on each grid ([`locate`]).
    tsr_start: CellGuess,
    pitch_start: CellGuess,
}

/// Where a value lies on one of the table's grids: the cell's lower node and the fraction of
/// the way to the next (0 and 1 at the clamped edges), as the bilinear interpolation uses it.
/// Found once ([`RotorTable::tsr_cell`], [`RotorTable::pitch_cell`]) and used for every
/// surface and every evaluation at that value (a blade's pitch is held over an interval).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridCell {
    index: usize,
    frac: f64,
}

/// The cell a value would lie in if its grid were uniform: the first guess of [`locate`],
/// which then steps to the true cell (the NREL 5-MW grids are uniform, so it is nearly always
/// right at once).
#[derive(Clone, Copy, Debug, PartialEq)]
struct CellGuess {
    first_node: f64,
    cells_per_unit: f64,
}

impl CellGuess {
    fn of(g: &[f64]) -> CellGuess {
        CellGuess {
            first_node: g[0],
            cells_per_unit: (g.len() - 1) as f64 / (g[g.len() - 1] - g[0]),
        }
    }
}

/// Why a rotor table was rejected; `what` names the source, `line` is 1-based.
#[derive(Clone, Debug, PartialEq)]
pub enum TableError {
    NotNumber {
        what: String,
        line: usize,
        text: String,
    },
    NumbersBeforeBlock {
        what: String,
        line: usize,
    },
    NoPitchVector {
        what: String,
    },
    NoTsrVector {
        what: String,
    },
    /// The `grid` ("pitch" or "TSR") vector is shorter than 2 or not increasing.
    Grid {
        what: String,
        grid: &'static str,
    },
    /// The `matrix` ("power", "thrust", "torque") has `rows` rows for `tsr` TSR values.
    MatrixRows {
        what: String,
        matrix: &'static str,
        rows: usize,
        tsr: usize,
    },
    /// Row `row` (1-based) of `matrix` has `values` entries for `pitch` pitch angles.
    MatrixRow {
        what: String,
        matrix: &'static str,
        row: usize,
        values: usize,
        pitch: usize,
    },
}

impl std::fmt::Display for TableError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use TableError::*;
        match self {
            NotNumber { what, line, text } => {
                write!(f, "{what}: line {line}: \"{text}\" is not a finite number")
            }
            NumbersBeforeBlock { what, line } => {
                write!(f, "{what}: line {line}: numbers before any block header")
            }
            NoPitchVector { what } => write!(f, "{what}: no pitch angle vector"),
            NoTsrVector { what } => write!(f, "{what}: no TSR vector"),
            Grid { what, grid } => write!(
                f,
                "{what}: the {grid} vector must have at least two strictly increasing entries"
            ),
            MatrixRows { what, matrix, rows, tsr } => write!(
                f,
                "{what}: {matrix} coefficient matrix has {rows} rows for {tsr} TSR values"
            ),
            MatrixRow { what, matrix, row, values, pitch } => write!(
                f,
                "{what}: {matrix} coefficient matrix row {row} has {values} values for {pitch} pitch angles"
            ),
        }
    }
}

impl std::error::Error for TableError {}

fn numbers(line: &str, what: &str, lineno: usize) -> Result<Vec<f64>, TableError> {
    line.split_whitespace()
        .map(|s| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| TableError::NotNumber {
                    what: what.into(),
                    line: lineno,
                    text: s.into(),
                })
        })
        .collect()
}

impl RotorTable {
    /// The built-in NREL 5-MW table.
    pub fn nrel5mw() -> &'static RotorTable {
        &NREL5MW
    }

    /// Parse ROSCO's text format: `#` comment lines name the blocks (pitch vector, TSR
    /// vector, wind speed, then the power, thrust and torque matrices, rows = TSR, columns =
    /// pitch). `what` names the source in errors.
    pub fn parse(text: &str, what: &str) -> Result<RotorTable, TableError> {
        let w = || what.to_string();
        #[derive(PartialEq)]
        enum Block {
            None,
            Pitch,
            Tsr,
            Wind,
            Matrix(usize),
        }
        let mut block = Block::None;
        let mut pitch_deg: Option<Vec<f64>> = None;
        let mut tsr: Option<Vec<f64>> = None;
        let mut mats: [Vec<Vec<f64>>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for (i, line) in text.lines().enumerate() {
            let l = line.trim();
            if let Some(c) = l.strip_prefix('#') {
                let c = c.to_ascii_lowercase();
                block = if c.contains("pitch angle vector") {
                    Block::Pitch
                } else if c.contains("tsr vector") {
                    Block::Tsr
                } else if c.contains("wind speed vector") {
                    Block::Wind
                } else if c.contains("power coefficient") {
                    Block::Matrix(0)
                } else if c.contains("thrust coefficient") {
                    Block::Matrix(1)
                } else if c.contains("torque coefficient") {
                    Block::Matrix(2)
                } else {
                    block
                };
                continue;
            }
            if l.is_empty() {
                continue;
            }
            let v = numbers(l, what, i + 1)?;
            match block {
                Block::Pitch => pitch_deg = Some(v),
                Block::Tsr => tsr = Some(v),
                Block::Wind => {}
                Block::Matrix(k) => mats[k].push(v),
                Block::None => {
                    return Err(TableError::NumbersBeforeBlock {
                        what: w(),
                        line: i + 1,
                    })
                }
            }
        }
        let pitch_deg = pitch_deg.ok_or_else(|| TableError::NoPitchVector { what: w() })?;
        let tsr = tsr.ok_or_else(|| TableError::NoTsrVector { what: w() })?;
        for (name, g) in [("pitch", &pitch_deg), ("TSR", &tsr)] {
            if g.len() < 2 || g.windows(2).any(|w| w[1] <= w[0]) {
                return Err(TableError::Grid {
                    what: w(),
                    grid: name,
                });
            }
        }
        let names = ["power", "thrust", "torque"];
        let mut flat: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for k in 0..3 {
            if mats[k].len() != tsr.len() {
                return Err(TableError::MatrixRows {
                    what: w(),
                    matrix: names[k],
                    rows: mats[k].len(),
                    tsr: tsr.len(),
                });
            }
            for (r, row) in mats[k].iter().enumerate() {
                if row.len() != pitch_deg.len() {
                    return Err(TableError::MatrixRow {
                        what: w(),
                        matrix: names[k],
                        row: r + 1,
                        values: row.len(),
                        pitch: pitch_deg.len(),
                    });
                }
                flat[k].extend_from_slice(row);
            }
        }
        let [cp, ct, cq] = flat;
        let pitch_rad: Vec<f64> = pitch_deg.iter().map(|d| d.to_radians()).collect();
        Ok(RotorTable {
            tsr_start: CellGuess::of(&tsr),
            pitch_start: CellGuess::of(&pitch_rad),
            pitch_rad,
            tsr,
            cp,
            ct,
            cq,
        })
    }

    /// Bilinear interpolation of one surface at (λ, β), clamped to the grid edges.
    pub fn coefficient(&self, c: Coefficient, tsr: f64, pitch_rad: f64) -> f64 {
        self.at(c, self.tsr_cell(tsr), self.pitch_cell(pitch_rad))
    }

    /// The cell of tip-speed ratio `tsr` on the table's grid (clamped to its edges).
    #[inline]
    pub fn tsr_cell(&self, tsr: f64) -> GridCell {
        locate(&self.tsr, self.tsr_start, tsr)
    }

    /// The cell of pitch angle `pitch_rad` on the table's grid (clamped to its edges).
    #[inline]
    pub fn pitch_cell(&self, pitch_rad: f64) -> GridCell {
        locate(&self.pitch_rad, self.pitch_start, pitch_rad)
    }

    /// Bilinear interpolation of one surface in the cells `tsr` and `pitch` (from this
    /// table's [`RotorTable::tsr_cell`], [`RotorTable::pitch_cell`]): the same value as
    /// [`RotorTable::coefficient`] at the values those cells were found for.
    #[inline]
    pub fn at(&self, c: Coefficient, tsr: GridCell, pitch: GridCell) -> f64 {
        let m = match c {
            Coefficient::Power => &self.cp,
            Coefficient::Thrust => &self.ct,
            Coefficient::Torque => &self.cq,
        };
        let (i, fi) = (tsr.index, tsr.frac);
        let (j, fj) = (pitch.index, pitch.frac);
        let n = self.pitch_rad.len();
        let at = |r: usize, c: usize| m[r * n + c];
        let lo = at(i, j) * (1.0 - fj) + at(i, j + 1) * fj;
        let hi = at(i + 1, j) * (1.0 - fj) + at(i + 1, j + 1) * fj;
        lo * (1.0 - fi) + hi * fi
    }

    pub fn cp(&self, tsr: f64, pitch_rad: f64) -> f64 {
        self.coefficient(Coefficient::Power, tsr, pitch_rad)
    }
    pub fn ct(&self, tsr: f64, pitch_rad: f64) -> f64 {
        self.coefficient(Coefficient::Thrust, tsr, pitch_rad)
    }
    pub fn cq(&self, tsr: f64, pitch_rad: f64) -> f64 {
        self.coefficient(Coefficient::Torque, tsr, pitch_rad)
    }

    /// The tabulated value at grid node (tsr index, pitch index), for tests.
    pub fn node(&self, c: Coefficient, i_tsr: usize, j_pitch: usize) -> f64 {
        let m = match c {
            Coefficient::Power => &self.cp,
            Coefficient::Thrust => &self.ct,
            Coefficient::Torque => &self.cq,
        };
        m[i_tsr * self.pitch_rad.len() + j_pitch]
    }
}

/// Cell index and fraction of `x` on the strictly increasing grid `g`, clamped to the edges.
fn locate(g: &[f64], start: CellGuess, x: f64) -> GridCell {
    let n = g.len();
    if x.is_nan() || x <= g[0] {
        // NaN falls to the first cell.
        return GridCell {
            index: 0,
            frac: 0.0,
        };
    }
    if x >= g[n - 1] {
        return GridCell {
            index: n - 2,
            frac: 1.0,
        };
    }
    // g[0] < x < g[n-1]: exactly one i has g[i] ≤ x < g[i+1]. Start where a uniform grid
    // would have it and step to it (both loops stop inside the grid by those bounds).
    let mut i = (((x - start.first_node) * start.cells_per_unit) as usize).min(n - 2);
    while g[i] > x {
        i -= 1;
    }
    while g[i + 1] <= x {
        i += 1;
    }
    GridCell {
        index: i,
        frac: (x - g[i]) / (g[i + 1] - g[i]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_table_has_the_documented_grid() {
        let t = RotorTable::nrel5mw();
        assert_eq!(t.pitch_rad.len(), 36);
        assert_eq!(t.tsr.len(), 26);
        assert!((t.pitch_rad[0].to_degrees() + 5.0).abs() < 1e-12);
        assert!((t.pitch_rad[35].to_degrees() - 30.0).abs() < 1e-12);
        assert_eq!(t.tsr[0], 2.0);
        assert_eq!(t.tsr[25], 14.5);
    }

    #[test]
    fn interpolation_hits_nodes_and_is_linear_between_them() {
        let t = RotorTable::nrel5mw();
        // Node (TSR 7.5, pitch 0 deg) is row 11, column 5 of the file's power matrix: 0.465861.
        let cp = t.cp(7.5, 0.0);
        assert!((cp - 0.465861).abs() < 1e-12, "{cp}");
        // Midway in both directions = mean of the four corners.
        let (i, j) = (10, 17);
        let mid = t.cq(
            0.5 * (t.tsr[i] + t.tsr[i + 1]),
            0.5 * (t.pitch_rad[j] + t.pitch_rad[j + 1]),
        );
        let want = 0.25
            * (t.node(Coefficient::Torque, i, j)
                + t.node(Coefficient::Torque, i + 1, j)
                + t.node(Coefficient::Torque, i, j + 1)
                + t.node(Coefficient::Torque, i + 1, j + 1));
        assert!((mid - want).abs() < 1e-12);
    }

    #[test]
    fn the_cell_search_finds_the_cell_a_binary_search_finds() {
        // The first cell k − 1 with g[k] > x (a binary search), against the guess-and-step
        // search: on the table's uniform grids (nodes, between nodes, ulps either side of a
        // node, outside) and on an uneven grid.
        fn reference(g: &[f64], x: f64) -> (usize, f64) {
            let n = g.len();
            if x.is_nan() || x <= g[0] {
                return (0, 0.0);
            }
            if x >= g[n - 1] {
                return (n - 2, 1.0);
            }
            let i = g.partition_point(|&v| v <= x) - 1;
            (i, (x - g[i]) / (g[i + 1] - g[i]))
        }
        let t = RotorTable::nrel5mw();
        let uneven = [-1.0, -0.9, 0.0, 0.001, 0.5, 3.0, 3.1, 40.0];
        for g in [&t.tsr[..], &t.pitch_rad[..], &uneven[..]] {
            let start = CellGuess::of(g);
            let (lo, hi) = (g[0], g[g.len() - 1]);
            let mut xs = vec![
                f64::NAN,
                lo - 1.0,
                hi + 1.0,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            for &v in g {
                for u in [-2i64, -1, 0, 1, 2] {
                    xs.push(f64::from_bits((v.to_bits() as i64 + u) as u64));
                }
                xs.push(-v);
            }
            for k in 0..=10_000 {
                xs.push(lo - 0.1 + (hi - lo + 0.2) * k as f64 / 10_000.0);
            }
            for x in xs {
                let c = locate(g, start, x);
                let (i, f) = reference(g, x);
                assert_eq!((c.index, c.frac.to_bits()), (i, f.to_bits()), "x = {x:e}");
            }
        }
    }

    #[test]
    fn outside_the_grid_the_edge_value_is_used() {
        let t = RotorTable::nrel5mw();
        let edge = t.cq(5.0, 30f64.to_radians());
        assert_eq!(t.cq(5.0, 80f64.to_radians()), edge);
        assert_eq!(t.ct(20.0, 0.0), t.ct(14.5, 0.0));
        assert_eq!(t.ct(f64::NAN, 0.0), t.ct(2.0, 0.0));
    }

    #[test]
    fn the_surfaces_are_consistent_cp_equals_tsr_times_cq() {
        // C_p = λ C_q holds for the source data to its printed precision (6 decimals on C_q,
        // so relative 0.2 %, or 1e-4 for |C_p| < 0.05).
        let t = RotorTable::nrel5mw();
        let mut worst = 0.0f64;
        for (i, &l) in t.tsr.iter().enumerate() {
            for j in 0..t.pitch_rad.len() {
                let cp = t.node(Coefficient::Power, i, j);
                let cq = t.node(Coefficient::Torque, i, j);
                worst = worst.max((cp - l * cq).abs() / cp.abs().max(0.05));
            }
        }
        assert!(worst < 2e-3, "max |Cp - λ Cq| / max(|Cp|, 0.05) = {worst}");
    }

    #[test]
    fn peak_power_coefficient_is_the_published_one() {
        // Jonkman et al. 2009 (NREL/TP-500-38060) §9: peak C_p 0.482 at λ = 7.55, β = 0.
        let t = RotorTable::nrel5mw();
        let mut best = (0.0, 0.0, 0.0);
        let mut l = 6.0;
        while l < 9.0 {
            let mut b = -2.0f64;
            while b < 2.0 {
                let cp = t.cp(l, b.to_radians());
                if cp > best.0 {
                    best = (cp, l, b);
                }
                b += 0.25;
            }
            l += 0.05;
        }
        println!("peak Cp {:.4} at λ {:.2}, β {:.2}°", best.0, best.1, best.2);
        assert!((best.0 - 0.482).abs() < 0.02 && (best.1 - 7.55).abs() < 0.6);
    }

    #[test]
    fn malformed_tables_are_rejected_with_the_line() {
        let e = RotorTable::parse("# Pitch angle vector\n0 1 x\n", "t.txt")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.txt") && e.contains("line 2") && e.contains("\"x\""),
            "{e}"
        );
        let e = RotorTable::parse(
            "# Pitch angle vector\n0 1\n# TSR vector\n2 3\n# Power coefficient\n1 2\n",
            "t.txt",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("power coefficient matrix has 1 rows"), "{e}");
    }
}
