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

use crate::assembly::{JacobianSink, KrmCoeffs};
use crate::error::CoreError;
use crate::force::{ForceInput, Port};
use crate::kinematics::{self, BodyKinematics};
use crate::math::{Vec2, Vec3, Wrench2};
use crate::model::{BodyId, DofKind, Model};
use crate::subsystem::{
    BodyLoads, ContactBody, Contactable, Coords, StepContext, Subsystem, SubsystemSnapshot,
};
use std::any::Any;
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
                    role: s.role,
                    frame: Default::default(),
                    com: Vec2::zeros(),
                    vel: Vec2::zeros(),
                    omega: 0.0,
                    mass: (!model.is_prescribed(BodyId(b))).then_some(body.mass),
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
        };
        let (q, v) = sys.initial();
        sys.update_kinematics(&q, &v, 0.0);
        sys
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

    /// Committed internal states of the force elements, concatenated in model order.
    pub fn force_states(&self) -> &[f64] {
        &self.force_state
    }

    /// `(q, v, t) => (poses, twists, Jacobians, M)`.
    pub fn update_kinematics(&mut self, q: &[f64], v: &[f64], t: f64) {
        self.t = t;
        kinematics::compute(&self.model, q, v, t, &mut self.kin);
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
            ports_into(&self.kin, &slot.ports, q, v, &mut x, &mut xd);
            let s0 = self.state_offset[i];
            let ns = slot.element.n_state();
            let inp = ForceInput {
                t: self.t,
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

impl Contactable for MainSystem {
    fn contact_bodies(&self) -> &[ContactBody] {
        &self.contact
    }
}

impl Subsystem for MainSystem {
    fn name(&self) -> &str {
        "main"
    }

    fn ndof(&self) -> usize {
        self.model.nq()
    }

    fn topology_version(&self) -> u64 {
        0
    }

    fn write_coordinates(&self, q: &mut [f64], v: &mut [f64]) {
        let (q0, v0) = self.initial();
        q.copy_from_slice(&q0);
        v.copy_from_slice(&v0);
    }

    fn dof_scales(&self, scales: &mut [f64]) {
        // lengths against the model's size, angles as they are
        let size = self
            .model
            .bodies
            .iter()
            .filter_map(|b| b.surface.as_ref().map(|s| s.outline.bounding_radius()))
            .fold(0.0, f64::max);
        let len = if size > 0.0 { size } else { 1.0 };
        for (s, d) in scales.iter_mut().zip(&self.model.dofs) {
            *s = match d.kind {
                DofKind::Translation => len,
                DofKind::Rotation => 1.0,
            };
        }
    }

    fn diagonal_blocks(&self, sizes: &mut Vec<usize>) {
        if self.model.nq() > 0 {
            sizes.push(self.model.nq());
        }
    }

    fn dof_name(&self, i: usize) -> String {
        format!("dof \"{}\"", self.model.dofs[i].name)
    }

    fn prepare(&mut self, ctx: &StepContext, x: Coords<'_>) -> Result<(), CoreError> {
        self.update_kinematics(x.q, x.v, ctx.t);
        Ok(())
    }

    fn load_forces(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
        f: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        let nb = self.model.bodies.len();
        self.applied.clear();
        if loads.wrenches.len() == nb {
            self.applied.extend_from_slice(&loads.wrenches);
        } else {
            self.applied.resize(nb, Wrench2::ZERO);
        }
        self.element_wrench.clear();
        self.element_wrench.resize(nb, Wrench2::ZERO);
        let model = self.model.clone();
        for (i, slot) in model.forces.iter().enumerate() {
            self.gather_ports(i, x.q, x.v);
            self.fbuf.clear();
            self.fbuf.resize(self.xbuf.len(), 0.0);
            let s0 = self.state_offset[i];
            let ns = slot.element.n_state();
            let inp = ForceInput {
                t: ctx.t,
                x: &self.xbuf,
                xd: &self.xdbuf,
                state: &self.force_state[s0..s0 + ns],
            };
            slot.element
                .eval(&inp, &mut self.fbuf)
                .map_err(|e| self.force_error(i, e))?;
            let mut at = 0;
            for p in &slot.ports {
                match *p {
                    Port::Body(b) => {
                        let w = Wrench2 {
                            force: Vec2::new(self.fbuf[at], self.fbuf[at + 1]),
                            moment: self.fbuf[at + 2],
                        };
                        self.applied[b.0] += w;
                        self.element_wrench[b.0] += w;
                        at += 3;
                    }
                    Port::Ground => at += 3,
                    Port::Dof(d) => {
                        f[d.0] += self.fbuf[at];
                        at += 1;
                    }
                }
            }
        }
        // Q += J^T (W - M c)
        for (b, k) in self.kin.iter().enumerate() {
            let body = &model.bodies[b];
            let w = self.applied[b];
            let net = Vec3::new(
                w.force.x - body.mass * k.bias.x,
                w.force.y - body.mass * k.bias.y,
                w.moment - body.inertia * k.bias.z,
            );
            for &(d, c) in &k.columns {
                f[d] += c.dot(&net);
            }
        }
        Ok(())
    }

    fn load_jacobian(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) -> Result<(), CoreError> {
        let nq = self.model.nq();
        if nq == 0 {
            return Ok(());
        }
        // the main block is small and dense: accumulate it here, then hand it over
        self.dense.clear();
        self.dense.resize(nq * nq, 0.0);
        for i in 0..nq {
            for j in 0..nq {
                self.dense[i * nq + j] = c.cm * self.mass[(i, j)];
            }
        }
        let model = self.model.clone();
        for (i, slot) in model.forces.iter().enumerate() {
            self.gather_ports(i, x.q, x.v);
            let n = self.xbuf.len();
            self.kbuf.clear();
            self.kbuf.resize(n * n, 0.0);
            self.rbuf.clear();
            self.rbuf.resize(n * n, 0.0);
            let s0 = self.state_offset[i];
            let ns = slot.element.n_state();
            let inp = ForceInput {
                t: ctx.t,
                x: &self.xbuf,
                xd: &self.xdbuf,
                state: &self.force_state[s0..s0 + ns],
            };
            slot.element
                .jacobian(&inp, &mut self.kbuf, &mut self.rbuf)
                .map_err(|e| self.force_error(i, e))?;
            // port maps: for each port coordinate, its (dof, weight) list
            let mut maps: Vec<Vec<(usize, f64)>> = Vec::with_capacity(n);
            for p in &slot.ports {
                match *p {
                    Port::Body(b) => {
                        for comp in 0..3 {
                            maps.push(
                                self.kin[b.0]
                                    .columns
                                    .iter()
                                    .map(|&(d, col)| (d, col[comp]))
                                    .collect(),
                            );
                        }
                    }
                    Port::Ground => maps.extend([Vec::new(), Vec::new(), Vec::new()]),
                    Port::Dof(d) => maps.push(vec![(d.0, 1.0)]),
                }
            }
            for a in 0..n {
                for b in 0..n {
                    let kr = c.ck * self.kbuf[a * n + b] + c.cr * self.rbuf[a * n + b];
                    if kr == 0.0 {
                        continue;
                    }
                    for &(di, wi) in &maps[a] {
                        for &(dj, wj) in &maps[b] {
                            self.dense[di * nq + dj] += wi * kr * wj;
                        }
                    }
                }
            }
        }
        // geometric stiffness of all wrenches applied at the centres of mass
        for (b, k) in self.kin.iter().enumerate() {
            let w = self.applied[b];
            if w.force != Vec2::zeros() {
                kinematics::add_geometric_stiffness(k, w.force, nq, c.ck, &mut self.dense);
            }
        }
        for i in 0..nq {
            for j in 0..nq {
                let v = self.dense[i * nq + j];
                if v != 0.0 || i == j {
                    sink.add(offset + i, offset + j, v);
                }
            }
        }
        Ok(())
    }

    fn mass_times(&self, _x: Coords<'_>, a: &[f64], out: &mut [f64]) {
        let nq = self.model.nq();
        for i in 0..nq {
            let mut s = 0.0;
            for j in 0..nq {
                s += self.mass[(i, j)] * a[j];
            }
            out[i] = s;
        }
    }

    fn apply_inverse_mass(
        &self,
        _x: Coords<'_>,
        f: &[f64],
        out: &mut [f64],
    ) -> Result<(), CoreError> {
        if self.model.nq() == 0 {
            return Ok(());
        }
        let lu = self
            .mass_lu
            .as_ref()
            .ok_or(CoreError::SingularMass { t: self.t })?;
        let mut r = nalgebra::DVector::from_column_slice(f);
        if !lu.solve_mut(&mut r) {
            return Err(CoreError::SingularMass { t: self.t });
        }
        out.copy_from_slice(r.as_slice());
        Ok(())
    }

    fn end_step(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        let model = self.model.clone();
        for (i, slot) in model.forces.iter().enumerate() {
            let ns = slot.element.n_state();
            if ns == 0 {
                continue;
            }
            self.gather_ports(i, x.q, x.v);
            let s0 = self.state_offset[i];
            let old = self.force_state[s0..s0 + ns].to_vec();
            let inp = ForceInput {
                t: ctx.t,
                x: &self.xbuf,
                xd: &self.xdbuf,
                state: &old,
            };
            let mut new = vec![0.0; ns];
            slot.element
                .commit(&inp, ctx.h, &mut new)
                .map_err(|e| self.force_error(i, e))?;
            self.force_state[s0..s0 + ns].copy_from_slice(&new);
        }
        Ok(())
    }

    fn kinetic_energy(&self, _x: Coords<'_>) -> f64 {
        // from the bodies' absolute motion, so that driven motion counts too
        self.kin
            .iter()
            .zip(&self.model.bodies)
            .map(|(k, b)| 0.5 * (b.mass * k.vel.norm_squared() + b.inertia * k.omega * k.omega))
            .sum()
    }

    fn save(&self) -> SubsystemSnapshot {
        SubsystemSnapshot {
            kind: "main".into(),
            version: 1,
            payload: postcard::to_stdvec(&self.force_state).expect("serializing f64s"),
        }
    }

    fn restore(&mut self, snap: &SubsystemSnapshot) -> Result<(), CoreError> {
        if snap.kind != "main" || snap.version != 1 {
            return Err(CoreError::Restore(format!(
                "expected a main-system snapshot v1, found \"{}\" v{}",
                snap.kind, snap.version
            )));
        }
        let s: Vec<f64> = postcard::from_bytes(&snap.payload)
            .map_err(|e| CoreError::Restore(format!("main-system payload: {e}")))?;
        if s.len() != self.force_state.len() {
            return Err(CoreError::Restore(format!(
                "the model's force elements have {} state values, the snapshot {}",
                self.force_state.len(),
                s.len()
            )));
        }
        self.force_state = s;
        Ok(())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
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
