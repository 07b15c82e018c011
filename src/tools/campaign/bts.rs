//! The TurbSim binary full-field file (`.bts`): its header, the checks that a box is complete
//! and long enough for a case, and the hub-height speed statistics. Reads files only.

use std::path::Path;

/// The header of a TurbSim binary full-field file (TurbSim's `WrBinTURBSIM`: little-endian
/// int16 ID, int32 NumGrid_Z, NumGrid_Y, tower points, time steps, float32 dz, dy, dt, hub
/// mean speed, hub height, grid bottom, then slope and offset of u, v, w, an int32 description
/// length and the description; then int16 u, v, w per grid point (y fastest) and tower point
/// per time step).
#[derive(Clone, Debug, PartialEq)]
pub struct BtsHeader {
    /// 8 = periodic, 7 = not.
    pub id: i16,
    pub nz: u32,
    pub ny: u32,
    pub n_tower: u32,
    pub nt: u32,
    pub dz_m: f32,
    pub dy_m: f32,
    pub dt_s: f32,
    pub u_hub_mps: f32,
    pub hub_height_m: f32,
    pub z_bottom_m: f32,
    /// (slope, offset) of u, v, w: velocity = (int16 − offset) / slope.
    pub scale: [(f32, f32); 3],
    pub description: String,
}

const FIXED_HEADER: usize = 70;

/// A `.bts` file that cannot be used; `what` is its path.
#[derive(Debug)]
pub struct BtsError {
    pub what: String,
    pub problem: BtsProblem,
}

/// What is wrong with a `.bts` ([`BtsError`]).
#[derive(Debug)]
pub enum BtsProblem {
    Open(std::io::Error),
    Read(std::io::Error),
    Io(std::io::Error),
    /// Fewer bytes than the fixed header.
    ShortHeader {
        bytes: usize,
    },
    /// Not 7 (non-periodic) or 8 (periodic).
    FileId(i16),
    NegativeCount {
        name: &'static str,
        value: i32,
    },
    NonFinite,
    NegativeDescriptionLength(i32),
    TruncatedHeader,
    /// The size is not what the header implies.
    Incomplete {
        bytes: u64,
        header: Box<BtsHeader>,
    },
    /// No grid, fewer than two steps, or a non-positive time step or hub speed.
    Degenerate(Box<BtsHeader>),
    /// A non-periodic box that serves less than the case's duration.
    TooShort {
        header: Box<BtsHeader>,
        duration_s: f64,
    },
}

impl std::fmt::Display for BtsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = &self.what;
        match &self.problem {
            BtsProblem::Open(e) => write!(f, "'{what}': cannot open: {e}"),
            BtsProblem::Read(e) => write!(f, "'{what}': cannot read: {e}"),
            BtsProblem::Io(e) => write!(f, "'{what}': {e}"),
            BtsProblem::ShortHeader { bytes } => {
                write!(f, "'{what}': {bytes} bytes, shorter than a TurbSim header")
            }
            BtsProblem::FileId(id) => write!(
                f,
                "'{what}': file ID {id} is not a TurbSim full-field file (7 or 8)"
            ),
            BtsProblem::NegativeCount { name, value } => {
                write!(f, "'{what}': negative {name} {value} in the header")
            }
            BtsProblem::NonFinite => write!(f, "'{what}': non-finite number in the header"),
            BtsProblem::NegativeDescriptionLength(len) => {
                write!(f, "'{what}': negative description length {len}")
            }
            BtsProblem::TruncatedHeader => write!(f, "'{what}': truncated in its header"),
            BtsProblem::Incomplete { bytes, header: h } => write!(
                f,
                "'{what}' is incomplete: {bytes} bytes, its header ({} x {} grid, {} tower points, {} steps) implies {}",
                h.nz,
                h.ny,
                h.n_tower,
                h.nt,
                h.file_bytes()
            ),
            BtsProblem::Degenerate(h) => write!(
                f,
                "'{what}': empty or degenerate box (grid {} x {}, {} steps, dt {} s, hub speed {} m/s)",
                h.nz, h.ny, h.nt, h.dt_s, h.u_hub_mps
            ),
            BtsProblem::TooShort { header: h, duration_s } => write!(
                f,
                "'{what}' spans {:.3} s, which serves {:.3} s of simulation (InflowWind starts half a grid width, {:.3} s, ahead); the case needs {duration_s} s",
                h.span_s(),
                h.serves_s(),
                h.span_s() - h.serves_s()
            ),
        }
    }
}

impl std::error::Error for BtsError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.problem {
            BtsProblem::Open(e) | BtsProblem::Read(e) | BtsProblem::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl BtsHeader {
    fn parse(b: &[u8], what: &str) -> Result<BtsHeader, BtsError> {
        let err = |problem| BtsError {
            what: what.to_string(),
            problem,
        };
        if b.len() < FIXED_HEADER {
            return Err(err(BtsProblem::ShortHeader { bytes: b.len() }));
        }
        let i16_at = |o: usize| i16::from_le_bytes([b[o], b[o + 1]]);
        let i32_at = |o: usize| i32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        let f32_at = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        let id = i16_at(0);
        if id != 7 && id != 8 {
            return Err(err(BtsProblem::FileId(id)));
        }
        let count = |o: usize, name: &'static str| -> Result<u32, BtsError> {
            u32::try_from(i32_at(o)).map_err(|_| {
                err(BtsProblem::NegativeCount {
                    name,
                    value: i32_at(o),
                })
            })
        };
        let f: Vec<f32> = (0..12).map(|k| f32_at(18 + 4 * k)).collect();
        if f.iter().any(|x| !x.is_finite()) {
            return Err(err(BtsProblem::NonFinite));
        }
        let len = i32_at(66);
        let len =
            usize::try_from(len).map_err(|_| err(BtsProblem::NegativeDescriptionLength(len)))?;
        let description = b
            .get(FIXED_HEADER..FIXED_HEADER + len)
            .map(|d| String::from_utf8_lossy(d).into_owned())
            .ok_or_else(|| err(BtsProblem::TruncatedHeader))?;
        Ok(BtsHeader {
            id,
            nz: count(2, "NumGrid_Z")?,
            ny: count(6, "NumGrid_Y")?,
            n_tower: count(10, "tower point count")?,
            nt: count(14, "time-step count")?,
            dz_m: f[0],
            dy_m: f[1],
            dt_s: f[2],
            u_hub_mps: f[3],
            hub_height_m: f[4],
            z_bottom_m: f[5],
            scale: [(f[6], f[7]), (f[8], f[9]), (f[10], f[11])],
            description,
        })
    }

    /// Read the header of `path` (only its first bytes).
    pub fn read(path: &Path) -> Result<BtsHeader, BtsError> {
        use std::io::Read;
        let what = path.display().to_string();
        let err = |problem| BtsError {
            what: what.clone(),
            problem,
        };
        let mut f = std::fs::File::open(path).map_err(|e| err(BtsProblem::Open(e)))?;
        let mut b = Vec::new();
        f.by_ref()
            .take(FIXED_HEADER as u64 + 4096)
            .read_to_end(&mut b)
            .map_err(|e| err(BtsProblem::Read(e)))?;
        BtsHeader::parse(&b, &what)
    }

    /// Bytes of the whole file as the header describes it.
    pub fn file_bytes(&self) -> u64 {
        let points = self.nz as u64 * self.ny as u64 + self.n_tower as u64;
        FIXED_HEADER as u64 + self.description.len() as u64 + 6 * self.nt as u64 * points
    }

    pub fn periodic(&self) -> bool {
        self.id == 8
    }

    /// Time span of the box (s): InflowWind's total time of a non-periodic box.
    pub fn span_s(&self) -> f64 {
        (self.nt.saturating_sub(1)) as f64 * self.dt_s as f64
    }

    /// The longest simulation a non-periodic box serves: InflowWind starts it half a grid
    /// width ahead of the rotor.
    pub fn serves_s(&self) -> f64 {
        let half_width_m = 0.5 * (self.ny.saturating_sub(1)) as f64 * self.dy_m as f64;
        self.span_s() - half_width_m / self.u_hub_mps as f64
    }
}

/// A `.bts` is complete: its size is what its header implies, it has a positive grid, time
/// step and hub speed, and (unless periodic) it covers `duration_s` of simulation.
pub fn check_bts(path: &Path, duration_s: f64) -> Result<BtsHeader, BtsError> {
    let h = BtsHeader::read(path)?;
    let err = |problem| BtsError {
        what: path.display().to_string(),
        problem,
    };
    let len = std::fs::metadata(path)
        .map_err(|e| err(BtsProblem::Io(e)))?
        .len();
    if len != h.file_bytes() {
        return Err(err(BtsProblem::Incomplete {
            bytes: len,
            header: Box::new(h.clone()),
        }));
    }
    if h.nz == 0 || h.ny == 0 || h.nt < 2 || h.dt_s <= 0.0 || h.u_hub_mps <= 0.0 {
        return Err(err(BtsProblem::Degenerate(Box::new(h))));
    }
    if !h.periodic() && h.serves_s() + 1e-6 < duration_s {
        return Err(err(BtsProblem::TooShort {
            header: Box::new(h),
            duration_s,
        }));
    }
    Ok(h)
}

/// Longitudinal wind of a complete `.bts` at hub height: (mean over time and the grid row
/// nearest the hub height, standard deviation over time at that row's centre point), m/s. For
/// checks: a box made for `URef` at the hub has a mean of about `URef` and, for an IEC class,
/// a standard deviation of the order of the class's σ₁.
pub fn hub_u_stats(path: &Path) -> Result<(f64, f64), BtsError> {
    let h = check_bts(path, 0.0)?;
    let b = std::fs::read(path).map_err(|e| BtsError {
        what: path.display().to_string(),
        problem: BtsProblem::Io(e),
    })?;
    let data = FIXED_HEADER + h.description.len();
    let row = (((h.hub_height_m - h.z_bottom_m) / h.dz_m).round() as i64).clamp(0, h.nz as i64 - 1)
        as usize;
    let (ny, per_step) = (h.ny as usize, (h.nz * h.ny + h.n_tower) as usize);
    let (scl, off) = h.scale[0];
    let u_at = |t: usize, y: usize| {
        let o = data + 6 * (t * per_step + row * ny + y);
        (i16::from_le_bytes([b[o], b[o + 1]]) as f64 - off as f64) / scl as f64
    };
    let nt = h.nt as usize;
    let mut sum = 0.0;
    for t in 0..nt {
        for y in 0..ny {
            sum += u_at(t, y);
        }
    }
    let centre: Vec<f64> = (0..nt).map(|t| u_at(t, ny / 2)).collect();
    let m = centre.iter().sum::<f64>() / nt as f64;
    let var = centre.iter().map(|u| (u - m).powi(2)).sum::<f64>() / nt as f64;
    Ok((sum / (nt * ny) as f64, var.sqrt()))
}
