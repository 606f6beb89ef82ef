//! The Ballast subsystem's stage kinds for a chain of stages in a model file: `fill`,
//! `vibrocompaction`, `run`, `insert`, `load`, `tamping`, `pour` ([`crate::stages::pour`]),
//! `linear-analysis` ([`crate::modal`]), and the
//! manual's tools `add_particles` and `shift_particles` ([`crate::stages::tools`]) ([`kinds`]
//! registers them).
//! Each compiles its `[[stages]]` entry, checked against the model, into a plan that the
//! chain runner ([`mbs_stages::run_chain`]) runs; every kind but the fill runs a
//! [`MediumStage`]. One file per kind; the helpers they share are here.

use super::medium::{CarriedWeight, LoadControl, LoadProbe, MediumStage};
use super::placement::{check_tool_path, place_on_surface, vertical_dof};
use crate::ballast::Ballast;
use crate::config::RestConfig;
use crate::config::SurfaceRole;
use crate::metrics::Window;
use crate::section::BallastSetup;
use crate::stages::Fill;
use crate::stages::vibration::MotionKeys;
use mbs_core::force::{BodyForce, DisplacementControl, ForceFrame};
use mbs_core::{BodyId, Drive, ForceSlot, Model, ModelParts, Port, Simulation, Vec2};
use mbs_models::{ModelError, RawStage};
use mbs_stages::chain::{ChainContext, StageKind, StageKinds, StagePlan};
use mbs_stages::{Stage, StageError};
use serde::Deserialize;
use std::sync::Arc;

mod fill;
mod insert;
mod linear_analysis;
mod load;
mod pour;
mod run;
mod tamping;
mod vibrocompaction;

pub use fill::FillKind;
pub use insert::InsertKind;
pub use linear_analysis::{LinearAnalysisKind, solver_named};
pub use load::LoadKind;
pub use pour::PourKind;
use run::MediumPlan;
pub use run::MediumRunKind;
pub use tamping::TampingKind;
pub use vibrocompaction::VibrocompactionKind;

/// The generic kinds with the Ballast subsystem's kinds added (its `run` records the
/// medium; a model without a `[ballast]` section gets the plain run).
pub fn kinds() -> StageKinds {
    StageKinds::generic()
        .with(FillKind)
        .with(VibrocompactionKind)
        .with(MediumRunKind)
        .with(InsertKind)
        .with(LoadKind)
        .with(TampingKind)
        .with(crate::stages::tools::AddParticlesKind)
        .with(crate::stages::tools::ShiftParticlesKind)
        .with(PourKind)
        .with(LinearAnalysisKind)
}

pub(super) fn invalid(raw: &RawStage, key: &str, message: impl Into<String>) -> ModelError {
    ModelError::InvalidValue {
        at: raw.locate(key),
        message: message.into(),
    }
}

pub(super) fn check_windows(raw: &RawStage, windows: &[Window]) -> Result<(), ModelError> {
    for w in windows {
        w.validate()
            .map_err(|m| invalid(raw, "windows", format!("window \"{}\": {m}", w.name)))?;
    }
    Ok(())
}

pub(super) fn medium(sim: &Simulation) -> Result<mbs_core::Handle<Ballast>, StageError> {
    sim.find::<Ballast>()
        .ok_or_else(|| StageError::Config("the simulation has no Ballast medium".into()))
}

fn body_named(raw: &RawStage, key: &str, model: &Model, name: &str) -> Result<BodyId, ModelError> {
    model
        .body_id(name)
        .ok_or_else(|| ModelError::UnknownReference {
            at: raw.locate(key),
            what: "body",
            name: name.into(),
            known: model.bodies.iter().map(|b| b.name.clone()).collect(),
        })
}
