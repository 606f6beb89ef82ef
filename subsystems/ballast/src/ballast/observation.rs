//! An observation of the medium's state ([`mbs_core::Simulation::observe`]): its contacts
//! detected and their forces evaluated at the current coordinates, for what is read from them,
//! with the state the detection changes (the broad phase's fat boxes) and the diagnostics
//! put back afterwards, so that the trajectory is that of a run never observed.

use super::{Ballast, MediumState, PhaseTimes};

/// What an observation keeps to put back.
pub(super) struct Kept {
    state: MediumState,
    narrow_calls: usize,
    tracked: u64,
    worst_check: [f64; 3],
    phase_times: PhaseTimes,
}

impl Ballast {
    /// Keeps the state and the diagnostics before an observation.
    pub(super) fn begin_observation(&mut self) {
        self.observing = Some(Kept {
            state: self.state.clone(),
            narrow_calls: self.narrow_calls,
            tracked: self.tracked,
            worst_check: self.worst_check,
            phase_times: self.phase_times,
        });
    }

    /// Puts back what [`Ballast::begin_observation`] kept; the contacts it found stay.
    pub(super) fn end_observation(&mut self) {
        if let Some(k) = self.observing.take() {
            self.state = k.state;
            self.narrow_calls = k.narrow_calls;
            self.tracked = k.tracked;
            self.worst_check = k.worst_check;
            self.phase_times = k.phase_times;
        }
    }
}
