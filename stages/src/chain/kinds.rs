//! Stage kinds: the compilers of `[[stages]]` entries, registered by the crates that own
//! them (the plain run here, the Ballast subsystem's fill, vibrocompaction, insert, load and
//! tamping in their crate), and what a compiled stage does in a chain.

use crate::chain::Common;
use crate::error::StageError;
use crate::stage::Stage;
use mbs_core::{Model, ModelParts, Simulation};
use mbs_models::{LoadedModel, ModelError, RawStage};
use std::sync::Arc;

/// What a stage kind's compiler sees of the chain.
pub struct ChainContext<'a> {
    /// The loaded model file.
    pub loaded: &'a LoadedModel,
    /// The position of the stage in the chain (0 first).
    pub index: usize,
    /// The main-system model in force during the stage (the bodies of earlier inserts and
    /// the stage's own included).
    pub model: &'a Arc<Model>,
    /// The keys every stage has.
    pub common: &'a Common,
    /// The stages before this one, compiled, in order.
    pub earlier: &'a [crate::chain::PlannedStage],
}

/// The compiler of one kind of stage (`kind = "vibrocompaction"`).
pub trait StageKind: Send + Sync {
    /// The `kind` it compiles.
    fn kind(&self) -> &'static str;

    /// Compiles an entry (its common keys already taken out of `raw.table`), checking it
    /// against the model in force; errors are located at the entry's keys. `Ok(None)`: this
    /// compiler does not take the entry, and the next one registered for the kind may.
    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError>;
}

/// A compiled stage: what it adds to the model, what it does at its start, and the stage
/// the runner runs.
pub trait StagePlan: Send + Sync {
    /// How long the stage may run (s): its `duration` key, or its kind's default.
    fn duration(&self) -> f64;

    /// Main-system parts the stage adds at its start (a load's force element), numbered as
    /// appended to `model`, the model in force with the stage's own inserted bodies. It must
    /// depend on the model alone: a resumed chain builds it again.
    fn model_parts(&self, _model: &Model) -> Option<ModelParts> {
        None
    }

    /// Drives (by name) the stage runs besides those of its `drives` key: their time counts
    /// from the stage's start.
    fn drives(&self) -> Vec<String> {
        Vec::new()
    }

    /// Force elements (by name) the stage switches on besides those of its `forces` key.
    fn forces(&self) -> Vec<String> {
        Vec::new()
    }

    /// Edits at the stage's start, after its bodies and parts were added and its drives and
    /// force elements switched: placing a sleeper on the surface, adding particles. Not
    /// called when a stage resumes from its own checkpoint (the edits are in it).
    fn begin(&self, _sim: &mut Simulation) -> Result<(), StageError> {
        Ok(())
    }

    /// The stage to run from the current state (at its start, or restored inside it).
    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError>;
}

/// The stage kinds a chain can use, by kind; later registrations of a kind are asked first.
#[derive(Clone, Default)]
pub struct StageKinds {
    kinds: Vec<Arc<dyn StageKind>>,
}

impl StageKinds {
    /// No kinds.
    pub fn new() -> Self {
        Self::default()
    }

    /// The kinds of this crate: `run`.
    pub fn generic() -> Self {
        Self::new().with(crate::chain::PlainRunKind)
    }

    /// This registry with `kind` added.
    pub fn with(mut self, kind: impl StageKind + 'static) -> Self {
        self.kinds.push(Arc::new(kind));
        self
    }

    /// The compilers of `kind`, the latest registered first.
    pub fn compilers(&self, kind: &str) -> impl Iterator<Item = &Arc<dyn StageKind>> {
        self.kinds.iter().rev().filter(move |k| k.kind() == kind)
    }

    /// Every kind known, sorted, once each.
    pub fn names(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = self.kinds.iter().map(|k| k.kind()).collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}
