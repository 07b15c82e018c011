//! What users read: the OpenFAST-style `.out` text format (writer and reader), the
//! per-turbine log, and the number formatting and row cache the log writes through.
//! Uses the models' row types; knows nothing of the session, the host or the tools.

pub(crate) mod cells;
pub mod log;
pub(crate) mod numfmt;
pub mod outfile;
