//! `mbs-sweep`: parameter studies of a model's chain of stages, handed to the engines that
//! run many jobs (GNU parallel on a workstation, a Slurm job array on a cluster), not
//! scheduled here.
//!
//! A sweep file ([`file`]) names a model with `[[stages]]`, the last stage to run, the axes
//! (a list or range of values of model keys named by element path, or a number of seeds),
//! the points (the full grid of the axes' values, or listed ones) and the outputs to gather
//! (keys of the stages' summaries). [`plan`] compiles every job's model, its overrides
//! checked by the model file's own checks and their errors located in the sweep file, and
//! [`write_plan`] writes the job list; [`write_scripts`] writes the engines' scripts with
//! limits from a probe run ([`probe`], [`estimate`]). [`run_one`] runs one job, idempotent and
//! resumable; [`gather`] collects the results into tables and plots.
//!
//! The crate knows no subsystem and no stage kind: the caller gives the model loader's
//! sections and the stage kinds ([`SweepContext`]) and the function that runs a chain with
//! its pictures ([`ChainRunner`]).

pub mod axes;
pub mod error;
pub mod estimate;
pub mod file;
pub mod gather;
pub mod jobs;
pub mod outputs;
pub mod plan;
pub mod plots;
pub mod run_one;
pub mod scripts;
pub mod stats;
pub mod status;

pub use error::SweepError;
pub use estimate::{Estimate, ProbeFigures, estimate};
pub use file::{SweepFile, read};
pub use gather::{Gathered, gather};
pub use jobs::Job;
pub use plan::{SweepContext, SweepPlan, plan, read_plan, write_plan};
pub use run_one::{ChainRunner, JobOutcome, JobSummary, ProbeRun, probe, record_failure, run_one};
pub use scripts::{Scripts, write_scripts};
