//! Replays of the FAST v7 OC3-Hywind reference trace (`fixtures/nrel-baseline/`, produced by
//! NREL's compiled Fortran) through [`BaselineController`] directly, in both pitch-feedback
//! modes (fixtures/README.md).
//!
//! Owns only test code: it reads the gzipped fixtures through the harness's table reader and
//! must not read anything outside `fixtures/` nor go through the DLL layers.

use super::*;

/// Tolerances for an f64 implementation against the float32 original (`docs/design/controller.md`).
const PITCH_TOL_RAD: f64 = 2e-5;
const TORQUE_TOL_NM: f64 = 0.5;

/// A fixture through the harness's one table reader: header names and rows.
fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let path = format!(
        "{}/fixtures/nrel-baseline/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    let t = crate::tools::harness::Table::read(&path).unwrap_or_else(|e| panic!("{e}"));
    (t.names, t.rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h.starts_with(name))
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// Host-side float32 rounding of a record value.
fn f32r(x: f64) -> f64 {
    x as f32 as f64
}

#[derive(Debug, Default)]
struct MaxErr {
    pitch_rad: f64,
    torque_nm: f64,
    rows: usize,
}

/// Runs the trace. `echo`: measured pitch = own previous demands (float32), first row from the
/// file; otherwise the file's measured pitch.
fn replay(echo: bool, from: RateLimitFrom, out_name: &str) -> MaxErr {
    let (ih, input) = read_csv("above_rated_600s.in.csv.gz");
    let (oh, output) = read_csv(out_name);
    let (it, ispd, ip1) = (col(&ih, "time_s"), col(&ih, "genspeed"), col(&ih, "pitch1"));
    let (ost, op1, otq) = (col(&oh, "status"), col(&oh, "r42_"), col(&oh, "r47_"));
    assert_eq!(col(&oh, "r43_"), op1 + 1);
    assert_eq!(col(&oh, "r44_"), op1 + 2);
    assert_eq!(input.len(), 48_001);
    assert_eq!(output.len(), input.len() + 1);

    let mut c = BaselineController::new(Variant::Oc3Hywind, from);
    let mut last: Option<Demands> = None;
    let mut err = MaxErr::default();
    for (row, (inp, out)) in input.iter().zip(&output).enumerate() {
        let status = out[ost];
        if status < 0.0 {
            continue;
        }
        let file_pitch = [f32r(inp[ip1]), f32r(inp[ip1 + 1]), f32r(inp[ip1 + 2])];
        let pitch_rad = match (echo, last) {
            (true, Some(d)) => d.pitch_rad.map(f32r),
            _ => file_pitch,
        };
        let m = Measurements {
            time_s: f32r(inp[it]),
            gen_speed_radps: f32r(inp[ispd]),
            pitch_rad,
        };
        let d = if status == 0.0 {
            c.initialise(&m)
        } else {
            c.step(&m)
        };
        for k in 0..3 {
            let e = (d.pitch_rad[k] - out[op1 + k]).abs();
            assert!(
                e <= PITCH_TOL_RAD,
                "row {row} blade {k}: {} vs {}",
                d.pitch_rad[k],
                out[op1 + k]
            );
            err.pitch_rad = err.pitch_rad.max(e);
        }
        let e = (d.gen_torque_nm - out[otq]).abs();
        assert!(
            e <= TORQUE_TOL_NM,
            "row {row} torque: {} vs {}",
            d.gen_torque_nm,
            out[otq]
        );
        err.torque_nm = err.torque_nm.max(e);
        err.rows += 1;
        last = Some(d);
    }
    assert_eq!(err.rows, 48_001);
    eprintln!("replay echo={echo} {from:?}: {err:?}");
    err
}

#[test]
fn replay_csvpitch_measured_base_matches_fast_v7_within_tolerance() {
    replay(
        false,
        RateLimitFrom::Measured,
        "above_rated_600s.oc3hywind_v7.csvpitch.out.csv.gz",
    );
}

#[test]
fn replay_echopitch_measured_base_matches_fast_v7_within_tolerance() {
    replay(
        true,
        RateLimitFrom::Measured,
        "above_rated_600s.oc3hywind_v7.echopitch.out.csv.gz",
    );
}

#[test]
fn replay_echopitch_command_base_matches_fast_v7_within_tolerance() {
    // With an ideal actuator the two rate-limit bases coincide.
    replay(
        true,
        RateLimitFrom::Command,
        "above_rated_600s.oc3hywind_v7.echopitch.out.csv.gz",
    );
}
