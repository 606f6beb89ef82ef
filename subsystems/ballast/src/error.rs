//! Errors of the Ballast subsystem.

/// What can go wrong building or running the Ballast subsystem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BallastError {
    /// Invalid parameters.
    #[error("ballast parameters: {0}")]
    Config(#[from] crate::config::ConfigError),
    /// Invalid geometry statistics.
    #[error("geometry statistics: {0}")]
    Geometry(String),
    /// Not all requested particles fit into the infill area.
    #[error(
        "only {fitted} of the {requested} particles fit into the infill area ({width} m wide, from {bottom} m to {top} m above the bottom); enlarge infill.width or infill.top, or reduce infill.count"
    )]
    InfillTooSmall {
        /// Particles requested.
        requested: usize,
        /// Particles that fit.
        fitted: usize,
        /// Width of the area (m).
        width: f64,
        /// Bottom of the area (m).
        bottom: f64,
        /// Top of the area (m).
        top: f64,
    },
    /// Two particles overlap where none may.
    #[error("particles {a} and {b} overlap at t = 0")]
    Overlap {
        /// Index of the first particle.
        a: usize,
        /// Index of the second particle.
        b: usize,
    },
    /// A selection names a particle that does not exist.
    #[error("no particle with id {0}")]
    UnknownParticle(u64),
    /// A stage of the Ballast subsystem was asked of a simulation without one.
    #[error("the simulation has no Ballast subsystem: the model has no [ballast] section")]
    NoMedium,
}
