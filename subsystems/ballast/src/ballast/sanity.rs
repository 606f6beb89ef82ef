//! The medium's physical checks of every accepted step (see `mbs_core::Sanity`): contact
//! depths, particle speeds and particles leaving the container.
//!
//! The limits are loose bounds on what a stable run of the model can produce, relative to the
//! particles' sizes and the model's own speeds, so that a correct run stays far below them
//! (the library's runs stay under a tenth of each; `docs/physics.md`, "Divergence checks")
//! while a diverging one, whose depths and speeds grow geometrically from step to step,
//! reaches them within a few steps:
//! - **depth**: a contact's depth at the last force evaluation over the smaller particle's
//!   bounding radius, at most [`DEPTH_LIMIT`] (a vertex that reached the other grain's centre
//!   is beyond anything a penalty spring models; the library's soft fills reach half of it in
//!   their hardest impacts);
//! - **speed**: a particle's fastest point, `|v| + |omega| r`, at most
//!   `SPEED_FACTOR (sqrt(2 g H) + 2 V_b + v_feed)`, with `H` the height from the floor to the
//!   highest particle top (at least the interior's height), `V_b` the fastest point of a
//!   main-system contact body and `v_feed` the feeding speed: a grain gains speed by falling
//!   and by being hit, and a contact gives back at most the speed of the impact that loaded
//!   it (not checked when all three are zero);
//! - **position**: a particle's centre at most `M` beyond the interior's sides or below its
//!   floor, `M` the larger of the interior's width and height and ten of the largest
//!   particles: the upward flight is bounded by the speed.

use super::Ballast;
use super::contacts::{BodyRef, PairType};
use crate::config::SurfaceRole;
use mbs_core::{Contactable, Coords, Sanity, Seen, StepContext, Unphysical};

/// The deepest a contact may be, over the smaller particle's bounding radius.
pub const DEPTH_LIMIT: f64 = 1.0;

/// How many times the speeds of free fall, of the bodies and of the feeding a particle may
/// reach.
pub const SPEED_FACTOR: f64 = 4.0;

/// The margin beyond the interior, in the largest particle diameters at least.
const MARGIN_DIAMETERS: f64 = 10.0;

impl Ballast {
    // the checks of an accepted step ending at `x`, the depths those of the last evaluation
    pub(super) fn physics_findings(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
    ) -> Sanity {
        let mut sanity = Sanity::default();
        if self.is_empty() {
            return sanity;
        }
        let mut each = [Sanity::default(), Sanity::default(), Sanity::default()];
        self.check_depths(env, &mut each[0]);
        self.check_motion(ctx, x, env, &mut each);
        for (k, s) in each.into_iter().enumerate() {
            self.worst_check[k] = self.worst_check[k].max(s.ratio());
            if let Some(w) = s.worst {
                sanity.consider(w);
            }
        }
        sanity
    }

    fn check_depths(&self, env: &dyn Contactable, sanity: &mut Sanity) {
        // the bounding radii from the hot array: the shapes' records are large and cold
        let hot = &self.particles.hot;
        let mut deepest: Option<(usize, f64)> = None;
        for (k, (c, r)) in self
            .frozen
            .contacts
            .iter()
            .zip(&self.frozen.results)
            .enumerate()
        {
            let size = [c.v, c.e]
                .iter()
                .filter_map(|b| match b {
                    BodyRef::Particle(i) => Some(hot[*i as usize].radius),
                    BodyRef::Body(_) => None,
                })
                .fold(f64::INFINITY, f64::min);
            let ratio = r.penetration / size;
            if deepest.is_none_or(|(_, d)| ratio > d) {
                deepest = Some((k, ratio));
            }
        }
        if let Some((k, ratio)) = deepest {
            let c = &self.frozen.contacts[k];
            sanity.consider(Unphysical {
                element: format!(
                    "the contact of {} on {}",
                    self.name_of(c.v, env),
                    self.name_of(c.e, env)
                ),
                quantity: "depth over the smaller particle's radius".into(),
                value: ratio,
                limit: DEPTH_LIMIT,
                unit: "",
                seen: Seen::LastEvaluation,
                hint: Some(format!(
                    "the grains meet faster than the contact's spring holds them apart: raise the \
                     frequency of {}, or lower the speed they meet with",
                    self.pair_key(c.pair)
                )),
            });
        }
    }

    fn check_motion(
        &self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        each: &mut [Sanity; 3],
    ) {
        let params = &self.model.params;
        let interior = params.interior();
        let hot = &self.particles.hot;
        let mut largest = 0.0f64;
        let mut top = f64::NEG_INFINITY;
        for (i, s) in hot.iter().enumerate() {
            largest = largest.max(s.radius);
            top = top.max(x.q[3 * i + 1] + s.radius);
        }
        let margin = (interior.u_hi - interior.u_lo)
            .max(interior.top - interior.bottom)
            .max(MARGIN_DIAMETERS * 2.0 * largest);
        let height = (top - interior.bottom)
            .max(interior.top - interior.bottom)
            .max(2.0 * largest);
        let bodies = env
            .contact_bodies()
            .iter()
            .map(|b| {
                // every outline point lies within this distance of the centre of mass
                let reach = b.outline.bounding_radius() + (b.com - b.frame.pos).norm();
                b.vel.norm() + b.omega.abs() * reach
            })
            .fold(0.0, f64::max);
        let feed = params.feeding.as_ref().map_or(0.0, |f| f.feed_speed.abs());
        let fall = (2.0 * ctx.gravity.norm() * height).sqrt();
        let speed_limit = SPEED_FACTOR * (fall + 2.0 * bodies + feed);
        let (mut fastest, mut fastest_speed) = (0, 0.0);
        let mut farthest: Option<(usize, f64, &'static str)> = None;
        for (i, s) in hot.iter().enumerate() {
            let (u, w) = (x.q[3 * i], x.q[3 * i + 1]);
            let (vu, vw, spin) = (x.v[3 * i], x.v[3 * i + 1], x.v[3 * i + 2].abs() * s.radius);
            // hypot is the costly part of this loop: only a particle whose bound could beat
            // the fastest so far pays for it (the bound is never below the speed, so the
            // fastest particle and its speed are those of the plain loop)
            if speed_bound(vu, vw) + spin > fastest_speed {
                let speed = vu.hypot(vw) + spin;
                if speed > fastest_speed {
                    (fastest, fastest_speed) = (i, speed);
                }
            }
            for (beyond, side) in [
                (interior.u_lo - u, "left of the interior"),
                (u - interior.u_hi, "right of the interior"),
                (interior.bottom - w, "below the floor"),
            ] {
                if beyond > 0.0 && farthest.is_none_or(|(_, b, _)| beyond > b) {
                    farthest = Some((i, beyond, side));
                }
            }
        }
        if speed_limit > 0.0 {
            each[1].consider(Unphysical {
                element: self.name_of(BodyRef::Particle(fastest as u32), env),
                quantity: "speed (its fastest point)".into(),
                value: fastest_speed,
                limit: speed_limit,
                unit: "m/s",
                seen: Seen::NewState,
                hint: None,
            });
        }
        if let Some((i, beyond, side)) = farthest {
            each[2].consider(Unphysical {
                element: self.name_of(BodyRef::Particle(i as u32), env),
                quantity: format!("distance {side}"),
                value: beyond,
                limit: margin,
                unit: "m",
                seen: Seen::NewState,
                hint: Some(
                    "the particle went through a wall or the floor: the contact with it is too \
                     soft for the speed it hit with"
                        .into(),
                ),
            });
        }
    }

    // a body of a contact as messages name it
    fn name_of(&self, b: BodyRef, env: &dyn Contactable) -> String {
        match b {
            BodyRef::Particle(i) => match self.particles.info.get(i as usize) {
                Some(info) => format!("particle {i} (id {})", info.id),
                None => format!("particle {i}"),
            },
            BodyRef::Body(k) => {
                let name = env
                    .contact_bodies()
                    .get(k as usize)
                    .and_then(|c| env.body_name(c.body));
                match name {
                    Some(n) => format!("body \"{n}\""),
                    None => format!("main-system body {k}"),
                }
            }
        }
    }

    // the model file's key of the contact constants a pair type uses, in backticks
    fn pair_key(&self, pair: PairType) -> String {
        let c = &self.model.params.contact;
        let (key, given) = match pair {
            PairType::Particle => return "`ballast.contact.particle`".into(),
            PairType::Body(SurfaceRole::VerticalWall) => {
                ("vertical_wall", c.vertical_wall.is_some())
            }
            PairType::Body(SurfaceRole::HorizontalWall) => {
                ("horizontal_wall", c.horizontal_wall.is_some())
            }
            PairType::Body(SurfaceRole::External) => ("external", c.external.is_some()),
        };
        if given {
            format!("`ballast.contact.{key}`")
        } else {
            format!(
                "`ballast.contact.particle` (which the {key} contacts use unless \
                 `ballast.contact.{key}` is given)"
            )
        }
    }
}

/// An upper bound of `u.hypot(w)` as computed (correctly rounded within one ulp): the sum of
/// the magnitudes is at least the true hypotenuse, and the factor covers both roundings; the
/// absolute term covers subnormal speeds.
#[inline]
fn speed_bound(u: f64, w: f64) -> f64 {
    (u.abs() + w.abs()) * (1.0 + 1e-15) + 1e-300
}

#[cfg(test)]
mod tests {
    use super::speed_bound;

    #[test]
    fn the_speed_bound_is_never_below_the_computed_hypotenuse() {
        // a seeded walk over magnitudes from subnormal to huge, with one component tiny
        let mut z: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            z
        };
        for _ in 0..200_000 {
            let (a, b) = (next(), next());
            let u = f64::from_bits(a >> 2) * if a & 1 == 0 { 1.0 } else { -1.0 };
            let w = match b % 3 {
                0 => u * 1e-9,
                1 => f64::from_bits(b >> 2),
                _ => u,
            };
            if u.is_finite() && w.is_finite() && u.hypot(w).is_finite() {
                assert!(speed_bound(u, w) >= u.hypot(w), "{u:e} {w:e}");
            }
        }
        assert!(speed_bound(0.0, 0.0) > 0.0);
        assert_eq!(speed_bound(3.0, 0.0).max(3.0), speed_bound(3.0, 0.0));
    }
}
