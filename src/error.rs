//! The errors of files the commands read themselves (the library's own errors name their files
//! already): each names the file.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// Reading a file or creating a folder failed.
    #[error("{}: {source}", .path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// A JSON file is not what the command reads (`expected` says what it should be).
    #[error("{}: {expected}: {source}", .path.display())]
    Json { path: PathBuf, expected: &'static str, source: serde_json::Error },
}

/// The text of `path`.
pub fn read_to_string(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|source| FileError::Io { path: path.to_path_buf(), source })
}

/// `path` and its parents, created if need be.
pub fn create_dir_all(path: &Path) -> Result<(), FileError> {
    std::fs::create_dir_all(path).map_err(|source| FileError::Io { path: path.to_path_buf(), source })
}

/// `path` read as the JSON of a `T`; `expected` names what the file should be.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path, expected: &'static str) -> Result<T, FileError> {
    serde_json::from_str(&read_to_string(path)?).map_err(|source| FileError::Json {
        path: path.to_path_buf(),
        expected,
        source,
    })
}
