//! Contacts: the frozen feature pairs of a step, their geometry at any configuration, and the
//! forces and exact Jacobian blocks of a contact law.
//!
//! A contact joins a *vertex body* V (whose vertex, or disk, penetrates) and an *edge body* E.
//! Its feature data is copied from the shapes at detection, in the bodies' own frames (origin
//! at the centre of mass), so that the geometry can be re-evaluated at every Newton iterate:
//!
//! ```text
//!   vertex-edge:  p = x_V + R_V rho,  q = x_E + R_E q_i,  n = R_E n_i,  t = perp(n)
//!                 Delta = -(p - q) . n,            point p
//!   disk-edge:    Delta = r - (x_V - q) . n,       point x_V - r n
//!   disk-vertex:  d = x_V - (x_E + R_E v),  n = d/|d|,  Delta = r - |d|,  point at the vertex
//!   disk-disk:    d = x_V - x_E,  n = d/|d|,  Delta = r_V + r_E - |d|,  point mid-overlap
//!   (t = perp(n) = (-n_y, n_x) always: along the edge of a counter-clockwise outline)
//! ```
//! With `r_V = point - x_V`, `r_E = point - x_E`, the relative velocity at the point is
//! `v_rel = v_V + w_V x r_V - v_E - w_E x r_E`, `Delta' = -n . v_rel`, `v_t = t . v_rel`; the
//! force `N n + F t` acts on V at the point and its opposite on E (Newton's third law exactly,
//! moments about each centre of mass).
//!
//! The files: `body.rs` holds the poses and twists a contact reads, `geometry.rs` the feature
//! data and the contact frame, `forces.rs` the law's evaluation and the forces it gives, and
//! `jacobian.rs` their exact derivatives.

mod body;
mod forces;
mod geometry;
mod jacobian;
#[cfg(test)]
mod tests;

pub use body::{Pose, Twist};
pub use forces::{ContactForces, LawForces, forces};
pub use geometry::{Frame, Geometry, frame};
pub use jacobian::{history_stiffness, jacobian};
