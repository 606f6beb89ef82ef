//! Switching drives and force elements between stages: the schedule edits of a running
//! simulation ([`crate::schedule`]).
//!
//! Like every edit they restart the integrator's history (the stored acceleration of velocity
//! Verlet includes the drives' accelerations and the elements' forces), and the main system's
//! kinematics are brought up to date at once, so that what is read after the switch is the
//! switched system.

use super::Simulation;
use crate::error::CoreError;
use crate::model::DriveId;
use crate::schedule::{DriveClock, ForceSwitch, Schedule};

impl Simulation {
    /// The clock of every drive and the switch of every force element.
    pub fn schedule(&self) -> &Schedule {
        self.main.schedule()
    }

    /// Replaces the schedule (one entry per drive and force element of the model).
    pub fn set_schedule(&mut self, schedule: Schedule) -> Result<(), CoreError> {
        self.main.set_schedule(schedule)?;
        self.state.history.clear();
        let nq = self.model.nq();
        let (q, v) = (&self.state.q[..nq], &self.state.v[..nq]);
        self.main.update_kinematics(q, v, self.state.t);
        Ok(())
    }

    /// Starts drive `d`'s clock now: its own time is zero at the current time.
    pub fn start_drive(&mut self, d: DriveId) -> Result<(), CoreError> {
        let t = self.state.t;
        self.set_drive_clock(d, DriveClock::Running { origin: t })
    }

    /// Freezes drive `d` at its current value (its rate and acceleration become zero).
    pub fn hold_drive(&mut self, d: DriveId) -> Result<(), CoreError> {
        let at = self.drive_clock(d)?.local_time(self.state.t);
        self.set_drive_clock(d, DriveClock::Held { at })
    }

    /// Sets drive `d`'s clock.
    pub fn set_drive_clock(&mut self, d: DriveId, clock: DriveClock) -> Result<(), CoreError> {
        self.drive_clock(d)?;
        let mut s = self.schedule().clone();
        s.drives[d.0] = clock;
        self.set_schedule(s)
    }

    /// Switches force element `i` (in [`crate::Model::forces`] order) on, its time counting
    /// from now, or off.
    pub fn switch_force(&mut self, i: usize, on: bool) -> Result<(), CoreError> {
        let n = self.model.forces.len();
        if i >= n {
            return Err(CoreError::Schedule(format!(
                "force element {i} does not exist (the model has {n})"
            )));
        }
        let mut s = self.schedule().clone();
        s.forces[i] = match on {
            true => ForceSwitch::On {
                origin: self.state.t,
            },
            false => ForceSwitch::Off,
        };
        self.set_schedule(s)
    }

    /// Sets the internal state of force element `i` between steps (the reference point of a
    /// displacement control when it is switched on); the integrator's history restarts.
    pub fn set_force_state(&mut self, i: usize, state: &[f64]) -> Result<(), CoreError> {
        self.main.set_force_state(i, state)?;
        self.state.history.clear();
        Ok(())
    }

    fn drive_clock(&self, d: DriveId) -> Result<DriveClock, CoreError> {
        self.schedule().drives.get(d.0).copied().ok_or_else(|| {
            CoreError::Schedule(format!(
                "drive {} does not exist (the model has {})",
                d.0,
                self.model.drives.len()
            ))
        })
    }
}
