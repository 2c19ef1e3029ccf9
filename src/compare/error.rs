//! Why a comparison could not be made: every variant names the file and, where there is one,
//! the 1-based line, the column and the offending text. All of them mean "unusable input" (exit 2).

use crate::output::text::{clip, quote};
use std::path::PathBuf;

/// A results directory, tolerances file or table that cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{dir}: not a results directory (it does not exist or is not a directory)")]
    NotADirectory { dir: PathBuf },

    #[error("{dir}: no run.json: not a finished run (a run writes run.json last; an interrupted or half-copied directory has none)")]
    NoRunRecord { dir: PathBuf },

    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("{file}:{line}: malformed CSV: {message}")]
    Csv {
        file: PathBuf,
        line: u64,
        message: String,
    },

    #[error("{file}: the header has no column {} (header: {})", quote(.column), clip(.header))]
    MissingColumn {
        file: PathBuf,
        column: String,
        header: String,
    },

    #[error("{file}: column {} appears twice in the header", quote(.column))]
    DuplicateColumn { file: PathBuf, column: String },

    #[error("{file}:{line}: column {}: cannot read {} as {expected}", clip(.column), quote(.value))]
    Parse {
        file: PathBuf,
        line: u64,
        column: String,
        value: String,
        expected: &'static str,
    },

    #[error("{file}:{line}: key {key} already appeared on line {first_line}")]
    DuplicateKey {
        file: PathBuf,
        line: u64,
        first_line: u64,
        key: String,
    },

    #[error("{file}: {message}")]
    Tolerances { file: PathBuf, message: String },

    #[error("{file} is required by the tolerances ({reason}) but is missing in {dir}")]
    RequiredFileMissing {
        file: &'static str,
        dir: PathBuf,
        reason: &'static str,
    },

    #[error("{file}: column {column:?} is required by the tolerances ({reason}) but is missing in {dir}")]
    RequiredColumnMissing {
        file: &'static str,
        column: &'static str,
        dir: PathBuf,
        reason: &'static str,
    },

    #[error(
        "the pc schedules differ at step {step}: pc = {pc_a} in {file_a} but {pc_b} in {file_b} \
         (relative difference {rel:e} > 1e-12); saturations at different pressures cannot be compared"
    )]
    ScheduleMismatch {
        step: i64,
        pc_a: f64,
        pc_b: f64,
        rel: f64,
        file_a: PathBuf,
        file_b: PathBuf,
    },

    #[error("nothing to compare: no contract file ({files}) is present in both {a} and {b}")]
    NothingInCommon {
        a: PathBuf,
        b: PathBuf,
        files: String,
    },
}

impl CompareError {
    /// The process exit code for every error: the input is unusable.
    pub const EXIT_CODE: u8 = 2;
}
