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

use crate::assembly::{JacobianPolicy, JacobianSink, KrmCoeffs};
use crate::error::CoreError;
use crate::geometry::Polygon;
use crate::math::{Pose2, Vec2, Vec3, Wrench2};
use crate::model::{BodyId, SurfaceRole};
use serde::{Deserialize, Serialize};
use std::any::Any;

/// Numbers every stage of one evaluation reads (Box2D's step context): made once per step
/// and evaluation point, with a new [`StepContext::point`] whenever the coordinates change.
#[derive(Clone, Copy, Debug)]
pub struct StepContext {
    /// Time at which forces are evaluated (s).
    pub t: f64,
    /// Time at the start of the step (s).
    pub t_start: f64,
    /// Step size (s).
    pub h: f64,
    /// Gravity `(u, w)` (m/s^2).
    pub gravity: Vec2,
    /// Jacobian policy of the run.
    pub policy: JacobianPolicy,
    /// Names the coordinates of the evaluation: every call that gets the same non-zero
    /// `point` sees the same `q` and `v`, bit for bit, so that a subsystem may keep what it
    /// derived from them (the simulation draws a new one from [`StepContext::new_point`]
    /// whenever the coordinates may have changed). 0 promises nothing.
    pub point: u64,
}

impl StepContext {
    /// A point number that no other evaluation in this process has had (never 0).
    pub fn new_point() -> u64 {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    }
}

/// A subsystem's own slice of the global coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Coords<'a> {
    /// Positions (m, rad), own range.
    pub q: &'a [f64],
    /// Velocities (m/s, rad/s), own range.
    pub v: &'a [f64],
}

/// A main-system body as another subsystem sees it.
#[derive(Clone, Debug)]
pub struct ContactBody {
    /// The body.
    pub body: BodyId,
    /// Its outline in the body frame (m), counter-clockwise.
    pub outline: Polygon,
    /// Pair type of contacts with it.
    pub role: SurfaceRole,
    /// Pose of the body frame in the world.
    pub frame: Pose2,
    /// Centre of mass in the world (m).
    pub com: Vec2,
    /// Velocity of the centre of mass (m/s).
    pub vel: Vec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
    /// Mass (kg) when the body moves freely along some dof; `None` when its motion is
    /// prescribed (fixed or driven), so that it acts like a wall of infinite mass.
    pub mass: Option<f64>,
    /// `(global dof, column)` pairs of the Jacobian of `(com, angle)`.
    pub columns: Vec<(usize, Vec3)>,
}

/// The read-only view of main-system bodies with contact outlines.
pub trait Contactable {
    /// The bodies that have a contact outline, at the current configuration.
    fn contact_bodies(&self) -> &[ContactBody];
}

impl Contactable for () {
    fn contact_bodies(&self) -> &[ContactBody] {
        &[]
    }
}

/// Wrenches that subsystems apply to main-system bodies during one evaluation.
#[derive(Clone, Debug, Default)]
pub struct BodyLoads {
    /// One wrench per main-system body (about its centre of mass).
    pub wrenches: Vec<Wrench2>,
}

impl BodyLoads {
    /// Sets every wrench to zero, for `nbody` bodies.
    pub fn reset(&mut self, nbody: usize) {
        self.wrenches.clear();
        self.wrenches.resize(nbody, Wrench2::ZERO);
    }

    /// Adds a wrench on a body.
    #[inline]
    pub fn add(&mut self, body: BodyId, w: Wrench2) {
        self.wrenches[body.0] += w;
    }
}

/// A subsystem's saved state: kind, schema version and an opaque payload it alone reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubsystemSnapshot {
    /// Kind of subsystem, e.g. `"main"` or `"ballast"`.
    pub kind: String,
    /// Version of the payload's schema.
    pub version: u32,
    /// The payload.
    pub payload: Vec<u8>,
}

/// Where [`Subsystem::stream_snapshot`] writes: the serialized form of a
/// [`SubsystemSnapshot`] (postcard: kind, version, payload length, payload bytes), with the
/// payload produced by a writer function that is called twice, once to count its bytes and
/// once to write them.
pub struct SnapshotStream<'a> {
    w: &'a mut dyn std::io::Write,
}

/// A function that writes a snapshot payload into a writer (called more than once, it must
/// write the same bytes each time).
pub type PayloadWriter<'a> = dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()> + 'a;

impl<'a> SnapshotStream<'a> {
    /// A stream into `w`.
    pub fn new(w: &'a mut dyn std::io::Write) -> Self {
        Self { w }
    }

    /// Writes one snapshot of `kind` and `version` whose payload `payload` writes.
    pub fn write(
        &mut self,
        kind: &str,
        version: u32,
        payload: &PayloadWriter<'_>,
    ) -> std::io::Result<()> {
        let mut counted = ByteCount(0);
        payload(&mut counted)?;
        let header = (kind, version, counted.0 as u64);
        crate::state::write_postcard(&header, &mut *self.w)?;
        let mut checked = ByteCount(0);
        payload(&mut Tee(&mut *self.w, &mut checked))?;
        if checked.0 != counted.0 {
            return Err(std::io::Error::other(format!(
                "the {kind} snapshot wrote {} bytes after counting {}",
                checked.0, counted.0
            )));
        }
        Ok(())
    }
}

// counts the bytes written into it
struct ByteCount(usize);

impl std::io::Write for ByteCount {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0 += bytes.len();
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

// writes into a writer and counts
struct Tee<'a>(&'a mut dyn std::io::Write, &'a mut ByteCount);

impl std::io::Write for Tee<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let n = self.0.write(bytes)?;
        self.1.0 += n;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

/// What one subsystem does in a step. See the crate docs for the order of the calls.
pub trait Subsystem: Send {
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

    /// Once per step, at the predicted configuration: broad and narrow phase. The contact set
    /// is then frozen for the step.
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

    /// After an accepted step ending at `x`: commit histories, create or remove bodies. When
    /// the topology changes, [`Subsystem::write_coordinates`] is asked for the new ones.
    fn end_step(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
    ) -> Result<(), CoreError>;

    /// The largest natural frequency of the subsystem's stiffest element (rad/s), used to pick
    /// a stable explicit step.
    fn max_frequency(&self) -> Option<f64> {
        None
    }

    /// Kinetic energy of the subsystem (J, per unit thickness where that applies).
    fn kinetic_energy(&self, x: Coords<'_>) -> f64;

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

    /// For stages and observers that know the concrete type.
    fn as_any(&self) -> &dyn Any;

    /// For stages that know the concrete type.
    fn as_any_mut(&mut self) -> &mut dyn Any;
}
