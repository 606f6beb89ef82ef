//! `mbs-ballast`: the Ballast subsystem, a 2-D discrete-element model of polygon and disk
//! particles (docs/physics.md §2-§4, §7).

pub mod ballast;
pub mod broad_phase;
pub mod bst;
pub mod buffers;
pub mod config;
pub mod contact;
pub mod container;
pub mod dual;
pub mod error;
pub mod generate;
pub mod hard_box;
pub mod history;
pub mod infill;
pub mod law;
pub mod limits;
pub mod metrics;
pub mod modal;
pub mod narrow;
pub mod picture;
pub mod record;
pub mod scenes;
pub mod section;
pub mod shape;
pub mod stages;

pub use ballast::{Ballast, PhaseTimes};
pub use config::BallastParams;
pub use error::BallastError;
pub use section::{BallastSection, BallastSetup};
pub use shape::{Shape, ShapeKind};
