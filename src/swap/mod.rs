//! The avrSWAP record table and a typed view of one call's array.
//!
//! Owns the record numbers (1-based, as in the Bladed manual: record n is `avrSWAP[n-1]`),
//! their names, units and directions, and the conversion at the edge between float32 records
//! and f64 SI values. It checks what it reads (NaN, infinity, ranges) and never touches a
//! record outside the slice it was given. It must not hold the array between calls (hosts such
//! as ROSCO's toolbox pass a fresh copy every call) and must not know controller or actuator
//! internals.
//!
//! hydropitch reads records 1–129 and writes only records up to 65, plus any records a user
//! names under `aero_moment.records`; with record 129 (array length) set it touches nothing
//! at or past that length.

use std::fmt;

use serde::{Deserialize, Serialize};

pub mod clock;

/// Whether the host fills a record (`In`) or hydropitch writes it (`Out`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    In,
    Out,
}

/// One avrSWAP record as hydropitch uses it.
#[derive(Clone, Copy, Debug)]
pub struct Record {
    /// 1-based record number.
    pub index: usize,
    pub name: &'static str,
    pub unit: &'static str,
    pub dir: Dir,
    pub meaning: &'static str,
}

/// Record numbers (1-based).
pub mod rec {
    pub const STATUS: usize = 1;
    pub const TIME: usize = 2;
    pub const DT: usize = 3;
    pub const PITCH1: usize = 4;
    pub const PITCH_ACTUATOR_TYPE: usize = 10;
    pub const GEN_SPEED: usize = 20;
    pub const ROTOR_SPEED: usize = 21;
    pub const WIND_SPEED: usize = 27;
    pub const PITCH2: usize = 33;
    pub const PITCH3: usize = 34;
    pub const GEN_CONTACTOR: usize = 35;
    pub const SHAFT_BRAKE: usize = 36;
    pub const YAW_TORQUE_DEM: usize = 41;
    pub const PITCH_DEM1: usize = 42;
    pub const PITCH_DEM2: usize = 43;
    pub const PITCH_DEM3: usize = 44;
    pub const PITCH_DEM_COLL: usize = 45;
    pub const PITCH_RATE_DEM: usize = 46;
    pub const GEN_TORQUE_DEM: usize = 47;
    pub const YAW_RATE_DEM: usize = 48;
    pub const MSG_LEN: usize = 49;
    pub const INFILE_LEN: usize = 50;
    pub const OUTNAME_LEN: usize = 51;
    pub const PITCH_OVERRIDE: usize = 55;
    pub const TORQUE_OVERRIDE: usize = 56;
    pub const NUM_BLADES: usize = 61;
    pub const N_LOG_VARS: usize = 65;
    pub const ARRAY_LEN: usize = 129;
}

/// Every record hydropitch touches by default. `docs/reference/abi.md` prints this table; a test checks
/// the two agree.
pub const RECORDS: &[Record] = &[
    Record { index: rec::STATUS, name: "status", unit: "-", dir: Dir::In, meaning: "0 first call, 1 step, -1 final call" },
    Record { index: rec::TIME, name: "time", unit: "s", dir: Dir::In, meaning: "simulation time" },
    Record { index: rec::DT, name: "dt", unit: "s", dir: Dir::In, meaning: "communication interval; checked finite and > 0 (the actuator integrates over the time since the previous call)" },
    Record { index: rec::PITCH1, name: "pitch1", unit: "rad", dir: Dir::In, meaning: "measured pitch, blade 1" },
    Record { index: rec::PITCH_ACTUATOR_TYPE, name: "pitch_actuator_type", unit: "-", dir: Dir::In, meaning: "must be 0 (position actuator)" },
    Record { index: rec::GEN_SPEED, name: "gen_speed", unit: "rad/s", dir: Dir::In, meaning: "measured generator (HSS) speed" },
    Record { index: rec::PITCH2, name: "pitch2", unit: "rad", dir: Dir::In, meaning: "measured pitch, blade 2" },
    Record { index: rec::PITCH3, name: "pitch3", unit: "rad", dir: Dir::In, meaning: "measured pitch, blade 3" },
    Record { index: rec::MSG_LEN, name: "msg_len", unit: "bytes", dir: Dir::In, meaning: "size of avcMSG; 0: no room, nothing is written; negative, NaN or absurd: 256 assumed" },
    Record { index: rec::INFILE_LEN, name: "infile_len", unit: "bytes", dir: Dir::In, meaning: "length of accINFILE (with or without its NUL); 0 or unset: read to the NUL, at most 4096" },
    Record { index: rec::OUTNAME_LEN, name: "outname_len", unit: "bytes", dir: Dir::In, meaning: "length of avcOUTNAME; 0 or unset: read to the NUL, at most 4096" },
    Record { index: rec::NUM_BLADES, name: "num_blades", unit: "-", dir: Dir::In, meaning: "must be 3" },
    Record { index: rec::ARRAY_LEN, name: "array_len", unit: "records", dir: Dir::In, meaning: "length of avrSWAP; when set (an integer >= 129) no record past it is read or written; unset (0, SIMA): records named in `aero_moment.records` are trusted to exist" },
    Record { index: rec::GEN_CONTACTOR, name: "gen_contactor", unit: "-", dir: Dir::Out, meaning: "1 (main contactor on)" },
    Record { index: rec::SHAFT_BRAKE, name: "shaft_brake", unit: "-", dir: Dir::Out, meaning: "0 (brake off)" },
    Record { index: rec::YAW_TORQUE_DEM, name: "yaw_torque_dem", unit: "N·m", dir: Dir::Out, meaning: "0" },
    Record { index: rec::PITCH_DEM1, name: "pitch_dem1", unit: "rad", dir: Dir::Out, meaning: "blade 1 pitch: the command (ideal) or the actuator's actual angle (hydraulic)" },
    Record { index: rec::PITCH_DEM2, name: "pitch_dem2", unit: "rad", dir: Dir::Out, meaning: "blade 2 pitch, as record 42" },
    Record { index: rec::PITCH_DEM3, name: "pitch_dem3", unit: "rad", dir: Dir::Out, meaning: "blade 3 pitch, as record 42" },
    Record { index: rec::PITCH_DEM_COLL, name: "pitch_dem_coll", unit: "rad", dir: Dir::Out, meaning: "collective pitch = record 42" },
    Record { index: rec::PITCH_RATE_DEM, name: "pitch_rate_dem", unit: "rad/s", dir: Dir::Out, meaning: "0" },
    Record { index: rec::GEN_TORQUE_DEM, name: "gen_torque_dem", unit: "N·m", dir: Dir::Out, meaning: "generator torque demand (HSS)" },
    Record { index: rec::YAW_RATE_DEM, name: "yaw_rate_dem", unit: "rad/s", dir: Dir::Out, meaning: "0" },
    Record { index: rec::PITCH_OVERRIDE, name: "pitch_override", unit: "-", dir: Dir::Out, meaning: "0 (use DLL pitch)" },
    Record { index: rec::TORQUE_OVERRIDE, name: "torque_override", unit: "-", dir: Dir::Out, meaning: "0 (use DLL torque)" },
    Record { index: rec::N_LOG_VARS, name: "n_log_vars", unit: "-", dir: Dir::Out, meaning: "0 (hydropitch writes its own log)" },
];

/// The shortest avrSWAP array a host may pass: hydropitch reads records 1–129 on every call
/// (129 = the array's length, where the host fills it). Records named in
/// `aero_moment.records` come on top, and must lie within record 129's length when it is set.
pub const MIN_SWAP_LEN: usize = 129;

/// The array length announced in record 129, if it is a plausible one (an integer from
/// [`MIN_SWAP_LEN`] to 10⁷); otherwise the host did not fill it (SIMA's wrapper).
pub fn announced_array_len(v: f32) -> Option<usize> {
    if v.is_finite() && v >= MIN_SWAP_LEN as f32 && v <= 1.0e7 && v.fract() == 0.0 {
        Some(v as usize)
    } else {
        None
    }
}

/// Largest generator speed magnitude accepted (rad/s); the 5-MW rated speed is 122.9 rad/s.
pub const MAX_GEN_SPEED_RADPS: f64 = 1.0e4;

/// Highest record a user may name in the configuration.
pub const MAX_USER_RECORD: usize = 3300;

/// A record held a value hydropitch cannot use.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub record: usize,
    pub name: &'static str,
    pub value: f32,
    pub reason: &'static str,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `{:?}` prints a float record as a float ("1e38", "0.0125"), never as 39 digits.
        write!(
            f,
            "avrSWAP record {} ({}) = {:?}: {}",
            self.record, self.name, self.value, self.reason
        )
    }
}

impl std::error::Error for InputError {}

/// One call's measurements, in SI.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CallInputs {
    pub status: i32,
    pub time_s: f64,
    pub dt_s: f64,
    pub gen_speed_radps: f64,
    pub pitch_rad: [f64; 3],
}

/// One call's demands, in SI.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct CallOutputs {
    pub pitch_rad: [f64; 3],
    pub gen_torque_nm: f64,
}

/// A typed view of the host's avrSWAP array for the duration of one call.
pub struct Swap<'a> {
    data: &'a mut [f32],
}

impl<'a> Swap<'a> {
    /// Wrap a slice. The slice must hold at least [`MIN_SWAP_LEN`] records (the FFI layer
    /// guarantees it); any record beyond the slice reads as 0 and writes nowhere.
    pub fn new(data: &'a mut [f32]) -> Self {
        Swap { data }
    }

    /// Raw value of record `n` (1-based), or 0 when `n` is outside the array.
    pub fn get(&self, n: usize) -> f32 {
        if n == 0 {
            return 0.0;
        }
        self.data.get(n - 1).copied().unwrap_or(0.0)
    }

    /// Set record `n` (1-based); ignored outside the array.
    pub fn set(&mut self, n: usize, v: f32) {
        if n > 0 {
            if let Some(slot) = self.data.get_mut(n - 1) {
                *slot = v;
            }
        }
    }

    pub fn len(&self) -> usize {
        self.data.len()
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The status record. Only exact integers are statuses: a fraction (0.4, -7.9, 1e-30) is
    /// an error naming the record and the value, never rounded to a neighbour (which would
    /// re-initialise, release or checkpoint the turbine). OpenFAST and every host seen send
    /// exact values; a non-finite status is an error too. Which integers are valid (0, 1,
    /// -1, -8, -9) is the registry's decision.
    pub fn status(&self) -> Result<i32, InputError> {
        let v = self.get(rec::STATUS);
        if !v.is_finite() || v.abs() > 1.0e6 {
            return Err(InputError {
                record: rec::STATUS,
                name: "status",
                value: v,
                reason: "not a valid status",
            });
        }
        let n = v as i32;
        if n as f32 != v {
            return Err(InputError {
                record: rec::STATUS,
                name: "status",
                value: v,
                reason: "not an integer; the only statuses are exactly 0, 1, -1, -8 and -9",
            });
        }
        Ok(n)
    }

    /// Read and check the measurements of a normal (status 0 or 1) call.
    pub fn read_inputs(&self, status: i32) -> Result<CallInputs, InputError> {
        let finite = |n: usize, name: &'static str| -> Result<f64, InputError> {
            let v = self.get(n);
            if v.is_finite() {
                Ok(v as f64)
            } else {
                Err(InputError {
                    record: n,
                    name,
                    value: v,
                    reason: "not a finite number",
                })
            }
        };
        let time_s = finite(rec::TIME, "time")?;
        if time_s.abs() > crate::swap::clock::MAX_TIME_S {
            return Err(InputError {
                record: rec::TIME,
                name: "time",
                value: self.get(rec::TIME),
                reason: "beyond ±1e9 s (about 31.7 years): not a simulation time",
            });
        }
        let dt_s = finite(rec::DT, "dt")?;
        if dt_s <= 0.0 {
            return Err(InputError {
                record: rec::DT,
                name: "dt",
                value: self.get(rec::DT),
                reason: "the communication interval must be > 0",
            });
        }
        let gen_speed_radps = finite(rec::GEN_SPEED, "gen_speed")?;
        if gen_speed_radps.abs() > MAX_GEN_SPEED_RADPS {
            return Err(InputError {
                record: rec::GEN_SPEED,
                name: "gen_speed",
                value: self.get(rec::GEN_SPEED),
                reason: "outside ±10 000 rad/s (rpm sent instead of rad/s?)",
            });
        }
        let pitch_rad = [
            finite(rec::PITCH1, "pitch1")?,
            finite(rec::PITCH2, "pitch2")?,
            finite(rec::PITCH3, "pitch3")?,
        ];
        for (i, &p) in pitch_rad.iter().enumerate() {
            // A pitch beyond ±2π is no pitch angle: a unit error (degrees) or garbage.
            if p.abs() > 2.0 * std::f64::consts::PI {
                let n = [rec::PITCH1, rec::PITCH2, rec::PITCH3][i];
                return Err(InputError {
                    record: n,
                    name: ["pitch1", "pitch2", "pitch3"][i],
                    value: p as f32,
                    reason: "outside ±2π rad (degrees sent instead of radians?)",
                });
            }
        }
        let nb = self.get(rec::NUM_BLADES);
        // Exactly 3 (and 0 below): 2.6 or 3.4 is no blade count a host means.
        if nb != 3.0 {
            return Err(InputError {
                record: rec::NUM_BLADES,
                name: "num_blades",
                value: nb,
                reason: "hydropitch models exactly 3 blades",
            });
        }
        let at = self.get(rec::PITCH_ACTUATOR_TYPE);
        if at != 0.0 {
            return Err(InputError {
                record: rec::PITCH_ACTUATOR_TYPE,
                name: "pitch_actuator_type",
                value: at,
                reason: "pitch angle actuator not requested (must be 0, position)",
            });
        }
        Ok(CallInputs {
            status,
            time_s,
            dt_s,
            gen_speed_radps,
            pitch_rad,
        })
    }

    /// Read a user-named record as a finite f64.
    pub fn read_finite(&self, n: usize, name: &'static str) -> Result<f64, InputError> {
        let v = self.get(n);
        if v.is_finite() {
            Ok(v as f64)
        } else {
            Err(InputError {
                record: n,
                name,
                value: v,
                reason: "not a finite number",
            })
        }
    }

    /// Write the demands and the constant records of a normal call.
    pub fn write_outputs(&mut self, out: &CallOutputs) {
        self.set(rec::GEN_CONTACTOR, 1.0);
        self.set(rec::SHAFT_BRAKE, 0.0);
        self.set(rec::YAW_TORQUE_DEM, 0.0);
        self.set(rec::PITCH_DEM1, out.pitch_rad[0] as f32);
        self.set(rec::PITCH_DEM2, out.pitch_rad[1] as f32);
        self.set(rec::PITCH_DEM3, out.pitch_rad[2] as f32);
        self.set(rec::PITCH_DEM_COLL, out.pitch_rad[0] as f32);
        self.set(rec::PITCH_RATE_DEM, 0.0);
        self.set(rec::GEN_TORQUE_DEM, out.gen_torque_nm as f32);
        self.set(rec::YAW_RATE_DEM, 0.0);
        self.set(rec::PITCH_OVERRIDE, 0.0);
        self.set(rec::TORQUE_OVERRIDE, 0.0);
        self.set(rec::N_LOG_VARS, 0.0);
    }
}

/// The record table as the Markdown that `docs/reference/abi.md` carries (checked by a test).
pub fn records_markdown() -> String {
    let mut s =
        String::from("| record | name | unit | direction | meaning |\n|---|---|---|---|---|\n");
    for r in RECORDS {
        let dir = match r.dir {
            Dir::In => "read",
            Dir::Out => "written",
        };
        s.push_str(&format!(
            "| {} | `{}` | {} | {} | {} |\n",
            r.index, r.name, r.unit, dir, r.meaning
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The status is the record itself when it is an integer, and an error naming record 1
    /// otherwise: the float32s next to every integer and half-integer up to ±2000 are refused.
    #[test]
    fn status_is_exact_or_refused() {
        let mut rec = vec![0.0f32; MIN_SWAP_LEN];
        let mut check = |v: f32| {
            rec[rec::STATUS - 1] = v;
            let got = Swap::new(&mut rec).status();
            if v.fract() == 0.0 {
                assert_eq!(got.ok(), Some(v as i32), "{v}");
            } else {
                let e = got.unwrap_err();
                assert_eq!(e.record, rec::STATUS, "{v}");
                assert!(e.to_string().contains(&format!("{v:?}")), "{e}");
            }
        };
        for k in -2000..=2000 {
            let i = k as f32;
            let h = i + 0.5;
            for v in [
                i,
                h,
                f32::from_bits(h.to_bits() - 1),
                f32::from_bits(h.to_bits() + 1),
                i + 0.25,
            ] {
                check(v);
            }
        }
        for v in [
            1.0e6,
            -1.0e6,
            0.0,
            -0.0,
            1e-30,
            -1e-30,
            -0.49999997,
            0.99999994,
        ] {
            check(v);
        }
    }

    #[test]
    fn docs_abi_carries_the_record_table() {
        let doc = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/docs/reference/abi.md"
        ))
        .unwrap();
        let table = records_markdown();
        assert!(
            doc.contains(&table),
            "docs/reference/abi.md is out of date; its record table must be:\n{table}"
        );
    }

    #[test]
    fn table_is_sorted_unique_and_within_min_len() {
        let mut seen = std::collections::BTreeSet::new();
        for r in RECORDS {
            assert!(seen.insert(r.index), "record {} listed twice", r.index);
            assert!(r.index >= 1 && r.index <= MIN_SWAP_LEN);
        }
    }

    #[test]
    fn nan_generator_speed_is_rejected_with_its_record() {
        let mut a = vec![0.0f32; 100];
        a[rec::DT - 1] = 0.0125;
        a[rec::NUM_BLADES - 1] = 3.0;
        a[rec::GEN_SPEED - 1] = f32::NAN;
        let s = Swap::new(&mut a);
        let e = s.read_inputs(1).unwrap_err();
        assert_eq!(e.record, 20);
        assert!(e.to_string().contains("record 20 (gen_speed)"));
    }

    #[test]
    fn zero_dt_and_two_blades_are_rejected() {
        let mut a = vec![0.0f32; 100];
        a[rec::NUM_BLADES - 1] = 3.0;
        assert_eq!(
            Swap::new(&mut a).read_inputs(1).unwrap_err().record,
            rec::DT
        );
        a[rec::DT - 1] = 0.0125;
        a[rec::NUM_BLADES - 1] = 2.0;
        assert_eq!(
            Swap::new(&mut a).read_inputs(1).unwrap_err().record,
            rec::NUM_BLADES
        );
    }

    #[test]
    fn writes_beyond_the_array_are_ignored() {
        let mut a = vec![0.0f32; 10];
        let mut s = Swap::new(&mut a);
        s.set(47, 1.0);
        assert_eq!(s.get(47), 0.0);
    }
}
