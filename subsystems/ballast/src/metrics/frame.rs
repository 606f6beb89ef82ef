//! Where the box (or the container) is now, and the structure of the medium measured in it.
//!
//! The box's three bodies share one chain of driven translations (`hard_box.rs`) and their
//! frames coincide with the world at rest, so the origin of `box.bottom`'s frame is the box's
//! displacement from its rest pose. A container ([`crate::container`]) moves with its first
//! body: its displacement is that of the body's frame origin from where it is at the model's
//! initial configuration. Measures relative to the box take the interior's faces and the
//! bottom's level where they are now; in a container they also leave out the area of its
//! outlines under the top surface ([`super::structure_with_solids`]).

use super::MeasureError;
use super::surface::{Structure, structure_with_solids, top_level_between};
use crate::ballast::Ballast;
use crate::config::Interior;
use crate::hard_box::BOX_BODIES;
use mbs_core::{Contactable, Handle, Model, Simulation, Vec2};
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
    /// The box (or container) of the interior `interior` at rest
    /// ([`crate::BallastParams::interior`], [`crate::config::BoxConfig::interior`]).
    pub fn at_rest(interior: &Interior) -> BoxFrame {
        BoxFrame::moved(interior, Vec2::zeros(), Vec2::zeros())
    }

    /// The box (or container) of the interior `interior` displaced by `offset` (m) from its
    /// rest pose and moving at `velocity` (m/s).
    pub fn moved(interior: &Interior, offset: Vec2, velocity: Vec2) -> BoxFrame {
        BoxFrame {
            offset,
            velocity,
            centre: interior.centre + offset.x,
            u_lo: interior.u_lo + offset.x,
            u_hi: interior.u_hi + offset.x,
            bottom: interior.bottom + offset.y,
        }
    }

    /// The world point (m) of the box-coordinate point `p` (m).
    pub fn to_world(&self, p: Vec2) -> Vec2 {
        Vec2::new(self.centre + p.x, self.bottom + p.y)
    }
}

/// The current placement of the box of the medium `ballast` in `sim` (its width and shift
/// from the medium's parameters, or its container's interior), from the main system's
/// kinematics at the current time and coordinates.
///
/// The kinematics are evaluated here rather than read from the main system's cache, which a
/// restore or a model extension leaves at the model's initial configuration until the next
/// step. A model without a body named `box.bottom` (or without the container's first body)
/// gives the box at rest.
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn box_frame(sim: &Simulation, ballast: Handle<Ballast>) -> BoxFrame {
    let params = sim.get(ballast).params();
    let interior = params.interior();
    let container = params.container.as_ref().filter(|_| params.box_.is_none());
    let name = match container {
        Some(c) => c.bodies.first().map(String::as_str),
        None => Some(BOX_BODIES[2]),
    };
    let Some(id) = name.and_then(|n| sim.model().body_id(n)) else {
        return BoxFrame::at_rest(&interior);
    };
    let main = sim.coords(0);
    let mut kin = Vec::new();
    // the drives as the schedule clocks them (a vibrocompaction stage's time counts from
    // its start)
    let drives = sim.schedule().drive_values(sim.model(), sim.time());
    mbs_core::kinematics::compute_with_drives(sim.model(), main.q, main.v, &drives, &mut kin);
    let Some(k) = kin.get(id.0) else {
        return BoxFrame::at_rest(&interior);
    };
    // the box's frames are the world's at rest; a container's body is where the model starts
    let rest = match container {
        None => Vec2::zeros(),
        Some(_) => initial_origin(sim.model(), id.0),
    };
    BoxFrame::moved(&interior, k.frame.pos - rest, k.vel)
}

// the origin of body `i`'s frame at the model's initial configuration (dofs at their initial
// values, drives at t = 0)
fn initial_origin(model: &Model, i: usize) -> Vec2 {
    let q: Vec<f64> = model.dofs.iter().map(|d| d.initial_value).collect();
    let v = vec![0.0; q.len()];
    let mut kin = Vec::new();
    mbs_core::kinematics::compute(model, &q, &v, 0.0, &mut kin);
    kin.get(i).map_or(Vec2::zeros(), |k| k.frame.pos)
}

/// The world outlines (m, counter-clockwise) of the container's bodies of the medium
/// `ballast` in `sim` where they are now, in the order of `container.bodies`; none for the
/// box (whose bodies lie outside its interior).
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn container_outlines(sim: &Simulation, ballast: Handle<Ballast>) -> Vec<Vec<Vec2>> {
    let params = sim.get(ballast).params();
    let Some(c) = params.container.as_ref().filter(|_| params.box_.is_none()) else {
        return Vec::new();
    };
    let model = sim.model();
    let bodies = sim.main().contact_bodies();
    c.bodies
        .iter()
        .filter_map(|name| {
            let id = model.body_id(name)?;
            let cb = bodies.iter().find(|cb| cb.body == id)?;
            Some(
                cb.outline
                    .vertices()
                    .iter()
                    .map(|p| cb.frame.transform_point(*p))
                    .collect(),
            )
        })
        .collect()
}

/// The displacement (m) of `box.bottom` from its rest pose in `sim`: [`box_frame`]'s offset.
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn box_offset(sim: &Simulation, ballast: Handle<Ballast>) -> Vec2 {
    box_frame(sim, ballast).offset
}

/// Top level and global porosity of the particles at `q` in the box placed at `frame`: over
/// the interior where it is now, above the bottom where it is now
/// ([`super::structure_above`]). For a box at rest it is [`super::structure`] over the
/// interior, bit for bit.
pub fn structure_in(b: &Ballast, q: &[f64], frame: &BoxFrame) -> Structure {
    structure_in_among(b, q, frame, &[])
}

/// [`structure_in`] with the area of the world outlines `solids` (m; a container's,
/// [`container_outlines`]) under the top surface left out of `S`
/// ([`super::structure_with_solids`]); without solids it is [`structure_in`], bit for bit.
pub fn structure_in_among(
    b: &Ballast,
    q: &[f64],
    frame: &BoxFrame,
    solids: &[Vec<Vec2>],
) -> Structure {
    structure_with_solids(b, q, (frame.u_lo, frame.u_hi), frame.bottom, solids)
}

/// Top level and global porosity of the medium `ballast` of `sim` in its box (or container)
/// where it is now ([`structure_in_among`] at [`box_frame`], among the container's outlines).
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn structure_in_box(sim: &Simulation, ballast: Handle<Ballast>) -> Structure {
    let frame = box_frame(sim, ballast);
    let solids = container_outlines(sim, ballast);
    let (b, x) = sim.with_coords(ballast);
    structure_in_among(b, x.q, &frame, &solids)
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
