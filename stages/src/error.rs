//! Why a stage could not run.

use std::path::PathBuf;

/// What went wrong in a stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StageError {
    /// Its files could not be read or written.
    #[error(transparent)]
    Io(#[from] mbs_io::IoError),
    /// The stage's configuration is not usable.
    #[error("{0}")]
    Config(String),
    /// A checkpoint's stage record is not this stage's.
    #[error("the checkpoint's stage record is of a {found} stage, not of a {expected} stage")]
    RecordKind {
        /// The kind this stage is.
        expected: String,
        /// The kind the record names.
        found: String,
    },
    /// A checkpoint's stage record cannot be read.
    #[error("the checkpoint's {kind} record is corrupt: {message}")]
    Record {
        /// The stage kind.
        kind: String,
        /// What is wrong.
        message: String,
    },
    /// Writing the stage's files failed during the run (a full disk, a directory where a file
    /// goes): the simulation was fine, and its last good state was saved where `saved` says.
    #[error("{}", output_note(.saved))]
    Output {
        /// What could not be written.
        #[source]
        source: mbs_core::CoreError,
        /// Where the last good state is, or why it could not be saved.
        saved: Result<PathBuf, String>,
    },
    /// The simulation failed; the last good state was saved where `saved` says.
    #[error("{}", saved_note(.saved))]
    Simulation {
        /// Why it failed.
        #[source]
        source: mbs_core::CoreError,
        /// Where the last good state is, or why it could not be saved.
        saved: Result<PathBuf, String>,
    },
}

fn saved_note(saved: &Result<PathBuf, String>) -> String {
    match saved {
        Ok(p) => format!(
            "the simulation failed; its last good state is in {}",
            p.display()
        ),
        Err(e) => format!("the simulation failed, and saving its last good state failed: {e}"),
    }
}

fn output_note(saved: &Result<PathBuf, String>) -> String {
    match saved {
        Ok(p) => format!(
            "writing the results failed (the simulation itself did not); its last good state is in {}",
            p.display()
        ),
        Err(e) => format!("writing the results failed, and so did saving the last good state: {e}"),
    }
}
