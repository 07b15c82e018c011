//! Reading and checking an OpenFAST text `.out` (ours or OpenFAST's): header lines, a channel
//! row starting with `Time`, a units row, then whitespace-separated numbers.
//!
//! A case counts as finished only when its `.out` passes [`OutFile::check_complete`]: every
//! row complete and finite, time increasing, and the last row at the case's end time.

use std::path::Path;

/// A whole `.out` in memory, column-major.
#[derive(Clone, Debug, PartialEq)]
pub struct OutFile {
    pub names: Vec<String>,
    pub units: Vec<String>,
    pub cols: Vec<Vec<f64>>,
}

impl OutFile {
    /// Parse a text `.out`; `what` names it in messages.
    pub fn parse(text: &str, what: &str) -> Result<OutFile, String> {
        let mut lines = text.lines().enumerate();
        let names: Vec<String> = loop {
            match lines.next() {
                None => {
                    return Err(format!(
                        "{what}: no channel row (a line starting with `Time`)"
                    ))
                }
                Some((_, l)) => {
                    let t: Vec<&str> = l.split_whitespace().collect();
                    if t.first() == Some(&"Time") {
                        break t.into_iter().map(String::from).collect();
                    }
                }
            }
        };
        let units: Vec<String> = match lines.next() {
            Some((_, l)) => l.split_whitespace().map(String::from).collect(),
            None => return Err(format!("{what}: no units row after the channel row")),
        };
        if units.len() != names.len() {
            return Err(format!(
                "{what}: {} channel names but {} units",
                names.len(),
                units.len()
            ));
        }
        let mut cols = vec![Vec::new(); names.len()];
        for (i, l) in lines {
            if l.trim().is_empty() {
                continue;
            }
            let mut n = 0;
            for (j, tok) in l.split_whitespace().enumerate() {
                if j >= cols.len() {
                    return Err(format!(
                        "{what}: line {}: more than {} values",
                        i + 1,
                        names.len()
                    ));
                }
                let v: f64 = tok.parse().map_err(|_| {
                    format!(
                        "{what}: line {}: `{tok}` in channel {} is not a number",
                        i + 1,
                        names[j]
                    )
                })?;
                if !v.is_finite() {
                    return Err(format!(
                        "{what}: line {}: channel {} is {v}",
                        i + 1,
                        names[j]
                    ));
                }
                cols[j].push(v);
                n += 1;
            }
            if n != names.len() {
                return Err(format!(
                    "{what}: line {}: {n} of {} values (truncated file?)",
                    i + 1,
                    names.len()
                ));
            }
        }
        if cols[0].is_empty() {
            return Err(format!("{what}: no data rows"));
        }
        Ok(OutFile { names, units, cols })
    }

    pub fn read(path: &Path) -> Result<OutFile, String> {
        let what = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{what}: cannot read: {e}"))?;
        OutFile::parse(&text, &what)
    }

    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.cols[i].as_slice())
    }

    pub fn unit(&self, name: &str) -> Option<&str> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.units[i].as_str())
    }

    pub fn time(&self) -> &[f64] {
        &self.cols[0]
    }

    /// The run reached `t_end_s` (within `tol_s`), time increases, and `required` channels exist.
    pub fn check_complete(
        &self,
        t_end_s: f64,
        tol_s: f64,
        required: &[&str],
        what: &str,
    ) -> Result<(), String> {
        for r in required {
            if self.col(r).is_none() {
                return Err(format!("{what}: missing channel `{r}`"));
            }
        }
        let t = self.time();
        if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "{what}: time does not increase at row {} ({} s after {} s)",
                i + 2,
                t[i + 1],
                t[i]
            ));
        }
        let last = *t.last().expect("parse rejects empty files");
        if last < t_end_s - tol_s {
            return Err(format!(
                "{what}: ends at {last} s, before the case's end {t_end_s} s (truncated or the run stopped early)"
            ));
        }
        Ok(())
    }
}

/// Factor that turns a channel's values into SI from its unit string (deg → rad, rpm → rad/s,
/// kN → N, kN-m → N·m, kW → W); `None` for units it does not know.
pub fn si_factor(unit: &str) -> Option<f64> {
    let u = unit.trim_matches(|c| c == '(' || c == ')');
    Some(match u {
        "deg" => std::f64::consts::PI / 180.0,
        "deg/s" => std::f64::consts::PI / 180.0,
        "rpm" => std::f64::consts::PI / 30.0,
        "kN" => 1e3,
        "kN-m" | "kNm" | "kN·m" => 1e3,
        "kW" => 1e3,
        "rad" | "rad/s" | "s" | "m" | "m/s" | "N" | "W" | "N-m" | "N·m" | "-" => 1.0,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const OUT: &str = "hydropitch\n\nsome header\n\n\n\nTime\tRotSpeed\tBldPitch1\n(s)\t(rpm)\t(deg)\n0.0\t12.1\t10\n0.5\t12.2\t11\n1.0\t12.0\t12\n";

    #[test]
    fn reads_channels_and_units() {
        let o = OutFile::parse(OUT, "x.out").unwrap();
        assert_eq!(o.names, ["Time", "RotSpeed", "BldPitch1"]);
        assert_eq!(o.unit("RotSpeed"), Some("(rpm)"));
        assert_eq!(o.col("BldPitch1").unwrap(), [10.0, 11.0, 12.0]);
        o.check_complete(1.0, 0.01, &["RotSpeed"], "x.out").unwrap();
    }

    #[test]
    fn truncated_and_short_files_are_rejected() {
        let cut = &OUT[..OUT.len() - 4];
        let e = OutFile::parse(cut, "x.out").unwrap_err();
        assert!(e.contains("line 11") && e.contains("truncated"), "{e}");
        let o = OutFile::parse(OUT, "x.out").unwrap();
        let e = o.check_complete(2.0, 0.01, &[], "x.out").unwrap_err();
        assert!(e.contains("ends at 1 s"), "{e}");
        let e = o
            .check_complete(1.0, 0.01, &["GenPwr"], "x.out")
            .unwrap_err();
        assert!(e.contains("GenPwr"), "{e}");
        let e = OutFile::parse(&OUT.replace("12.2", "NaN"), "x.out").unwrap_err();
        assert!(e.contains("RotSpeed"), "{e}");
        assert!(OutFile::parse("no channels\n", "x.out").is_err());
    }
}
