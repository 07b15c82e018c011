//! ROSCO's Python toolbox as a real client: `tests/python/rosco_client.py` loads the built
//! library with ROSCO's `ControllerInterface` and closes the loop with `rosco.toolbox.sim.Sim`
//! on the NREL 5-MW Cp surfaces (`fixtures/rotor/`), 10 -> 17 m/s wind step, 300 s, twice in
//! one process. The script checks rated rotor speed 12.1 rpm +- 1 %, a realistic pitch and
//! identical runs; this test checks the numbers it prints as well.
//!
//! Python: `$HYDROPITCH_PYTHON`, else `target/pyenv/bin/python` (made by `.ci/run` from
//! `tests/python/requirements.txt`, which pins `rosco`). The test needs one, so it
//! is ignored by `cargo test` (reported as ignored, with this reason); `.ci/run` runs it with
//! `cargo test --test python_readers --test rosco_client -- --ignored`, and there, as
//! anywhere it is asked for, a missing Python fails it.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn python() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("HYDROPITCH_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/pyenv/bin/python");
    p.exists().then_some(p)
}

#[test]
#[ignore = "needs a Python with rosco: target/pyenv (made by .ci/run) or $HYDROPITCH_PYTHON; run with -- --ignored"]
fn rosco_toolbox_sim_settles_at_rated_speed_with_realistic_pitch_twice_identically() {
    let py = python().expect(
        "no $HYDROPITCH_PYTHON and no target/pyenv/bin/python (.ci/run makes the venv from tests/python/requirements.txt)",
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = common::cdylib();
    let wd = std::env::temp_dir().join(format!("hydropitch-rosco-{}", std::process::id()));
    std::fs::create_dir_all(&wd).unwrap();
    let out = Command::new(&py)
        .arg(root.join("tests/python/rosco_client.py"))
        .arg(&lib)
        .arg(root.join("fixtures/rotor/Cp_Ct_Cq.NREL5MW.txt"))
        .arg(&wd)
        .env("MPLBACKEND", "Agg")
        .output()
        .expect("python runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or("");
    eprintln!("rosco_client.py: {last}");
    assert!(
        out.status.success(),
        "rosco_client.py failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(last).expect("a JSON line");
    let rpm = v["rpm_mean"].as_f64().unwrap();
    assert!((rpm / 12.1 - 1.0).abs() <= 0.01, "{v}");
    let pitch = v["pitch_deg_mean"].as_f64().unwrap();
    // NREL 5-MW steady pitch is 12.1 deg at 16 m/s and 14.9 deg at 18 m/s (NREL/TP-500-38060).
    assert!((10.0..=17.0).contains(&pitch), "{v}");
    assert_eq!(v["identical"], true, "{v}");
}
