//! The edit API: changes to a running simulation between steps that keep save → restore →
//! continue bit-identical. A subsystem is edited with its own coordinates in hand, and may
//! grow them in place (new particles); the main system grows by an extended model (new
//! sleepers, tools).
//!
//! Every edit restarts the integrator's history (the multistep past and velocity Verlet's
//! stored acceleration), as a change of topology always did: the step after an edit is a
//! first step. A checkpoint written after an edit holds the edited state; one written before
//! it, restored and edited the same way at the same time, continues to the same bits.

use super::{Handle, Simulation};
use crate::error::CoreError;
use crate::main_system::MainSystem;
use crate::model::Model;
use crate::subsystem::{Coords, Subsystem};
use std::any::Any;
use std::sync::Arc;

/// One subsystem's coordinates during an edit: read, changed in place, or grown at their end.
pub struct EditCoords<'a> {
    q: &'a mut Vec<f64>,
    v: &'a mut Vec<f64>,
    start: usize,
    len: usize,
}

impl EditCoords<'_> {
    /// Positions of the subsystem (m, rad), own range.
    pub fn q(&self) -> &[f64] {
        &self.q[self.start..self.start + self.len]
    }

    /// Velocities of the subsystem (m/s, rad/s), own range.
    pub fn v(&self) -> &[f64] {
        &self.v[self.start..self.start + self.len]
    }

    /// Both, as the subsystem's calls see them.
    pub fn coords(&self) -> Coords<'_> {
        Coords {
            q: self.q(),
            v: self.v(),
        }
    }

    /// Positions and velocities, mutably.
    pub fn q_v_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        let r = self.start..self.start + self.len;
        (&mut self.q[r.clone()], &mut self.v[r])
    }

    /// Appends dofs after the subsystem's last one (`q` and `v` of equal length). The global
    /// vectors grow in place: the coordinates of everything else keep their values.
    pub fn append(&mut self, q: &[f64], v: &[f64]) {
        assert_eq!(
            q.len(),
            v.len(),
            "appended positions and velocities differ in length"
        );
        let at = self.start + self.len;
        self.q.splice(at..at, q.iter().copied());
        self.v.splice(at..at, v.iter().copied());
        self.len += q.len();
    }
}

impl Simulation {
    /// Edits a subsystem between steps: `f` gets the subsystem and its coordinates, may change
    /// both, and may append dofs (the subsystem's [`Subsystem::ndof`] must then count them).
    /// The integrator's history restarts.
    pub fn edit<T: Subsystem, R>(
        &mut self,
        h: Handle<T>,
        f: impl FnOnce(&mut T, &mut EditCoords<'_>) -> R,
    ) -> Result<R, CoreError> {
        self.setup();
        let i = h.index();
        self.try_get(h)?;
        let mut coords = EditCoords {
            q: &mut self.state.q,
            v: &mut self.state.v,
            start: self.ws.offsets[i],
            len: self.ws.layout[i],
        };
        let sub = (self.subsystems[i - 1].as_mut() as &mut dyn Any)
            .downcast_mut::<T>()
            .expect("checked by try_get");
        let out = f(sub, &mut coords);
        let len = coords.len;
        if sub.ndof() != len {
            return Err(CoreError::Subsystem {
                subsystem: sub.name().to_string(),
                message: format!(
                    "an edit left {len} coordinates for {} degrees of freedom",
                    sub.ndof()
                ),
            });
        }
        self.state.layout[i] = len;
        self.ws.versions = self.current_versions();
        self.state.history.clear();
        self.configure();
        Ok(out)
    }

    /// Replaces the model by an extension of it ([`Model::extend`]): the same bodies, joints,
    /// dofs, drives and force elements first, then new ones. The main system's coordinates
    /// grow in place by the new dofs at their initial values; force-element states carry
    /// over; the other subsystems see the new bodies from the next step on.
    pub fn extend_model(&mut self, model: Arc<Model>) -> Result<(), CoreError> {
        self.setup();
        let old = &self.model;
        model.extends(old).map_err(CoreError::Restore)?;
        let mut main = MainSystem::new(model.clone());
        main.carry_force_states(&self.main)?;
        let (q0, v0) = main.initial();
        let old_nq = old.nq();
        self.state
            .q
            .splice(old_nq..old_nq, q0[old_nq..].iter().copied());
        self.state
            .v
            .splice(old_nq..old_nq, v0[old_nq..].iter().copied());
        self.state.layout[0] = model.nq();
        self.main = main;
        self.model = model;
        self.ws.versions = self.current_versions();
        self.state.history.clear();
        self.configure();
        let nq = self.model.nq();
        let (q, v) = (&self.state.q[..nq], &self.state.v[..nq]);
        self.main.update_kinematics(q, v, self.state.t);
        Ok(())
    }
}

impl Simulation {
    /// Edits the main system's coordinates between steps (placing an inserted sleeper on the
    /// surface): `f` gets the positions and velocities of the main-system dofs (nq each).
    /// The integrator's history restarts and the kinematics follow the edit at once.
    pub fn edit_main<R>(&mut self, f: impl FnOnce(&mut [f64], &mut [f64]) -> R) -> R {
        self.setup();
        let nq = self.model.nq();
        let (q, v) = (&mut self.state.q, &mut self.state.v);
        let out = f(&mut q[..nq], &mut v[..nq]);
        self.state.history.clear();
        let (q, v) = (&self.state.q[..nq], &self.state.v[..nq]);
        self.main.update_kinematics(q, v, self.state.t);
        out
    }
}
