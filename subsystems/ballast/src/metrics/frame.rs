//! Where the box is now, and the structure of the medium measured in it.
//!
//! The box's three bodies share one chain of driven translations (`hard_box.rs`) and their
//! frames coincide with the world at rest, so the origin of `box.bottom`'s frame is the box's
//! displacement from its rest pose. Measures relative to the box take the interior's faces and
//! the bottom's level where they are now.

use super::MeasureError;
use super::surface::{Structure, structure_above, top_level_between};
use crate::ballast::Ballast;
use crate::config::BoxConfig;
use crate::hard_box::BOX_BODIES;
use mbs_core::{Handle, Simulation, Vec2};
use serde::{Deserialize, Serialize};

/// The box's current placement: its displacement and velocity, and where its interior is.
///
/// World coordinates are `(u, w)`; box coordinates are `u` from the box's centre line and `w`
/// above its bottom's top face, both where the box is now.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BoxFrame {
    /// Displacement of the box from its rest pose (m): the origin of `box.bottom`'s frame;
    /// zero for a fixed box and for a model without a box.
    pub offset: Vec2,
    /// Velocity of the box (m/s): that of `box.bottom`'s frame origin.
    pub velocity: Vec2,
    /// The box's centre line now (m, world `u`): `shift + offset.u`.
    pub centre: f64,
    /// The interior's left face now (m, world `u`): `shift - width / 2 + offset.u`.
    pub u_lo: f64,
    /// The interior's right face now (m, world `u`): `shift + width / 2 + offset.u`.
    pub u_hi: f64,
    /// The bottom's top face now (m, world `w`): `offset.w`.
    pub bottom: f64,
}

impl BoxFrame {
    /// The box of `config` at rest.
    pub fn at_rest(config: &BoxConfig) -> BoxFrame {
        BoxFrame::moved(config, Vec2::zeros(), Vec2::zeros())
    }

    /// The box of `config` displaced by `offset` (m) from its rest pose and moving at
    /// `velocity` (m/s).
    pub fn moved(config: &BoxConfig, offset: Vec2, velocity: Vec2) -> BoxFrame {
        BoxFrame {
            offset,
            velocity,
            centre: config.shift + offset.x,
            u_lo: config.shift - 0.5 * config.width + offset.x,
            u_hi: config.shift + 0.5 * config.width + offset.x,
            bottom: offset.y,
        }
    }

    /// The world point (m) of the box-coordinate point `p` (m).
    pub fn to_world(&self, p: Vec2) -> Vec2 {
        Vec2::new(self.centre + p.x, self.bottom + p.y)
    }
}

/// The current placement of the box of the medium `ballast` in `sim` (its width and shift
/// from the medium's parameters), from the main system's kinematics at the current time and
/// coordinates.
///
/// The kinematics are evaluated here rather than read from the main system's cache, which a
/// restore or a model extension leaves at the model's initial configuration until the next
/// step. A model without a body named `box.bottom` gives the box at rest.
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn box_frame(sim: &Simulation, ballast: Handle<Ballast>) -> BoxFrame {
    let config = &sim.get(ballast).params().box_;
    let Some(id) = sim.model().body_id(BOX_BODIES[2]) else {
        return BoxFrame::at_rest(config);
    };
    let main = sim.coords(0);
    let mut kin = Vec::new();
    // the drives as the schedule clocks them (a vibrocompaction stage's time counts from
    // its start)
    let drives = sim.schedule().drive_values(sim.model(), sim.time());
    mbs_core::kinematics::compute_with_drives(sim.model(), main.q, main.v, &drives, &mut kin);
    match kin.get(id.0) {
        Some(k) => BoxFrame::moved(config, k.frame.pos, k.vel),
        None => BoxFrame::at_rest(config),
    }
}

/// The displacement (m) of `box.bottom` from its rest pose in `sim`: [`box_frame`]'s offset.
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn box_offset(sim: &Simulation, ballast: Handle<Ballast>) -> Vec2 {
    box_frame(sim, ballast).offset
}

/// Top level and global porosity of the particles at `q` in the box placed at `frame`: over
/// the interior where it is now, above the bottom where it is now ([`structure_above`]). For
/// a box at rest it is [`super::structure`] over the interior, bit for bit.
pub fn structure_in(b: &Ballast, q: &[f64], frame: &BoxFrame) -> Structure {
    structure_above(b, q, frame.u_lo, frame.u_hi, frame.bottom)
}

/// Top level and global porosity of the medium `ballast` of `sim` in its box where the box is
/// now ([`structure_in`] at [`box_frame`]).
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn structure_in_box(sim: &Simulation, ballast: Handle<Ballast>) -> Structure {
    let frame = box_frame(sim, ballast);
    let (b, x) = sim.with_coords(ballast);
    structure_in(b, x.q, &frame)
}

/// The top middle level (m above the box's current bottom) over the box-coordinate interval
/// `[xb, xe]` (m from the box's centre line), the particles at `q` in the box placed at
/// `frame` ([`top_level_between`]); for shrinkage, an interval in the middle of the box keeps
/// the slopes at the walls out.
///
/// # Errors
/// [`MeasureError::Interval`] unless `xb < xe`, both finite.
pub fn top_level_in(
    b: &Ballast,
    q: &[f64],
    frame: &BoxFrame,
    xb: f64,
    xe: f64,
) -> Result<f64, MeasureError> {
    if !(xb.is_finite() && xe.is_finite() && xb < xe) {
        return Err(MeasureError::Interval { u0: xb, u1: xe });
    }
    top_level_between(b, q, frame.centre + xb, frame.centre + xe, frame.bottom)
}

/// The angle (degrees, from 0 to 90) of a heap's slope in the box placed at `frame`: that of the
/// least-squares line through the top surface of [`structure_in`] over the columns more than
/// `margin` (m) from either wall whose height stands above `above` (m over the bottom; the
/// level of the medium the heap was poured on). `None` when fewer than 8 columns qualify or
/// they do not vary in `u`.
pub fn heap_angle(
    b: &Ballast,
    q: &[f64],
    frame: &BoxFrame,
    margin: f64,
    above: f64,
) -> Option<f64> {
    let s = structure_in(b, q, frame);
    let pts: Vec<(f64, f64)> = s
        .surface
        .iter()
        .copied()
        .filter(|&(u, h)| u > frame.u_lo + margin && u < frame.u_hi - margin && h > above)
        .collect();
    if pts.len() < 8 {
        return None;
    }
    let n = pts.len() as f64;
    let mu = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let mh = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut suh, mut suu) = (0.0, 0.0);
    for &(u, h) in &pts {
        suh += (u - mu) * (h - mh);
        suu += (u - mu) * (u - mu);
    }
    (suu > 0.0).then(|| (suh / suu).abs().atan().to_degrees())
}
