//! The chain of a model file: every `[[stages]]` entry compiled by its kind, with the model
//! in force during each stage, before anything runs.

use crate::chain::{ChainContext, Common, StageKinds, StagePlan};
use mbs_core::Model;
use mbs_models::{LoadedModel, ModelError, RawStage};
use std::collections::BTreeSet;
use std::sync::Arc;

/// One compiled stage of a chain.
pub struct PlannedStage {
    /// Position in the chain (0 first).
    pub index: usize,
    /// Name (unique; its directory is `NN-name`).
    pub name: String,
    /// Kind.
    pub kind: String,
    /// The common keys.
    pub common: Common,
    /// How long it may run (s).
    pub duration: f64,
    /// What it does.
    pub plan: Box<dyn StagePlan>,
    /// The main-system model in force during the stage: every body and part added by it and
    /// the stages before it; each stage's model extends the previous one's.
    pub model: Arc<Model>,
    /// Drives it runs, by name (its `drives` key and its kind's).
    pub drives: Vec<String>,
    /// Force elements it switches on, by name (its `forces` key and its kind's).
    pub forces: Vec<String>,
}

impl PlannedStage {
    /// The directory name of the stage's files, `NN-name` (NN from 01).
    pub fn dir_name(&self) -> String {
        format!("{:02}-{}", self.index + 1, self.name)
    }
}

/// The stages of a model file, compiled.
pub struct ChainPlan {
    /// The stages in order.
    pub stages: Vec<PlannedStage>,
    /// Drives some stage names: held until a stage runs them.
    pub staged_drives: BTreeSet<String>,
    /// Force elements some stage names: off except in the stages that name them.
    pub staged_forces: BTreeSet<String>,
}

impl ChainPlan {
    /// The stage called `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.stages.iter().position(|s| s.name == name)
    }
}

/// Compiles the `[[stages]]` of `loaded` with the kinds of `kinds`. An unknown kind, a bad
/// key, a drive or body that does not exist, or a stage that cannot end is an error located
/// at the entry, and nothing runs.
pub fn compile_chain(loaded: &LoadedModel, kinds: &StageKinds) -> Result<ChainPlan, ModelError> {
    let mut stages: Vec<PlannedStage> = Vec::new();
    // the model in force: the previous stage's
    let mut current = loaded.model.clone();
    for (k, raw) in loaded.stages.iter().enumerate() {
        // the loader's model with this stage's bodies, and the parts of the stages before
        let mut full = loaded.model_at(k);
        for s in &stages {
            full = extend_by(&full, s.plan.as_ref(), raw)?;
        }
        let (common, own) = Common::split(raw, &full)?;
        let cx = ChainContext {
            loaded,
            index: k,
            model: &full,
            common: &common,
            earlier: &stages,
        };
        let plan = compile_one(kinds, &own, &cx)?;
        let full = extend_by(&full, plan.as_ref(), raw)?;
        let model = Arc::new(
            current
                .extended_to(&full)
                .map_err(|e| model_error(raw, e))?,
        );
        let mut drives = common.drives.clone();
        drives.extend(plan.drives());
        let mut forces = common.forces.clone();
        forces.extend(plan.forces());
        for d in &drives {
            if model.drive_id(d).is_none() {
                return Err(model_error(
                    raw,
                    format!("its kind runs drive \"{d}\", which the model lacks"),
                ));
            }
        }
        current = model.clone();
        stages.push(PlannedStage {
            index: k,
            name: raw.name.clone(),
            kind: raw.kind.clone(),
            duration: plan.duration(),
            common,
            plan,
            model,
            drives,
            forces,
        });
    }
    let staged_drives = stages
        .iter()
        .flat_map(|s| s.drives.iter().cloned())
        .collect();
    let staged_forces = stages
        .iter()
        .flat_map(|s| s.forces.iter().cloned())
        .collect();
    Ok(ChainPlan {
        stages,
        staged_drives,
        staged_forces,
    })
}

// the first registered compiler of the entry's kind that takes it
fn compile_one(
    kinds: &StageKinds,
    raw: &RawStage,
    cx: &ChainContext<'_>,
) -> Result<Box<dyn StagePlan>, ModelError> {
    let mut any = false;
    for c in kinds.compilers(&raw.kind) {
        any = true;
        if let Some(plan) = c.compile(raw, cx)? {
            return Ok(plan);
        }
    }
    let message = match any {
        true => format!(
            "a `{}` stage does not apply to this model (it has no subsystem such a stage works on)",
            raw.kind
        ),
        false => format!(
            "unknown stage kind `{}`; the kinds are {}",
            raw.kind,
            kinds.names().join(", ")
        ),
    };
    Err(ModelError::InvalidValue {
        at: raw.locate("kind"),
        message,
    })
}

// `model` with the parts `plan` adds
fn extend_by(
    model: &Arc<Model>,
    plan: &dyn StagePlan,
    raw: &RawStage,
) -> Result<Arc<Model>, ModelError> {
    match plan.model_parts(model) {
        Some(parts) => Ok(Arc::new(
            model.extend(parts).map_err(|e| model_error(raw, e))?,
        )),
        None => Ok(model.clone()),
    }
}

fn model_error(raw: &RawStage, e: impl std::fmt::Display) -> ModelError {
    ModelError::InvalidValue {
        at: raw.locate(""),
        message: format!("stage \"{}\": {e}", raw.name),
    }
}
