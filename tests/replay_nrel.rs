//! Replays NREL's reference trace (FAST v7 OC3-Hywind controller, `fixtures/nrel-baseline/`)
//! through the exported `DISCON` symbol with the ideal actuator, and compares every call's
//! pitch and torque demands with the compiled original.

mod common;
use common::*;

const PITCH_TOL_RAD: f64 = 2e-5;
const TORQUE_TOL_NM: f64 = 0.5;

#[derive(Clone, Copy, PartialEq)]
enum Feedback {
    /// Records 4/33/34 carry the file's measured pitch.
    Csv,
    /// Records 4/33/34 carry the previous demands (ideal actuator).
    Echo,
}

struct Replay {
    max_pitch_err: f64,
    max_torque_err: f64,
    outputs: Vec<[f32; 4]>,
}

fn replay(
    name: &str,
    rate_from: &str,
    fb: Feedback,
    openfast_records: bool,
    reference: Option<&Table>,
) -> Replay {
    let cfg = config_file(
        name,
        &format!(
            r#"{{"controller": {{"variant": "oc3-hywind", "pitch_rate_limit_from": "{rate_from}"}}, "actuator": {{"model": "ideal"}}, "log": {{"enabled": false}}}}"#
        ),
    );
    let input = read_table(&fixture("nrel-baseline/above_rated_600s.in.csv.gz"));
    let (ct, cg, p1, p2, p3, cw) = (
        input.col("time_s").unwrap(),
        input.col("genspeed_radps").unwrap(),
        input.col("pitch1_rad").unwrap(),
        input.col("pitch2_rad").unwrap(),
        input.col("pitch3_rad").unwrap(),
        input.col("wind_mps").unwrap(),
    );
    let mut host = Host::new(name, cfg.to_str().unwrap(), openfast_records);
    let mut out = Replay {
        max_pitch_err: 0.0,
        max_torque_err: 0.0,
        outputs: Vec::new(),
    };
    let cols = reference.map(|r| {
        [
            r.col("r42_pitch1_dem_rad").unwrap(),
            r.col("r43_pitch2_dem_rad").unwrap(),
            r.col("r44_pitch3_dem_rad").unwrap(),
            r.col("r47_gen_torque_dem_Nm").unwrap(),
        ]
    });
    for (i, row) in input.rows.iter().enumerate() {
        let pitch = match (fb, i) {
            (Feedback::Echo, i) if i > 0 => host.pitch_demands(),
            _ => [row[p1] as f32, row[p2] as f32, row[p3] as f32],
        };
        host.set(27, row[cw] as f32);
        let status = if i == 0 { 0 } else { 1 };
        let fail = host.call(status, row[ct] as f32, 0.0125, row[cg] as f32, pitch);
        // Choice documented in docs/reference/abi.md: the first call returns 0 (an informational message,
        // no warning code); NREL's original returns 1 with its banner.
        assert_eq!(
            fail,
            0,
            "call {i} at t = {}: aviFAIL {fail}: {}",
            row[ct],
            host.message()
        );
        let o = [host.get(42), host.get(43), host.get(44), host.get(47)];
        out.outputs.push(o);
        if let (Some(r), Some(c)) = (reference, cols) {
            let rr = &r.rows[i];
            assert_eq!(rr[r.col("status").unwrap()] as i32, status);
            for b in 0..3 {
                let e = (o[b] as f64 - rr[c[b]]).abs();
                out.max_pitch_err = out.max_pitch_err.max(e);
                assert!(
                    e <= PITCH_TOL_RAD,
                    "call {i} t = {} blade {}: pitch {} vs reference {}",
                    row[ct],
                    b + 1,
                    o[b],
                    rr[c[b]]
                );
            }
            let e = (o[3] as f64 - rr[c[3]]).abs();
            out.max_torque_err = out.max_torque_err.max(e);
            assert!(
                e <= TORQUE_TOL_NM,
                "call {i} t = {}: torque {} vs reference {}",
                row[ct],
                o[3],
                rr[c[3]]
            );
        }
    }
    // The final call (status -1) writes nothing: the outputs stay those of the last step,
    // as the reference's last row shows.
    let before = host.swap.clone();
    let last = input.rows.last().unwrap();
    let fail = host.call(
        -1,
        last[ct] as f32,
        0.0125,
        last[cg] as f32,
        host.pitch_demands(),
    );
    assert_eq!(fail, 0, "{}", host.message());
    for r in [35, 36, 41, 42, 43, 44, 45, 46, 47, 48, 55, 56, 65] {
        assert_eq!(
            host.get(r),
            before[r - 1],
            "record {r} changed on the final call"
        );
    }
    if let (Some(r), Some(c)) = (reference, cols) {
        let fin = r.rows.last().unwrap();
        assert_eq!(fin[r.col("status").unwrap()] as i32, -1);
        assert!((host.get(47) as f64 - fin[c[3]]).abs() <= TORQUE_TOL_NM);
    }
    // Once released, the instance is gone: a status-1 call for it is an error.
    let fail = host.call(1, 600.0125, 0.0125, 122.9, [0.1; 3]);
    assert_eq!(fail, -1);
    if openfast_records {
        assert!(host.message().contains("status) = 0"), "{}", host.message());
    } else {
        // SIMA's wrapper leaves record 49 at 0: no room, the message goes to stderr only.
        assert_eq!(host.message(), "");
    }
    out
}

fn reference(mode: &str) -> Table {
    read_table(&fixture(&format!(
        "nrel-baseline/above_rated_600s.oc3hywind_v7.{mode}.out.csv.gz"
    )))
}

#[test]
fn csvpitch_measured_matches_fast_v7_through_discon() {
    let r = replay(
        "csv-measured",
        "measured",
        Feedback::Csv,
        true,
        Some(&reference("csvpitch")),
    );
    eprintln!(
        "csvpitch/measured: max |Δpitch| = {:.3e} rad, max |Δtorque| = {:.3e} N·m",
        r.max_pitch_err, r.max_torque_err
    );
}

#[test]
fn echopitch_matches_fast_v7_with_either_rate_limit_base() {
    let t = reference("echopitch");
    for from in ["measured", "command"] {
        let r = replay(
            &format!("echo-{from}"),
            from,
            Feedback::Echo,
            true,
            Some(&t),
        );
        eprintln!(
            "echopitch/{from}: max |Δpitch| = {:.3e} rad, max |Δtorque| = {:.3e} N·m",
            r.max_pitch_err, r.max_torque_err
        );
    }
}

#[test]
fn command_base_departs_from_fast_v7_when_a_blade_sticks() {
    // With the measured pitch of blade 3 stuck from t = 300 s, limiting the rate from the
    // previous command lets the commands integrate freely: they must differ from FAST v7.
    let t = reference("csvpitch");
    let r = replay("csv-command", "command", Feedback::Csv, true, None);
    let c = t.col("r44_pitch3_dem_rad").unwrap();
    let max = r
        .outputs
        .iter()
        .zip(&t.rows)
        .map(|(o, rr)| (o[2] as f64 - rr[c]).abs())
        .fold(0.0, f64::max);
    assert!(max > 1e-2, "max blade-3 difference only {max} rad");
}

#[test]
fn sima_records_only_give_the_same_run_as_openfast_records() {
    let of = replay("of-records", "measured", Feedback::Csv, true, None);
    let sima = replay("sima-records", "measured", Feedback::Csv, false, None);
    assert_eq!(of.outputs.len(), sima.outputs.len());
    for (i, (a, b)) in of.outputs.iter().zip(&sima.outputs).enumerate() {
        assert_eq!(a, b, "call {i}");
    }
}

#[test]
fn two_turbines_on_two_threads_match_their_solo_runs() {
    let solo_a = replay("solo-a", "measured", Feedback::Csv, true, None).outputs;
    let solo_b = replay("solo-b", "command", Feedback::Echo, true, None).outputs;
    let ta =
        std::thread::spawn(|| replay("thread-a", "measured", Feedback::Csv, true, None).outputs);
    let tb =
        std::thread::spawn(|| replay("thread-b", "command", Feedback::Echo, true, None).outputs);
    let (pa, pb) = (ta.join().unwrap(), tb.join().unwrap());
    assert_eq!(pa, solo_a);
    assert_eq!(pb, solo_b);
    assert_ne!(
        solo_a, solo_b,
        "the two inputs must differ for this test to mean anything"
    );
}
