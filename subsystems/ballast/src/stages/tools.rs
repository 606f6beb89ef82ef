//! The manual's tools as stage kinds: `add_particles` (new grains in a rectangle of the box,
//! placed row by row like the initial infill, then left to fall and settle) and
//! `shift_particles` (the manual's "shift of selected particles": grains chosen by id or by
//! a rectangle moved up, down, left or right by a distance).
//!
//! ```toml
//! [[stages]]
//! name = "top_up"
//! kind = "add_particles"
//! count = 40
//! region = { xb = -0.4, xe = 0.4, yb = 1.0, ye = 1.6 }  # m, box coordinates
//! gap = 0.005               # m between neighbours (default [ballast.infill].gap)
//! seed = 9                  # default: the ballast's seed + the stage's index
//! geometry_file = "big.bst" # default: the model's geometry statistics
//! rest = { max_speed = 0.01, hold_time = 0.1 }  # optional: end at rest
//! duration = 1.5            # s: the new grains fall and settle
//!
//! [[stages]]
//! name = "lift"
//! kind = "shift_particles"
//! select = { rectangle = { xb = -0.1, xe = 0.1, yb = 0.0, ye = 0.3 } }  # or { ids = [3, 17] }
//! direction = "up"          # "up", "down", "left" or "right"
//! distance = 0.02           # m
//! duration = 0.5            # s: the medium runs after the shift
//! ```
//!
//! The edit is made once, at the stage's start ([`StagePlan::begin`]); the stage then runs a
//! [`MediumStage`] (with `rest` and `windows` as a `run` stage has them). Its checkpoints hold
//! the edited medium and the ids edited, so a chain resumed inside the stage continues from
//! the edited state and reports the same ids. Box coordinates are `u` (m) from the box's
//! centre line and `w` (m) above its bottom, where the box is at the stage's start.
//!
//! * An addition's region must lie inside the box (checked when the chain is compiled); the
//!   grains are drawn with their own seeded generator, so the same stage adds the same grains.
//!   A region too small for `count` grains, or a new grain overlapping a grain already in the
//!   medium, is an error at the stage's start, before anything is added. The new grains start
//!   at rest (those above the feeding drop height at the feed speed, as in the infill);
//!   main-system bodies other than the box (a sleeper) are not checked against them.
//! * A shift's rectangle may lie anywhere (grains that left the box are brought back this
//!   way); a rectangle that selects no grain, or ids that do not exist, are errors at the
//!   stage's start. A shifted grain starts from rest: its velocity and angular velocity are
//!   zeroed, so that a grain moved by hand does not carry the speed it had. Shifted grains are
//!   not checked for overlaps: the contacts push apart what a shift presses together.

mod edits;

pub use edits::{Addition, Region, Selection, Shift, ShiftDirection, ToolError};

use super::kinds::{check_windows, invalid, medium};
use super::medium::MediumStage;
use crate::ballast::Ballast;
use crate::bst::GeometryStats;
use crate::config::RestConfig;
use crate::generate::ParticleGenerator;
use crate::metrics::Window;
use crate::section::BallastSetup;
use mbs_core::{Flow, Handle, Simulation, StepStats, Vec2};
use mbs_models::{ModelError, RawStage};
use mbs_stages::chain::{ChainContext, StageKind, StagePlan};
use mbs_stages::{Stage, StageError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::sync::Mutex;

// ---- the stage ----------------------------------------------------------------------------

/// What a tool stage did at its start, kept in its checkpoints.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ToolRecord {
    /// Ids of the particles added or shifted, in order.
    pub ids: Vec<u64>,
}

// a medium stage that reports the tool's edit
struct ToolStage {
    medium: MediumStage,
    added: bool,
    offset: Vec2,
    record: ToolRecord,
}

impl Stage for ToolStage {
    fn kind(&self) -> &'static str {
        self.medium.kind
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        self.medium.columns(sim)
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        self.medium.row(sim, out)
    }

    fn areas(&self, sim: &Simulation) -> Vec<mbs_io::record::AreaRecord> {
        self.medium.areas(sim)
    }

    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        self.medium.after_step(sim, stats)
    }

    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(&(&self.record, self.medium.save())).expect("ids serialize")
    }

    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        let (record, inner): (ToolRecord, Vec<u8>) =
            postcard::from_bytes(payload).map_err(|e| StageError::Record {
                kind: self.kind().into(),
                message: e.to_string(),
            })?;
        self.record = record;
        self.medium.restore(&inner)
    }

    fn results(&self, sim: &Simulation) -> serde_json::Value {
        let mut v = self.medium.results(sim);
        if let serde_json::Value::Object(m) = &mut v {
            let ids = &self.record.ids;
            let what = if self.added { "added" } else { "shifted" };
            m.insert(format!("{what}_particles"), serde_json::json!(ids.len()));
            if self.added {
                // consecutive: ids are handed out in order and never reused
                m.insert("added_first_id".into(), serde_json::json!(ids.first()));
                m.insert("added_last_id".into(), serde_json::json!(ids.last()));
            } else {
                m.insert("shifted_ids".into(), serde_json::json!(ids));
                m.insert(
                    "shift_m".into(),
                    serde_json::json!([self.offset.x, self.offset.y]),
                );
            }
        }
        v
    }
}

/// What both tools' plans share: the run after the edit, and the edit's ids from `begin`
/// to `stage`.
struct ToolRun {
    kind: &'static str,
    name: String,
    duration: f64,
    rest: Option<RestConfig>,
    windows: Vec<Window>,
    // the ids of the edit made by `begin`, for the stage built right after it (a stage
    // resumed inside itself takes them from its checkpoint instead)
    edited: Mutex<Option<ToolRecord>>,
}

impl ToolRun {
    fn new(
        raw: &RawStage,
        cx: &ChainContext<'_>,
        kind: &'static str,
        why: &str,
    ) -> Result<Self, ModelError> {
        Ok(ToolRun {
            kind,
            name: raw.name.clone(),
            duration: cx.common.required_duration(raw, why)?,
            rest: None,
            windows: Vec::new(),
            edited: Mutex::new(None),
        })
    }

    fn begin(
        &self,
        sim: &mut Simulation,
        edit: impl FnOnce(&mut Simulation, Handle<Ballast>) -> Result<Vec<u64>, ToolError>,
    ) -> Result<(), StageError> {
        let b = medium(sim)?;
        let ids = edit(sim, b)
            .map_err(|e| StageError::Config(format!("stage \"{}\": {e}", self.name)))?;
        *self.edited.lock().unwrap_or_else(|p| p.into_inner()) = Some(ToolRecord { ids });
        Ok(())
    }

    fn stage(&self, sim: &Simulation, offset: Vec2) -> Result<Box<dyn Stage>, StageError> {
        let mut m = MediumStage::new(self.kind, sim, medium(sim)?, self.windows.clone());
        m.rest = self.rest.clone();
        let record = self
            .edited
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
            .unwrap_or_default();
        Ok(Box::new(ToolStage {
            medium: m,
            added: self.kind == "add_particles",
            offset,
            record,
        }))
    }
}

// ---- add_particles --------------------------------------------------------------------------

/// `kind = "add_particles"`: `count` new grains placed in `region` at the stage's start,
/// which then fall and settle (see the module's text). Keys: `count`, `region = { xb, xe,
/// yb, ye }` (m, box coordinates), `gap` (m, default `[ballast.infill].gap`), `seed`
/// (default the ballast's seed plus the stage's index), `geometry_file` (a `.bst` file
/// relative to the model file; default the model's statistics), `rest`, `windows`;
/// `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct AddParticlesKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AddKeys {
    count: usize,
    region: Region,
    #[serde(default)]
    gap: Option<f64>,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    geometry_file: Option<String>,
    #[serde(default)]
    rest: Option<RestConfig>,
    #[serde(default)]
    windows: Vec<Window>,
}

struct AddPlan {
    run: ToolRun,
    addition: Addition,
}

impl StageKind for AddParticlesKind {
    fn kind(&self) -> &'static str {
        "add_particles"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let Some(setup) = cx.loaded.section::<BallastSetup>() else {
            return Ok(None);
        };
        let k: AddKeys = raw.deserialize()?;
        if k.count == 0 {
            return Err(invalid(raw, "count", "add at least 1 particle"));
        }
        k.region
            .validate()
            .and_then(|()| {
                let i = setup.params.interior();
                k.region.check_inside(i.u_hi - i.u_lo, i.top - i.bottom)
            })
            .map_err(|m| invalid(raw, "region", m))?;
        let gap = k.gap.unwrap_or(setup.params.infill.gap);
        if !(gap >= 0.0 && gap.is_finite()) {
            return Err(invalid(
                raw,
                "gap",
                format!("the gap must be 0 or more, got {gap} m"),
            ));
        }
        let generator = match &k.geometry_file {
            None => ParticleGenerator::new(&setup.stats),
            Some(name) => {
                let dir = cx
                    .loaded
                    .source_path
                    .parent()
                    .unwrap_or(std::path::Path::new(""));
                let file = dir.join(name);
                let stats = GeometryStats::from_path(&file).map_err(|e| {
                    invalid(raw, "geometry_file", format!("{}: {e}", file.display()))
                })?;
                ParticleGenerator::new(&stats)
            }
        }
        .map_err(|e| invalid(raw, "geometry_file", e.to_string()))?;
        check_windows(raw, &k.windows)?;
        let mut run = ToolRun::new(
            raw,
            cx,
            "add_particles",
            "the new grains fall and settle for this long (s)",
        )?;
        run.rest = k.rest;
        run.windows = k.windows;
        Ok(Some(Box::new(AddPlan {
            run,
            addition: Addition {
                count: k.count,
                region: k.region,
                gap,
                seed: k
                    .seed
                    .unwrap_or_else(|| setup.params.seed.wrapping_add(cx.index as u64)),
                generator,
            },
        })))
    }
}

impl StagePlan for AddPlan {
    fn duration(&self) -> f64 {
        self.run.duration
    }

    fn begin(&self, sim: &mut Simulation) -> Result<(), StageError> {
        self.run.begin(sim, |sim, b| self.addition.apply(sim, b))
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        self.run.stage(sim, Vec2::zeros())
    }
}

// ---- shift_particles ------------------------------------------------------------------------

/// `kind = "shift_particles"`: the grains of `select` moved by `distance` along `direction`
/// at the stage's start, which then runs the medium (see the module's text). Keys:
/// `select = { ids = [..] }` or `select = { rectangle = { xb, xe, yb, ye } }` (m, box
/// coordinates), `direction` (`"up"`, `"down"`, `"left"`, `"right"`), `distance` (m,
/// positive), `rest`, `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShiftParticlesKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShiftKeys {
    select: SelectKeys,
    direction: String,
    distance: f64,
    #[serde(default)]
    rest: Option<RestConfig>,
    #[serde(default)]
    windows: Vec<Window>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SelectKeys {
    #[serde(default)]
    ids: Option<Vec<u64>>,
    #[serde(default)]
    rectangle: Option<Region>,
}

struct ShiftPlan {
    run: ToolRun,
    shift: Shift,
}

impl StageKind for ShiftParticlesKind {
    fn kind(&self) -> &'static str {
        "shift_particles"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        if cx.loaded.section::<BallastSetup>().is_none() {
            return Ok(None);
        }
        let k: ShiftKeys = raw.deserialize()?;
        let select = match (k.select.ids, k.select.rectangle) {
            (Some(ids), None) => {
                if ids.is_empty() {
                    return Err(invalid(raw, "select.ids", "select at least one id"));
                }
                let mut seen = BTreeSet::new();
                if let Some(d) = ids.iter().find(|&&i| !seen.insert(i)) {
                    return Err(invalid(raw, "select.ids", format!("id {d} is given twice")));
                }
                Selection::Ids(ids)
            }
            (None, Some(r)) => {
                r.validate()
                    .map_err(|m| invalid(raw, "select.rectangle", m))?;
                Selection::Rectangle(r)
            }
            _ => {
                return Err(invalid(
                    raw,
                    "select",
                    "give `select = { ids = [..] }` or `select = { rectangle = { xb, xe, yb, ye } }`, one of them",
                ));
            }
        };
        let direction = ShiftDirection::parse(&k.direction).ok_or_else(|| {
            invalid(
                raw,
                "direction",
                format!(
                    "`direction` is \"up\", \"down\", \"left\" or \"right\", not \"{}\"",
                    k.direction
                ),
            )
        })?;
        if !(k.distance > 0.0 && k.distance.is_finite()) {
            return Err(invalid(
                raw,
                "distance",
                format!("the distance must be positive, got {} m", k.distance),
            ));
        }
        check_windows(raw, &k.windows)?;
        let mut run = ToolRun::new(
            raw,
            cx,
            "shift_particles",
            "the medium runs this long after the shift (s)",
        )?;
        run.rest = k.rest;
        run.windows = k.windows;
        Ok(Some(Box::new(ShiftPlan {
            run,
            shift: Shift {
                select,
                offset: direction.unit() * k.distance,
            },
        })))
    }
}

impl StagePlan for ShiftPlan {
    fn duration(&self) -> f64 {
        self.run.duration
    }

    fn begin(&self, sim: &mut Simulation) -> Result<(), StageError> {
        self.run.begin(sim, |sim, b| self.shift.apply(sim, b))
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        self.run.stage(sim, self.shift.offset)
    }
}
