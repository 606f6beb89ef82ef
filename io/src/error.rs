//! Errors of reading and writing results, each naming its file.

use std::path::PathBuf;

/// What went wrong with a file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// Reading, writing or creating a file or directory failed.
    #[error("{action} {}", path.display())]
    File {
        /// What was being done: "writing", "reading", "creating".
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint file is not one, or is damaged.
    #[error("{}: {message}", path.display())]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A recording is not one, is damaged, or does not match the run continuing it.
    #[error("{}: {message}", path.display())]
    Record {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A JSON document could not be made.
    #[error("encoding {} as JSON", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
    /// A series file is not a CSV series (a header line, then rows of numbers).
    #[error("{}: {message}", path.display())]
    Series {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A plot could not be made: nothing to plot, a column that is not there, or drawing or
    /// encoding failed.
    #[error("plotting {}: {message}", path.display())]
    Plot {
        /// The file: the plot being written, or the series that lacks a column.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// An export could not be made from a recording or a state: no frame in the window asked
    /// for, nothing asked for, or a frame that does not hold what its file says.
    #[error("{}: {message}", path.display())]
    Export {
        /// The recording or checkpoint exported.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The viewer's page could not be served: the address could not be bound.
    #[error("serving the page on {address}")]
    Serve {
        /// The address asked for.
        address: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A picture could not be made.
    #[error("{message}")]
    Picture {
        /// What failed.
        message: String,
    },
}

impl IoError {
    /// An error of `action` on `path`.
    pub fn file(action: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        IoError::File {
            action,
            path: path.into(),
            source,
        }
    }
}
