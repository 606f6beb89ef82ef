//! What a stage is to the runner.

use crate::error::StageError;
use mbs_core::{Flow, Simulation, StepStats};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// A stage of a study: filling, compaction, loading, or plain integration.
pub trait Stage {
    /// The kind, as a checkpoint's stage record names it (`fill`).
    fn kind(&self) -> &'static str;

    /// The columns of the time series after `t_s` and `step`, units in the names
    /// (`kinetic_energy_J`).
    fn columns(&self, sim: &Simulation) -> Vec<String>;

    /// Appends the values of [`Stage::columns`] at the current state.
    fn row(&self, sim: &Simulation, out: &mut Vec<f64>);

    /// Called after every accepted step, before it is recorded: the stage's end criterion,
    /// which may stop the run with a reason. It may update the stage's own record. Asked
    /// again at a state it has already seen (a resumed stage asks at its checkpoint, to tell a
    /// stage that had already ended), it must give the same answer and leave the same record.
    fn after_step(&mut self, _sim: &Simulation, _stats: &StepStats) -> Flow {
        ControlFlow::Continue(())
    }

    /// The model time (s) of the stage's next edit of the simulation, if it makes edits
    /// (particles poured as time passes); asked before every stretch of integration. The
    /// runner integrates up to that time (the step that would pass it is shortened to end on
    /// it, as at an end time), then calls [`Stage::edit`]. A time at or before the current one
    /// asks for the edit at once; `None` (the default): no edit before the end.
    ///
    /// It must follow from the stage's record and the simulation's state alone, so that a
    /// stage resumed from a checkpoint edits at the times an uninterrupted one does.
    fn next_edit(&self, _sim: &Simulation) -> Option<f64> {
        None
    }

    /// Edits the simulation between two steps, at the time [`Stage::next_edit`] named (adds
    /// the particles due), and updates the stage's record so that its next edit is later
    /// than the current time (the runner refuses an edit that asks for another at the same
    /// time). It runs after the step's criterion, series row and checkpoint, so a checkpoint
    /// written at that step holds the state before the edit.
    fn edit(&mut self, _sim: &mut Simulation) -> Result<(), StageError> {
        Ok(())
    }

    /// Called once at the stage's end, after its last step and checkpoint and before its
    /// picture, files and summary: an analysis of the final state that needs the simulation
    /// mutably (a linearization). It must leave the state as it found it.
    fn finish(&mut self, _sim: &mut Simulation) -> Result<(), StageError> {
        Ok(())
    }

    /// What the stage keeps in a checkpoint (its criterion's progress), in its own format.
    fn save(&self) -> Vec<u8> {
        Vec::new()
    }

    /// Takes back what [`Stage::save`] kept.
    fn restore(&mut self, _payload: &[u8]) -> Result<(), StageError> {
        Ok(())
    }

    /// What the stage found, for its summary: a JSON object whose keys carry their units
    /// (`shrinkage`, `top_level_m`); `Null` when it reports nothing of its own.
    fn results(&self, _sim: &Simulation) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// Writes the stage's own files into `dir` at its end (a force-displacement table) and
    /// returns their paths.
    fn write_files(&self, _sim: &Simulation, _dir: &Path) -> Result<Vec<PathBuf>, StageError> {
        Ok(Vec::new())
    }

    /// The areas the stage marks on its recording's frames and pictures, where they are now
    /// (world outlines, m): its porosity windows. None by default.
    fn areas(&self, _sim: &Simulation) -> Vec<mbs_io::record::AreaRecord> {
        Vec::new()
    }
}
