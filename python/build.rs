//! Builds the DISCON library (the main crate's cdylib, `cargo build --release --lib
//! --no-default-features`, exactly what a user builds for OpenFAST) and puts it at
//! `hydropitch/lib/libhydropitch.so` so that the wheel ships it and `hydropitch.dll_path()`
//! finds it. The library goes to the main crate's own `target/` (shared with the user's own
//! builds of it); `HYDROPITCH_DLL=<file>` takes an already built library instead.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let root = here.parent().unwrap().to_path_buf();
    println!("cargo:rerun-if-env-changed=HYDROPITCH_DLL");
    for p in ["src", "Cargo.toml", "Cargo.lock", "build.rs", "include", "cbindgen.toml"] {
        println!("cargo:rerun-if-changed={}", root.join(p).display());
    }
    let name = if cfg!(target_os = "macos") {
        "libhydropitch.dylib"
    } else if cfg!(target_os = "windows") {
        "hydropitch.dll"
    } else {
        "libhydropitch.so"
    };
    let built = match std::env::var_os("HYDROPITCH_DLL") {
        Some(p) => PathBuf::from(p),
        None => build_dll(&root, name),
    };
    let dest_dir = here.join("hydropitch").join("lib");
    std::fs::create_dir_all(&dest_dir).expect("create hydropitch/lib");
    let dest = dest_dir.join(name);
    copy_if_changed(&built, &dest);
}

fn build_dll(root: &Path, name: &str) -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = root.join("target");
    let mut cmd = Command::new(cargo);
    cmd.args(["build", "--release", "--lib", "--no-default-features", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target);
    // This build script's own settings are not the library's.
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy().into_owned();
        if (k.starts_with("CARGO_") && k != "CARGO_HOME") || k == "RUSTFLAGS" || k == "TARGET" {
            cmd.env_remove(&k);
        }
    }
    let status = cmd.status().expect("run cargo build for the DISCON library");
    assert!(status.success(), "cargo build --release --lib (the DISCON library) failed");
    let p = target.join("release").join(name);
    assert!(p.exists(), "{} was not built", p.display());
    p
}

fn copy_if_changed(from: &Path, to: &Path) {
    let same = std::fs::read(to).ok().is_some_and(|old| std::fs::read(from).is_ok_and(|new| new == old));
    if !same {
        std::fs::copy(from, to).unwrap_or_else(|e| panic!("copy {} -> {}: {e}", from.display(), to.display()));
    }
}
