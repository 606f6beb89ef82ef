//! Why a sweep could not be planned, a job not run, or the results not gathered.

use mbs_models::{Location, ModelError, OverrideError};
use std::path::PathBuf;

/// What went wrong in a sweep.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The sweep file cannot be read, is not TOML, or has a key of the wrong type or name.
    #[error(transparent)]
    File(ModelError),
    /// A value of the sweep file that cannot be used.
    #[error("{at}: {message}")]
    Invalid {
        /// The value.
        at: Location,
        /// What is wrong and what is expected.
        message: String,
    },
    /// The model file, or a job's override of it, is refused.
    #[error(transparent)]
    Override(#[from] OverrideError),
    /// A job's chain of stages failed (its files say how far it got).
    #[error("job {index} ({name}): {source}")]
    Chain {
        /// The job's index.
        index: usize,
        /// The job's name.
        name: String,
        /// What failed.
        #[source]
        source: Box<mbs_stages::StageError>,
    },
    /// A file of the sweep's folder could not be read or written.
    #[error(transparent)]
    Io(#[from] mbs_io::IoError),
    /// A file of the sweep's folder holds what no plan or job wrote.
    #[error("{}: {message}", .path.display())]
    Folder {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An output of the sweep file that a finished stage's summary lacks.
    #[error("{at}: output `{output}`: {message}")]
    Output {
        /// Where the output is defined in the sweep file.
        at: Location,
        /// Its name.
        output: String,
        /// What the summary lacks.
        message: String,
    },
}

impl SweepError {
    /// Whether a job failed because its simulation did (its last good state saved), rather
    /// than by its input or its files.
    pub fn is_simulation_failure(&self) -> bool {
        match self {
            SweepError::Chain { source, .. } => {
                matches!(**source, mbs_stages::StageError::Simulation { .. })
            }
            _ => false,
        }
    }
}

/// A file of the sweep's folder that could not be read, or that is not what it should be.
pub(crate) fn folder(path: impl Into<PathBuf>, message: impl Into<String>) -> SweepError {
    SweepError::Folder {
        path: path.into(),
        message: message.into(),
    }
}
