//! Generates the C header from the exported items in `src/ffi/` with cbindgen.
//!
//! The header is written to `$OUT_DIR/hydropitch.h` on every build; `tests/header.rs` fails
//! when it differs from the committed `include/hydropitch.h`. Set `HYDROPITCH_WRITE_HEADER=1`
//! to write the committed copy as well.

use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=src/ffi");
    println!("cargo:rerun-if-changed=src/lib.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-env-changed=HYDROPITCH_WRITE_HEADER");
    let crate_dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(env::var("OUT_DIR").unwrap()).join("hydropitch.h");
    let config =
        cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    match cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
    {
        Ok(bindings) => {
            bindings.write_to_file(&out);
            if env::var_os("HYDROPITCH_WRITE_HEADER").is_some() {
                bindings.write_to_file(crate_dir.join("include").join("hydropitch.h"));
            }
        }
        Err(e) => {
            // Do not break the build of the library over the header; the header test fails.
            println!("cargo:warning=cbindgen could not generate the header: {e}");
            std::fs::write(&out, format!("/* cbindgen failed: {e} */\n")).unwrap();
        }
    }
}
