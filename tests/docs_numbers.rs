//! Numbers quoted in `docs/` against what the code computes. Each number is read from the
//! document as printed and must agree with the code within half a unit of its last printed
//! digit (or the tolerance stated beside the table).

mod common;
use common::*;

use hydropitch::config::HydraulicConfig;
use hydropitch::model::controller::{TorqueLaw, Variant};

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
        ("reference/configuration.md", "constant torque"),
        ("design/controller.md", "torque"),
    ] {
        let (v, tol) = number_after(&doc(file), before);
        assert!(
            (v - q).abs() <= tol,
            "docs/{file} quotes {v} N·m after `{before}`; the code gives {q:.4} N·m"
        );
    }
}

/// `docs/design/actuator-model.md` §7, the 15° step table: every cell as `hydropitch step --to-deg 15
/// --sample-s 0.0125` prints it (with the row's config), within one unit of its last digit.
#[test]
fn step_table_is_what_the_step_command_prints() {
    let text = doc("design/actuator-model.md");
    let dt = 0.0125;
    let to = 15f64.to_radians();
    for (row, json) in [
        ("default, no anti-windup", r#"{}"#),
        ("default, anti-windup", r#"{"anti_windup": true}"#),
        (
            "paper-gains, no anti-windup",
            r#"{"preset": "paper-gains"}"#,
        ),
        (
            "paper-gains, anti-windup",
            r#"{"preset": "paper-gains", "anti_windup": true}"#,
        ),
    ] {
        let cfg: HydraulicConfig = serde_json::from_str(json).unwrap();
        let p = cfg.resolve("actuator.hydraulic").unwrap();
        let u_max = p.u_max_v;
        let rows = hydropitch::tools::harness::step(Box::new(p), 0.0, to, 0.0, 8.0, dt);
        let m = hydropitch::tools::harness::step_metrics(&rows, 0, 0.0, to, u_max, dt);
        let cells = doc_row(&text, row);
        let measured = [
            ("rise", m.rise_time_s),
            ("overshoot", m.overshoot_pct),
            ("settling", m.settling_time_s),
            ("peak spool", m.peak_spool_m),
            ("peak voltage", m.peak_voltage_v),
            ("time at 10 V", m.voltage_saturated_s),
        ];
        for (k, (what, v)) in measured.iter().enumerate() {
            let (quoted, unit) = doc_number(&cells[k + 1]);
            assert!(
                (quoted - v).abs() <= unit,
                "docs/design/actuator-model.md, step table, `{row}`, {what}: quoted {quoted}, measured {v}"
            );
        }
    }
}
