use std::path::{Path, PathBuf};

use thiserror::Error;

/// A failure to read, convert or write a Matrix Market file.
///
/// Displayed as `M.mtx:7: <message>` when a line of the file is at fault, or
/// `M.mtx: <message>` when none is (the file is missing, a write failed, …),
/// the form editors and compilers use, so a user can jump to the line.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{}{}: {message}", .path.display(), line_suffix(*.line))]
pub struct MtxError {
    /// The file, as the caller named it.
    pub path: PathBuf,
    /// The 1-based line of the file at fault, if one is.
    pub line: Option<usize>,
    /// What is wrong, in words for the user (it includes the OS error text
    /// of a failed read or write).
    pub message: String,
}

impl MtxError {
    /// An error at `line` (1-based) of `path`.
    pub(crate) fn at(path: &Path, line: usize, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            line: Some(line),
            message: message.into(),
        }
    }

    /// An error about `path` as a whole.
    pub(crate) fn file(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            line: None,
            message: message.into(),
        }
    }
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(":{l}")).unwrap_or_default()
}

/// Result alias of this crate.
pub type Result<T, E = MtxError> = std::result::Result<T, E>;
