//! The filling stage: the generated medium falls into its box until it is at rest or the end
//! time comes.
//!
//! Rest is **every particle fed (below the drop height) and the largest particle speed below
//! `rest.max_speed` for `rest.hold_time` without interruption**, checked after every step.
//! The time since which the medium has been at rest is the stage's record: a checkpoint keeps
//! it, so that a resumed fill stops at the step an uninterrupted one stops at.
//!
//! The series records, besides time and step, the medium's kinetic energy, largest and mean
//! speed, loaded contacts, mean coordination number and the reaction on every main-system body
//! with an outline (the box walls and bottom, sleepers, tools), per unit thickness.

use crate::ballast::Ballast;
use crate::config::RestConfig;
use crate::error::BallastError;
use crate::metrics::{self, Kinematics, Structure};
use mbs_core::{
    Contactable, CoreError, Ending, Flow, Handle, RunOutcome, RunStats, Simulation, StepObserver,
    StepStats, Stop,
};
use mbs_stages::{Stage, StageError};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// Why a fill stopped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum FillStop {
    /// The medium came to rest at this time (s).
    AtRest(f64),
    /// The end time was reached first.
    EndTime,
}

/// What a fill did and what it produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FillReport {
    /// Why it stopped.
    pub stop: FillStop,
    /// Time at the end (s).
    pub time: f64,
    /// Integrator totals of this run.
    pub run: RunStats,
    /// Number of particles.
    pub particles: usize,
    /// Total particle mass (kg, per thickness).
    pub mass: f64,
    /// Total particle area (m^2).
    pub area: f64,
    /// Kinematics at the end.
    pub kinematics: Kinematics,
    /// Top level and global porosity at the end, over the interior at rest (a container's
    /// outlines under the top surface are no pore space).
    pub structure: Structure,
    /// Loaded contact points at the end.
    pub contacts: usize,
    /// Mean coordination number at the end.
    pub coordination: f64,
}

impl FillReport {
    /// Why and when the fill stopped, in words.
    pub fn stopped(&self) -> String {
        match self.stop {
            FillStop::AtRest(t) => format!("at rest at t = {t:.6} s"),
            FillStop::EndTime => format!("at the end time t = {:.6} s", self.time),
        }
    }
}

/// The medium at the end of the fill, a line each: particles, mass, area, top level,
/// porosity, contacts, kinematics.
impl std::fmt::Display for FillReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.structure;
        writeln!(f, "particles   {}", self.particles)?;
        writeln!(f, "mass        {:.6e} kg (per m of thickness)", self.mass)?;
        writeln!(f, "area        {:.6e} m^2", self.area)?;
        writeln!(f, "top level   {:.6} m", s.top_level)?;
        writeln!(
            f,
            "porosity    {:.4} (global: (S - S1) / S, S = {:.6e} m^2, S1 = {:.6e} m^2)",
            s.porosity, s.occupied_area, s.particle_area
        )?;
        writeln!(
            f,
            "contacts    {} loaded points, mean coordination {:.3}",
            self.contacts, self.coordination
        )?;
        let k = &self.kinematics;
        writeln!(
            f,
            "kinematics  kinetic energy {:.3e} J, max speed {:.3e} m/s, mean speed {:.3e} m/s",
            k.kinetic_energy, k.max_speed, k.mean_speed
        )?;
        writeln!(f, "forces are per metre of out-of-plane thickness")
    }
}

/// The filling stage of the simulation's Ballast subsystem.
#[derive(Clone, Debug)]
pub struct Fill {
    ballast: Handle<Ballast>,
    rest: RestConfig,
    // time since which the medium has been at rest (s)
    rest_since: Option<f64>,
}

impl Fill {
    /// The fill of the first Ballast subsystem of `sim`, with its rest criterion.
    pub fn new(sim: &Simulation) -> Result<Fill, BallastError> {
        let ballast = sim.find::<Ballast>().ok_or(BallastError::NoMedium)?;
        Ok(Fill {
            ballast,
            rest: sim.get(ballast).params().rest.clone(),
            rest_since: None,
        })
    }

    /// This fill with another rest criterion.
    pub fn with_rest(mut self, rest: RestConfig) -> Fill {
        self.rest = rest;
        self
    }

    /// The medium it fills.
    pub fn ballast(&self) -> Handle<Ballast> {
        self.ballast
    }

    /// The report of the medium after a run of this stage: at rest when its rest criterion
    /// holds at the end, else at the end time (also when the run was stopped, or paused, by
    /// something else).
    pub fn report(&self, sim: &Simulation, outcome: &RunOutcome) -> FillReport {
        let stop = match (&outcome.ending, self.rest_since) {
            (Ending::Stopped(_), Some(s)) if sim.time() - s >= self.rest.hold_time => {
                FillStop::AtRest(sim.time())
            }
            _ => FillStop::EndTime,
        };
        report(sim, self.ballast, stop, outcome.stats)
    }
}

impl Stage for Fill {
    fn kind(&self) -> &'static str {
        "fill"
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        let mut h: Vec<String> = [
            "kinetic_energy_J",
            "max_speed_m_s",
            "mean_speed_m_s",
            "contacts",
            "coordination",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        h.extend(reaction_columns(sim));
        h
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        let (b, x) = sim.with_coords(self.ballast);
        let kin = metrics::kinematics(b, x.v);
        let (_, coord) = b.coordination();
        out.extend_from_slice(&[
            kin.kinetic_energy,
            kin.max_speed,
            kin.mean_speed,
            b.loaded_contacts() as f64,
            coord,
        ]);
        push_reactions(sim, b, out);
    }

    // the rest criterion
    fn after_step(&mut self, sim: &Simulation, _: &StepStats) -> Flow {
        let t = sim.time();
        let (b, x) = sim.with_coords(self.ballast);
        let kin = metrics::kinematics(b, x.v);
        let all_fed = b.info().iter().all(|p| p.fed);
        let at_rest = all_fed && kin.max_speed < self.rest.max_speed;
        self.rest_since = match (at_rest, self.rest_since) {
            (false, _) => None,
            (true, None) => Some(t),
            (true, Some(s)) => Some(s),
        };
        match self.rest_since {
            Some(s) if t - s >= self.rest.hold_time => ControlFlow::Break(Stop::Done(format!(
                "at rest since t = {s:.6} s (largest speed {:.3e} m/s)",
                kin.max_speed
            ))),
            _ => ControlFlow::Continue(()),
        }
    }

    fn results(&self, sim: &Simulation) -> serde_json::Value {
        let stop = match self.rest_since {
            Some(s) if sim.time() - s >= self.rest.hold_time => FillStop::AtRest(sim.time()),
            _ => FillStop::EndTime,
        };
        let r = report(sim, self.ballast, stop, RunStats::default());
        serde_json::json!({
            "particles": r.particles,
            "mass_kg": r.mass,
            "particle_area_m2": r.area,
            "top_level_m": r.structure.top_level,
            "porosity": r.structure.porosity,
            "contacts": r.contacts,
            "coordination": r.coordination,
            "kinetic_energy_J": r.kinematics.kinetic_energy,
            "max_speed_m_s": r.kinematics.max_speed,
            "at_rest": matches!(r.stop, FillStop::AtRest(_)),
        })
    }

    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(&self.rest_since).expect("an option of a number serializes")
    }

    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        self.rest_since = postcard::from_bytes(payload).map_err(|e| StageError::Record {
            kind: "fill".into(),
            message: e.to_string(),
        })?;
        Ok(())
    }
}

impl StepObserver for Fill {
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        Stage::after_step(self, sim, stats)
    }
}

/// The series' columns of the particles' resultant force on every main-system body with an
/// outline (walls, bottom, sleepers, tools): `<body>_Fu_N`, `<body>_Fw_N` (per thickness).
pub fn reaction_columns(sim: &Simulation) -> Vec<String> {
    let model = sim.model();
    let mut h = Vec::new();
    for cb in sim.main().contact_bodies() {
        let name = &model.bodies[cb.body.0].name;
        h.push(format!("{name}_Fu_N"));
        h.push(format!("{name}_Fw_N"));
    }
    h
}

/// Appends the values of [`reaction_columns`] (N).
pub fn push_reactions(sim: &Simulation, b: &Ballast, out: &mut Vec<f64>) {
    let n = sim.main().contact_bodies().len();
    for w in b.body_reactions(n) {
        out.push(w.force.x);
        out.push(w.force.y);
    }
}

/// Runs the filling stage until `end_time` (s) or rest, without files; `observer` sees every
/// step after the rest criterion.
pub fn fill(
    sim: &mut Simulation,
    end_time: f64,
    observer: &mut dyn StepObserver,
) -> Result<FillReport, CoreError> {
    let mut stage = Fill::new(sim).map_err(|e| CoreError::Subsystem {
        subsystem: "ballast".into(),
        message: e.to_string(),
    })?;
    let outcome = sim.run_until(
        end_time,
        &mut (&mut stage as &mut dyn StepObserver, observer),
    )?;
    Ok(stage.report(sim, &outcome))
}

/// The report of a medium in its current state.
pub fn report(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    stop: FillStop,
    run: RunStats,
) -> FillReport {
    let (b, c) = sim.with_coords(ballast);
    let p = b.params();
    // over the interior at rest: the box's, or the container's less its outlines' area
    let structure = match &p.box_ {
        Some(bx) => {
            let lo = bx.shift - 0.5 * bx.width;
            let hi = bx.shift + 0.5 * bx.width;
            metrics::structure(b, c.q, lo, hi)
        }
        None => {
            let i = p.interior();
            let solids = metrics::container_outlines(sim, ballast);
            metrics::structure_with_solids(b, c.q, (i.u_lo, i.u_hi), i.bottom, &solids)
        }
    };
    FillReport {
        stop,
        time: sim.time(),
        run,
        particles: b.len(),
        mass: b.masses().iter().sum(),
        area: b.shapes().iter().map(|s| s.area).sum(),
        kinematics: metrics::kinematics(b, c.v),
        structure,
        contacts: b.loaded_contacts(),
        coordination: b.coordination().1,
    }
}
