//! The Ballast subsystem's stages, as [`mbs_stages::Stage`]s that the stage runner
//! ([`mbs_stages::run_stage`]) and the tests drive alike: the filling stage ([`mod@fill`]), the
//! pouring stage ([`pour`]), the plain run of a model with a medium ([`medium_run`]), and the
//! stage kinds of a chain of stages in a model file (the manual's tools among them:
//! [`tools`]).

pub mod fill;
pub mod kinds;
pub mod medium;
pub mod medium_run;
pub mod placement;
pub mod pour;
pub mod stiffness;
pub mod tools;
pub mod vibration;

pub use fill::{Fill, FillReport, FillStop, fill};
pub use kinds::PourKind;
pub use kinds::kinds;
pub use medium::{CarriedWeight, LoadControl, LoadProbe, MediumStage};
pub use medium_run::{MediumRun, plain_run};
pub use pour::{Pour, PourRecord, PourSource, PourStage};
pub use vibration::box_vibrations;
