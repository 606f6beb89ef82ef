//! Why a measure cannot be taken.

/// What is wrong with the arguments of a measure; each variant names the argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeasureError {
    /// A porosity window is not a rectangle of positive size.
    #[error("porosity window \"{name}\": {message}")]
    Window {
        /// The window's name.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A horizontal interval is not finite or has no positive width.
    #[error("the interval [{u0}, {u1}] m is not a finite interval of positive width")]
    Interval {
        /// Its left end (m).
        u0: f64,
        /// Its right end (m).
        u1: f64,
    },
    /// A segregation profile of no bins.
    #[error("a segregation profile needs at least one bin")]
    NoBins,
    /// A selection of grains that does not have one flag per particle.
    #[error("a selection of {flags} flags for a medium of {particles} particles")]
    Selection {
        /// The flags given.
        flags: usize,
        /// The particles of the medium.
        particles: usize,
    },
    /// The radius below which a grain is small is not finite and positive.
    #[error("the radius below which a grain is small must be finite and positive, not {0} m")]
    SmallRadius(f64),
}
