//! The Ballast subsystem's stages, as [`mbs_stages::Stage`]s that the stage runner
//! ([`mbs_stages::run_stage`]) and the tests drive alike: the filling stage ([`fill`]).

pub mod fill;

pub use fill::{Fill, FillReport, FillStop, fill};
