//! The Ballast subsystem's stages, as [`mbs_stages::Stage`]s that the command's stage runner
//! and the tests drive alike: the filling stage ([`fill`]).

pub mod fill;

pub use fill::{Fill, FillReport, FillStop, fill};
