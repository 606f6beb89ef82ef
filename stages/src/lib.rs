//! `mbs-stages`: stages of a simulation study and the runner that drives them.
//!
//! A [`Stage`] says what its time series records, when it is done (its end criterion, an
//! observer of every accepted step) and what it keeps in a checkpoint. [`run_stage`] is the
//! one place that runs a stage: it integrates with [`mbs_core::Simulation::run_until`],
//! records the series on a fixed grid of step numbers, writes checkpoints at a cadence of
//! model time with the stage's record in them, continues a resumed stage to the bits of an
//! uninterrupted one, and saves the last good state when the simulation fails.
//!
//! The Ballast subsystem's stages (the fill) implement [`Stage`] in their own crate;
//! [`PlainRun`] is the stage of plain integration.

pub mod chain;
pub mod error;
pub mod pause;
mod plain;
pub mod provenance;
pub mod recording;
pub mod runner;
pub mod stage;

pub use chain::{
    ChainConfig, ChainHooks, ChainPlan, StageKind, StageKinds, StagePlan, compile_chain, run_chain,
};
pub use error::StageError;
pub use pause::PausedAt;
pub use plain::PlainRun;
pub use provenance::{what_differs, write_model_record};
pub use runner::{StageConfig, StageRun, model_stamp, run_stage, run_stage_with};
pub use stage::Stage;
