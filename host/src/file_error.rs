//! The error of reading or writing one file, naming it: what the inputs and outputs of every tool
//! report when the file system or a format library fails.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Csv {
        path: String,
        #[source]
        source: csv::Error,
    },
    #[error("{path}: {source}")]
    Json {
        path: String,
        #[source]
        source: serde_json::Error,
    },
}

impl FileError {
    /// `map_err` for an I/O error on `path`.
    pub fn io(path: &Path) -> impl Fn(std::io::Error) -> Self + '_ {
        move |source| Self::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// `map_err` for a CSV error on `path`.
    pub fn csv(path: &Path) -> impl Fn(csv::Error) -> Self + '_ {
        move |source| Self::Csv {
            path: path.display().to_string(),
            source,
        }
    }

    /// `map_err` for a JSON error on `path`.
    pub fn json(path: &Path) -> impl Fn(serde_json::Error) -> Self + '_ {
        move |source| Self::Json {
            path: path.display().to_string(),
            source,
        }
    }
}
