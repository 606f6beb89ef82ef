//! Results of a medium (docs/physics.md §7): kinematics, statistics, structure and the
//! measures the stages report.
//!
//! * The **top surface** is the upper envelope of the particles, sampled at the centres of
//!   columns half a median particle radius wide: in each column, the highest point of any
//!   particle outline on the column's centre line (exact for polygons and disks).
//! * The **top middle level** `H` is the mean of the envelope over the columns the medium
//!   covers inside the box ([`structure`]), or over a given interval ([`top_level_between`]).
//! * **Global porosity** `zeta = (S - S1) / S`: `S` is the area between the bottom and the
//!   envelope over those columns (midpoint rule), `S1` the area of the particles in it.
//! * **Local porosity** in a rectangle: particle outlines are clipped to the rectangle exactly
//!   (Sutherland–Hodgman against a convex window; disks by the exact circle–rectangle area).
//! * **Shrinkage** `xi = (H0 - H) / H0` ([`shrinkage`]).
//! * **Segregation** of small and big grains along the medium or with depth
//!   ([`segregation`]).
//!
//! Levels relative to the moving box: [`BoxFrame`] is where the box is now (the displacement
//! of `box.bottom` from its rest pose), and [`structure_in_box`], [`top_level_in`] and
//! [`local_porosity_in_box`] measure above its current bottom, so that a box vibrating by
//! `+-2 mm` does not show `+-2 mm` of shrinkage. [`structure`] and [`local_porosity`] measure
//! in the world, above `w = 0`. A container of the model's outlines ([`crate::container`]) is
//! measured over its interior, above its bottom, and the area of its outlines under the top
//! surface (a track bed's shoulders) is no pore space ([`structure_with_solids`],
//! [`container_outlines`]).
//!
//! | file | what it holds |
//! |------|---------------|
//! | `kinematics.rs` | [`Kinematics`]: speeds and kinetic energy |
//! | `area.rs` | world outlines and the exact area of a particle inside a rectangle |
//! | `surface.rs` | the top surface: [`Structure`], levels, [`surface_under`], [`shrinkage`] |
//! | `frame.rs` | [`BoxFrame`]: the box's current placement, the structure in it, [`heap_angle`] |
//! | `window.rs` | [`Window`]: named porosity windows in box coordinates |
//! | `segregation.rs` | [`Segregation`]: the share of small grains along the medium or with depth |
//! | `error.rs` | [`MeasureError`] |

mod area;
mod error;
mod frame;
mod kinematics;
mod segregation;
mod surface;
mod window;

pub use area::{clipped_area, world_polygon};
pub use error::MeasureError;
pub use frame::{
    BoxFrame, box_frame, box_offset, container_outlines, heap_angle, structure_in,
    structure_in_among, structure_in_box, top_level_in,
};
pub use kinematics::{Kinematics, kinematics};
pub use segregation::{
    Along, Segregation, SegregationBin, Small, segregation, segregation_among, small_grains,
};
pub use surface::{
    Structure, TopSurface, shrinkage, structure, structure_above, structure_with_solids,
    surface_under, top_level_between, top_surface,
};
pub use window::{Window, local_porosity, local_porosity_in, local_porosity_in_box};
