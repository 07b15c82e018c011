//! A host that sends garbage: random statuses, times, speeds, pitches, string sizes and M_A
//! records, NaN and infinities included. Every call must return aviFAIL in {-1, 0, 1}; no call
//! may reach the panic guard (an "internal error" message), and every demand written must be
//! finite.

mod common;
use common::*;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Mostly plausible values, sometimes wild ones.
    fn value(&mut self, typical: f64, spread: f64) -> f32 {
        match self.next() % 20 {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            3 => -1.0e30,
            4 => 1.0e30,
            5 => 0.0,
            6 => -(typical + spread * self.unit()) as f32,
            _ => (typical + spread * (2.0 * self.unit() - 1.0)) as f32,
        }
    }
}

#[test]
fn garbage_inputs_never_panic_and_never_write_non_finite_demands() {
    let cfg = config_file(
        "garbage",
        r#"{"faults": [{"blade": 3, "preset": "VEF-M2", "t_on_s": 0.5}, {"blade": 1, "kind": "VSL", "spool_m": "hold", "t_on_s": 1, "t_off_s": 2}],
            "aero_moment": {"source": "records", "records": [130, 131, 132]}, "log": {"enabled": false}}"#,
    );
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut counts = [0usize; 3];
    for run in 0..12 {
        let mut h = Host::new(
            &format!("garbage-{run}"),
            cfg.to_str().unwrap(),
            run % 2 == 0,
        );
        let mut t = 0.0f32;
        for k in 0..300 {
            // Status 0 is rare: each one re-tunes the spool PI (≈ 0.1 s).
            let status = match (k, rng.next() % 300) {
                (0, _) => 0,
                (_, 0) => 0,
                (_, 1..=3) => -1,
                (_, 4..=9) => (rng.next() % 20) as i32 - 10,
                _ => 1,
            };
            t += if rng.next() % 30 == 0 {
                0.0125 * (1 + rng.next() % 40) as f32
            } else {
                0.0125
            };
            h.set(1, status as f32);
            h.set(
                2,
                if rng.next() % 40 == 0 {
                    rng.value(0.0, 1e3)
                } else {
                    t
                },
            );
            h.set(
                3,
                if rng.next() % 40 == 0 {
                    rng.value(0.0125, 0.1)
                } else {
                    0.0125
                },
            );
            let p = h.pitch_demands();
            for (i, r) in [4, 33, 34].into_iter().enumerate() {
                h.set(
                    r,
                    if rng.next() % 10 == 0 {
                        rng.value(0.2, 2.0)
                    } else {
                        p[i]
                    },
                );
            }
            h.set(
                20,
                if rng.next() % 10 == 0 {
                    rng.value(122.9, 200.0)
                } else {
                    122.9 + 5.0 * rng.unit() as f32
                },
            );
            for r in [130, 131, 132] {
                h.set(
                    r,
                    if rng.next() % 10 == 0 {
                        rng.value(-2e4, 1e6)
                    } else {
                        -2e4
                    },
                );
            }
            if rng.next() % 25 == 0 {
                h.set(61, rng.value(3.0, 3.0));
            } else {
                h.set(61, 3.0);
            }
            if rng.next() % 25 == 0 {
                // Absurd string sizes are treated as unset, not believed.
                h.set(49, rng.value(100.0, 1e9));
                // The host's buffer holds what a believed size (up to MAX_STR_LEN) announces,
                // so DISCON is told the truth about memory and only the value is odd.
                let cap = hydropitch::ffi::MAX_STR_LEN;
                if h.msg.len() < cap {
                    h.msg.resize(cap, 0);
                }
            }
            let before: Vec<f32> = [42, 43, 44, 47].iter().map(|&r| h.get(r)).collect();
            let fail = h.raw_call();
            assert!((-1..=1).contains(&fail), "aviFAIL {fail}");
            let m = h.message();
            assert!(
                !m.contains("internal error"),
                "a panic was caught at run {run} call {k}: {m}"
            );
            if fail >= 0 && status >= 0 {
                for r in [42, 43, 44, 47] {
                    assert!(
                        h.get(r).is_finite(),
                        "record {r} = {} at run {run} call {k}",
                        h.get(r)
                    );
                }
            } else if fail < 0 {
                let after: Vec<f32> = [42, 43, 44, 47].iter().map(|&r| h.get(r)).collect();
                assert!(
                    before
                        .iter()
                        .zip(&after)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "a failed call wrote demands"
                );
            }
            counts[(fail + 1) as usize] += 1;
        }
        h.set(1, -1.0);
        h.raw_call();
    }
    // The mix exercised errors, successes and (rarely) warnings.
    eprintln!("aviFAIL -1/0/1 counts: {counts:?}");
    assert!(counts[0] > 100 && counts[1] > 1000, "{counts:?}");
}
