//! Chains of stages from a model file's `[[stages]]`: "the final position of the medium in
//! the first stage is the initial position of the second".
//!
//! Each entry is compiled by the [`StageKind`] registered for its `kind` into a
//! [`StagePlan`] ([`compile_chain`], before anything runs: a bad entry is an error located
//! in the file), and [`run_chain`] runs the plans in order, each stage in its own directory,
//! each from the checkpoint the one before it wrote. The keys every stage has are in
//! [`Common`].

mod common;
mod kinds;
mod plain_kind;
mod plan;
mod run;

pub use common::{COMMON_KEYS, Common};
pub use kinds::{ChainContext, StageKind, StageKinds, StagePlan};
pub use plain_kind::PlainRunKind;
pub use plan::{ChainPlan, PlannedStage, compile_chain};
pub use run::{
    CHECKPOINT_FILE, ChainConfig, ChainHooks, ChainProgress, ChainReport, SERIES_FILE,
    SUMMARY_FILE, StageSummary, initial_schedule, run_chain,
};
