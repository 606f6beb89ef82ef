//! Recording a stage's run frame by frame (`mbs_io::record`): when a frame is due, what a
//! frame holds (a [`FrameSource`] of the subsystem that has particles), and the camera that
//! writes the frames as the runner's observer steps.
//!
//! A frame is due every `N` accepted steps of the run, or whenever the model time passes a
//! multiple of an interval: both follow from the step and its time alone, so a resumed stage
//! records the frames an uninterrupted one does. The runner writes a step's frame before its
//! checkpoint; a resumed recording keeps its frames up to the checkpoint's time and drops the
//! rest, then appends ([`mbs_io::record::RecordWriter::resume`]).

use mbs_core::Simulation;
use mbs_io::IoError;
use mbs_io::record::{AreaRecord, Frame, RecordHeader, RecordWriter, ShapeRecord};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a frame holds, from a simulation: the subsystem with particles provides it.
pub trait FrameSource: Send + Sync {
    /// The recording's header for `sim`.
    fn header(&self, sim: &Simulation) -> RecordHeader;
    /// The frame of the current state; the contact network when `contacts`; the areas it
    /// marks (the medium's occupied area), to which the stage's own are added.
    fn frame(&self, sim: &Simulation, stage: &str, contacts: bool) -> Frame;
    /// The outline of the frame's particle `i`.
    fn shape(&self, sim: &Simulation, i: usize) -> ShapeRecord;
}

/// The areas a stage marks on its frames besides the source's (its porosity windows).
pub(crate) type Areas<'a> = &'a dyn Fn(&Simulation) -> Vec<AreaRecord>;

/// When frames are due.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordKeys {
    /// A frame every this many accepted steps.
    #[serde(default)]
    pub every: Option<u64>,
    /// A frame whenever the model time passes a multiple of this (s).
    #[serde(default)]
    pub interval: Option<f64>,
    /// Also the contact network (pairs and normal force).
    #[serde(default)]
    pub contacts: bool,
}

impl RecordKeys {
    /// What is wrong with the keys, if anything.
    pub fn check(&self) -> Result<(), String> {
        match (self.every, self.interval) {
            (Some(0), _) => Err("a frame every 0 steps: give at least 1".into()),
            (_, Some(i)) if !(i > 0.0) || !i.is_finite() => {
                Err(format!("the interval must be positive (s), got {i}"))
            }
            (Some(_), Some(_)) => Err("give either every (steps) or interval (s), not both".into()),
            (None, None) => Err("give every (steps) or interval (s)".into()),
            _ => Ok(()),
        }
    }
}

/// A recording a stage makes: its file, its cadence and what its frames hold.
#[derive(Clone)]
pub struct Recording {
    /// The file (`record.xva` in the stage's directory).
    pub path: PathBuf,
    /// When frames are due.
    pub keys: RecordKeys,
    /// What a frame holds.
    pub source: Arc<dyn FrameSource>,
}

impl std::fmt::Debug for Recording {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recording")
            .field("path", &self.path)
            .field("keys", &self.keys)
            .finish()
    }
}

// writes the frames of one stage's run
pub(crate) struct Camera {
    writer: RecordWriter,
    rec: Recording,
    stage: String,
    // time of the last step seen (s), and of the last frame written
    last_step: f64,
    last_frame: f64,
}

impl Camera {
    // the recording of a fresh stage (its first frame at once), or of a resumed one
    pub(crate) fn start(
        rec: &Recording,
        sim: &Simulation,
        stage: &str,
        resumed: bool,
        areas: Areas<'_>,
    ) -> Result<Camera, IoError> {
        let header = rec.source.header(sim);
        let writer = match resumed {
            true => RecordWriter::resume(&rec.path, &header, sim.time())?,
            false => RecordWriter::create(&rec.path, &header)?,
        };
        let mut cam = Camera {
            writer,
            rec: rec.clone(),
            stage: stage.into(),
            last_step: sim.time(),
            last_frame: f64::NEG_INFINITY,
        };
        if !resumed {
            cam.shoot(sim, areas)?;
        }
        Ok(cam)
    }

    // after an accepted step: a frame when one is due
    pub(crate) fn after_step(&mut self, sim: &Simulation, areas: Areas<'_>) -> Result<(), IoError> {
        let t = sim.time();
        let due = match (self.rec.keys.every, self.rec.keys.interval) {
            (Some(n), _) => sim.state().stats.steps.is_multiple_of(n),
            (None, Some(dt)) => (t / dt).floor() > (self.last_step / dt).floor(),
            (None, None) => false,
        };
        self.last_step = t;
        if due { self.shoot(sim, areas) } else { Ok(()) }
    }

    // at the stage's end: its last state, unless it was the last frame; the file synced
    pub(crate) fn finish(mut self, sim: &Simulation, areas: Areas<'_>) -> Result<PathBuf, IoError> {
        if self.last_frame < sim.time() {
            self.shoot(sim, areas)?;
        }
        let path = self.rec.path.clone();
        self.writer.finish()?;
        Ok(path)
    }

    // every frame shot is in the file (before a checkpoint is written)
    pub(crate) fn flush(&mut self) -> Result<(), IoError> {
        self.writer.flush().map(|_| ())
    }

    fn shoot(&mut self, sim: &Simulation, areas: Areas<'_>) -> Result<(), IoError> {
        let mut frame = self
            .rec
            .source
            .frame(sim, &self.stage, self.rec.keys.contacts);
        frame.areas.extend(areas(sim));
        let source = &self.rec.source;
        self.writer.write(&frame, |i| source.shape(sim, i))?;
        self.last_frame = sim.time();
        Ok(())
    }
}

/// The file name of a stage's recording.
pub const RECORD_FILE: &str = "record.xva";

/// The recording of a stage whose directory is `dir`, if `keys` ask for one.
pub fn recording_in(
    dir: &Path,
    keys: Option<RecordKeys>,
    source: Option<&Arc<dyn FrameSource>>,
) -> Option<Recording> {
    Some(Recording {
        path: dir.join(RECORD_FILE),
        keys: keys?,
        source: source?.clone(),
    })
}
