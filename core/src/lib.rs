//! `mbs-core`: the planar multibody core.
//!
//! A [`Model`] (bodies, generalized joints made of elementary transformations, drives, force
//! elements) is compiled once and never changes; the [`SimOptions`] of a run (method, step,
//! tolerances) are kept apart from it. A [`State`] holds everything that changes: time, the
//! global coordinates, the integrator history and each subsystem's snapshot; saving and
//! restoring it continues a run bit for bit. The [`Simulation`] owns all three, plus a
//! workspace of caches that is never saved.
//!
//! The main system (the joint tree) is the first [`Subsystem`]; other subsystems, such as the
//! Ballast DEM, own the coordinates after it, are reached by typed [`Handle`]s, and see
//! main-system bodies through [`Contactable`]. The order of one step is declared once, in
//! [`pipeline`]; [`Simulation::run_until`] is the one run loop, and [`StepObserver`]s steer it.
//!
//! Units are SI throughout. The plane's horizontal and vertical axes are `u` and `w`.

pub mod analysis;
pub mod assembly;
pub mod drive;
pub mod error;
pub mod force;
pub mod geometry;
pub mod integrator;
pub mod kinematics;
pub mod main_system;
pub mod math;
pub mod model;
pub mod observer;
pub mod options;
mod parallel;
pub mod pipeline;
pub mod rng;
pub mod schedule;
pub mod simulation;
pub mod state;
pub mod subsystem;
mod workspace;

pub use assembly::{DofMap, JacobianPolicy, JacobianSink, KrmCoeffs};
pub use drive::Drive;
pub use error::{CoreError, UnphysicalStep};
pub use force::{ForceElement, ForceError, ForceInput, ForceSlot, Port, PortKind};
pub use geometry::Polygon;
pub use integrator::{Method, RunStats, StepStats};
pub use main_system::MainSystem;
pub use math::{Mat3, Pose2, Twist2, Vec2, Vec3, Wrench2};
pub use model::{
    Body, BodyId, ContactSurface, Dof, DofId, DofKind, DriveId, Elementary, ElementaryAxis, Joint,
    Model, ModelBuildError, ModelParts, Motion, NamedDrive, Plane, SurfaceTag,
};
pub use observer::{Flow, ObserverError, StepObserver, Stop};
pub use options::{AdaptiveOptions, JacobianUpdate, NewtonOptions, OptionsError, SimOptions};
pub use rng::Rng;
pub use schedule::{DriveClock, ForceSwitch, Schedule};
pub use simulation::{EditCoords, Ending, Handle, RunOutcome, Simulation};
pub use state::State;
pub use subsystem::{
    BodyLoads, ContactBody, Contactable, Coords, PayloadWriter, Sanity, Seen, SnapshotStream,
    StepContext, Subsystem, SubsystemSnapshot, Unphysical,
};
