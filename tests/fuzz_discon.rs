//! A seeded, bounded property test of the whole DISCON contract: random records (NaN and
//! infinities included), any status (0, 1, −1, −8, −9 and nonsense), random array lengths
//! (each ending at a `PROT_NONE` guard page, record 129 set or not), random string sizes,
//! parameter-file names (real files, "", "-", a folder, /dev/zero, missing, not UTF-8) and
//! turbine names. For every call:
//! - no crash (the guard pages turn any access past the array or the message buffer into a
//!   SIGSEGV that fails the test), and no panic reaching the guard ("internal error");
//! - aviFAIL is −1, 0 or 1;
//! - aviFAIL ≥ 0 on status 0 or 1: records 42–44 and 47 are finite;
//! - no record outside the documented written set (35, 36, 41–48, 55, 56, 65) changes, and a
//!   call with aviFAIL < 0, or of status −1, −8 or −9, changes no record at all.
//!
//! CI runs `DEFAULT_CALLS` calls with a fixed seed. Longer runs: `HYDROPITCH_FUZZ_CALLS=200000
//! HYDROPITCH_FUZZ_SEED=<n> cargo test --release --test fuzz_discon -- --nocapture`
//! (`docs/reference/abi.md`).

#![cfg(unix)]

mod common;
use common::*;

use std::os::raw::c_int;

use hydropitch::ffi::DISCON;

const DEFAULT_CALLS: usize = 6000;
const WRITTEN: [usize; 13] = [35, 36, 41, 42, 43, 44, 45, 46, 47, 48, 55, 56, 65];

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Mostly plausible, sometimes wild.
    fn value(&mut self, typical: f64, spread: f64) -> f32 {
        match self.below(24) {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            3 => -1.0e38,
            4 => 1.0e38,
            5 => 0.0,
            6 => f32::MIN_POSITIVE,
            7 => -(typical + spread * self.unit()) as f32,
            _ => (typical + spread * (2.0 * self.unit() - 1.0)) as f32,
        }
    }
}

fn env_usize(k: &str, d: u64) -> u64 {
    std::env::var(k)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(d)
}

#[test]
fn random_hosts_never_crash_and_touch_only_documented_records() {
    let calls = env_usize("HYDROPITCH_FUZZ_CALLS", DEFAULT_CALLS as u64) as usize;
    let seed = env_usize("HYDROPITCH_FUZZ_SEED", 0x5EED_2026);
    let mut rng = Rng(seed | 1);
    let dir = std::env::temp_dir().join(format!("hydropitch-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Built-in defaults log to `<name>.hydropitch.out` in the working folder: use the scratch
    // one (this binary has this one test, so nothing else depends on the working folder).
    std::env::set_current_dir(&dir).unwrap();
    let cfg = |name: &str, json: &str| {
        let p = dir.join(name);
        std::fs::write(&p, json).unwrap();
        p.to_str().unwrap().to_string().into_bytes()
    };
    // Records named by configs stay below 129 + 3 so that, with record 129 unset, the
    // documented contract (the host's array holds the named records) can be kept.
    let files: Vec<Vec<u8>> = vec![
        cfg(
            "ideal.json",
            r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
        ),
        cfg(
            "hyd.json",
            r#"{"faults": [{"blade": 2, "preset": "VEF-M2", "t_on_s": 0.5}], "aero_moment": {"source": "records", "records": [130, 131, 132]}, "log": {"enabled": false}}"#,
        ),
        cfg(
            "log.json",
            &format!(
                r#"{{"actuator": {{"model": "ideal"}}, "log": {{"path": "{}"}}}}"#,
                dir.join("shared.out").display()
            ),
        ),
        cfg("dup.json", r#"{"log": {}, "log": {}}"#),
        cfg("bad.json", r#"{"actuator": {"model": "electric"}}"#),
        b"".to_vec(),
        b"-".to_vec(),
        dir.to_str().unwrap().as_bytes().to_vec(),
        b"/dev/zero".to_vec(),
        b"/nonexistent/hp.json".to_vec(),
        b"caf\xe9-\xff.json".to_vec(),
        // Refused at status 0: read by position, or in range but hanging / failing / NaN.
        cfg(
            "array.json",
            r#"[{"variant":"nrel-5mw"},{"model":"ideal"}]"#,
        ),
        cfg(
            "atol.json",
            r#"{"actuator":{"hydraulic":{"atol":1e-300,"rtol":0}},"log":{"enabled":false}}"#,
        ),
        cfg(
            "stepmax.json",
            r#"{"actuator":{"hydraulic":{"step_max_s":1e-9}},"log":{"enabled":false}}"#,
        ),
        cfg(
            "substep.json",
            r#"{"actuator":{"hydraulic":{"integrator":"rk4-fixed","substep_max_s":1e-12}},"log":{"enabled":false}}"#,
        ),
        cfg(
            "kp.json",
            r#"{"actuator":{"hydraulic":{"kp_v_per_m":1e300,"ti_s":1e-300}},"log":{"enabled":false}}"#,
        ),
        // Accepted at the floors: a bounded cost per call.
        cfg(
            "floor.json",
            r#"{"actuator":{"hydraulic":{"atol":1e-10,"rtol":0,"step_max_s":1e-5}},"faults":[{"blade":1,"preset":"VEF-M3","t_on_s":0.2}],"log":{"enabled":false}}"#,
        ),
        dir.join("ck.chkp").to_str().unwrap().as_bytes().to_vec(),
    ];
    let refused_at_start = [
        "array.json",
        "atol.json",
        "stepmax.json",
        "substep.json",
        "kp.json",
    ];
    let damaged = dir.join("damaged.chkp");
    let names: Vec<Vec<u8>> = vec![
        b"fz-a.SrvD".to_vec(),
        b"fz-b.SrvD".to_vec(),
        b"fz-\xff".to_vec(),
        b"fz-\xfe".to_vec(),
        b"".to_vec(),
    ];
    let mut counts = [0usize; 3];
    let mut tried = [0usize; 3]; // fractional statuses, refused configs, damaged checkpoints
    let mut t = 0.0f32;
    let mut k = 0;
    while k < calls {
        // A fresh array of a random length for a burst of calls, as hosts keep theirs.
        let n = match rng.below(4) {
            0 => 129,
            1 => 500,
            2 => 3300,
            _ => 133 + rng.below(400) as usize,
        };
        let announce = rng.below(3) != 0;
        // Unannounced, the array must hold the records a config names (130–132): the contract.
        let n = if announce { n } else { n.max(132) };
        let mut a = Guarded::new(4 * n);
        a.floats().fill(0.0);
        let msg_len = [256usize, 1, 0, 8197][rng.below(4) as usize];
        let msg = Guarded::new(msg_len.max(256));
        for _ in 0..(20 + rng.below(200)) {
            if k >= calls {
                break;
            }
            k += 1;
            let name = &names[rng.below(names.len() as u64) as usize];
            let status: f32 = match rng.below(100) {
                0..=2 => 0.0,
                3..=4 => -1.0,
                5 => -8.0,
                6 => -9.0,
                7..=9 => rng.value(0.0, 20.0),
                // Fractions next to the valid statuses (Fortran's NINT would round them).
                10..=12 => [
                    0.4, 1e-30, -0.6, -1.4, -7.9, -8.4, 0.5, 1.4, -9.3, 0.99999994,
                ][rng.below(10) as usize],
                _ => 1.0,
            };
            // A checkpoint is written where accINFILE says: keep those in the scratch folder.
            // A restart sometimes from a damaged copy of the checkpoint: one byte changed.
            let mut damaged_now = false;
            let damaged_bytes = damaged.to_str().unwrap().as_bytes().to_vec();
            let file = if status == -9.0 && rng.below(2) == 0 {
                if let Ok(mut b) = std::fs::read(dir.join("ck.chkp")) {
                    if !b.is_empty() {
                        let i = rng.below(b.len() as u64) as usize;
                        let was = b[i];
                        b[i] = if was.is_ascii_digit() {
                            b'0' + (was - b'0' + 1 + rng.below(9) as u8) % 10
                        } else {
                            was ^ (1 + rng.below(127) as u8)
                        };
                        std::fs::write(&damaged, &b).unwrap();
                        damaged_now = true;
                    }
                }
                &damaged_bytes
            } else if matches!(status.round(), -8.0 | -9.0) {
                &files[files.len() - 1]
            } else {
                &files[rng.below(files.len() as u64) as usize]
            };
            t += if rng.below(20) == 0 {
                0.0125 * rng.below(200) as f32
            } else {
                0.0125
            };
            let s = a.floats();
            let prev = [s[41], s[42], s[43]];
            s[0] = status;
            s[1] = if rng.below(30) == 0 {
                rng.value(0.0, 1e9)
            } else {
                t
            };
            s[2] = if rng.below(30) == 0 {
                rng.value(0.0125, 0.1)
            } else {
                0.0125
            };
            for (i, r) in [4usize, 33, 34].into_iter().enumerate() {
                s[r - 1] = if rng.below(10) == 0 {
                    rng.value(0.2, 3.0)
                } else if prev[i].is_finite() {
                    prev[i]
                } else {
                    0.1
                };
            }
            s[9] = if rng.below(50) == 0 {
                rng.value(0.0, 2.0)
            } else {
                0.0
            };
            s[19] = if rng.below(10) == 0 {
                rng.value(122.9, 2e4)
            } else {
                (122.9 + 5.0 * rng.unit()) as f32
            };
            s[60] = if rng.below(40) == 0 {
                rng.value(3.0, 3.0)
            } else {
                3.0
            };
            for r in 130..=132 {
                if r <= n {
                    s[r - 1] = if rng.below(10) == 0 {
                        rng.value(-2e4, 1e9)
                    } else {
                        -2e4
                    };
                }
            }
            // String sizes: the true buffer sizes (with or without the NUL), 0, or garbage that
            // must not be believed beyond the buffers the host has.
            s[48] = match rng.below(5) {
                0 => 0.0,
                1 => f32::NAN,
                2 => -5.0,
                _ => msg_len as f32,
            };
            s[49] = match rng.below(4) {
                0 => 0.0,
                1 => file.len() as f32,
                _ => (file.len() + 1) as f32,
            };
            s[50] = match rng.below(4) {
                0 => 0.0,
                1 => name.len() as f32,
                _ => (name.len() + 1) as f32,
            };
            s[128] = if announce { n as f32 } else { 0.0 };
            let before: Vec<u32> = s.iter().map(|v| v.to_bits()).collect();
            let mut infile = file.clone();
            infile.push(0);
            let mut outname = name.clone();
            outname.push(0);
            let mut fail: c_int = 12345;
            // SAFETY: buffers of the announced sizes; NUL-terminated strings; the array and
            // message buffer end at guard pages.
            unsafe {
                DISCON(
                    a.ptr.cast(),
                    &mut fail,
                    infile.as_ptr().cast(),
                    outname.as_mut_ptr().cast(),
                    msg.ptr.cast(),
                )
            };
            let text = {
                // SAFETY: the buffer is mapped; DISCON NUL-terminates within what it writes.
                let b = unsafe { std::slice::from_raw_parts(msg.ptr, msg.len) };
                let end = b.iter().position(|&c| c == 0).unwrap_or(0);
                String::from_utf8_lossy(&b[..end]).into_owned()
            };
            let ctx = || {
                format!("call {k}: status {status}, n {n}, announce {announce}, file {:?}, name {:?}: aviFAIL {fail}: {text}", String::from_utf8_lossy(file), String::from_utf8_lossy(name))
            };
            assert!((-1..=1).contains(&fail), "{}", ctx());
            assert!(!text.contains("internal error"), "{}", ctx());
            let s = a.floats();
            let normal = status == 0.0 || status == 1.0;
            if status.is_finite() && status.fract() != 0.0 {
                // (The message itself may not fit: record 49 may say 0 or 1 byte.)
                assert_eq!(fail, -1, "fractional status accepted: {}", ctx());
                tried[0] += 1;
            }
            let fname = String::from_utf8_lossy(file);
            if status == 0.0 && refused_at_start.iter().any(|f| fname.ends_with(f)) {
                assert_eq!(fail, -1, "refused config accepted: {}", ctx());
                tried[1] += 1;
            }
            if damaged_now {
                assert_eq!(fail, -1, "a damaged checkpoint was restored: {}", ctx());
                tried[2] += 1;
            }
            if fail >= 0 && normal {
                for r in [42, 43, 44, 47] {
                    assert!(s[r - 1].is_finite(), "record {r} = {}: {}", s[r - 1], ctx());
                }
            }
            for (i, (&b, v)) in before.iter().zip(s.iter()).enumerate() {
                let r = i + 1;
                let may = fail >= 0 && normal && WRITTEN.contains(&r);
                assert!(
                    may || b == v.to_bits(),
                    "record {r} changed from {} to {v}: {}",
                    f32::from_bits(b),
                    ctx()
                );
            }
            counts[(fail + 1) as usize] += 1;
        }
    }
    // Release whatever is still alive.
    for name in &names {
        let mut a = vec![0.0f32; 129];
        a[0] = -1.0;
        let mut fail = 0;
        let mut outname = name.clone();
        outname.push(0);
        // SAFETY: a 129-record array, a NUL-terminated name, no message buffer.
        unsafe {
            DISCON(
                a.as_mut_ptr(),
                &mut fail,
                std::ptr::null(),
                outname.as_mut_ptr().cast(),
                std::ptr::null_mut(),
            )
        };
    }
    eprintln!("{calls} calls, seed {seed:#x}: aviFAIL -1/0/1 = {counts:?}; fractional statuses, refused configs, damaged checkpoints: {tried:?}");
    assert!(
        counts[0] > calls / 20 && counts[1] > calls / 50,
        "the mix did not exercise both outcomes: {counts:?}"
    );
}
