//! The stage of plain integration: a time series of chosen main-system dofs (value and rate)
//! and, when asked, the energies; it ends at its end time.

use crate::stage::Stage;
use mbs_core::{DofId, DofKind, Simulation};

/// Plain integration, recording `dofs` and, with `energy`, the kinetic and potential energy.
#[derive(Clone, Debug)]
pub struct PlainRun {
    /// The main-system dofs recorded (value and rate), in the model's dof order.
    pub dofs: Vec<DofId>,
    /// Also record the kinetic and potential energy (J).
    pub energy: bool,
}

impl Stage for PlainRun {
    fn kind(&self) -> &'static str {
        "run"
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        let model = sim.model();
        let mut h = Vec::new();
        for d in &self.dofs {
            let dof = &model.dofs[d.0];
            let (u, r) = match dof.kind {
                DofKind::Translation => ("m", "m_s"),
                DofKind::Rotation => ("rad", "rad_s"),
            };
            h.push(format!("{}_{u}", dof.name));
            h.push(format!("{}_rate_{r}", dof.name));
        }
        if self.energy {
            h.push("kinetic_J".into());
            h.push("potential_J".into());
        }
        h
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        for d in &self.dofs {
            out.push(sim.state().q[d.0]);
            out.push(sim.state().v[d.0]);
        }
        if self.energy {
            out.push(sim.kinetic_energy());
            out.push(sim.potential_energy());
        }
    }
}
