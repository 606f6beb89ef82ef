//! The main system: the joint tree of the model as the first [`Subsystem`].
//!
//! Equations of motion in joint coordinates (Lagrange):
//! `M(q) q'' = Q`, with `M = sum_b J_b^T M_b J_b` and
//! `Q = sum_b J_b^T (W_b - M_b c_b) + Q_dof`, where `J_b` is the Jacobian of body `b`'s
//! `(com, angle)`, `c_b` its bias acceleration, `W_b` the wrench on it (force elements and
//! reactions of other subsystems) and `Q_dof` the forces of elements attached to joint coordinates.
//!
//! The Newton matrix holds `c_m M + c_r G^T R G + c_k (G^T K G + K_geo)`, with `G` the port maps
//! and `K_geo = -d(J^T)/dq W` the geometric stiffness of the applied wrenches. The derivatives of
//! `M(q) q''` and of the velocity-product terms are left out (they are small at the step sizes
//! the contacts need, and Newton converges without them; the residual is exact).

use crate::error::CoreError;
use crate::force::{ForceInput, Port};
use crate::kinematics::{self, BodyKinematics};
use crate::math::{Vec2, Wrench2};
use crate::model::{BodyId, Model};
use crate::schedule::{ForceSwitch, Schedule};
use crate::subsystem::ContactBody;

mod subsystem;
use std::sync::Arc;

/// The joint tree of a [`Model`], with its force elements and their internal states.
pub struct MainSystem {
    model: Arc<Model>,
    kin: Vec<BodyKinematics>,
    contact: Vec<ContactBody>,
    mass: nalgebra::DMatrix<f64>,
    mass_lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
    /// committed internal states of the force elements, concatenated
    force_state: Vec<f64>,
    state_offset: Vec<usize>,
    /// total wrench on each body in the last evaluation (force elements + loads)
    applied: Vec<Wrench2>,
    /// wrench of the force elements alone in the last evaluation
    element_wrench: Vec<Wrench2>,
    xbuf: Vec<f64>,
    xdbuf: Vec<f64>,
    fbuf: Vec<f64>,
    kbuf: Vec<f64>,
    rbuf: Vec<f64>,
    dense: Vec<f64>,
    t: f64,
    /// the clock of each drive and the switch of each force element
    schedule: Schedule,
}

impl MainSystem {
    /// The main system of a model, at its initial configuration.
    pub fn new(model: Arc<Model>) -> Self {
        let mut state_offset = Vec::with_capacity(model.forces.len());
        let mut n = 0;
        for f in &model.forces {
            state_offset.push(n);
            n += f.element.n_state();
        }
        let mut force_state = vec![0.0; n];
        for (i, f) in model.forces.iter().enumerate() {
            let s = state_offset[i];
            f.element
                .init_state(&mut force_state[s..s + f.element.n_state()]);
        }
        let contact = model
            .bodies
            .iter()
            .enumerate()
            .filter_map(|(b, body)| {
                body.surface.as_ref().map(|s| ContactBody {
                    body: BodyId(b),
                    outline: s.outline.clone(),
                    tag: s.tag.clone(),
                    frame: Default::default(),
                    com: Vec2::zeros(),
                    vel: Vec2::zeros(),
                    omega: 0.0,
                    mass: body.mass,
                    prescribed: model.is_prescribed(BodyId(b)),
                    columns: Vec::new(),
                })
            })
            .collect();
        let nb = model.bodies.len();
        let nq = model.nq();
        let mut sys = Self {
            model,
            kin: Vec::new(),
            contact,
            mass: nalgebra::DMatrix::zeros(nq, nq),
            mass_lu: None,
            force_state,
            state_offset,
            applied: vec![Wrench2::ZERO; nb],
            element_wrench: vec![Wrench2::ZERO; nb],
            xbuf: Vec::new(),
            xdbuf: Vec::new(),
            fbuf: Vec::new(),
            kbuf: Vec::new(),
            rbuf: Vec::new(),
            dense: Vec::new(),
            t: 0.0,
            schedule: Schedule::default(),
        };
        sys.schedule = Schedule::plain(&sys.model);
        let (q, v) = sys.initial();
        sys.update_kinematics(&q, &v, 0.0);
        sys
    }

    /// Takes the force-element states of `old`, the main system of a model that this one's
    /// extends ([`Model::extends`]): its elements with a state come first here, in order.
    pub fn carry_force_states(&mut self, old: &MainSystem) -> Result<(), CoreError> {
        let n = old.force_state.len();
        if n > self.force_state.len() {
            return Err(CoreError::Restore(format!(
                "the extended model's force elements have {} state values, the old model's {n}",
                self.force_state.len()
            )));
        }
        self.force_state[..n].copy_from_slice(&old.force_state);
        self.schedule = old.schedule.extended(&old.model, &self.model);
        Ok(())
    }

    /// Replaces the internal state of force element `i` (its [`crate::ForceElement::n_state`]
    /// values).
    pub fn set_force_state(&mut self, i: usize, state: &[f64]) -> Result<(), CoreError> {
        let Some(slot) = self.model.forces.get(i) else {
            return Err(CoreError::Schedule(format!(
                "force element {i} does not exist (the model has {})",
                self.model.forces.len()
            )));
        };
        let n = slot.element.n_state();
        if state.len() != n {
            return Err(CoreError::Force {
                element: slot.name.clone(),
                message: format!("it has {n} state values, {} were given", state.len()),
            });
        }
        let s0 = self.state_offset[i];
        self.force_state[s0..s0 + n].copy_from_slice(state);
        Ok(())
    }

    /// The clock of every drive and the switch of every force element.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// Replaces the schedule (one entry per drive and per force element of the model).
    pub fn set_schedule(&mut self, schedule: Schedule) -> Result<(), CoreError> {
        if !schedule.fits(&self.model) {
            return Err(CoreError::Schedule(format!(
                "a schedule of {} drives and {} force elements does not fit the model's {} and {}",
                schedule.drives.len(),
                schedule.forces.len(),
                self.model.drives.len(),
                self.model.forces.len()
            )));
        }
        self.schedule = schedule;
        Ok(())
    }

    // the time force element `i` sees at model time `t`, or `None` when it is switched off
    pub(crate) fn element_time(&self, i: usize, t: f64) -> Option<f64> {
        match self.schedule.forces[i] {
            ForceSwitch::On { origin } => Some(t - origin),
            ForceSwitch::Off => None,
        }
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// Initial coordinates and rates from the model.
    pub fn initial(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.model.dofs.iter().map(|d| d.initial_value).collect(),
            self.model.dofs.iter().map(|d| d.initial_rate).collect(),
        )
    }

    /// Kinematics of every body at the last evaluation.
    pub fn kinematics(&self) -> &[BodyKinematics] {
        &self.kin
    }

    /// The mass matrix at the last evaluation (nq x nq).
    pub fn mass_matrix(&self) -> &nalgebra::DMatrix<f64> {
        &self.mass
    }

    /// Wrench of the force elements on each body at the last evaluation.
    pub fn element_wrenches(&self) -> &[Wrench2] {
        &self.element_wrench
    }

    /// Total applied wrench (force elements and other subsystems) on each body at the last
    /// evaluation.
    pub fn applied_wrenches(&self) -> &[Wrench2] {
        &self.applied
    }

    /// The committed internal state of force element `i`.
    pub fn force_state(&self, i: usize) -> &[f64] {
        let s0 = self.state_offset[i];
        &self.force_state[s0..s0 + self.model.forces[i].element.n_state()]
    }

    /// Committed internal states of the force elements, concatenated in model order.
    pub fn force_states(&self) -> &[f64] {
        &self.force_state
    }

    /// `(q, v, t) => (poses, twists, Jacobians, M)`.
    pub fn update_kinematics(&mut self, q: &[f64], v: &[f64], t: f64) {
        self.t = t;
        let drives = self.schedule.drive_values(&self.model, t);
        kinematics::compute_with_drives(&self.model, q, v, &drives, &mut self.kin);
        for c in &mut self.contact {
            let k = &self.kin[c.body.0];
            c.frame = k.frame;
            c.com = k.com;
            c.vel = k.vel;
            c.omega = k.omega;
            c.columns.clear();
            c.columns.extend_from_slice(&k.columns);
        }
        self.mass = kinematics::mass_matrix(&self.model, &self.kin);
        self.mass_lu = (self.model.nq() > 0).then(|| self.mass.clone().lu());
    }

    // fills xbuf / xdbuf with the port coordinates of force element `i`
    fn gather_ports(&mut self, i: usize, q: &[f64], v: &[f64]) {
        ports_into(
            &self.kin,
            &self.model.forces[i].ports,
            q,
            v,
            &mut self.xbuf,
            &mut self.xdbuf,
        );
    }

    fn force_error(&self, i: usize, e: crate::force::ForceError) -> CoreError {
        CoreError::Force {
            element: self.model.forces[i].name.clone(),
            message: e.message,
        }
    }

    /// Total potential energy of the force elements that define one (J), at the configuration
    /// of the last kinematics update (`q`, `v` are the main-system coordinates).
    pub fn potential_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let (mut x, mut xd) = (Vec::new(), Vec::new());
        let mut e = 0.0;
        for (i, slot) in self.model.forces.iter().enumerate() {
            let Some(t) = self.element_time(i, self.t) else {
                continue;
            };
            ports_into(&self.kin, &slot.ports, q, v, &mut x, &mut xd);
            let s0 = self.state_offset[i];
            let ns = slot.element.n_state();
            let inp = ForceInput {
                t,
                x: &x,
                xd: &xd,
                state: &self.force_state[s0..s0 + ns],
            };
            e += slot.element.potential_energy(&inp).unwrap_or(0.0);
        }
        e
    }

    /// Reaction wrenches that the joints exert on each body, `M_b a_b - W_b`, for joint
    /// accelerations `qdd` (nq): for a driven body, the force the drive must provide.
    pub fn reactions(&self, qdd: &[f64]) -> Vec<Wrench2> {
        self.kin
            .iter()
            .enumerate()
            .map(|(b, k)| {
                let body = &self.model.bodies[b];
                let mut a = k.bias;
                for &(d, c) in &k.columns {
                    a += c * qdd[d];
                }
                let w = self.applied[b];
                Wrench2 {
                    force: Vec2::new(body.mass * a.x, body.mass * a.y) - w.force,
                    moment: body.inertia * a.z - w.moment,
                }
            })
            .collect()
    }
}

// the coordinates of a force element's ports: body (com, angle), base zeros, dof (q)
fn ports_into(
    kin: &[BodyKinematics],
    ports: &[Port],
    q: &[f64],
    v: &[f64],
    x: &mut Vec<f64>,
    xd: &mut Vec<f64>,
) {
    x.clear();
    xd.clear();
    for p in ports {
        match *p {
            Port::Body(b) => {
                let k = &kin[b.0];
                x.extend_from_slice(&[k.com.x, k.com.y, k.frame.angle]);
                xd.extend_from_slice(&[k.vel.x, k.vel.y, k.omega]);
            }
            Port::Ground => {
                x.extend_from_slice(&[0.0; 3]);
                xd.extend_from_slice(&[0.0; 3]);
            }
            Port::Dof(d) => {
                x.push(q[d.0]);
                xd.push(v[d.0]);
            }
        }
    }
}
