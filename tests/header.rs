//! The committed C header must be exactly what cbindgen generates from the source, and a C
//! program that includes it must compile warning-free, load the library and drive it.

mod common;

use std::path::Path;
use std::process::Command;

#[test]
fn committed_header_matches_cbindgen_output() {
    let generated = std::fs::read_to_string(concat!(env!("OUT_DIR"), "/hydropitch.h")).unwrap();
    let committed =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("include/hydropitch.h"))
            .unwrap();
    assert!(
        generated == committed,
        "include/hydropitch.h is stale: regenerate with `HYDROPITCH_WRITE_HEADER=1 cargo build` and commit it"
    );
    assert!(committed.contains("void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, char *avcOUTNAME, char *avcMSG);"));
}

#[test]
#[cfg(unix)]
fn c_program_including_the_header_loads_the_library_and_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("hydropitch-c-smoke-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let exe = out.join("smoke");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(root.join("include"))
        .arg(root.join("tests/c/smoke.c"))
        .arg("-o")
        .arg(&exe)
        .args(["-ldl", "-lm"])
        .status()
        .expect("a C compiler (cc) is needed for this test");
    assert!(status.success(), "C smoke program failed to compile");
    let cfg = common::config_file("c-smoke", r#"{"log": {"enabled": false}}"#);
    let run = Command::new(&exe)
        .arg(common::cdylib())
        .arg(&cfg)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    eprintln!("{stdout}{}", String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "C smoke program failed");
    assert!(stdout.contains("calls: 400 ok"), "{stdout}");
}
