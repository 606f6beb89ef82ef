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
use super::particles::HotParticle;
use crate::config::SurfaceRole;
use crate::container::Interior;
use mbs_core::{Contactable, Coords, Sanity, Seen, StepContext, Unphysical};
use rayon::prelude::*;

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
        // one pass over the particles, in chunks on all threads for a large medium, joined in
        // particle order so that every figure is the single-threaded pass's
        let n = self.len();
        let hot = &self.particles.hot;
        let scan = |range: std::ops::Range<usize>| MotionScan::of(hot, x, &interior, range);
        let m = if self.parallel.parallel(n) {
            let chunk = self.parallel.min_chunk(8192);
            (0..n.div_ceil(chunk))
                .into_par_iter()
                .map(|c| scan(c * chunk..((c + 1) * chunk).min(n)))
                .reduce(MotionScan::default, MotionScan::then)
        } else {
            scan(0..n)
        };
        let (largest, top) = (m.largest, m.top);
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
        let ((fastest, fastest_speed), farthest) = (m.fastest, m.farthest);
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

/// What the motion checks need of a run of particles: the largest bounding radius, the highest
/// particle top, the fastest particle and the one farthest outside the interior, each the first
/// in particle order on a tie.
#[derive(Clone, Copy)]
struct MotionScan {
    /// Largest bounding radius (m).
    largest: f64,
    /// Highest `w + radius` (m).
    top: f64,
    /// The fastest particle and the speed of its fastest point (m/s); (0, 0) when none moves.
    fastest: (usize, f64),
    /// The particle farthest outside the interior, how far (m) and on which side.
    farthest: Option<(usize, f64, &'static str)>,
}

impl Default for MotionScan {
    fn default() -> Self {
        MotionScan {
            largest: 0.0,
            top: f64::NEG_INFINITY,
            fastest: (0, 0.0),
            farthest: None,
        }
    }
}

impl MotionScan {
    // the particles `range` of the hot records `hot` at `x`
    fn of(
        hot: &[HotParticle],
        x: Coords<'_>,
        interior: &Interior,
        range: std::ops::Range<usize>,
    ) -> Self {
        let mut m = MotionScan::default();
        for i in range {
            let r = hot[i].radius;
            let (u, w) = (x.q[3 * i], x.q[3 * i + 1]);
            m.largest = m.largest.max(r);
            m.top = m.top.max(w + r);
            let (vu, vw, spin) = (x.v[3 * i], x.v[3 * i + 1], x.v[3 * i + 2].abs() * r);
            // hypot is the costly part of this loop: only a particle that may beat the
            // fastest so far pays for it
            if may_exceed(vu, vw, spin, m.fastest.1) {
                let speed = vu.hypot(vw) + spin;
                if speed > m.fastest.1 {
                    m.fastest = (i, speed);
                }
            }
            for (beyond, side) in [
                (interior.u_lo - u, "left of the interior"),
                (u - interior.u_hi, "right of the interior"),
                (interior.bottom - w, "below the floor"),
            ] {
                if beyond > 0.0 && m.farthest.is_none_or(|(_, b, _)| beyond > b) {
                    m.farthest = Some((i, beyond, side));
                }
            }
        }
        m
    }

    // this run's scan followed by the next run's, as one pass over both would find
    fn then(self, next: MotionScan) -> MotionScan {
        MotionScan {
            largest: self.largest.max(next.largest),
            top: self.top.max(next.top),
            fastest: if next.fastest.1 > self.fastest.1 {
                next.fastest
            } else {
                self.fastest
            },
            farthest: match (self.farthest, next.farthest) {
                (Some(a), Some(b)) if b.1 > a.1 => Some(b),
                (None, b) => b,
                (a, _) => a,
            },
        }
    }
}

/// Whether `u.hypot(w) + spin`, as computed, may exceed `best` (m/s, >= 0): never false when it
/// does. A test on squares with room for every rounding (of the hypotenuse, within one ulp, of
/// the sum with `spin`, of the squares), and true outright below 1e-150 m/s, where the squares
/// lose their digits.
#[inline]
fn may_exceed(u: f64, w: f64, spin: f64, best: f64) -> bool {
    let room = best - spin - best * 1e-15;
    if !(room > 1e-150) {
        return true;
    }
    u * u + w * w > room * room * (1.0 - 1e-14)
}

#[cfg(test)]
mod tests {
    use super::{Coords, HotParticle, Interior, MotionScan, may_exceed};

    // the scan in chunks of any size, joined in order, finds what one pass finds, ties and
    // particles outside the interior included
    #[test]
    fn a_motion_scan_in_chunks_joined_in_order_is_the_single_pass() {
        let n = 500;
        let hot: Vec<HotParticle> = (0..n)
            .map(|i| HotParticle {
                radius: 0.01 + 0.001 * (i % 7) as f64,
                disk: i % 2 == 0,
                fed: true,
            })
            .collect();
        let (mut q, mut v) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
        for i in 0..n {
            let k = (i * 37 % 101) as f64;
            q[3 * i] = -0.6 + 1.2 * k / 100.0;
            q[3 * i + 1] = -0.05 + 0.5 * ((i * 53 % 97) as f64) / 96.0;
            v[3 * i] = 0.01 * k;
            v[3 * i + 1] = -0.02 * k;
            v[3 * i + 2] = (i % 3) as f64;
            // a tie: every particle whose k is 100 moves at 5 m/s, the fastest
            if k == 100.0 {
                (v[3 * i], v[3 * i + 1], v[3 * i + 2]) = (3.0, -4.0, 0.0);
            }
        }
        let interior = Interior {
            centre: 0.0,
            u_lo: -0.5,
            u_hi: 0.5,
            bottom: 0.0,
            top: 2.0,
        };
        let x = Coords { q: &q, v: &v };
        let one = MotionScan::of(&hot, x, &interior, 0..n);
        assert_eq!(
            one.fastest,
            (30, 5.0),
            "the first of the tied: 30, 131, 232, ..."
        );
        assert!(one.farthest.is_some());
        for chunk in [1, 7, 64, 499] {
            let joined = (0..n.div_ceil(chunk))
                .map(|c| MotionScan::of(&hot, x, &interior, c * chunk..((c + 1) * chunk).min(n)))
                .fold(MotionScan::default(), MotionScan::then);
            assert_eq!(joined.fastest, one.fastest, "{chunk}");
            assert_eq!(joined.farthest, one.farthest, "{chunk}");
            assert_eq!(joined.largest.to_bits(), one.largest.to_bits());
            assert_eq!(joined.top.to_bits(), one.top.to_bits());
        }
    }

    #[test]
    fn the_speed_filter_never_skips_a_particle_that_is_faster() {
        // a seeded walk over speeds from subnormal to huge, spins and bests near the speed
        let mut z: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            z
        };
        let mut checked = 0;
        for _ in 0..400_000 {
            let (a, b, c) = (next(), next(), next());
            let u = f64::from_bits(a >> 2) * if a & 1 == 0 { 1.0 } else { -1.0 };
            let w = match b % 3 {
                0 => u * 1e-9,
                1 => f64::from_bits(b >> 2),
                _ => u,
            };
            let spin = match c % 3 {
                0 => 0.0,
                1 => u.abs() * 1e3,
                _ => u.abs() * (c % 1000) as f64 * 1e-3,
            };
            let speed = u.hypot(w) + spin;
            if !speed.is_finite() {
                continue;
            }
            // a best just below, at and just above the speed
            for best in [
                speed * (1.0 - 1e-15),
                speed,
                speed * (1.0 + 1e-15),
                speed * 0.5,
            ] {
                if speed > best {
                    assert!(
                        may_exceed(u, w, spin, best),
                        "{u:e} {w:e} {spin:e} {best:e}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 100_000);
        // and it does skip a clearly slower particle
        assert!(!may_exceed(0.3, 0.4, 0.1, 1.0));
        assert!(may_exceed(0.3, 0.4, 0.1, 0.55));
    }
}
