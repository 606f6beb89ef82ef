//! The model record beside a run's checkpoints (`model.json`, [`mbs_models::ModelRecord`]):
//! written when a run starts in a directory, read when a checkpoint there is stamped with
//! another model, to list what differs.

use crate::error::StageError;
use mbs_io::checkpoint::ModelStamp;
use mbs_models::provenance::listed;
use mbs_models::{LoadedModel, MODEL_RECORD_FILE, ModelRecord, differences};
use std::path::Path;

/// At most this many differences are listed in a message.
const LISTED: usize = 12;

/// Writes the record of `loaded` (through stage `through`, or all of it) into `dir`, unless
/// the one there is the same.
pub fn write_model_record(
    loaded: &LoadedModel,
    through: Option<usize>,
    dir: &Path,
) -> Result<(), StageError> {
    let record = loaded.record(through);
    let path = dir.join(MODEL_RECORD_FILE);
    if read_record(dir).as_ref() == Some(&record) {
        return Ok(());
    }
    mbs_io::write_json(&path, &record)?;
    Ok(())
}

// the record in `dir`, if there is a readable one
fn read_record(dir: &Path) -> Option<ModelRecord> {
    let text = std::fs::read_to_string(dir.join(MODEL_RECORD_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// What differs between the model a checkpoint in `dir` is stamped with (`theirs`) and
/// `loaded` (through stage `through`), as indented lines: from the record beside the
/// checkpoint when it is that model's, else a line saying it is not known.
pub fn what_differs(
    loaded: &LoadedModel,
    through: Option<usize>,
    theirs: &ModelStamp,
    dir: &Path,
) -> String {
    match read_record(dir).filter(|r| r.fingerprint == theirs.fingerprint) {
        Some(before) => {
            let diffs = differences(&before, &loaded.record(through));
            match diffs.is_empty() {
                true => "  (the two files hold the same keys and values: the fingerprints of \
                         another version of this program?)"
                    .into(),
                false => listed(&diffs, LISTED),
            }
        }
        None => format!(
            "  (what it was written under is not known: {} holds no record of that model)",
            dir.join(MODEL_RECORD_FILE).display()
        ),
    }
}
