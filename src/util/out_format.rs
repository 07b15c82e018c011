//! The layout an output file has, as the configuration and the writers name it.

/// Which layout an output file has: OpenFAST's text (`.out`, `output::outfile::write_header`) or its binary
/// layout (`.outb`, `output::outfile::binary`), the `OutFileFmt` 1 and 2 of OpenFAST's decks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutFormat {
    #[default]
    Text,
    Binary,
}

impl OutFormat {
    /// `text` or `binary`, as the command line and the config files spell it.
    pub fn name(self) -> &'static str {
        match self {
            OutFormat::Text => "text",
            OutFormat::Binary => "binary",
        }
    }

    /// The file name extension: `out` or `outb`.
    pub fn extension(self) -> &'static str {
        match self {
            OutFormat::Text => "out",
            OutFormat::Binary => "outb",
        }
    }

    /// `text` or `binary` (case-insensitive); `None` for anything else.
    pub fn parse(s: &str) -> Option<OutFormat> {
        match s.to_ascii_lowercase().as_str() {
            "text" => Some(OutFormat::Text),
            "binary" => Some(OutFormat::Binary),
            _ => None,
        }
    }

    /// The layout of a file by its name: binary when it ends in `.outb`.
    pub fn of_path(p: &std::path::Path) -> OutFormat {
        match p.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("outb") => OutFormat::Binary,
            _ => OutFormat::Text,
        }
    }
}
