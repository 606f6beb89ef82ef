//! The main system as the first subsystem: its forces, Jacobian blocks, mass matrix, history
//! commits and snapshot.

use super::MainSystem;
use crate::assembly::{JacobianSink, KrmCoeffs};
use crate::error::CoreError;
use crate::force::{ForceInput, Port};
use crate::kinematics;
use crate::math::{Vec2, Vec3, Wrench2};
use crate::model::DofKind;
use crate::schedule::Schedule;
use crate::subsystem::{
    BodyLoads, ContactBody, Contactable, Coords, StepContext, Subsystem, SubsystemSnapshot,
};

impl Contactable for MainSystem {
    fn contact_bodies(&self) -> &[ContactBody] {
        &self.contact
    }

    fn body_name(&self, body: crate::model::BodyId) -> Option<&str> {
        self.model.bodies.get(body.0).map(|b| b.name.as_str())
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
            let Some(t) = self.element_time(i, ctx.t) else {
                continue;
            };
            self.gather_ports(i, x.q, x.v);
            self.fbuf.clear();
            self.fbuf.resize(self.xbuf.len(), 0.0);
            let s0 = self.state_offset[i];
            let ns = slot.element.n_state();
            let inp = ForceInput {
                t,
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
            let Some(t) = self.element_time(i, ctx.t) else {
                continue;
            };
            self.gather_ports(i, x.q, x.v);
            let n = self.xbuf.len();
            self.kbuf.clear();
            self.kbuf.resize(n * n, 0.0);
            self.rbuf.clear();
            self.rbuf.resize(n * n, 0.0);
            let s0 = self.state_offset[i];
            let ns = slot.element.n_state();
            let inp = ForceInput {
                t,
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

    fn motion_energies(&self, _x: Coords<'_>, v: &[f64]) -> [f64; 3] {
        let mut e = [0.0; 3];
        for (b, k) in self.kin.iter().enumerate() {
            let body = &self.model.bodies[b];
            let twist = k
                .columns
                .iter()
                .fold(Vec3::zeros(), |t, &(d, col)| t + col * v[d]);
            e[0] += 0.5 * body.mass * twist.x * twist.x;
            e[1] += 0.5 * body.mass * twist.y * twist.y;
            e[2] += 0.5 * body.inertia * twist.z * twist.z;
        }
        e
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
            let Some(t) = self.element_time(i, ctx.t) else {
                continue;
            };
            self.gather_ports(i, x.q, x.v);
            let s0 = self.state_offset[i];
            let old = self.force_state[s0..s0 + ns].to_vec();
            let inp = ForceInput {
                t,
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

    // v2: the force-element states and the schedule; v1 (before schedules): the states alone,
    // with every clock running from zero
    fn save(&self) -> SubsystemSnapshot {
        SubsystemSnapshot {
            kind: "main".into(),
            version: 2,
            payload: postcard::to_stdvec(&(&self.force_state, &self.schedule))
                .expect("serializing f64s and a schedule"),
        }
    }

    fn restore(&mut self, snap: &SubsystemSnapshot) -> Result<(), CoreError> {
        let corrupt = |e: postcard::Error| CoreError::Restore(format!("main-system payload: {e}"));
        let (s, schedule): (Vec<f64>, Schedule) = match (snap.kind.as_str(), snap.version) {
            ("main", 1) => (
                postcard::from_bytes(&snap.payload).map_err(corrupt)?,
                Schedule::plain(&self.model),
            ),
            ("main", 2) => postcard::from_bytes(&snap.payload).map_err(corrupt)?,
            _ => {
                return Err(CoreError::Restore(format!(
                    "expected a main-system snapshot v1 or v2, found \"{}\" v{}",
                    snap.kind, snap.version
                )));
            }
        };
        if s.len() != self.force_state.len() {
            return Err(CoreError::Restore(format!(
                "the model's force elements have {} state values, the snapshot {}",
                self.force_state.len(),
                s.len()
            )));
        }
        self.force_state = s;
        self.set_schedule(schedule)
    }
}
