//! The `run` kind: plain integration for its `duration`, recording the model's `[output]`
//! dofs and energies.

use crate::chain::{ChainContext, StageKind, StagePlan};
use crate::error::StageError;
use crate::plain::PlainRun;
use crate::stage::Stage;
use mbs_core::Simulation;
use mbs_models::{ModelError, RawStage};

/// The compiler of `kind = "run"` stages.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlainRunKind;

struct PlainRunPlan {
    duration: f64,
    stage: PlainRun,
}

impl StageKind for PlainRunKind {
    fn kind(&self) -> &'static str {
        "run"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let _: NoKeys = raw.deserialize()?;
        let duration = cx
            .common
            .required_duration(raw, "a run stage ends at its duration (s)")?;
        Ok(Some(Box::new(PlainRunPlan {
            duration,
            stage: PlainRun {
                dofs: cx.loaded.output.dofs.clone(),
                energy: cx.loaded.output.energy,
            },
        })))
    }
}

// a run stage has no keys of its own
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct NoKeys {}

impl StagePlan for PlainRunPlan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn stage(&self, _sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        Ok(Box::new(self.stage.clone()))
    }
}
