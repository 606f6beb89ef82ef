//! The plain run of a model with a medium, as `ballast run` runs it: the plain run's
//! columns, the energies always among them, followed by the series of a medium stage.
//!
//! Its series has, after `t_s` and `step`: the model's recorded dofs (value and rate), the
//! whole model's energies `kinetic_J` and `potential_J` (the main system's bodies and force
//! elements, the particles' motion and weight and the contacts' springs: see
//! [`mbs_core::Subsystem::potential_energy`]), then the medium's own columns of a
//! [`MediumStage`]: the particles' kinetic energy (`kinetic_energy_J`), their largest speed,
//! the loaded contacts, the coordination, the top level, shrinkage and porosity, the box's
//! motion and the reaction on every main-system body with an outline. It ends at its end time.

use super::medium::MediumStage;
use crate::ballast::Ballast;
use crate::error::BallastError;
use crate::metrics;
use mbs_core::{DofId, Flow, Handle, Simulation, StepStats};
use mbs_stages::{PlainRun, Stage, StageError};

/// The plain run of a simulation with a medium; see the module's text.
#[derive(Clone, Debug)]
pub struct MediumRun {
    plain: PlainRun,
    ballast: Handle<Ballast>,
    medium: MediumStage,
}

impl MediumRun {
    /// The run of the first medium of `sim`, recording the main-system `dofs`, its start
    /// values (top level, porosity) taken now.
    pub fn new(sim: &Simulation, dofs: Vec<DofId>) -> Result<MediumRun, BallastError> {
        let ballast = sim.find::<Ballast>().ok_or(BallastError::NoMedium)?;
        Ok(MediumRun {
            plain: PlainRun { dofs, energy: true },
            ballast,
            medium: MediumStage::new("run", sim, ballast, Vec::new()),
        })
    }
}

/// The stage of a plain run of `sim`: a [`MediumRun`] with `plain`'s dofs when the simulation
/// has a medium, else `plain` itself.
pub fn plain_run(sim: &Simulation, plain: PlainRun) -> Box<dyn Stage> {
    match MediumRun::new(sim, plain.dofs.clone()) {
        Ok(run) => Box::new(run),
        Err(_) => Box::new(plain),
    }
}

impl Stage for MediumRun {
    fn kind(&self) -> &'static str {
        "run"
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        let mut h = self.plain.columns(sim);
        h.extend(self.medium.columns(sim));
        h
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        self.plain.row(sim, out);
        self.medium.row(sim, out);
    }

    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        self.medium.after_step(sim, stats)
    }

    fn save(&self) -> Vec<u8> {
        self.medium.save()
    }

    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        self.medium.restore(payload)
    }

    /// The medium stage's results (top level, shrinkage and porosity at the start and the
    /// end) with the medium's state at the end: particles, loaded contacts, coordination,
    /// the particles' kinetic energy and largest speed.
    fn results(&self, sim: &Simulation) -> serde_json::Value {
        let mut r = self.medium.results(sim);
        let (b, x) = sim.with_coords(self.ballast);
        let kin = metrics::kinematics(b, x.v);
        if let serde_json::Value::Object(m) = &mut r {
            for (k, v) in [
                ("particles", serde_json::json!(b.len())),
                ("contacts", serde_json::json!(b.loaded_contacts())),
                ("coordination", serde_json::json!(b.coordination().1)),
                ("kinetic_energy_J", serde_json::json!(kin.kinetic_energy)),
                ("max_speed_m_s", serde_json::json!(kin.max_speed)),
            ] {
                m.insert(k.into(), v);
            }
        }
        r
    }

    fn areas(&self, sim: &Simulation) -> Vec<mbs_io::record::AreaRecord> {
        self.medium.areas(sim)
    }
}
