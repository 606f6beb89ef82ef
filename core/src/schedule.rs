//! The schedule: when each drive's clock runs and which force elements act.
//!
//! A study runs in stages (fill, vibrocompaction, loading), and a drive or a force element
//! belongs to a stage: it is switched on at the stage's start, and its time counts from there.
//! The model's drives and force elements are functions of their own time `τ`; the schedule maps
//! the model time `t` to it:
//!
//! ```text
//!   drive clock Running { origin }   τ = t - origin           value, rate, acceleration at τ
//!   drive clock Held { at }          τ = at (frozen)          value at `at`, rate 0, accel. 0
//!   force switch On { origin }       τ = t - origin           the element acts
//!   force switch Off                 -                        no force, no Jacobian, state kept
//! ```
//!
//! A fresh model runs every clock from `origin = 0` and every element on, which is the plain
//! meaning of a model without stages. The schedule is part of the main system's snapshot, so a
//! checkpoint holds it and a restored run continues with the same clocks.

use crate::drive::{Drive, DriveValue};
use crate::model::Model;
use serde::{Deserialize, Serialize};

/// How a drive's time runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum DriveClock {
    /// The drive is evaluated at `t - origin` (s).
    Running {
        /// Model time at which the drive's own time is zero (s).
        origin: f64,
    },
    /// The drive is frozen at its own time `at` (s): its value there, with zero rate and
    /// acceleration.
    Held {
        /// The drive's own time it is frozen at (s).
        at: f64,
    },
}

impl Default for DriveClock {
    fn default() -> Self {
        DriveClock::Running { origin: 0.0 }
    }
}

impl DriveClock {
    /// The drive's own time at model time `t` (s).
    pub fn local_time(&self, t: f64) -> f64 {
        match *self {
            DriveClock::Running { origin } => t - origin,
            DriveClock::Held { at } => at,
        }
    }

    /// Value, rate and acceleration of `drive` at model time `t`.
    pub fn eval(&self, drive: &Drive, t: f64) -> DriveValue {
        match *self {
            DriveClock::Running { origin } => drive.eval(t - origin),
            DriveClock::Held { at } => DriveValue {
                value: drive.eval(at).value,
                rate: 0.0,
                accel: 0.0,
            },
        }
    }
}

/// Whether a force element acts, and from when its time counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ForceSwitch {
    /// The element acts; its time is `t - origin` (s).
    On {
        /// Model time at which the element's own time is zero (s).
        origin: f64,
    },
    /// The element does not act; its internal state is kept as it was.
    Off,
}

impl Default for ForceSwitch {
    fn default() -> Self {
        ForceSwitch::On { origin: 0.0 }
    }
}

/// The clock of every drive and the switch of every force element of a model.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// One clock per drive, in [`Model::drives`] order (ndrive).
    pub drives: Vec<DriveClock>,
    /// One switch per force element, in [`Model::forces`] order (nforce).
    pub forces: Vec<ForceSwitch>,
}

impl Schedule {
    /// Every clock running from zero and every element on: the model as written.
    pub fn plain(model: &Model) -> Self {
        Self {
            drives: vec![DriveClock::default(); model.drives.len()],
            forces: vec![ForceSwitch::default(); model.forces.len()],
        }
    }

    /// True when the schedule has an entry for each drive and force element of `model`.
    pub fn fits(&self, model: &Model) -> bool {
        self.drives.len() == model.drives.len() && self.forces.len() == model.forces.len()
    }

    /// This schedule for an extension of its model ([`Model::extend`]): the entries of the
    /// old drives and elements kept, the new ones plain. The old model's force elements keep
    /// their places in the extension except gravity, which is matched by name.
    pub fn extended(&self, old: &Model, new: &Model) -> Schedule {
        let mut s = Schedule::plain(new);
        s.drives[..self.drives.len()].copy_from_slice(&self.drives);
        for (i, f) in old.forces.iter().enumerate() {
            if let Some(j) = new.forces.iter().position(|g| g.name == f.name) {
                s.forces[j] = self.forces[i];
            }
        }
        s
    }

    /// The values of every drive of `model` at model time `t`.
    pub fn drive_values(&self, model: &Model, t: f64) -> Vec<DriveValue> {
        model
            .drives
            .iter()
            .zip(&self.drives)
            .map(|(d, c)| c.eval(&d.drive, t))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_running_clock_evaluates_the_drive_from_its_origin() {
        let d = Drive::Sine {
            amplitude: 0.5,
            frequency: 2.0,
            phase: 0.0,
            offset: 0.0,
        };
        let c = DriveClock::Running { origin: 1.25 };
        assert_eq!(c.eval(&d, 1.25), d.eval(0.0));
        assert_eq!(c.eval(&d, 1.5), d.eval(0.25));
    }

    #[test]
    fn a_held_clock_keeps_the_value_with_no_rate() {
        let d = Drive::Linear {
            offset: 1.0,
            rate: 2.0,
        };
        let c = DriveClock::Held { at: 0.5 };
        let v = c.eval(&d, 10.0);
        assert_eq!(v.value, 2.0);
        assert_eq!(v.rate, 0.0);
        assert_eq!(v.accel, 0.0);
    }

    #[test]
    fn a_plain_clock_gives_the_drive_at_model_time_bit_for_bit() {
        let d = Drive::Sine {
            amplitude: 0.003,
            frequency: 35.0,
            phase: 0.1,
            offset: 0.0,
        };
        for t in [0.0, 1e-7, 0.123456789, 3.0] {
            assert_eq!(DriveClock::default().eval(&d, t), d.eval(t));
        }
    }
}
