//! Disk–disk contacts, exact (docs/physics.md §3.1, "Disks").
//!
//! ```text
//! contact(A = (c_a, r_a), B = (c_b, r_b)):
//!   dist  = |c_a - c_b|
//!   depth = r_a + r_b - dist;  if depth <= 0: none       // touching is no contact
//!   n     = (c_a - c_b) / dist, or +u if the centres coincide
//!   point = ((c_a - n r_a) + (c_b + n r_b)) / 2         // middle of the overlap
//! ```
//!
//! The disk A is always the penetrating side (`vertex_side = A`) and B the penetrated one, so
//! the normal points from B towards A. Swapping the disks negates the normal and keeps the
//! depth and the point, to the bit (the formulas are symmetric under the swap).
//!
//! **(choice)** Centres closer than `1e-14 (r_a + r_b)` count as coincident: the direction is
//! then meaningless and the normal is the world's `+u` axis `(1, 0)` in either order (so this
//! one case is not mirrored).

use super::Frame;
use super::{ContactPoint, NO_FEATURE, Side};
use crate::shape::Shape;
use mbs_core::Vec2;

/// Centre distances below this fraction of `r_a + r_b` count as coincident centres.
pub const COINCIDENT_FRACTION: f64 = 1e-14;

/// Appends the contact between disks `a` at `pa` and `b` at `pb`, if they overlap.
///
/// The disks are centred at their frame origins; the sensitivity depths are not used.
#[inline]
pub fn collide(
    a: &Shape,
    pa: &Frame,
    b: &Shape,
    pb: &Frame,
    _delta_a: f64,
    _delta_b: f64,
    out: &mut Vec<ContactPoint>,
) {
    let (ra, rb) = (a.radius, b.radius);
    let d = pa.pos - pb.pos;
    let dist = d.norm();
    let depth = (ra + rb) - dist;
    if !(depth > 0.0) {
        return;
    }

    // direction from b to a, or the documented default for coincident centres
    let normal = if dist > COINCIDENT_FRACTION * (ra + rb) {
        d / dist
    } else {
        Vec2::new(1.0, 0.0)
    };

    // middle of the overlap segment between the two deepest points
    let point = ((pa.pos - normal * ra) + (pb.pos + normal * rb)) * 0.5;
    out.push(ContactPoint {
        vertex_side: Side::A,
        vertex: NO_FEATURE,
        edge: NO_FEATURE,
        point,
        normal,
        depth,
    });
}
