//! The stage of a settled medium: what every stage after the fill records of the medium, and
//! the end criteria it may have.
//!
//! Levels are measured relative to the box bottom's current position (a box vibrating by
//! `A` does not show `A` of shrinkage): the particles' coordinates are taken relative to the
//! box's displacement before the structure is measured. The *top middle level* `H` is the
//! mean height of the medium's top surface over the width it covers (the area under the
//! surface over that width, so that `H` falls exactly as the global porosity does when the
//! particles' area is kept); the shrinkage is `xi = (H0 - H) / H0` with `H0` at the stage's
//! start. A mean over the middle of the box alone was tried and follows the heap that forms
//! there under vertical vibration more than the compaction.
//! Porosities are the global one `(S - S1) / S` and the local one of each named window.
//!
//! End criteria (any that is given ends the stage; the duration ends it at the latest):
//! * rest: the largest particle speed below `max_speed` for `hold_time`;
//! * carried weight: the medium carries at least `fraction` of the weight of the given
//!   bodies (with rest, when both are given);
//! * a load's displacement beyond `max_displacement` (see [`LoadProbe`]).
//!
//! A stage may track a tool (a tamping tine, see [`MediumStage::tool`]): the largest
//! magnitude of the medium's total contact force on it over the stage is kept in the record
//! and reported as `tool_peak_force_N`, with the time it occurred.

use crate::ballast::Ballast;
use crate::config::RestConfig;
use crate::metrics::{self, Window};
use mbs_core::force::DisplacementControl;
use mbs_core::{BodyId, Contactable, Flow, Handle, Simulation, StepStats, Stop, Vec2};
use mbs_stages::{Stage, StageError};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// Bodies whose weight the medium should carry before the stage ends.
#[derive(Clone, Debug, PartialEq)]
pub struct CarriedWeight {
    /// The bodies (with contact outlines).
    pub bodies: Vec<BodyId>,
    /// The fraction of their weight the medium must carry (0 to 1).
    pub fraction: f64,
}

/// How a load stage drives its body.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadControl {
    /// A force rising linearly to `magnitude` (N, per thickness) over the ramp, then held.
    Force {
        /// The force at the end of the ramp (N).
        magnitude: f64,
    },
    /// A prescribed displacement through a stiff spring-dashpot (the element itself, to
    /// evaluate the force it applies).
    Displacement(DisplacementControl),
}

/// A body loaded along a direction: what a stiffness experiment records.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadProbe {
    /// The loaded body.
    pub body: BodyId,
    /// Unit direction of the applied load (world): `(0, -1)` presses down.
    pub direction: Vec2,
    /// Index of the load's force element in the model.
    pub force: usize,
    /// Duration of the load's ramp (s).
    pub ramp_time: f64,
    /// Force or displacement control.
    pub control: LoadControl,
    /// The stage ends when the body has moved this far along the direction (m).
    pub max_displacement: Option<f64>,
}

impl LoadProbe {
    /// The force the load applies now (N), from its element's time and state.
    pub fn applied(&self, sim: &Simulation) -> f64 {
        let origin = match sim.schedule().forces[self.force] {
            mbs_core::ForceSwitch::On { origin } => origin,
            mbs_core::ForceSwitch::Off => return 0.0,
        };
        let tau = sim.time() - origin;
        match &self.control {
            LoadControl::Force { magnitude } => magnitude * (tau / self.ramp_time).clamp(0.0, 1.0),
            LoadControl::Displacement(c) => {
                let x0 = sim.main().force_state(self.force);
                let k = &sim.main().kinematics()[self.body.0];
                let d = c.displacement.eval(tau);
                let target = Vec2::new(x0[0], x0[1]) + c.direction * d.value;
                let s = (target - k.com).dot(&c.direction);
                let sd = d.rate - k.vel.dot(&c.direction);
                c.stiffness * s + c.damping * sd
            }
        }
    }

    /// The load at which stiffness thresholds are taken: the force's magnitude, or the
    /// largest load of the samples under displacement control.
    pub fn magnitude(&self, samples: &[[f64; 5]]) -> f64 {
        match &self.control {
            LoadControl::Force { magnitude } => *magnitude,
            LoadControl::Displacement(_) => samples.iter().map(|s| s[1]).fold(0.0, f64::max),
        }
    }
}

/// What a medium stage keeps in its checkpoint: its values at its start and its criterion's
/// progress.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MediumRecord {
    /// Top middle level at the start (m).
    pub h0: f64,
    /// Global porosity at the start.
    pub porosity0: f64,
    /// Each window's porosity at the start.
    pub windows0: Vec<f64>,
    /// The loaded body's position at the start (m, world).
    pub body0: [f64; 2],
    /// Time since which the rest criterion has held (s).
    pub rest_since: Option<f64>,
    /// The load's samples: time (s), applied load (N), displacement (m), resistance (N),
    /// contact points on the body; one per 1/400 of the load's ramp time.
    pub load_samples: Vec<[f64; 5]>,
    /// The largest magnitude of the medium's contact force on the tracked tool so far (N,
    /// per thickness), and the time it occurred (s); zero before anything touched it.
    pub tool_peak: [f64; 2],
}

/// A stage of the settled medium; see the module's text.
#[derive(Clone, Debug)]
pub struct MediumStage {
    /// The kind it runs as (`run`, `vibrocompaction`, `insert`, `load`, `tamping`).
    pub kind: &'static str,
    ballast: Handle<Ballast>,
    /// Named porosity windows (box coordinates).
    pub windows: Vec<Window>,
    /// Rest criterion.
    pub rest: Option<RestConfig>,
    /// Carried-weight criterion.
    pub carried: Option<CarriedWeight>,
    /// The load of a stiffness experiment.
    pub load: Option<LoadProbe>,
    /// A tool whose peak contact force the stage records (a tamping tine: a main-system
    /// body with a contact outline).
    pub tool: Option<BodyId>,
    /// Extra results of the stage's kind (the vibration's peak acceleration), merged into
    /// its results.
    pub extra: serde_json::Map<String, serde_json::Value>,
    record: MediumRecord,
}

/// The medium's structure relative to the moving box: (top middle level, global porosity,
/// each window's porosity).
pub fn box_structure(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    windows: &[Window],
) -> (f64, f64, Vec<f64>) {
    let (b, x) = sim.with_coords(ballast);
    let frame = metrics::box_frame(sim, ballast);
    let solids = metrics::container_outlines(sim, ballast);
    let s = metrics::structure_in_among(b, x.q, &frame, &solids);
    let w = windows
        .iter()
        .map(|w| metrics::local_porosity_in(b, x.q, &frame, w).unwrap_or(f64::NAN))
        .collect();
    (s.top_level, s.porosity, w)
}

impl MediumStage {
    /// A stage of the medium `ballast` of `sim`, its start values taken now.
    pub fn new(
        kind: &'static str,
        sim: &Simulation,
        ballast: Handle<Ballast>,
        windows: Vec<Window>,
    ) -> Self {
        let (h0, porosity0, windows0) = box_structure(sim, ballast, &windows);
        Self {
            kind,
            ballast,
            windows,
            rest: None,
            carried: None,
            load: None,
            tool: None,
            extra: serde_json::Map::new(),
            record: MediumRecord {
                h0,
                porosity0,
                windows0,
                ..Default::default()
            },
        }
    }

    /// This stage with a load probe; the body's start position is taken now.
    pub fn with_load(mut self, sim: &Simulation, load: LoadProbe) -> Self {
        let p = sim.main().kinematics()[load.body.0].com;
        self.record.body0 = [p.x, p.y];
        self.load = Some(load);
        self
    }

    /// The values at the stage's start.
    pub fn start(&self) -> &MediumRecord {
        &self.record
    }

    // the position of `body` among the contact bodies
    fn contact_index(sim: &Simulation, body: BodyId) -> Option<usize> {
        sim.main()
            .contact_bodies()
            .iter()
            .position(|c| c.body == body)
    }

    /// The load probe's values now: applied force (N), displacement along the load (m),
    /// the medium's reaction against the load (N) and the contact points on the body.
    pub fn load_values(&self, sim: &Simulation) -> Option<(f64, f64, f64, usize)> {
        let l = self.load.as_ref()?;
        let (b, _) = sim.with_coords(self.ballast);
        let n = sim.main().contact_bodies().len();
        let k = Self::contact_index(sim, l.body)?;
        let reaction = b.body_reactions(n)[k].force;
        let contacts = b.body_contacts(n)[k];
        let applied = l.applied(sim);
        let p = sim.main().kinematics()[l.body.0].com;
        let d = (p - Vec2::new(self.record.body0[0], self.record.body0[1])).dot(&l.direction);
        Some((applied, d, -reaction.dot(&l.direction), contacts))
    }

    /// The magnitude of the medium's total contact force on the tracked tool now (N, per
    /// thickness); `None` without a tool or when it has no contact outline.
    pub fn tool_force(&self, sim: &Simulation) -> Option<f64> {
        let tool = self.tool?;
        let k = Self::contact_index(sim, tool)?;
        let (b, _) = sim.with_coords(self.ballast);
        let n = sim.main().contact_bodies().len();
        Some(b.body_reactions(n)[k].force.norm())
    }

    // the fraction of the carried bodies' weight the medium carries now
    fn carried_fraction(&self, sim: &Simulation, c: &CarriedWeight) -> f64 {
        let (b, _) = sim.with_coords(self.ballast);
        let n = sim.main().contact_bodies().len();
        let r = b.body_reactions(n);
        let g = sim.model().gravity.norm();
        let (mut carried, mut weight) = (0.0, 0.0);
        for &body in &c.bodies {
            weight += sim.model().bodies[body.0].mass * g;
            if let Some(k) = Self::contact_index(sim, body) {
                carried += r[k]
                    .force
                    .dot(&(-sim.model().gravity / g.max(f64::MIN_POSITIVE)));
            }
        }
        if weight > 0.0 { carried / weight } else { 1.0 }
    }
}

impl Stage for MediumStage {
    fn kind(&self) -> &'static str {
        self.kind
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        let mut h: Vec<String> = [
            "kinetic_energy_J",
            "max_speed_m_s",
            "contacts",
            "coordination",
            "top_level_m",
            "shrinkage",
            "porosity",
            "box_u_m",
            "box_w_m",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for w in &self.windows {
            h.push(format!("porosity_{}", w.name));
        }
        if self.load.is_some() {
            h.extend(
                ["load_N", "displacement_m", "resistance_N", "body_contacts"].map(String::from),
            );
        }
        h.extend(super::fill::reaction_columns(sim));
        h
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        let (b, x) = sim.with_coords(self.ballast);
        let kin = metrics::kinematics(b, x.v);
        let (top, porosity, windows) = box_structure(sim, self.ballast, &self.windows);
        let off = metrics::box_offset(sim, self.ballast);
        out.extend_from_slice(&[
            kin.kinetic_energy,
            kin.max_speed,
            b.loaded_contacts() as f64,
            b.coordination().1,
            top,
            metrics::shrinkage(self.record.h0, top),
            porosity,
            off.x,
            off.y,
        ]);
        out.extend(windows);
        if let Some((f, d, r, n)) = self.load_values(sim) {
            out.extend_from_slice(&[f, d, r, n as f64]);
        }
        super::fill::push_reactions(sim, b, out);
    }

    fn after_step(&mut self, sim: &Simulation, _: &StepStats) -> Flow {
        let t = sim.time();
        if let Some(f) = self.tool_force(sim)
            && f > self.record.tool_peak[0]
        {
            self.record.tool_peak = [f, t];
        }
        // the load's values once per step: a sample every 1/400 of its ramp, and its limit
        if let (Some(l), Some((f, d, r, n))) = (&self.load, self.load_values(sim)) {
            let next = self
                .record
                .load_samples
                .last()
                .map_or(f64::NEG_INFINITY, |s| s[0] + l.ramp_time / 400.0);
            if t >= next {
                self.record.load_samples.push([t, f, d, r, n as f64]);
            }
            if l.max_displacement.is_some_and(|limit| d.abs() >= limit) {
                return ControlFlow::Break(Stop::Done(format!(
                    "the load's displacement reached {d:.6e} m at t = {t:.6} s"
                )));
            }
        }
        let carried = self
            .carried
            .as_ref()
            .map(|c| (self.carried_fraction(sim, c), c.fraction));
        let carried_ok = carried.is_none_or(|(now, wanted)| now >= wanted);
        let Some(rest) = &self.rest else {
            return match (carried, carried_ok) {
                (Some((now, _)), true) => ControlFlow::Break(Stop::Done(format!(
                    "the medium carries {:.1} % of the weight at t = {t:.6} s",
                    100.0 * now
                ))),
                _ => ControlFlow::Continue(()),
            };
        };
        let (b, x) = sim.with_coords(self.ballast);
        let max_speed = metrics::kinematics(b, x.v).max_speed;
        let at_rest = max_speed < rest.max_speed && carried_ok;
        self.record.rest_since = match (at_rest, self.record.rest_since) {
            (false, _) => None,
            (true, None) => Some(t),
            (true, s) => s,
        };
        match self.record.rest_since {
            Some(s) if t - s >= rest.hold_time => ControlFlow::Break(Stop::Done(format!(
                "at rest since t = {s:.6} s (largest speed {max_speed:.3e} m/s)"
            ))),
            _ => ControlFlow::Continue(()),
        }
    }

    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(&self.record).expect("numbers serialize")
    }

    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        self.record = postcard::from_bytes(payload).map_err(|e| StageError::Record {
            kind: self.kind.into(),
            message: e.to_string(),
        })?;
        Ok(())
    }

    fn results(&self, sim: &Simulation) -> serde_json::Value {
        let (top, porosity, windows) = box_structure(sim, self.ballast, &self.windows);
        let r = &self.record;
        let mut m = serde_json::Map::new();
        let mut put = |k: &str, v: f64| {
            m.insert(k.into(), serde_json::json!(v));
        };
        put("top_level_start_m", r.h0);
        put("top_level_end_m", top);
        put("shrinkage", metrics::shrinkage(r.h0, top));
        put("porosity_start", r.porosity0);
        put("porosity_end", porosity);
        for (i, w) in self.windows.iter().enumerate() {
            put(
                &format!("porosity_{}_start", w.name),
                r.windows0.get(i).copied().unwrap_or(f64::NAN),
            );
            put(&format!("porosity_{}_end", w.name), windows[i]);
        }
        if self.tool.is_some() {
            put("tool_peak_force_N", r.tool_peak[0]);
            put("tool_peak_at_s", r.tool_peak[1]);
        }
        if let Some(l) = &self.load {
            let s = crate::stages::stiffness::Stiffness::of(
                &self.record.load_samples,
                l.magnitude(&self.record.load_samples),
            );
            for (k, v) in s.entries() {
                m.insert(k.into(), v);
            }
        }
        for (k, v) in &self.extra {
            m.insert(k.clone(), v.clone());
        }
        serde_json::Value::Object(m)
    }

    fn areas(&self, sim: &Simulation) -> Vec<mbs_io::record::AreaRecord> {
        crate::record::window_areas(sim, self.ballast, &self.windows)
    }

    fn write_files(
        &self,
        _sim: &Simulation,
        dir: &std::path::Path,
    ) -> Result<Vec<std::path::PathBuf>, StageError> {
        if self.load.is_none() {
            return Ok(Vec::new());
        }
        let p = dir.join("force-displacement.csv");
        let mut text = String::from("t_s,load_N,displacement_m,resistance_N,body_contacts\n");
        for r in &self.record.load_samples {
            text.push_str(&format!("{},{},{},{},{}\n", r[0], r[1], r[2], r[3], r[4]));
        }
        mbs_io::write_atomic(&p, text.as_bytes())
            .map_err(|e| mbs_io::IoError::file("writing", &p, e))?;
        Ok(vec![p])
    }
}
