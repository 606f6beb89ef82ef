//! Quantities derived from a state without changing it: energies, the reactions of the
//! main system's joints, the linearized system about the state and its modes.

mod linear;
pub mod modes;

pub use linear::{Linearization, asymmetry};

use crate::error::CoreError;
use crate::math::Wrench2;
use crate::simulation::Simulation;
use crate::subsystem::Subsystem;

impl Simulation {
    /// Kinetic energy of all subsystems at the current state (J).
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = self.main.kinetic_energy(self.coords(0));
        for (i, s) in self.subsystems.iter().enumerate() {
            e += s.kinetic_energy(self.coords(i + 1));
        }
        e
    }

    /// Potential energy at the current state (J): the main system's force elements and what
    /// each subsystem counts ([`Subsystem::potential_energy`]: a medium's particles under
    /// gravity and its contacts' springs).
    pub fn potential_energy(&self) -> f64 {
        let c = self.coords(0);
        let mut e = self.main.potential_energy(c.q, c.v);
        for (i, s) in self.subsystems.iter().enumerate() {
            e += s.potential_energy(self.coords(i + 1), self.model.gravity);
        }
        e
    }

    /// Evaluates every force at the current state and returns the reaction wrench of each
    /// main-system body's joint (`M_b a_b - W_b`); for a driven body it is the force the drive
    /// exerts. Does not change the state.
    pub fn reactions(&mut self) -> Result<Vec<Wrench2>, CoreError> {
        self.setup();
        let ctx = self.ctx(self.state.t, self.state.h);
        let (q, v) = (self.state.q.clone(), self.state.v.clone());
        let mut f = vec![0.0; q.len()];
        self.prepare_all(&ctx, &q, &v)?;
        self.forces(&ctx, &q, &v, &mut f)?;
        let nq = self.ws.layout[0];
        let mut qdd = vec![0.0; nq];
        self.main
            .apply_inverse_mass(self.coords(0), &f[..nq], &mut qdd)?;
        Ok(self.main.reactions(&qdd))
    }
}
