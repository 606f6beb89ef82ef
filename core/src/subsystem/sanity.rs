//! The cheap physical checks of an accepted step: what a subsystem reports when its bodies
//! move in a way no stable integration of its forces can produce.
//!
//! A diverging explicit run does three things before any number turns infinite: contacts
//! sink deep into the bodies, bodies gain speed no force of the model can supply, and bodies
//! leave the region the model holds them in. Each subsystem that can tell checks its own
//! bodies after every accepted step ([`crate::Subsystem::check_physics`]) and reports its
//! worst finding relative to its limit; the simulation refuses the step when one reaches its
//! limit and keeps the step's start.

/// Which configuration a check looked at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seen {
    /// The coordinates the step ends at (positions, speeds).
    NewState,
    /// The configuration of the step's last force evaluation (contact depths): the step's end
    /// for velocity Verlet and the implicit methods, its start for symplectic Euler.
    LastEvaluation,
}

/// A quantity of one body beyond the limit a stable run keeps it under.
#[derive(Clone, Debug, PartialEq)]
pub struct Unphysical {
    /// The body, as messages name it (e.g. `particle 17 (id 17)`).
    pub element: String,
    /// What was measured (e.g. `contact depth over the particle's size`).
    pub quantity: String,
    /// Its value, in `unit`.
    pub value: f64,
    /// The limit a stable run stays under, in `unit`.
    pub limit: f64,
    /// Unit of `value` and `limit` (`m/s`, `m`, or empty for a ratio).
    pub unit: &'static str,
    /// The configuration measured.
    pub seen: Seen,
    /// What most likely causes this finding when the step is stable, in the subsystem's
    /// terms (the input to change), if it can tell.
    pub hint: Option<String>,
}

impl Unphysical {
    /// `value / limit`: 1 or more is a failure.
    pub fn ratio(&self) -> f64 {
        self.value / self.limit
    }
}

/// The outcome of one subsystem's checks of a step: its worst quantity relative to its limit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sanity {
    /// The quantity closest to (or beyond) its limit; `None` when nothing was measured.
    pub worst: Option<Unphysical>,
}

impl Sanity {
    /// Keeps the worse of the current finding and `u`.
    pub fn consider(&mut self, u: Unphysical) {
        if self.worst.as_ref().is_none_or(|w| u.ratio() > w.ratio()) {
            self.worst = Some(u);
        }
    }

    /// The worst ratio (0 when nothing was measured).
    pub fn ratio(&self) -> f64 {
        self.worst.as_ref().map_or(0.0, Unphysical::ratio)
    }

    /// The finding that fails the step, if the worst quantity reached its limit.
    pub fn failure(&self) -> Option<&Unphysical> {
        self.worst.as_ref().filter(|w| !(w.ratio() < 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn finding(value: f64) -> Unphysical {
        Unphysical {
            element: "particle 1".into(),
            quantity: "speed".into(),
            value,
            limit: 10.0,
            unit: "m/s",
            seen: Seen::NewState,
            hint: None,
        }
    }

    #[test]
    fn the_worst_finding_is_kept_and_fails_at_its_limit() {
        let mut s = Sanity::default();
        assert_eq!(s.ratio(), 0.0);
        s.consider(finding(3.0));
        s.consider(finding(9.0));
        s.consider(finding(5.0));
        assert_eq!(s.ratio(), 0.9);
        assert!(s.failure().is_none());
        s.consider(finding(10.0));
        assert_eq!(s.failure().map(|f| f.value), Some(10.0));
    }

    #[test]
    fn a_nan_measure_fails() {
        let mut s = Sanity::default();
        s.consider(finding(f64::NAN));
        // NaN compares false: it is kept only when nothing else was, and then it fails
        assert!(s.failure().is_some());
    }
}
