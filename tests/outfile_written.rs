//! The built-in campaign engine checks its `.out` on disk against what it wrote instead of
//! parsing it again (`outfile::Written`, docs/design/performance.md §10). That is only sound if what
//! the writer says a reader finds is what a reader finds, and if any difference between the
//! file and the bytes written is caught: both are checked here on a closed-loop run with
//! faults, alarms and the reaction channels.

use std::path::Path;

use hydropitch::config::Config;
use hydropitch::model::sim::{Turbulence, TurbulenceClass, Wind};
use hydropitch::output::outfile::{Digest, OutFile, OutFileError};
use hydropitch::tools::harness::simulate::{simulate, write_out, write_out_written, SimSpec};

#[test]
fn what_the_writer_says_it_wrote_is_what_a_reader_reads_and_any_change_is_caught() {
    let dir = std::env::temp_dir().join(format!("hp-written-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c = Config::from_json(
        r#"{"faults": [{"blade": 3, "preset": "VEF-M2", "t_on_s": 5}, {"blade": 2, "preset": "VSL-", "t_on_s": 8}],
            "detector": {"reactions": {"vef_compensate_friction": true, "vsl_shutdown": true}},
            "log": {"enabled": false}}"#,
        Path::new("t.json"),
    )
    .unwrap();
    let r = c.resolve(Path::new("t.json")).unwrap();
    let wind = Wind::Turbulent(Box::new(Turbulence::generate(
        17.0,
        TurbulenceClass::A,
        3,
        40.0,
        90.0,
        63.0,
    )));
    let res = simulate(
        r,
        &SimSpec {
            wind: &wind,
            duration_s: 40.0,
            outname: dir.join("sim").to_str().unwrap(),
            config_file: Path::new("t.json"),
            floating: None,
        },
        &mut |_| {},
    )
    .unwrap();
    let out = dir.join("w.out");
    let w = write_out_written(&out, &res.rows, ["test", "written"], "check")
        .unwrap()
        .expect("every value finite");
    // The same bytes as the plain writer.
    let plain = dir.join("plain.out");
    write_out(&plain, &res.rows, ["test", "written"], "check").unwrap();
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(bytes, std::fs::read(&plain).unwrap());
    // What a reader finds, value for value and bit for bit (the sign of zero too).
    let read = OutFile::read(&out).unwrap();
    assert_eq!(read.names, w.file.names);
    assert_eq!(read.units, w.file.units);
    assert!(
        read.names.iter().any(|n| n == "RctStop3"),
        "{:?}",
        read.names
    );
    assert_eq!(read.rows.len(), res.rows.len());
    assert_eq!(read.rows.len(), w.file.rows.len());
    for (k, (a, b)) in read.rows.iter().zip(&w.file.rows).enumerate() {
        assert_eq!(a.len(), b.len());
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            assert_eq!(x.to_bits(), y.to_bits(), "row {k}, {}", read.names[j]);
        }
    }
    // The run did exercise the fault and detector cells (not just zeros).
    let j = read.find("Fault3").unwrap();
    assert!(read.rows.iter().any(|r| r[j] != 0.0));
    let neg = read.rows.iter().flatten().filter(|x| **x < 0.0).count();
    assert!(neg > 0);
    // The digest is the file's.
    let d = Digest::of_file(&out).unwrap();
    assert_eq!((d.len(), d.value()), (w.digest.len(), w.digest.value()));
    assert_eq!(d.len(), bytes.len() as u64);
    assert_eq!(w.clone().verify(&out, "w.out").unwrap(), w.file);

    // Cut short by one byte, a lost piece in the middle, one byte changed, a byte appended:
    // each is named, none passes.
    let changed = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = bytes.clone();
        f(&mut b);
        std::fs::write(&out, &b).unwrap();
        match w.clone().verify(&out, "w.out") {
            Err(e @ OutFileError::Changed { .. }) => e.to_string(),
            other => panic!("not caught: {other:?}"),
        }
    };
    let m = changed(&|b| {
        b.pop();
    });
    assert!(m.contains("bytes on disk") && m.starts_with("w.out"), "{m}");
    changed(&|b| {
        let n = b.len() / 2;
        b.drain(n..n + 4096);
    });
    let m = changed(&|b| {
        let n = b.len() / 3;
        b[n] ^= 0x01;
    });
    assert!(m.contains("does not hold what was written"), "{m}");
    changed(&|b| b.push(b'\n'));
    // A row a reader would reject (a non-finite value): no table, the file still written.
    let mut bad = res.rows[..3].to_vec();
    bad[1].power_w = f64::NAN;
    assert!(write_out_written(&out, &bad, ["test", "nan"], "check")
        .unwrap()
        .is_none());
    assert!(matches!(
        OutFile::read(&out),
        Err(OutFileError::NotFinite { .. })
    ));
    assert!(
        write_out_written(&out, &res.rows[..3], ["test", "ok"], "check")
            .unwrap()
            .is_some()
    );
    // A missing file is a read error.
    std::fs::remove_file(&out).unwrap();
    assert!(matches!(
        w.clone().verify(&out, "w.out"),
        Err(OutFileError::Read { .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_digest_does_not_depend_on_how_the_bytes_are_cut() {
    let data: Vec<u8> = (0..10_007u32).map(|i| (i * 7919 % 251) as u8).collect();
    let mut whole = Digest::new();
    whole.update(&data);
    for piece in [1, 3, 7, 8, 9, 64, 1000, 4096] {
        let mut d = Digest::new();
        for c in data.chunks(piece) {
            d.update(c);
        }
        d.update(&[]);
        assert_eq!(d, whole, "pieces of {piece}");
        assert_eq!(d.value(), whole.value());
    }
    // Any one byte changed, and any shorter stream, gives another digest.
    for i in (0..data.len()).step_by(97) {
        let mut b = data.clone();
        b[i] = b[i].wrapping_add(1);
        let mut d = Digest::new();
        d.update(&b);
        assert_ne!(d.value(), whole.value(), "byte {i}");
        let mut d = Digest::new();
        d.update(&data[..i]);
        assert_ne!(d.value(), whole.value(), "first {i} bytes");
    }
    // Trailing zeros are not lost in the padding.
    let (mut a, mut b) = (Digest::new(), Digest::new());
    a.update(b"abc");
    b.update(b"abc\0");
    assert_ne!(a.value(), b.value());
}
