//! Checkpoints: the complete simulation state together with the record of the stage that was
//! running (its start, its end criterion's progress), so that a stage resumed from its last
//! checkpoint continues to the bits of an uninterrupted run.
//!
//! The file is `MBSCHKPT`, a little-endian `u32` format version, the stamp of the model it
//! belongs to and the stage record in postcard form (each an `Option`: absent when unknown,
//! and for a plain state), then the state as [`mbs_core::State::to_bytes`] writes it. Version
//! 1 (no stamp) is still read. The state streams from the simulation: a checkpoint of a large medium is never
//! held in memory whole.

use crate::atomic::write_atomic_with;
use crate::error::IoError;
use mbs_core::{Simulation, State};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Magic bytes at the start of a checkpoint file.
pub const CHECKPOINT_MAGIC: &[u8; 8] = b"MBSCHKPT";
/// Version of the checkpoint layout.
pub const CHECKPOINT_VERSION: u32 = 2;

/// Which model a checkpoint belongs to: its name and the fingerprint of its content
/// (`mbs_models::LoadedModel::fingerprint`), so that a state is never read under another
/// model unnoticed.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelStamp {
    /// The model's name.
    pub name: String,
    /// The fingerprint of its content.
    pub fingerprint: u64,
}

/// What a stage keeps in a checkpoint besides the simulation state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    /// Kind of stage, e.g. `fill`.
    pub kind: String,
    /// Name of the stage (unique in a chain of stages).
    pub name: String,
    /// Model time at which the stage started (s): its times count from here.
    pub started_at: f64,
    /// What the stage alone reads back (the fill's rest timer), in its own format.
    pub payload: Vec<u8>,
}

/// A checkpoint read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The simulation state, with every subsystem's snapshot.
    pub state: State,
    /// The record of the stage that was running, if any.
    pub stage: Option<StageRecord>,
    /// The model it belongs to, when the writer knew it (version 2 on).
    pub model: Option<ModelStamp>,
}

/// Writes a checkpoint of `sim` (and of the running stage's record, and the stamp of its
/// model) to `path`, atomically.
pub fn write(
    path: &Path,
    sim: &Simulation,
    stage: Option<&StageRecord>,
    model: Option<&ModelStamp>,
) -> Result<(), IoError> {
    write_atomic_with(path, |w| {
        w.write_all(CHECKPOINT_MAGIC)?;
        w.write_all(&CHECKPOINT_VERSION.to_le_bytes())?;
        mbs_core::state::write_postcard(&model, w)?;
        mbs_core::state::write_postcard(&stage, w)?;
        sim.write_state(w)
    })
    .map_err(|e| IoError::file("writing", path, e))
}

/// Reads a checkpoint written by [`write`].
pub fn read(path: &Path) -> Result<Checkpoint, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file("reading", path, e))?;
    from_bytes(&bytes).map_err(|message| IoError::Checkpoint {
        path: path.to_path_buf(),
        message,
    })
}

/// Reads the checkpoint at `path` if there is one.
pub fn read_if_present(path: &Path) -> Result<Option<Checkpoint>, IoError> {
    if path.exists() {
        read(path).map(Some)
    } else {
        Ok(None)
    }
}

/// Decodes the bytes of a checkpoint; the error says what is wrong with them.
pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, String> {
    if bytes.starts_with(mbs_core::state::STATE_MAGIC) {
        return Err(
            "a checkpoint of an earlier version of this program (a bare state, without the \
             running stage's record): run the stage again"
                .into(),
        );
    }
    if bytes.len() < 12 || &bytes[..8] != CHECKPOINT_MAGIC {
        return Err("not a checkpoint (bad magic bytes)".into());
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    let (model, rest) = match version {
        1 => (None, &bytes[12..]),
        CHECKPOINT_VERSION => postcard::take_from_bytes::<Option<ModelStamp>>(&bytes[12..])
            .map_err(|e| format!("corrupt model stamp: {e}"))?,
        _ => {
            return Err(format!(
                "checkpoint format version {version}; this program reads versions 1 to {CHECKPOINT_VERSION}"
            ));
        }
    };
    let (stage, rest) = postcard::take_from_bytes::<Option<StageRecord>>(rest)
        .map_err(|e| format!("corrupt stage record: {e}"))?;
    let state = State::from_bytes(rest).map_err(|e| e.to_string())?;
    Ok(Checkpoint {
        state,
        stage,
        model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_state_of_an_earlier_version_is_refused_saying_so() {
        let mut old = mbs_core::state::STATE_MAGIC.to_vec();
        old.extend_from_slice(&1u32.to_le_bytes());
        let e = from_bytes(&old).unwrap_err();
        assert!(e.contains("earlier version of this program"), "{e}");
        assert_eq!(
            from_bytes(b"not a file at all").unwrap_err(),
            "not a checkpoint (bad magic bytes)"
        );
    }
}
