//! `docs/results/bit-identity/compare.sh`, the check that a change keeps every output byte
//! (`docs/design/performance.md`): it says "same" for a build against itself, and it catches a
//! difference (a run with another turbulence seed) with its exit status.

use std::path::{Path, PathBuf};
use std::process::Command;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/bit-identity/compare.sh")
}

/// A fresh directory under the system's temporary one.
fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hp-bit-identity-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(reference: &Path, new: &Path, out: &Path) -> (i32, String) {
    let o = Command::new("bash")
        .arg(script())
        .arg(reference)
        .arg(new)
        .arg(out)
        .output()
        .expect("run compare.sh");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
    )
}

#[test]
fn a_build_against_itself_is_the_same_in_all_nine_files() {
    let dir = tmp("same");
    let bin = Path::new(env!("CARGO_BIN_EXE_hydropitch"));
    let (code, text) = run(bin, bin, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, 0, "{text}");
    assert_eq!(
        text.lines().filter(|l| l.ends_with(" same")).count(),
        9,
        "{text}"
    );
}

#[test]
fn other_outputs_are_reported_different_with_exit_status_1() {
    let dir = tmp("different");
    let bin = Path::new(env!("CARGO_BIN_EXE_hydropitch"));
    // The same binary, every run with turbulence seed 2 instead of the default 1.
    let wrapper = dir.join("seed2.sh");
    std::fs::write(
        &wrapper,
        format!("#!/bin/sh\nexec '{}' \"$@\" --seed 2\n", bin.display()),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&wrapper, std::fs::Permissions::from_mode(0o755)).unwrap();
    let (code, text) = run(bin, &wrapper, &dir.join("out"));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, 1, "{text}");
    for c in ["def", "exc", "flt"] {
        assert!(
            text.contains(&format!("{c}/simulate.out DIFFERENT")),
            "{text}"
        );
    }
}
