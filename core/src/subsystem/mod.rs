//! Subsystems: owners of contiguous ranges of the global coordinate vectors.
//!
//! The main system (the joint tree, [`crate::MainSystem`]) is the first subsystem and always
//! owns the first `nq` coordinates. Other subsystems (the Ballast DEM) own the ranges after it,
//! may create or remove bodies at run time (their topology version then changes), and see the
//! main system's bodies only through the read-only [`Contactable`] view, handing reactions back
//! as wrenches in [`BodyLoads`].
//!
//! Sign and scale conventions are written once here: forces are *added* (`f +=`), Jacobian
//! blocks are *added* as `c_m M + c_r R + c_k K` with `K = -df/dq` and `R = -df/dv`.

mod contact;
mod context;
mod sanity;
mod snapshot;

pub use contact::{BodyLoads, ContactBody, Contactable};
pub use context::{Coords, StepContext};
pub use sanity::{Sanity, Seen, Unphysical};
pub use snapshot::{PayloadWriter, SnapshotStream, SubsystemSnapshot};

use crate::assembly::{JacobianSink, KrmCoeffs};
use crate::error::CoreError;
use crate::math::Vec2;
use std::any::Any;

/// What one subsystem does in a step. See the crate docs for the order of the calls.
///
/// `Any` is a supertrait so that [`crate::Simulation::get`] hands a subsystem back as its
/// concrete type through a typed [`crate::Handle`]; no caller downcasts.
pub trait Subsystem: Any + Send {
    /// Name, used in messages.
    fn name(&self) -> &str;

    /// Number of degrees of freedom now.
    fn ndof(&self) -> usize;

    /// A number that changes whenever the dofs or their coupling pattern change.
    fn topology_version(&self) -> u64;

    /// Writes the subsystem's own coordinates (after a topology change or at the start).
    fn write_coordinates(&self, q: &mut [f64], v: &mut [f64]);

    /// A characteristic size of each dof for convergence tests: m for lengths; for angles, the
    /// length an angle is multiplied by (a particle's radius) or 1.
    fn dof_scales(&self, scales: &mut [f64]);

    /// Sizes of the diagonal blocks of the Newton matrix, in dof order (they sum to `ndof`).
    fn diagonal_blocks(&self, sizes: &mut Vec<usize>);

    /// A description of dof `i` for messages, e.g. `particle 12 (id 40) angle`.
    fn dof_name(&self, i: usize) -> String;

    /// Position-level preparation at the start of each evaluation (kinematics).
    fn prepare(&mut self, _ctx: &StepContext, _x: Coords<'_>) -> Result<(), CoreError> {
        Ok(())
    }

    /// Once per attempt at a step, at the configuration the method evaluates first (the
    /// predictor of the implicit methods, the current state of symplectic Euler, the drift of
    /// velocity Verlet, which also detects at the start of its first step): broad and narrow
    /// phase. The contact set is then frozen for the attempt; a halved step detects again.
    fn detect(
        &mut self,
        _ctx: &StepContext,
        _x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        Ok(())
    }

    /// `f +=` generalized forces on own dofs; reactions on main-system bodies go to `loads`.
    fn load_forces(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        f: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError>;

    /// Adds `c_m M + c_r R + c_k K` into `sink`; `offset` is the first global index of the
    /// subsystem's dofs. Called after [`Subsystem::load_forces`] at the same configuration.
    fn load_jacobian(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) -> Result<(), CoreError>;

    /// `out = M a` on own dofs.
    fn mass_times(&self, x: Coords<'_>, a: &[f64], out: &mut [f64]);

    /// `out = M^-1 f` on own dofs.
    fn apply_inverse_mass(
        &self,
        x: Coords<'_>,
        f: &[f64],
        out: &mut [f64],
    ) -> Result<(), CoreError>;

    /// `a = M^-1 f`, with `f` the forces that [`Subsystem::load_forces`] adds to a zero
    /// vector, for the explicit methods; the reactions go to `loads` as there. `f` is scratch
    /// of the own length, whose contents are unspecified after the call. A subsystem with a
    /// diagonal mass matrix overrides this to compute each body's sum and acceleration in one
    /// pass, which must give the bits of the default.
    fn accelerations(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        f: &mut [f64],
        a: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        f.fill(0.0);
        self.load_forces(ctx, x, env, f, loads)?;
        self.apply_inverse_mass(x, f, a)
    }

    /// Before [`crate::Simulation::observe`] evaluates the contacts and forces at the current
    /// state: a subsystem whose detection or forces change what it saves (a broad phase's
    /// boxes, a generator) keeps that part here, to put it back in
    /// [`Subsystem::end_observation`]. What the evaluation leaves in the workspace (the contact
    /// set and its forces) stays, to be read. The default keeps nothing.
    fn begin_observation(&mut self) {}

    /// After [`crate::Simulation::observe`]: puts back what [`Subsystem::begin_observation`]
    /// kept, so that the state, and so the trajectory, is as before. The default does nothing.
    fn end_observation(&mut self) {}

    /// After an accepted step ending at `x`: commit histories, create or remove bodies. When
    /// the topology changes, [`Subsystem::write_coordinates`] is asked for the new ones.
    fn end_step(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
    ) -> Result<(), CoreError>;

    /// The cheap physical checks of an accepted step that ends at `x`, before it is
    /// committed: contact depths at the last force evaluation, speeds and positions of the
    /// new state against what the model can produce (see [`Sanity`]). `env` is the main
    /// system at the last evaluation. The default checks nothing.
    fn check_physics(
        &mut self,
        _ctx: &StepContext,
        _x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Sanity {
        Sanity::default()
    }

    /// The frequency `omega` (rad/s) of the subsystem's stiffest element such that `2 / omega`
    /// is the stable step of the explicit `method` (its natural frequency scaled by
    /// `2 / x_crit`, with `x_crit` the method's critical `h omega` for the element's damping:
    /// [`Method::critical_x`](crate::Method::critical_x)), used to pick a stable explicit step.
    /// Implicit methods ask too, for the step the messages compare with.
    fn max_frequency(&self, _method: crate::Method) -> Option<f64> {
        None
    }

    /// The model input that sets [`Subsystem::max_frequency`] for `method` (its key, as an
    /// error names it when the step it gives is too small to run), if the subsystem can tell.
    fn stiffest_element(&self, _method: crate::Method) -> Option<String> {
        None
    }

    /// Kinetic energy of the subsystem (J, per unit thickness where that applies).
    fn kinetic_energy(&self, x: Coords<'_>) -> f64;

    /// The potential energy of the subsystem at `x` under the model's uniform gravity
    /// `gravity` (m/s^2): its bodies' weight and its elastic elements (J, per unit thickness
    /// where that applies), with the same zero as the main system's gravity (`-m g . x`). The
    /// default has none.
    fn potential_energy(&self, _x: Coords<'_>, _gravity: Vec2) -> f64 {
        0.0
    }

    /// The kinetic energy of the velocities `v` (own range, e.g. a mode shape) at the
    /// configuration of the last [`Subsystem::prepare`], split into the bodies' horizontal,
    /// vertical and rotational motion (J). The default knows no split and returns zeros, so
    /// that a mode's participations then sum to less than one.
    fn motion_energies(&self, _x: Coords<'_>, _v: &[f64]) -> [f64; 3] {
        [0.0; 3]
    }

    /// Saves everything needed to continue bit for bit (besides the global coordinates).
    fn save(&self) -> SubsystemSnapshot;

    /// Writes the snapshot of [`Subsystem::save`] into `out` without holding its payload
    /// whole: a large subsystem overrides this to serialize straight into the checkpoint file
    /// (or the state hash). The bytes must be those of `save`.
    fn stream_snapshot(&self, out: &mut SnapshotStream<'_>) -> std::io::Result<()> {
        let s = self.save();
        out.write(&s.kind, s.version, &|w| w.write_all(&s.payload))
    }

    /// Restores a snapshot made by [`Subsystem::save`] of the same model.
    fn restore(&mut self, snapshot: &SubsystemSnapshot) -> Result<(), CoreError>;
}
