//! Cross-check with an independent reader: a `simulate.out` and a DLL log read by
//! `openfast-io`'s `FASTOutputFile` (tests/python/read_out.py) give the channel names, units
//! and statistics hydropitch computed itself.
//!
//! Python: `$HYDROPITCH_PYTHON`, else `target/pyenv/bin/python` (made by `.ci/run` from
//! `tests/python/requirements.txt`). The test needs one, so it is
//! ignored by `cargo test` (reported as ignored, with this reason); `.ci/run` runs it with
//! `cargo test --test python_readers --test rosco_client -- --ignored`, and there, as
//! anywhere it is asked for, a missing Python fails it.

use std::path::{Path, PathBuf};
use std::process::Command;

use hydropitch::config::Config;
use hydropitch::model::sim::{Turbulence, TurbulenceClass, Wind};
use hydropitch::tools::harness::simulate::{simulate, stats, write_out, SimSpec};

fn python() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("HYDROPITCH_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/pyenv/bin/python");
    p.exists().then_some(p)
}

fn read_with_openfast_io(py: &Path, out: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_out.py");
    let o = Command::new(py)
        .arg(&script)
        .arg(out)
        .output()
        .expect("python runs");
    assert!(
        o.status.success(),
        "read_out.py failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON from read_out.py")
}

#[test]
#[ignore = "needs a Python with openfast-io: target/pyenv (made by .ci/run) or $HYDROPITCH_PYTHON; run with -- --ignored"]
fn openfast_io_reads_simulate_out_with_our_channels_and_statistics() {
    let py = python().expect(
        "no $HYDROPITCH_PYTHON and no target/pyenv/bin/python (.ci/run makes the venv from tests/python/requirements.txt)",
    );
    let dir = std::env::temp_dir().join(format!("hp-pyreader-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut c = Config::from_json(
        r#"{"faults": [{"blade": 3, "preset": "VSL-", "t_on_s": 40}]}"#,
        Path::new("t.json"),
    )
    .unwrap();
    c.log.path = Some(dir.join("dll.out").display().to_string());
    let r = c.resolve(Path::new("t.json")).unwrap();
    let wind = Wind::Turbulent(Box::new(Turbulence::generate(
        17.0,
        TurbulenceClass::C,
        1,
        80.0,
        90.0,
        63.0,
    )));
    let res = simulate(
        r,
        &SimSpec {
            wind: &wind,
            duration_s: 80.0,
            outname: dir.join("sim").to_str().unwrap(),
            config_file: Path::new("t.json"),
        },
        &mut |_| {},
    )
    .unwrap();
    let out = dir.join("simulate.out");
    write_out(&out, &res.rows, ["test", "test"], "cross-check").unwrap();
    let j = read_with_openfast_io(&py, &out);

    let names: Vec<&str> = j["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let units: Vec<&str> = j["units"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let unit = |n: &str| {
        units[names
            .iter()
            .position(|x| *x == n)
            .unwrap_or_else(|| panic!("openfast-io did not find channel {n}: {names:?}"))]
    };
    assert_eq!(j["rows"].as_u64().unwrap() as usize, res.rows.len());
    for (n, u) in [
        ("Time", "s"),
        ("Wind1VelX", "m/s"),
        ("RotSpeed", "rpm"),
        ("GenSpeed", "rpm"),
        ("GenTq", "kN-m"),
        ("GenPwr", "kW"),
        ("RotThrust", "kN"),
        ("BldPitch3", "deg"),
        ("BlPitchC1", "deg"),
        ("PA3", "bar"),
        ("Xvs3", "mm"),
    ] {
        assert_eq!(unit(n), u, "unit of {n}");
    }
    let ours_pw = stats(res.rows.iter().map(|x| x.power_w * 1e-3));
    let ours_rpm = stats(
        res.rows
            .iter()
            .map(|x| x.rotor_speed_radps * 30.0 / std::f64::consts::PI),
    );
    let ours_b3 = stats(res.rows.iter().map(|x| x.pitch_rad[2].to_degrees()));
    let theirs = |k: &str, n: &str| j[k][n].as_f64().unwrap();
    println!(
        "GenPwr mean: ours {:.4} kW, openfast-io {:.4} kW; RotSpeed std: ours {:.5} rpm, openfast-io {:.5} rpm; BldPitch1 max (openfast-io) {:.3} deg, BldPitch3 mean ours {:.4} / openfast-io {:.4} deg",
        ours_pw.0,
        theirs("mean", "GenPwr"),
        ours_rpm.1,
        theirs("std", "RotSpeed"),
        theirs("max", "BldPitch1"),
        ours_b3.0,
        theirs("mean", "BldPitch3"),
    );
    // Printed with 7 significant digits: agreement to 1e-5 relative.
    assert!((theirs("mean", "GenPwr") / ours_pw.0 - 1.0).abs() < 1e-5);
    assert!((theirs("std", "RotSpeed") / ours_rpm.1 - 1.0).abs() < 1e-4);
    assert!((theirs("mean", "BldPitch3") - ours_b3.0).abs() < 1e-4);

    // The DLL's own log, read by the same reader.
    let j = read_with_openfast_io(&py, &dir.join("dll.out"));
    let names: Vec<&str> = j["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(names[0], "Time");
    assert!(
        names.contains(&"BldPitch3") && names.contains(&"GenSpeed"),
        "{names:?}"
    );
    let n_log = j["rows"].as_u64().unwrap() as usize;
    let log_gen_rpm = j["mean"]["GenSpeed"].as_f64().unwrap();
    let ours_gen = stats(
        res.rows
            .iter()
            .map(|x| x.gen_speed_radps * 30.0 / std::f64::consts::PI),
    )
    .0;
    println!(
        "DLL log: {n_log} rows, mean GenSpeed {log_gen_rpm:.3} rpm (simulate: {ours_gen:.3} rpm)"
    );
    assert_eq!(n_log, res.rows.len());
    // The log holds the float32 records the DLL received.
    assert!((log_gen_rpm / ours_gen - 1.0).abs() < 1e-5);
    std::fs::remove_dir_all(&dir).ok();
}
