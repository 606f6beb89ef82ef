//! `mbs-ballast`: the Ballast subsystem, a 2-D discrete-element model of polygon and disk
//! particles (PHYSICS.md §2-§4, §7).

pub mod narrow;
pub mod shape;

pub use shape::{Shape, ShapeKind};
