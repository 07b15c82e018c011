//! Numbers quoted in `docs/` against what the code computes. Each number is read from the
//! document as printed and must agree with the code within half a unit of its last printed
//! digit (or the tolerance stated beside the table).

use std::path::Path;

use hydropitch::controller::{TorqueLaw, Variant};

fn doc(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs").join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The first number printed right after an occurrence of `before` in `text` (spaces
/// between digit groups allowed), with half a unit of its last digit.
fn number_after(text: &str, before: &str) -> (f64, f64) {
    for (i, _) in text.match_indices(before) {
        let s: String = text[i + before.len()..]
            .chars()
            .skip_while(|c| *c == ' ')
            .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == ' ' || *c == '\u{202f}')
            .filter(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        let s = s.trim_end_matches('.');
        if let Ok(v) = s.parse::<f64>() {
            let decimals = s.split('.').nth(1).map_or(0, str::len);
            return (v, 0.5 * 10f64.powi(-(decimals as i32)));
        }
    }
    panic!("no number after `{before}`")
}

#[test]
fn oc3_region_3_torque_as_quoted_in_the_docs() {
    // Region 3 (above rated speed): the constant torque of the OC3-Hywind variant.
    let q = TorqueLaw::new(Variant::Oc3Hywind).torque_nm(130.0, 0.2);
    for (file, before) in [
        ("configuration.md", "constant torque"),
        ("controller.md", "torque"),
    ] {
        let (v, tol) = number_after(&doc(file), before);
        assert!(
            (v - q).abs() <= tol,
            "docs/{file} quotes {v} N·m after `{before}`; the code gives {q:.4} N·m"
        );
    }
}
