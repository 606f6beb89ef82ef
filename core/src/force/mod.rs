//! Force elements: functions from the coordinates of their attachments to generalized forces.
//!
//! An element is attached to *ports*: a body (its coordinates are the centre of mass `(u, w)`
//! and the angle `phi`, 3 values), the base (3 values, always zero) or a joint coordinate (1
//! value). It returns the generalized force on each port (force (N) and moment about the centre
//! of mass (N m) for a body; force or torque for a dof) and, when asked, its Jacobians
//! `K = -df/dx` and `R = -df/dx'` (the Chrono sign convention). The default Jacobian is central
//! finite differences; the built-ins override it with analytic blocks and the tests compare both.

mod body_load;
mod displacement_control;
mod element;
mod gravity;
mod joint_spring;
mod point_spring;
#[cfg(test)]
mod tests;

pub use body_load::{BodyDamping, BodyForce, ForceFrame};
pub use displacement_control::DisplacementControl;
pub use element::{
    ForceElement, ForceError, ForceInput, ForceSlot, Port, PortKind, finite_difference_jacobian,
};
pub use gravity::Gravity;
pub use joint_spring::JointSpringDamper;
pub use point_spring::PointSpringDamper;
