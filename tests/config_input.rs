//! The parameter file as hosts and users hand it over: duplicate keys, a byte-order mark,
//! FIFOs and devices, huge files, non-UTF-8 names, the names hosts send for "no file", and
//! out-of-range values. Each case gives a message naming the file, the key and the value.

mod common;
use common::*;

use std::path::Path;

use hydropitch::config::{Config, LoadError};

fn schema_key(json: &str) -> (String, String) {
    match Config::from_json(json, Path::new("dup.json")) {
        Err(LoadError::Schema { key, message, .. }) => (key, message),
        other => panic!("expected a schema error for {json}, got {other:?}"),
    }
}

#[test]
fn duplicate_keys_are_rejected_naming_the_key() {
    // `"faults"` twice would silently run fault-free (the last one wins in plain serde_json).
    let (key, msg) = schema_key(
        r#"{"faults": [{"blade": 3, "preset": "VSL-", "t_on_s": 10}], "log": {"enabled": false}, "faults": []}"#,
    );
    assert_eq!(key, "faults");
    assert!(msg.contains("twice"), "{msg}");
    // Nested, inside an array element.
    let (key, _) =
        schema_key(r#"{"faults": [{"blade": 3, "preset": "VSL-", "t_on_s": 10, "t_on_s": 50}]}"#);
    assert_eq!(key, "faults[0].t_on_s");
    let (key, _) =
        schema_key(r#"{"actuator": {"hydraulic": {}, "model": "ideal", "model": "hydraulic"}}"#);
    assert_eq!(key, "actuator.model");
    // The whole message names the file too.
    let e = Config::from_json(r#"{"log": {}, "log": {}}"#, Path::new("dup.json")).unwrap_err();
    let s = e.to_string();
    assert!(s.contains("dup.json") && s.contains("`log`"), "{s}");
}

#[test]
fn a_utf8_byte_order_mark_is_accepted() {
    let dir = config_file("bom", "{}");
    let p = dir.parent().unwrap().join("bom.json");
    let mut bytes = vec![0xEF, 0xBB, 0xBF];
    bytes.extend_from_slice(br#"{"actuator": {"model": "ideal"}}"#);
    std::fs::write(&p, bytes).unwrap();
    let (c, _) = Config::load(p.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.actuator.model, hydropitch::config::ActuatorModel::Ideal);
}

#[test]
fn a_constant_aero_moment_is_range_checked() {
    let c = Config::from_json(
        r#"{"aero_moment": {"source": "constant", "m_a_nm": 1e300}}"#,
        Path::new("ma.json"),
    )
    .unwrap();
    let s = c.resolve(Path::new("ma.json")).unwrap_err().to_string();
    assert!(
        s.contains("aero_moment.m_a_nm") && s.contains("1e300"),
        "{s}"
    );
    // A plausible moment is fine.
    let c = Config::from_json(
        r#"{"aero_moment": {"source": "constant", "m_a_nm": -20000}}"#,
        Path::new("ma.json"),
    )
    .unwrap();
    c.resolve(Path::new("ma.json")).unwrap();
}

#[test]
fn devices_and_fifos_are_refused_at_once_with_the_reason() {
    let t = std::time::Instant::now();
    let e = Config::load("/dev/zero").unwrap_err().to_string();
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
    let dir = config_file("fifo", "{}");
    let fifo = dir.parent().unwrap().join("params.fifo");
    let _ = std::fs::remove_file(&fifo);
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let e = Config::load(fifo.to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("params.fifo") && e.contains("not a regular file"),
        "{e}"
    );
    // Neither blocked (a FIFO without a writer blocks open(2)) nor read forever.
    assert!(t.elapsed().as_secs_f64() < 5.0);
}

#[test]
fn a_file_over_one_mebibyte_is_refused() {
    let dir = config_file("huge", "{}");
    let p = dir.parent().unwrap().join("huge.json");
    let mut text = String::from("{\"log\": {\"enabled\": false}}");
    text.push_str(&" ".repeat((1 << 20) + 10));
    std::fs::write(&p, text).unwrap();
    let e = Config::load(p.to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("huge.json") && e.contains("1 MiB"), "{e}");
}

#[test]
fn what_openfast_and_roscos_client_send_for_an_empty_name_gives_built_in_defaults() {
    // OpenFAST v5.0.0 with DLL_InFile = "" sent "./-"; with the ServoDyn folder prepended it
    // is "<folder>/-". ROSCO's client sends its working folder. All mean: no file.
    let dir = config_file("defaults", "{}");
    let folder = dir.parent().unwrap().to_str().unwrap().to_string();
    for name in [
        "".to_string(),
        "   ".to_string(),
        "./-".to_string(),
        "-".to_string(),
        format!("{folder}/-"),
        folder.clone(),
        format!("{folder}/"),
    ] {
        let (c, shown) = Config::load(&name).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_eq!(c, Config::default(), "{name:?}");
        assert!(
            shown.to_string_lossy().contains("built-in defaults"),
            "{name:?}: {}",
            shown.display()
        );
    }
    // A real file in that folder is still read.
    let (c, _) = Config::load(dir.to_str().unwrap()).unwrap();
    assert_eq!(c, Config::default());
    // A missing file is still an error, not silently defaults.
    let e = Config::load(&format!("{folder}/missing.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("missing.json") && e.contains("cannot read"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn a_non_utf8_file_name_is_opened_as_bytes() {
    use std::os::unix::ffi::OsStrExt;
    let dir = config_file("bytes", "{}");
    let raw: &[u8] = b"caf\xe9.json"; // Latin-1 "café.json": not UTF-8
    let p = dir.parent().unwrap().join(std::ffi::OsStr::from_bytes(raw));
    std::fs::write(&p, r#"{"actuator": {"model": "ideal"}}"#).unwrap();
    let (c, _) = Config::load_bytes(p.as_os_str().as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.actuator.model, hydropitch::config::ActuatorModel::Ideal);
}
