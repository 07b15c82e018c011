//! ABI tests with raw buffers: what a careless or unusual host can pass to `DISCON`, and what
//! it gets back. Each case checks the documented `aviFAIL` and message, and that the process
//! survives to make the next call.

mod common;
use common::*;

use std::os::raw::{c_char, c_int};
use std::ptr;

use hydropitch::ffi::DISCON;

fn ideal_cfg(tag: &str) -> String {
    config_file(
        tag,
        r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
    )
    .to_str()
    .unwrap()
    .to_string()
}

fn start(h: &mut Host) -> c_int {
    h.call(0, 0.0, 0.0125, 122.9, [0.1; 3])
}

#[test]
fn null_avi_fail_returns_without_touching_anything() {
    let mut a = vec![7.0f32; 100];
    // SAFETY: null aviFAIL is part of the contract: nothing happens.
    unsafe {
        DISCON(
            a.as_mut_ptr(),
            ptr::null_mut(),
            ptr::null(),
            ptr::null_mut(),
            ptr::null_mut(),
        )
    };
    assert!(a.iter().all(|&v| v == 7.0));
}

#[test]
fn null_swap_is_an_error_with_a_message() {
    let mut fail: c_int = 0;
    let mut msg = vec![1 as c_char; 256];
    // SAFETY: null avrSWAP is handled; msg is 256 bytes (the fallback size).
    unsafe {
        DISCON(
            ptr::null_mut(),
            &mut fail,
            ptr::null(),
            ptr::null_mut(),
            msg.as_mut_ptr(),
        )
    };
    assert_eq!(fail, -1);
    let s = unsafe { std::ffi::CStr::from_ptr(msg.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    assert!(s.contains("avrSWAP is a null pointer"), "{s}");
}

#[test]
fn null_strings_mean_defaults_and_an_unnamed_turbine() {
    let mut a = vec![0.0f32; 200];
    a[2] = 0.0125;
    a[19] = 122.9;
    a[60] = 3.0;
    let mut fail: c_int = 5;
    // Built-in defaults are the hydraulic actuator; its log goes to ./hydropitch.out unless
    // disabled, so run in a scratch directory.
    let dir = std::env::temp_dir().join(format!("hydropitch-null-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let old = std::env::current_dir().unwrap();
    std::env::set_current_dir(&dir).unwrap();
    // SAFETY: null strings and message are part of the contract.
    unsafe {
        DISCON(
            a.as_mut_ptr(),
            &mut fail,
            ptr::null(),
            ptr::null_mut(),
            ptr::null_mut(),
        )
    };
    std::env::set_current_dir(old).unwrap();
    assert_eq!(fail, 0);
    assert!(a[46] > 0.0, "torque demand written");
    a[0] = -1.0;
    // SAFETY: as above.
    unsafe {
        DISCON(
            a.as_mut_ptr(),
            &mut fail,
            ptr::null(),
            ptr::null_mut(),
            ptr::null_mut(),
        )
    };
    assert_eq!(fail, 0);
}

#[test]
fn one_byte_message_buffer_gets_only_a_nul() {
    let mut h = Host::new("abi-1byte", "/no/such/file.json", true);
    h.set(49, 1.0);
    h.msg = vec![0x55; 4];
    let fail = start(&mut h);
    assert_eq!(fail, -1);
    assert_eq!(h.msg[0], 0, "NUL at byte 0");
    assert_eq!(h.msg[1], 0x55, "nothing written past the 1-byte buffer");
}

#[test]
fn short_message_buffer_is_truncated_and_nul_terminated() {
    let mut h = Host::new("abi-short", "/no/such/file.json", true);
    h.set(49, 20.0);
    h.msg = vec![0x55; 32];
    assert_eq!(start(&mut h), -1);
    assert_eq!(h.msg[19], 0);
    assert_eq!(h.msg[20], 0x55);
    assert_eq!(h.message().len(), 19);
}

#[test]
fn infile_without_nul_is_read_to_record_50() {
    let cfg = ideal_cfg("nonul");
    let mut h = Host::new("abi-nonul", &cfg, true);
    // Record 50 = exact length without NUL (as ROSCO's toolbox sends); follow the name with
    // junk instead of a NUL.
    let mut bytes = cfg.clone().into_bytes();
    bytes.extend_from_slice(b"JUNKJUNK");
    h.set(50, cfg.len() as f32);
    h.set(3, 0.0125);
    h.set(20, 122.9);
    let mut fail: c_int = 9;
    let name = h.outname.clone();
    let mut name = name;
    // SAFETY: record 50 bytes of `bytes` are readable; no NUL needed.
    unsafe {
        DISCON(
            h.swap.as_mut_ptr(),
            &mut fail,
            bytes.as_ptr().cast(),
            name.as_mut_ptr().cast(),
            h.msg.as_mut_ptr(),
        )
    };
    assert_eq!(fail, 0, "{}", h.message());
    assert!(h.message().contains("hydropitch.json"), "{}", h.message());
}

#[test]
fn missing_file_is_named() {
    let mut h = Host::new("abi-missing", "/no/such/dir/params.json", true);
    assert_eq!(start(&mut h), -1);
    let m = h.message();
    assert!(
        m.contains("/no/such/dir/params.json") && m.contains("cannot read"),
        "{m}"
    );
    // The process survives and a later good start works.
    let cfg = ideal_cfg("after-missing");
    let mut h = Host::new("abi-missing", &cfg, true);
    assert_eq!(start(&mut h), 0, "{}", h.message());
}

#[test]
fn bad_key_is_named_with_file_and_path() {
    let cfg = config_file("badkey", r#"{"actuator": {"model": "ideal", "modle": 3}}"#);
    let mut h = Host::new("abi-badkey", cfg.to_str().unwrap(), true);
    assert_eq!(start(&mut h), -1);
    let m = h.message();
    assert!(
        m.contains(cfg.to_str().unwrap())
            && m.contains("actuator.modle")
            && m.contains("unknown field"),
        "{m}"
    );
}

#[test]
fn out_of_range_value_is_named_with_its_value() {
    let cfg = config_file(
        "badval",
        r#"{"actuator": {"model": "ideal", "host_pitch_tolerance_deg": -2}}"#,
    );
    let mut h = Host::new("abi-badval", cfg.to_str().unwrap(), true);
    assert_eq!(start(&mut h), -1);
    let m = h.message();
    assert!(
        m.contains("actuator.host_pitch_tolerance_deg") && m.contains("-2"),
        "{m}"
    );
}

#[test]
fn nan_speed_time_pitch_and_bad_dt_are_errors_naming_the_record() {
    let cfg = ideal_cfg("nan");
    let mut h = Host::new("abi-nan", &cfg, true);
    assert_eq!(start(&mut h), 0, "{}", h.message());
    let cases: [(usize, f32, &str); 6] = [
        (20, f32::NAN, "record 20"),
        (2, f32::INFINITY, "record 2"),
        (4, f32::NAN, "record 4"),
        (34, f32::NEG_INFINITY, "record 34"),
        (3, 0.0, "record 3"),
        (3, -0.0125, "record 3"),
    ];
    for (rec, v, want) in cases {
        h.call(1, 0.0125, 0.0125, 122.9, [0.1; 3]);
        h.set(rec, v);
        let fail = h.raw_call();
        assert_eq!(fail, -1, "record {rec} = {v}");
        assert!(h.message().contains(want), "{}", h.message());
    }
    // Good input again works: an input error does not poison the instance.
    assert_eq!(
        h.call(1, 0.025, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        h.message()
    );
}

#[test]
fn two_blades_and_non_position_actuator_are_rejected() {
    let cfg = ideal_cfg("blades");
    let mut h = Host::new("abi-blades", &cfg, true);
    h.set(61, 2.0);
    assert_eq!(start(&mut h), -1);
    assert!(h.message().contains("record 61"), "{}", h.message());
    h.set(61, 3.0);
    h.set(10, 1.0);
    assert_eq!(start(&mut h), -1);
    assert!(h.message().contains("record 10"), "{}", h.message());
}

#[test]
fn unknown_status_and_step_before_start_are_errors() {
    let cfg = ideal_cfg("status");
    let mut h = Host::new("abi-status", &cfg, true);
    assert_eq!(h.call(1, 0.0, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(h.message().contains("status) = 0"), "{}", h.message());
    assert_eq!(h.call(7, 0.0, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(h.message().contains("unknown status"), "{}", h.message());
    assert_eq!(h.call(-9, 0.0, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(h.message().contains("checkpoint"), "{}", h.message());
}

#[test]
fn status_zero_again_fully_reinitialises() {
    let cfg = ideal_cfg("reinit");
    let run = |h: &mut Host| -> Vec<[f32; 4]> {
        let mut v = Vec::new();
        for k in 0..400 {
            let t = k as f32 * 0.0125;
            let status = if k == 0 { 0 } else { 1 };
            assert_eq!(
                h.call(status, t, 0.0125, 125.0 + (t * 0.7).sin(), [0.05; 3]),
                0
            );
            v.push([h.get(42), h.get(43), h.get(44), h.get(47)]);
        }
        v
    };
    let mut h = Host::new("abi-reinit", &cfg, true);
    let first = run(&mut h);
    let second = run(&mut h);
    assert_eq!(first, second);
}

#[test]
fn out_of_range_speed_and_time_jump_are_errors() {
    let cfg = ideal_cfg("range");
    let mut h = Host::new("abi-range", &cfg, true);
    assert_eq!(h.call(0, 0.0, 0.0125, 122.9, [0.1; 3]), 0);
    // 1173.7 rpm sent as if it were rad/s is fine (a fast generator), 11737 is not.
    assert_eq!(h.call(1, 0.0125, 0.0125, 11737.0, [0.1; 3]), -1);
    assert!(
        h.message().contains("record 20") && h.message().contains("11737"),
        "{}",
        h.message()
    );
    assert_eq!(h.call(1, 5.0, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(
        h.message().contains("record 2") && h.message().contains("previous call"),
        "{}",
        h.message()
    );
    assert_eq!(
        h.call(1, 0.025, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        h.message()
    );
}

#[test]
fn time_going_backwards_is_an_error() {
    let cfg = ideal_cfg("backwards");
    let mut h = Host::new("abi-back", &cfg, true);
    assert_eq!(h.call(0, 10.0, 0.0125, 122.9, [0.1; 3]), 0);
    assert_eq!(h.call(1, 9.0, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(h.message().contains("backwards"), "{}", h.message());
}

#[test]
fn written_records_are_exactly_the_documented_set() {
    let cfg = ideal_cfg("records");
    let mut h = Host::new("abi-records", &cfg, true);
    for (i, v) in h.swap.iter_mut().enumerate() {
        if ![0usize, 1, 2, 3, 9, 19, 20, 27, 32, 33, 48, 49, 50, 60, 128].contains(&i) {
            *v = -777.0;
        }
    }
    start(&mut h);
    let written: Vec<usize> = (1..=3300).filter(|&r| h.get(r) != -777.0).collect();
    let expected = [
        1, 2, 3, 4, 10, 20, 21, 28, 33, 34, 35, 36, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 55,
        56, 61, 65, 129,
    ];
    assert_eq!(written, expected);
    assert_eq!(
        (
            h.get(35),
            h.get(36),
            h.get(41),
            h.get(46),
            h.get(48),
            h.get(55),
            h.get(56),
            h.get(65)
        ),
        (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(h.get(45), h.get(42));
}

#[test]
fn turbine_names_that_are_not_utf8_are_told_apart_by_their_bytes() {
    // Two avcOUTNAME byte strings that a lossy decoding maps to the same text ("t\u{fffd}").
    let cfg = ideal_cfg("names-bytes");
    let mut a = Host::new("x", &cfg, true);
    a.outname = b"turbine-\xff\0".to_vec();
    let mut b = Host::new("x", &cfg, true);
    b.outname = b"turbine-\xfe\0".to_vec();
    for h in [&mut a, &mut b] {
        let n = h.outname.len() as f32;
        h.set(51, n);
    }
    assert_eq!(start(&mut a), 0, "{}", a.message());
    // b never had a status-0 call: it is not a's turbine.
    let fail = b.call(1, 0.0125, 0.0125, 122.9, [0.1; 3]);
    assert_eq!(
        fail, -1,
        "a name that differs in its bytes shared an instance"
    );
    assert!(
        b.message().contains("no controller instance"),
        "{}",
        b.message()
    );
    assert_eq!(
        a.call(1, 0.0125, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        a.message()
    );
    a.call(-1, 0.0, 0.0125, 0.0, [0.0; 3]);
}

/// Call DISCON on a guarded array of `n` records (record 129 = `n` when `announce`), with a
/// guarded message buffer of `msg_len` bytes announced in record 49.
#[cfg(unix)]
fn guarded_call(
    a: &mut Guarded,
    msg: &mut Guarded,
    infile: &std::ffi::CStr,
    name: &[u8],
) -> (c_int, String) {
    let mut fail: c_int = 7;
    let mut outname = name.to_vec();
    // SAFETY: the array and message buffer are valid for the sizes announced; DISCON must not
    // go past them (the guard pages would kill the test).
    unsafe {
        DISCON(
            a.ptr.cast(),
            &mut fail,
            infile.as_ptr(),
            outname.as_mut_ptr().cast(),
            msg.ptr.cast(),
        )
    };
    let text = if msg.len > 0 {
        // SAFETY: DISCON NUL-terminates within the buffer when it writes at all.
        let b = unsafe { std::slice::from_raw_parts(msg.ptr, msg.len) };
        let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
        String::from_utf8_lossy(&b[..end]).into_owned()
    } else {
        String::new()
    };
    (fail, text)
}

#[cfg(unix)]
#[test]
fn with_record_129_set_nothing_at_or_past_the_end_of_the_array_is_touched() {
    // 129 records (the documented minimum) and ROSCO's client's 500, each ending at a guard
    // page; M_A read from records 130-132 (past the 129-record array) or 600-602 (past 500).
    for (n, recs, fits) in [
        (129usize, [130usize, 131, 132], false),
        (500, [130, 131, 132], true),
        (500, [600, 601, 602], false),
    ] {
        let cfg = config_file(
            &format!("guard-{n}-{}", recs[0]),
            &format!(
                r#"{{"actuator": {{"model": "ideal"}}, "aero_moment": {{"source": "records", "records": [{}, {}, {}]}}, "log": {{"enabled": false}}}}"#,
                recs[0], recs[1], recs[2]
            ),
        );
        let infile = std::ffi::CString::new(cfg.to_str().unwrap()).unwrap();
        let mut a = Guarded::new(4 * n);
        let mut msg = Guarded::new(256);
        let name = format!("guard-{n}-{}\0", recs[0]).into_bytes();
        {
            let s = a.floats();
            s.fill(0.0);
            s[2] = 0.0125;
            s[19] = 122.9;
            s[3] = 0.1;
            s[32] = 0.1;
            s[33] = 0.1;
            s[48] = 256.0;
            s[49] = (infile.as_bytes().len() + 1) as f32;
            s[50] = name.len() as f32;
            s[60] = 3.0;
            s[128] = n as f32;
            for &r in &recs {
                if r <= n {
                    s[r - 1] = -2.0e4;
                }
            }
        }
        let (fail, text) = guarded_call(&mut a, &mut msg, &infile, &name);
        if fits {
            assert_eq!(fail, 0, "{n}: {text}");
            for k in 1..50 {
                let s = a.floats();
                s[0] = 1.0;
                s[1] = k as f32 * 0.0125;
                let (fail, text) = guarded_call(&mut a, &mut msg, &infile, &name);
                assert_eq!(fail, 0, "{n}: {text}");
            }
        } else {
            assert_eq!(fail, -1, "{n}: {text}");
            assert!(
                text.contains(&format!("record {}", recs[0])) && text.contains("beyond"),
                "{n}: {text}"
            );
        }
        a.floats()[0] = -1.0;
        guarded_call(&mut a, &mut msg, &infile, &name);
    }
}

#[cfg(unix)]
#[test]
fn record_49_zero_means_no_room_for_a_message() {
    let cfg = std::ffi::CString::new("/nonexistent/hydropitch.json").unwrap();
    let mut a = Guarded::new(4 * 129);
    // A 1-byte message buffer followed by a guard page; record 49 = 0.
    let msg = Guarded::new(1);
    // SAFETY: one mapped byte.
    unsafe { *msg.ptr = b'x' };
    {
        let s = a.floats();
        s.fill(0.0);
        s[2] = 0.0125;
        s[60] = 3.0;
        s[128] = 129.0;
    }
    let mut fail: c_int = 7;
    let mut name = b"no-room\0".to_vec();
    // SAFETY: valid buffers; record 49 = 0 says avcMSG has no room.
    unsafe {
        DISCON(
            a.ptr.cast(),
            &mut fail,
            cfg.as_ptr(),
            name.as_mut_ptr().cast(),
            msg.ptr.cast(),
        )
    };
    // The error is still reported through aviFAIL; the byte is untouched.
    assert_eq!(fail, -1);
    // SAFETY: one mapped byte.
    assert_eq!(unsafe { *msg.ptr }, b'x');
}
