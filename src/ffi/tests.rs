//! Unit tests that need the test-only panic switch (compiled only under `cfg(test)`).

use super::*;

pub const PANIC_NAME: &str = "hydropitch-test-panic";

fn swap0() -> Vec<f32> {
    let mut a = vec![0.0f32; 300];
    a[rec::DT - 1] = 0.0125;
    a[rec::GEN_SPEED - 1] = 122.9;
    a[rec::NUM_BLADES - 1] = 3.0;
    a[rec::MSG_LEN - 1] = 200.0;
    for r in [rec::PITCH1, rec::PITCH2, rec::PITCH3] {
        a[r - 1] = 0.1;
    }
    a
}

#[test]
fn injected_panic_is_caught_reported_and_only_that_instance_stops() {
    let cfg = std::env::temp_dir().join("hydropitch-panic-test.json");
    std::fs::write(
        &cfg,
        r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
    )
    .unwrap();
    let infile = std::ffi::CString::new(cfg.to_str().unwrap()).unwrap();
    let mut msg = vec![0 as c_char; 200];
    let mut fail: c_int = 99;
    let call = |a: &mut Vec<f32>, name: &str, fail: &mut c_int, msg: &mut Vec<c_char>| {
        let mut n = std::ffi::CString::new(name).unwrap().into_bytes_with_nul();
        // SAFETY: valid buffers of the announced sizes.
        unsafe {
            DISCON(
                a.as_mut_ptr(),
                fail,
                infile.as_ptr(),
                n.as_mut_ptr().cast(),
                msg.as_mut_ptr(),
            )
        };
        // SAFETY: DISCON NUL-terminates within the buffer.
        unsafe { std::ffi::CStr::from_ptr(msg.as_ptr()) }
            .to_string_lossy()
            .into_owned()
    };
    for name in [PANIC_NAME, "healthy-neighbour"] {
        let mut a = swap0();
        call(&mut a, name, &mut fail, &mut msg);
        assert_eq!(fail, 0, "{name} starts");
    }
    let mut a = swap0();
    a[0] = 1.0;
    a[1] = 0.0125;
    let text = call(&mut a, PANIC_NAME, &mut fail, &mut msg);
    assert_eq!(fail, -1);
    assert!(
        text.contains("internal error") && text.contains(PANIC_NAME),
        "{text}"
    );
    // The stopped instance keeps failing, politely.
    let text = call(&mut a, PANIC_NAME, &mut fail, &mut msg);
    assert_eq!(fail, -1);
    assert!(text.contains("stopped"), "{text}");
    // Its neighbour is untouched.
    let mut b = swap0();
    b[0] = 1.0;
    b[1] = 0.0125;
    call(&mut b, "healthy-neighbour", &mut fail, &mut msg);
    assert_eq!(fail, 0);
    assert!(b[rec::GEN_TORQUE_DEM - 1] > 0.0);
    // Status 0 restarts the stopped one, status -1 releases both.
    let mut a = swap0();
    call(&mut a, PANIC_NAME, &mut fail, &mut msg);
    assert_eq!(fail, 0);
    for name in [PANIC_NAME, "healthy-neighbour"] {
        let mut a = swap0();
        a[0] = -1.0;
        call(&mut a, name, &mut fail, &mut msg);
        assert_eq!(fail, 0);
    }
}

/// The announced sizes are the records rounded as `f32::round` does, for every float32 in the
/// accepted range near the half-integers and at its ends.
#[test]
fn announced_lengths_round_as_f32_round() {
    for k in 1..=4096u32 {
        let base = k as f32;
        for v in [
            base,
            base - 0.5,
            base + 0.5,
            f32::from_bits((base + 0.5).to_bits() - 1),
            f32::from_bits((base - 0.5).to_bits() + 1),
        ] {
            if v >= 1.0 {
                assert_eq!(strings::announced_len(v), Some(v.round() as usize), "{v}");
            }
        }
    }
    let top = MAX_STR_LEN as f32;
    assert_eq!(strings::announced_len(top), Some(MAX_STR_LEN));
    assert_eq!(strings::announced_len(top + 1.0), None);
    assert_eq!(strings::announced_len(0.999), None);
}

/// The registry's name hash is FNV-1a: the published 64-bit test values (empty input, "a").
#[test]
fn registry_hashes_names_by_fnv_1a() {
    assert_eq!(registry::fnv1a(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(registry::fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
}

/// A panic inside the guard (every turbine's work in `DISCON`) reaches the host only as the
/// message in `avcMSG`: no "panicked at" line and no backtrace on stderr, even with
/// RUST_BACKTRACE=1 (both used to be printed, e.g. for `step_max_s` below 1e-8). Run in a
/// child process so that its stderr can be read.
#[test]
fn a_guarded_panic_prints_nothing_on_stderr() {
    if std::env::var_os("HYDROPITCH_QUIET_CHILD").is_some() {
        let e = guard::catch(b"quiet", || -> u32 { panic!("boom-quiet") }).unwrap_err();
        println!("REPORT: {e}");
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "ffi::tests::a_guarded_panic_prints_nothing_on_stderr",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("HYDROPITCH_QUIET_CHILD", "1")
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{so}\n{se}");
    assert!(
        so.contains("REPORT: ") && so.contains("boom-quiet") && so.contains("src/ffi/tests.rs"),
        "{so}"
    );
    assert!(
        !se.contains("panicked") && !se.contains("backtrace") && !se.contains("boom-quiet"),
        "stderr: {se}"
    );
}
