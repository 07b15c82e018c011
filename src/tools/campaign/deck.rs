//! Editing OpenFAST and TurbSim input decks, one keyword line at a time.
//!
//! OpenFAST input files are line oriented: a value first, then the keyword, then a free
//! comment (`          60   TMax            - Total run time (s)`). A value is one token or a
//! quoted string (which may contain spaces). [`keyword_value`] finds the one line whose second
//! field is the keyword and returns its value; [`set_keyword`] replaces that value and keeps
//! the rest of the line byte for byte. A keyword found zero or several times is an error
//! naming the file and keyword. Tables (airfoil lists, OutList) are never edited.
//!

use std::path::{Path, PathBuf};

use super::error::KeywordError;

/// The value of a keyword line: (0-based line, value text without quotes).
pub fn keyword_value(text: &str, key: &str, file: &str) -> Result<(usize, String), KeywordError> {
    let hits: Vec<(usize, String)> = text
        .lines()
        .enumerate()
        .filter_map(|(i, l)| split_line(l).and_then(|(v, k, _)| (k == key).then_some((i, v))))
        .map(|(i, v)| (i, unquote(&v)))
        .collect();
    match hits.len() {
        1 => Ok(hits.into_iter().next().expect("one")),
        found => Err(KeywordError {
            file: file.to_string(),
            key: key.to_string(),
            found,
        }),
    }
}

/// Replace a keyword's value; the keyword and comment stay as they were.
pub fn set_keyword(text: &str, key: &str, value: &str, file: &str) -> Result<String, KeywordError> {
    let (line, _) = keyword_value(text, key, file)?;
    let mut out = String::with_capacity(text.len() + value.len());
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i == line {
            let (_, _, rest_at) = split_line(l).expect("line was parsed");
            let indent = &l[..l.len() - l.trim_start().len()];
            out.push_str(indent);
            out.push_str(value);
            out.push_str(&l[rest_at..]);
        } else {
            out.push_str(l);
        }
    }
    Ok(out)
}

/// Quote a string value as OpenFAST writes them.
pub fn quoted(s: &str) -> String {
    format!("\"{s}\"")
}

fn unquote(v: &str) -> String {
    v.strip_prefix('"')
        .and_then(|v| v.strip_suffix('"'))
        .unwrap_or(v)
        .to_string()
}

/// (value as written, keyword, byte offset where the value ends) of a keyword line.
fn split_line(l: &str) -> Option<(String, String, usize)> {
    let start = l.len() - l.trim_start().len();
    let s = &l[start..];
    let vlen = if let Some(rest) = s.strip_prefix('"') {
        rest.find('"')? + 2
    } else {
        s.find(char::is_whitespace)?
    };
    let value = &s[..vlen];
    let after = &s[vlen..];
    let key = after.split_whitespace().next()?;
    if !after.starts_with(char::is_whitespace) {
        return None;
    }
    Some((value.to_string(), key.to_string(), start + vlen))
}

/// Every keyword line whose value is a quoted relative path that names an existing file (or a
/// root name in an existing folder, like HydroDyn's `PotFile`) in `base`: made absolute.
pub fn absolutise(text: &str, base: &Path) -> String {
    let mut out = String::with_capacity(text.len());
    for l in text.split_inclusive('\n') {
        let mut done = false;
        if let Some((v, _k, end)) = split_line(l) {
            if v.starts_with('"') {
                let p = unquote(&v);
                let rel = Path::new(&p);
                let looks_like_path = p.contains('/') || p.contains('.');
                if !p.is_empty() && rel.is_relative() && looks_like_path {
                    let full = base.join(rel);
                    let ok = full.is_file()
                        || (p.contains('/') && full.parent().is_some_and(|d| d.is_dir()));
                    if ok {
                        let indent = &l[..l.len() - l.trim_start().len()];
                        out.push_str(indent);
                        out.push_str(&quoted(&normalise(&full).to_string_lossy()));
                        out.push_str(&l[end..]);
                        done = true;
                    }
                }
            }
        }
        if !done {
            out.push_str(l);
        }
    }
    out
}

pub(crate) fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}
