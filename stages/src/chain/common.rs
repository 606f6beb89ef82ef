//! The keys every `[[stages]]` entry may have, whatever its kind: how long it runs, how
//! often it records, and which drives and force elements it switches on.
//!
//! ```toml
//! [[stages]]
//! name = "squeeze"
//! kind = "tamping"
//! duration = 0.8          # s after the stage's start (the end time, unless it stops first)
//! every = 20              # a series row every 20 steps (default: [output].every)
//! checkpoint_every = 0.1  # s of model time between checkpoints (default: the command's)
//! drives = ["squeeze", "tine_vibration"]   # run from the stage's start
//! forces = ["tine_load"]                   # act during the stage
//! ```
//!
//! A drive named by some stage is *staged*: it is held at its value at its own time 0 until a
//! stage names it, runs from the start of the stage that switches it on (and on through the
//! stages right after that name it too), and is held at its value when a stage that does not
//! name it begins. A staged force element acts only in the stages that name it. Drives and
//! force elements that no stage names run on model time from t = 0, as in a model without
//! stages.

use mbs_core::Model;
use mbs_models::{ModelError, RawStage};
use serde::Deserialize;

/// The keys of [`COMMON_KEYS`], read from a stage entry.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Common {
    /// How long the stage may run (s): its end time is its start plus this.
    #[serde(default)]
    pub duration: Option<f64>,
    /// A series row every this many accepted steps.
    #[serde(default)]
    pub every: Option<u64>,
    /// Model time between checkpoints (s).
    #[serde(default)]
    pub checkpoint_every: Option<f64>,
    /// Drives the stage runs, by name.
    #[serde(default)]
    pub drives: Vec<String>,
    /// Force elements the stage switches on, by name.
    #[serde(default)]
    pub forces: Vec<String>,
    /// A recording of the stage: `{ every = N }` steps or `{ interval = S }` seconds, and
    /// `contacts = true` for the contact network.
    #[serde(default)]
    pub record: Option<crate::recording::RecordKeys>,
}

/// The keys [`Common`] takes out of every stage entry before its kind sees it.
pub const COMMON_KEYS: [&str; 6] = [
    "duration",
    "every",
    "checkpoint_every",
    "drives",
    "forces",
    "record",
];

impl Common {
    /// Splits the common keys off `raw`: the common part, and the entry with the kind's keys
    /// alone. The values are checked; drives and force elements must exist in `model`.
    pub fn split(raw: &RawStage, model: &Model) -> Result<(Common, RawStage), ModelError> {
        let mut own = raw.clone();
        let mut common = raw.clone();
        common.table = toml::Table::new();
        for k in COMMON_KEYS {
            if let Some(v) = own.table.remove(k) {
                common.table.insert(k.to_string(), v);
            }
        }
        let c: Common = common.deserialize()?;
        let bad = |key: &str, message: String| ModelError::InvalidValue {
            at: raw.locate(key),
            message,
        };
        if let Some(d) = c.duration
            && !(d > 0.0 && d.is_finite())
        {
            return Err(bad(
                "duration",
                format!("the duration must be positive, got {d} s"),
            ));
        }
        if c.every == Some(0) {
            return Err(bad("every", "a row every 0 steps: give at least 1".into()));
        }
        if let Some(e) = c.checkpoint_every
            && !(e > 0.0 && e.is_finite())
        {
            return Err(bad(
                "checkpoint_every",
                format!("the checkpoint interval must be positive, got {e} s"),
            ));
        }
        if let Some(r) = &c.record {
            r.check().map_err(|m| bad("record", m))?;
        }
        for d in &c.drives {
            if model.drive_id(d).is_none() {
                return Err(ModelError::UnknownReference {
                    at: raw.locate("drives"),
                    what: "drive",
                    name: d.clone(),
                    known: model.drives.iter().map(|d| d.name.clone()).collect(),
                });
            }
        }
        for f in &c.forces {
            if model.force_index(f).is_none() {
                return Err(ModelError::UnknownReference {
                    at: raw.locate("forces"),
                    what: "force element",
                    name: f.clone(),
                    known: model.forces.iter().map(|f| f.name.clone()).collect(),
                });
            }
        }
        Ok((c, own))
    }

    /// The duration, or an error located at the entry saying the stage needs one.
    pub fn required_duration(&self, raw: &RawStage, why: &str) -> Result<f64, ModelError> {
        self.duration.ok_or_else(|| ModelError::MissingKey {
            at: raw.locate(""),
            key: "duration".into(),
            hint: why.into(),
        })
    }
}
