//! The Ballast as a subsystem of the simulation: each method hands its phase of the step to
//! the module that does it.

use super::Ballast;
use super::loads::Sums;
use mbs_core::{
    BodyLoads, Contactable, Coords, CoreError, JacobianSink, KrmCoeffs, Method, Sanity,
    SnapshotStream, StepContext, Subsystem, SubsystemSnapshot, Vec2,
};

impl Subsystem for Ballast {
    fn name(&self) -> &str {
        "ballast"
    }

    fn ndof(&self) -> usize {
        3 * self.len()
    }

    fn topology_version(&self) -> u64 {
        self.state.version
    }

    fn write_coordinates(&self, q: &mut [f64], v: &mut [f64]) {
        // a topology change always leaves the new coordinates pending
        debug_assert!(
            self.pending.is_some() || q.is_empty(),
            "the ballast topology changed without new coordinates"
        );
        if let Some(p) = &self.pending {
            q.copy_from_slice(&p.q);
            v.copy_from_slice(&p.v);
        }
    }

    fn dof_scales(&self, scales: &mut [f64]) {
        for (i, s) in self.shapes().iter().enumerate() {
            scales[3 * i] = s.radius;
            scales[3 * i + 1] = s.radius;
            scales[3 * i + 2] = 1.0;
        }
    }

    fn diagonal_blocks(&self, sizes: &mut Vec<usize>) {
        sizes.extend(std::iter::repeat_n(3, self.len()));
    }

    fn dof_name(&self, i: usize) -> String {
        let p = i / 3;
        let what = ["u", "w", "angle"][i % 3];
        match self.info().get(p) {
            Some(info) => format!("particle {p} (id {}) {what}", info.id),
            None => format!("particle {p} {what}"),
        }
    }

    fn prepare(&mut self, _ctx: &StepContext, _x: Coords<'_>) -> Result<(), CoreError> {
        // the coordinates are in the simulation's vectors now
        self.pending = None;
        self.refresh_max_frequency();
        Ok(())
    }

    fn detect(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        self.detect_contacts(ctx, x, env)
    }

    fn load_forces(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        f: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        self.sum_loads(ctx, x, env, f, loads, Sums::AddedToForces);
        Ok(())
    }

    fn accelerations(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        _f: &mut [f64],
        a: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        // each particle's sum is scaled where it is made: the force vector is neither cleared
        // nor written nor read again
        self.sum_loads(ctx, x, env, a, loads, Sums::Accelerations);
        Ok(())
    }

    fn load_jacobian(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) -> Result<(), CoreError> {
        self.add_jacobian(ctx, x, env, c, offset, sink);
        Ok(())
    }

    fn mass_times(&self, _x: Coords<'_>, a: &[f64], out: &mut [f64]) {
        self.particles.mass_times(a, out);
    }

    fn apply_inverse_mass(
        &self,
        _x: Coords<'_>,
        f: &[f64],
        out: &mut [f64],
    ) -> Result<(), CoreError> {
        self.particles.apply_inverse_mass(f, out, self.parallel);
        Ok(())
    }

    fn end_step(
        &mut self,
        _ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        self.commit_histories();
        if let Some(drop) = self.model.params.drop_level() {
            self.particles.feed_below(x.q, x.v, drop);
        }
        Ok(())
    }

    fn check_physics(&mut self, ctx: &StepContext, x: Coords<'_>, env: &dyn Contactable) -> Sanity {
        self.physics_findings(ctx, x, env)
    }

    fn max_frequency(&self, method: Method) -> Option<f64> {
        self.current_max_frequency(method).map(|(w, _)| w)
    }

    fn begin_observation(&mut self) {
        Ballast::begin_observation(self);
    }

    fn end_observation(&mut self) {
        Ballast::end_observation(self);
    }

    fn stiffest_element(&self, method: Method) -> Option<String> {
        self.current_max_frequency(method)
            .map(|(_, source)| format!("ballast.{source}"))
    }

    fn kinetic_energy(&self, x: Coords<'_>) -> f64 {
        self.particles.kinetic_energy(x.v)
    }

    fn potential_energy(&self, x: Coords<'_>, gravity: Vec2) -> f64 {
        self.gravity_potential(x.q, gravity) + self.contact_elastic_energy()
    }

    fn motion_energies(&self, _x: Coords<'_>, v: &[f64]) -> [f64; 3] {
        let p = &self.particles;
        let mut e = [0.0; 3];
        for i in 0..self.len() {
            e[0] += 0.5 * p.mass[i] * v[3 * i] * v[3 * i];
            e[1] += 0.5 * p.mass[i] * v[3 * i + 1] * v[3 * i + 1];
            e[2] += 0.5 * p.inertia[i] * v[3 * i + 2] * v[3 * i + 2];
        }
        e
    }

    fn save(&self) -> SubsystemSnapshot {
        self.to_snapshot()
    }

    fn stream_snapshot(&self, out: &mut SnapshotStream<'_>) -> std::io::Result<()> {
        self.stream_to(out)
    }

    fn restore(&mut self, snapshot: &SubsystemSnapshot) -> Result<(), CoreError> {
        self.restore_from(snapshot)
    }
}
