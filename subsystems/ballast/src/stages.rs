//! Stages as library functions that the command and the tests call alike.
//!
//! The filling stage integrates until the model's end time or until the medium is at rest:
//! **every particle fed (below the drop height) and the largest particle speed below
//! `rest.max_speed` for `rest.hold_time` without interruption**, checked after every step.

use crate::ballast::Ballast;
use crate::metrics::{self, Kinematics, Structure};
use mbs_core::{CoreError, RunStats, Simulation, StepObserver, StepStats};
use serde::{Deserialize, Serialize};

/// Index (among the simulation's extra subsystems) of the first Ballast subsystem.
pub fn ballast_index(sim: &Simulation) -> Option<usize> {
    sim.subsystems()
        .iter()
        .position(|s| s.as_any().downcast_ref::<Ballast>().is_some())
}

/// The Ballast subsystem of a simulation, with its global-subsystem index (1-based: 0 is the
/// main system).
pub fn ballast(sim: &Simulation) -> Option<(&Ballast, usize)> {
    let i = ballast_index(sim)?;
    sim.subsystems()[i]
        .as_any()
        .downcast_ref::<Ballast>()
        .map(|b| (b, i + 1))
}

/// Mutable access to the Ballast subsystem and a copy of its coordinates.
pub fn ballast_mut(sim: &mut Simulation) -> Option<(&mut Ballast, Vec<f64>, Vec<f64>)> {
    let i = ballast_index(sim)?;
    let c = sim.coords(i + 1);
    let (q, v) = (c.q.to_vec(), c.v.to_vec());
    let b = sim.subsystems_mut()[i]
        .as_any_mut()
        .downcast_mut::<Ballast>()?;
    Some((b, q, v))
}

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
    /// Top level and global porosity at the end.
    pub structure: Structure,
    /// Loaded contact points at the end.
    pub contacts: usize,
    /// Mean coordination number at the end.
    pub coordination: f64,
}

/// Runs the filling stage until `end_time` (s) or rest; `observer` sees every step.
pub fn fill(
    sim: &mut Simulation,
    end_time: f64,
    observer: &mut dyn StepObserver,
) -> Result<FillReport, CoreError> {
    let (b, _) = ballast(sim)
        .ok_or_else(|| CoreError::Options("the model has no ballast subsystem".into()))?;
    let rest = b.params().rest.clone();
    let mut run = RunStats::default();
    let mut stop = FillStop::EndTime;
    let eps = 1e-12 * end_time.abs().max(1.0);
    while sim.time() < end_time - eps {
        let remaining = end_time - sim.time();
        let h = sim.state().h.min(sim.nominal_step());
        let stats: StepStats = if remaining < h * (1.0 - 1e-9) {
            sim.step_limited(remaining)?
        } else {
            sim.step()?
        };
        run.add(&stats);
        observer
            .after_step(sim, &stats)
            .map_err(CoreError::Observer)?;
        // the rest criterion
        let t = sim.time();
        let (b, k) = ballast(sim).expect("checked above");
        let kin = metrics::kinematics(b, sim.coords(k).v);
        let all_fed = b.info().iter().all(|p| p.fed);
        let at_rest = all_fed && kin.max_speed < rest.max_speed;
        let since = match (at_rest, b.rest_since) {
            (false, _) => None,
            (true, None) => Some(t),
            (true, Some(s)) => Some(s),
        };
        let (bm, _, _) = ballast_mut(sim).expect("checked above");
        bm.rest_since = since;
        if let Some(s) = since
            && t - s >= rest.hold_time
        {
            stop = FillStop::AtRest(t);
            break;
        }
    }
    Ok(report(sim, stop, run))
}

/// The report of a medium in its current state.
pub fn report(sim: &Simulation, stop: FillStop, run: RunStats) -> FillReport {
    let (b, k) = ballast(sim).expect("a ballast subsystem");
    let c = sim.coords(k);
    let p = b.params();
    let lo = p.box_.shift - 0.5 * p.box_.width;
    let hi = p.box_.shift + 0.5 * p.box_.width;
    FillReport {
        stop,
        time: sim.time(),
        run,
        particles: b.len(),
        mass: b.masses().iter().sum(),
        area: b.shapes().iter().map(|s| s.area).sum(),
        kinematics: metrics::kinematics(b, c.v),
        structure: metrics::structure(b, c.q, lo, hi),
        contacts: b.loaded_contacts(),
        coordination: b.coordination().1,
    }
}
