//! A container made of main-system outlines, the alternative to the hard box (the manual's
//! "volume set by the user"): `[ballast.container]` names bodies of the model file whose
//! contact outlines hold the medium (a track bed's floor slab, its sloped shoulders and end
//! walls), and gives the interior, the rectangle the infill, the measures and the picture use.
//!
//! ```toml
//! [ballast.container]
//! bodies = ["bed.floor", "bed.shoulder_left", "bed.shoulder_right"]
//! interior = { u_lo = -1.6, u_hi = 1.6, bottom = 0.0, top = 2.0 }   # m
//! ```
//!
//! The section adds no bodies: the container's bodies are the model's own, fixed or moved by
//! their own joints and drives, and touch the particles as any outlined body does (by their
//! `contact` tag). A contact outline may be non-convex, but a concave bed is better built from
//! convex pieces (a slab and two wedges): the sensitivity depth of an outline is a fifth of its
//! inscribed radius, which a thin concave outline makes small.
//!
//! The model's compile checks the names against the compiled model ([`check_container`]):
//! each must be a body with an outline, and the lowest row of the infill must clear every
//! outline of the container at rest.

use crate::config::{BallastParams, BoxConfig, ConfigError, invalid, positive};
use mbs_core::{Model, Vec2};
use serde::{Deserialize, Serialize};

/// The interior of a container (m, world at rest): `u` in `[u_lo, u_hi]`, `w` in
/// `[bottom, top]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteriorConfig {
    /// Left end of the interior (m, world `u`).
    pub u_lo: f64,
    /// Right end of the interior (m, world `u`).
    pub u_hi: f64,
    /// The floor level: heights of the infill, the feeding and the measures count from it (m,
    /// world `w`).
    pub bottom: f64,
    /// The top of the interior (m, world `w`): the infill stays below it.
    pub top: f64,
}

/// `[ballast.container]`: bodies of the model whose outlines make the container, and its
/// interior.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerConfig {
    /// Names of `[[bodies]]` of the model file (or of its URDF includes), each with a contact
    /// outline.
    pub bodies: Vec<String>,
    /// The interior (m).
    pub interior: InteriorConfig,
}

/// Where the medium is held, at rest, in world coordinates (m): the hard box's interior or a
/// container's. The infill, the measures and the picture use it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interior {
    /// The centre line (m, world `u`): the box's shift, the middle of a container's interior.
    pub centre: f64,
    /// Left face (m, world `u`).
    pub u_lo: f64,
    /// Right face (m, world `u`).
    pub u_hi: f64,
    /// The floor level (m, world `w`): 0 for the box.
    pub bottom: f64,
    /// The top (m, world `w`): the box's walls' height.
    pub top: f64,
}

impl ContainerConfig {
    /// The interior, its centre line in the middle.
    pub fn interior(&self) -> Interior {
        let i = &self.interior;
        Interior {
            centre: 0.5 * (i.u_lo + i.u_hi),
            u_lo: i.u_lo,
            u_hi: i.u_hi,
            bottom: i.bottom,
            top: i.top,
        }
    }

    /// Checks the container's own keys and those of `params` that must fit it: the infill
    /// inside the interior, no compaction (which moves the hard box).
    pub fn validate(&self, params: &BallastParams) -> Result<(), ConfigError> {
        if self.bodies.is_empty() {
            return Err(invalid(
                "container.bodies",
                "name at least one body of the model whose outline holds the medium",
            ));
        }
        for (k, name) in self.bodies.iter().enumerate() {
            if name.is_empty() {
                return Err(invalid(
                    &format!("container.bodies[{k}]"),
                    "a body name may not be empty",
                ));
            }
            if self.bodies[..k].contains(name) {
                return Err(invalid(
                    &format!("container.bodies[{k}]"),
                    format!("\"{name}\" is named twice"),
                ));
            }
        }
        let i = &self.interior;
        for (key, x) in [
            ("u_lo", i.u_lo),
            ("u_hi", i.u_hi),
            ("bottom", i.bottom),
            ("top", i.top),
        ] {
            if !x.is_finite() {
                return Err(invalid(
                    &format!("container.interior.{key}"),
                    format!("must be finite, got {x}"),
                ));
            }
        }
        if i.u_hi <= i.u_lo {
            return Err(invalid(
                "container.interior.u_hi",
                format!("must be right of u_lo = {} m, got {} m", i.u_lo, i.u_hi),
            ));
        }
        if i.top <= i.bottom {
            return Err(invalid(
                "container.interior.top",
                format!("must be above bottom = {} m, got {} m", i.bottom, i.top),
            ));
        }
        let (width, height) = (i.u_hi - i.u_lo, i.top - i.bottom);
        let inf = &params.infill;
        positive("infill.width", inf.width)?;
        if inf.width > width {
            return Err(invalid(
                "infill.width",
                format!(
                    "the infill must fit in the container's interior, {width} m wide (u_lo to u_hi), got {} m",
                    inf.width
                ),
            ));
        }
        if inf.bottom >= height {
            return Err(invalid(
                "infill.bottom",
                format!(
                    "must be below the container's top, {height} m above its bottom, got {} m",
                    inf.bottom
                ),
            ));
        }
        if let Some(top) = inf.top
            && top > height
        {
            return Err(invalid(
                "infill.top",
                format!(
                    "must not be above the container's top, {height} m above its bottom, got {top} m"
                ),
            ));
        }
        let c = &params.compaction;
        if c.horizontal_amplitude > 0.0 || c.vertical_amplitude > 0.0 {
            return Err(invalid(
                "compaction",
                "compaction moves the hard box; a container's bodies move by their own joints and drives",
            ));
        }
        Ok(())
    }
}

impl BoxConfig {
    /// The box's interior at rest: `u` in `[shift - width/2, shift + width/2]`, `w` in
    /// `[0, height]` (m).
    pub fn interior(&self) -> Interior {
        Interior {
            centre: self.shift,
            u_lo: self.shift - 0.5 * self.width,
            u_hi: self.shift + 0.5 * self.width,
            bottom: 0.0,
            top: self.height,
        }
    }
}

impl BallastParams {
    /// Where the medium is held at rest: the box's interior or the container's (m, world).
    /// Parameters that passed [`BallastParams::validate`] have one of them; without either
    /// (never validated) it is a box of zero size at the origin.
    pub fn interior(&self) -> Interior {
        match (&self.box_, &self.container) {
            (Some(b), _) => b.interior(),
            (None, Some(c)) => c.interior(),
            (None, None) => Interior {
                centre: 0.0,
                u_lo: 0.0,
                u_hi: 0.0,
                bottom: 0.0,
                top: 0.0,
            },
        }
    }

    /// The point the infill is laid out from (m, world): its centre line and the level its
    /// heights count from; `(0, 0)` for the box (the box's shift moves the box, not the
    /// medium), the interior's centre and bottom for a container.
    pub fn infill_origin(&self) -> Vec2 {
        match &self.container {
            Some(c) if self.box_.is_none() => {
                let i = c.interior();
                Vec2::new(i.centre, i.bottom)
            }
            _ => Vec2::zeros(),
        }
    }

    /// The top of the infill area above the infill's origin (m): `infill.top`, or else the
    /// container's top, or else unbounded (a box is fed from above).
    pub fn infill_top(&self) -> f64 {
        match (self.infill.top, &self.container) {
            (Some(t), _) => t,
            (None, Some(c)) if self.box_.is_none() => c.interior.top - c.interior.bottom,
            (None, _) => f64::INFINITY,
        }
    }

    /// The world level (m) below which a fed particle feels gravity: the feeding's drop
    /// height above the infill's origin.
    pub fn drop_level(&self) -> Option<f64> {
        let floor = self.infill_origin().y;
        self.feeding.as_ref().map(|f| f.drop_height + floor)
    }
}

/// Why a container does not fit the model it is part of; each variant names the entry of
/// `container.bodies` (by index) or the key at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContainerError {
    /// A name that is no body of the model.
    #[error("the container's body \"{name}\" is not a body of the model (its bodies: {known})")]
    UnknownBody {
        /// Index in `container.bodies`.
        index: usize,
        /// The name as written.
        name: String,
        /// The model's bodies with an outline, comma-separated.
        known: String,
    },
    /// A body without a contact outline.
    #[error(
        "the container's body \"{name}\" has no contact outline: give it `outline = [[u, w], ...]` (m, counter-clockwise) and a `contact` tag"
    )]
    NoOutline {
        /// Index in `container.bodies`.
        index: usize,
        /// The body's name.
        name: String,
    },
    /// The infill's lowest row would start inside an outline of the container.
    #[error(
        "the infill's lowest row at w = {base} m lies inside the container's body \"{name}\", whose outline reaches w = {reach} m over the infill's width: raise infill.bottom or narrow infill.width"
    )]
    InfillInside {
        /// The body's name.
        name: String,
        /// The world level of the infill's lowest row (m).
        base: f64,
        /// The highest point of the body's outline over the infill's width (m, world `w`).
        reach: f64,
    },
}

/// The world outlines (m, counter-clockwise) of the bodies named `names` in `model` at its
/// initial configuration (dofs at their initial values, drives at t = 0), in the order of the
/// names; a name that is no body with an outline is left out.
pub fn outlines_at_rest(model: &Model, names: &[String]) -> Vec<(String, Vec<Vec2>)> {
    let q: Vec<f64> = model.dofs.iter().map(|d| d.initial_value).collect();
    let v = vec![0.0; q.len()];
    let mut kin = Vec::new();
    mbs_core::kinematics::compute(model, &q, &v, 0.0, &mut kin);
    names
        .iter()
        .filter_map(|name| {
            let id = model.body_id(name)?;
            let surface = model.bodies[id.0].surface.as_ref()?;
            let frame = kin.get(id.0)?.frame;
            let world = surface
                .outline
                .vertices()
                .iter()
                .map(|p| frame.transform_point(*p))
                .collect();
            Some((name.clone(), world))
        })
        .collect()
}

/// Checks the container of `params` (if it has one) against the compiled `model`: every
/// named body exists and has an outline, and the infill's lowest row (`infill.bottom` above
/// the interior's bottom, shifted by `infill.vertical_translation`) clears every outline of
/// the container at rest over the infill's width.
///
/// # Errors
/// The first [`ContainerError`], in the order of the names.
pub fn check_container(params: &BallastParams, model: &Model) -> Result<(), ContainerError> {
    let Some(c) = &params.container else {
        return Ok(());
    };
    for (index, name) in c.bodies.iter().enumerate() {
        let Some(id) = model.body_id(name) else {
            let known: Vec<&str> = model
                .bodies
                .iter()
                .filter(|b| b.surface.is_some())
                .map(|b| b.name.as_str())
                .collect();
            return Err(ContainerError::UnknownBody {
                index,
                name: name.clone(),
                known: if known.is_empty() {
                    "none has an outline".into()
                } else {
                    known.join(", ")
                },
            });
        };
        if model.bodies[id.0].surface.is_none() {
            return Err(ContainerError::NoOutline {
                index,
                name: name.clone(),
            });
        }
    }
    let interior = c.interior();
    let inf = &params.infill;
    let (u0, u1) = (
        interior.centre - 0.5 * inf.width,
        interior.centre + 0.5 * inf.width,
    );
    let base = interior.bottom + inf.bottom + inf.vertical_translation;
    for (name, world) in outlines_at_rest(model, &c.bodies) {
        if let Some(reach) = highest_over(&world, u0, u1)
            && reach > base
        {
            return Err(ContainerError::InfillInside { name, base, reach });
        }
    }
    Ok(())
}

// the highest point of a world polygon over the open strip u0 < u < u1 (None where the
// polygon meets the strip in no area: outside it or touching its side)
fn highest_over(world: &[Vec2], u0: f64, u1: f64) -> Option<f64> {
    let (lo, hi) = mbs_core::geometry::bounds(world);
    let (b, t) = (lo.y - 1.0, hi.y + 1.0);
    let strip = [
        Vec2::new(u0, b),
        Vec2::new(u1, b),
        Vec2::new(u1, t),
        Vec2::new(u0, t),
    ];
    let clipped = crate::narrow::oracle::clip_convex(world, &strip);
    if clipped.len() < 3 {
        return None;
    }
    let scale = (hi - lo).norm().max(f64::MIN_POSITIVE);
    if mbs_core::geometry::signed_area(&clipped).abs() <= 1e-12 * scale * scale {
        return None;
    }
    clipped.iter().map(|p| p.y).reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_touching_the_strip_from_outside_does_not_reach_over_it() {
        let wall = [
            Vec2::new(1.0, 0.0),
            Vec2::new(1.2, 0.0),
            Vec2::new(1.2, 0.7),
            Vec2::new(1.0, 0.7),
        ];
        assert_eq!(highest_over(&wall, -1.0, 1.0), None);
        let wedge = [
            Vec2::new(0.5, 0.0),
            Vec2::new(1.1, 0.0),
            Vec2::new(1.1, 0.4),
        ];
        let reach = highest_over(&wedge, -1.0, 0.8).unwrap();
        assert!((reach - 0.2).abs() < 1e-12, "{reach}");
    }
}
