//! The loads of the particles: the contact forces at the evaluation point, each particle's
//! sum of them with gravity and the ground layer (as forces or as accelerations), the
//! reactions on the main-system bodies, and the measures read from the last evaluation
//! (force factor, body reactions, coordination).
//!
//! The ground layer (docs/physics.md §3.4) moves with the box: its level is `height` above
//! the bottom's current position and its drag acts on the velocity relative to the bottom
//! ([`Ground`]).

use super::Ballast;
use super::contacts::{BodyRef, Contact};
use crate::buffers::clear_with_room;
use crate::config::SurfaceRole;
use crate::contact::{self, Pose, Twist};
use mbs_core::{BodyLoads, ContactBody, Contactable, Coords, StepContext, Vec2, Wrench2};
use rayon::prelude::*;
use std::time::Instant;

/// What each particle's sum of loads becomes.
#[derive(Clone, Copy)]
pub(super) enum Sums {
    /// Added to the force vector (N, N m), as `Subsystem::load_forces` does.
    AddedToForces,
    /// Scaled by the inverse mass and inertia and written (m/s², rad/s²).
    Accelerations,
}

/// The velocity of particle `i` at the velocities `v`.
pub(super) fn twist(v: &[f64], i: usize) -> Twist {
    Twist {
        vel: Vec2::new(v[3 * i], v[3 * i + 1]),
        omega: v[3 * i + 2],
    }
}

/// The pose and velocity of every main-system body of the view.
pub(super) fn body_states(env: &dyn Contactable) -> Vec<(Pose<f64>, Twist)> {
    env.contact_bodies()
        .iter()
        .map(|cb| {
            (
                Pose::new(cb.com.x, cb.com.y, cb.frame.angle),
                Twist {
                    vel: cb.vel,
                    omega: cb.omega,
                },
            )
        })
        .collect()
}

/// The bottom that the ground layer sits on: the lowest horizontal-wall body of the view (the
/// box's bottom: the one whose outline reaches lowest, the first of them on a tie), or the
/// fixed world when the view has none.
///
/// Its displacement from the rest pose is its frame's origin: the box's bodies have their
/// frames at the world origin at rest (`hard_box.rs`), as has a fixed floor built the same way;
/// a horizontal wall whose frame lies elsewhere at rest lifts the layer by its frame's `w`.
/// A particle is in the layer when its centre is less than `height` above the bottom's
/// current level, and the drag acts on its velocity relative to the bottom's velocity field at
/// its centre. A bottom at rest (zero displacement, velocity and angular velocity) gives
/// exactly the arithmetic of the absolute drag, so a fixed box keeps its bits.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Ground {
    /// Vertical displacement of the bottom's frame origin from its rest pose (m).
    lift: f64,
    /// The bottom's centre of mass (m) and velocity, when it moves.
    motion: Option<(Vec2, Twist)>,
}

impl Ground {
    /// The bottom of the view `env` now.
    pub(super) fn of(env: &dyn Contactable) -> Ground {
        let mut lowest: Option<(f64, &ContactBody)> = None;
        for cb in env.contact_bodies() {
            if SurfaceRole::from_tag(&cb.tag) != Some(SurfaceRole::HorizontalWall) {
                continue;
            }
            let reach = cb
                .outline
                .vertices()
                .iter()
                .map(|p| cb.frame.transform_point(*p).y)
                .fold(f64::INFINITY, f64::min);
            if lowest.is_none_or(|(r, _)| reach < r) {
                lowest = Some((reach, cb));
            }
        }
        match lowest {
            None => Ground::default(),
            Some((_, cb)) => Ground {
                lift: cb.frame.pos.y,
                motion: (cb.vel != Vec2::zeros() || cb.omega != 0.0).then_some((
                    cb.com,
                    Twist {
                        vel: cb.vel,
                        omega: cb.omega,
                    },
                )),
            },
        }
    }

    /// True when a particle centre at the level `w` (m) is in a layer `height` (m) thick.
    #[inline]
    pub(super) fn holds(&self, w: f64, height: f64) -> bool {
        w - self.lift < height
    }

    /// The velocity (m/s) and angular velocity (rad/s) of a particle at `p` (m) relative to
    /// the bottom.
    #[inline]
    fn relative(&self, p: Vec2, vel: Vec2, omega: f64) -> (Vec2, f64) {
        match &self.motion {
            None => (vel, omega),
            Some((com, t)) => {
                let r = p - com;
                let field = t.vel + Vec2::new(-r.y, r.x) * t.omega;
                (vel - field, omega - t.omega)
            }
        }
    }
}

impl Ballast {
    /// Computes the contact forces at `x`, each particle's sum of them with gravity and the
    /// ground layer into `out` (as `sums` says), and the reactions on the main-system bodies
    /// into `loads`.
    pub(super) fn sum_loads(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        out: &mut [f64],
        loads: &mut BodyLoads,
        sums: Sums,
    ) {
        let started = Instant::now();
        self.update_poses(x.q, ctx.point);
        self.evaluate_contacts(ctx.h, x, env);
        self.sum_per_particle(ctx.gravity, &Ground::of(env), x, out, sums);
        self.add_reactions(env.contact_bodies(), loads);
        self.phase_times.forces += started.elapsed().as_secs_f64();
        self.phase_times.force_evaluations += 1;
    }

    // the forces of every contact at x, for the step h (s), in contact order
    fn evaluate_contacts(&mut self, h: f64, x: Coords<'_>, env: &dyn Contactable) {
        let body_state = body_states(env);
        let law = &*self.model.law;
        let poses = &self.poses.poses;
        let state = |r: BodyRef| match r {
            BodyRef::Particle(i) => (poses[i as usize], twist(x.v, i as usize)),
            BodyRef::Body(b) => body_state[b as usize],
        };
        let mut results = std::mem::take(&mut self.frozen.results);
        let this = &*self;
        let evaluate = |c: &Contact| {
            let (pv, tv) = state(c.v);
            let (pe, te) = state(c.e);
            contact::forces(
                law,
                &this.contact_constants(c),
                &c.geometry,
                &pv,
                &pe,
                &tv,
                &te,
                c.history,
                h,
            )
        };
        let contacts = &self.frozen.contacts;
        clear_with_room(&mut results, contacts.len());
        if self.parallel.parallel(contacts.len()) {
            contacts
                .par_iter()
                .with_min_len(self.parallel.min_chunk(512))
                .map(evaluate)
                .collect_into_vec(&mut results);
        } else {
            results.extend(contacts.iter().map(evaluate));
        }
        self.frozen.results = results;
    }

    // each particle sums its own contacts in contact order, then gravity `g` (m/s²) and the
    // ground layer on `ground`: the same bits on any number of threads
    fn sum_per_particle(
        &self,
        g: Vec2,
        ground: &Ground,
        x: Coords<'_>,
        out: &mut [f64],
        sums: Sums,
    ) {
        let layer = self.model.params.ground_layer.clone();
        let set = &self.frozen;
        let (start, incidence, results) = (&set.incidence_start, &set.incidence, &set.results);
        let p = &self.particles;
        let (hot, mass) = (&p.hot, &p.mass);
        let (im, ij) = (&p.inv_mass, &p.inv_inertia);
        let per_particle = |(i, out): (usize, &mut [f64])| {
            // the same additions in the same order either way: a sum that starts at +0.0 is
            // the force that `f +=` makes of a cleared vector
            let mut fi = match sums {
                Sums::AddedToForces => [out[0], out[1], out[2]],
                Sums::Accelerations => [0.0; 3],
            };
            for &(k, on_v) in &incidence[start[i] as usize..start[i + 1] as usize] {
                let r = &results[k as usize];
                let w = if on_v { r.on_v } else { r.on_e() };
                fi[0] += w[0];
                fi[1] += w[1];
                fi[2] += w[2];
            }
            if hot[i].fed {
                fi[0] += mass[i] * g.x;
                fi[1] += mass[i] * g.y;
            }
            if let Some(l) = &layer
                && ground.holds(x.q[3 * i + 1], l.height)
            {
                let (vel, omega) = ground.relative(
                    Vec2::new(x.q[3 * i], x.q[3 * i + 1]),
                    Vec2::new(x.v[3 * i], x.v[3 * i + 1]),
                    x.v[3 * i + 2],
                );
                fi[0] -= l.damping * vel.x;
                fi[1] -= l.damping * vel.y;
                fi[2] -= l.angular_damping * omega;
            }
            match sums {
                Sums::AddedToForces => out.copy_from_slice(&fi),
                Sums::Accelerations => {
                    out[0] = fi[0] * im[i];
                    out[1] = fi[1] * im[i];
                    out[2] = fi[2] * ij[i];
                }
            }
        };
        if self.parallel.parallel(self.len()) {
            out.par_chunks_mut(3)
                .enumerate()
                .with_min_len(self.parallel.min_chunk(1024))
                .for_each(per_particle);
        } else {
            out.chunks_mut(3).enumerate().for_each(per_particle);
        }
    }

    // the reactions of the contacts on the main-system bodies, into `loads`
    fn add_reactions(&self, bodies: &[ContactBody], loads: &mut BodyLoads) {
        let set = &self.frozen;
        for &k in &set.body_contacts {
            let (c, r) = (&set.contacts[k as usize], &set.results[k as usize]);
            for (b, w) in [(c.v, r.on_v), (c.e, r.on_e())] {
                if let BodyRef::Body(j) = b {
                    loads.add(
                        bodies[j as usize].body,
                        Wrench2 {
                            force: Vec2::new(w[0], w[1]),
                            moment: w[2],
                        },
                    );
                }
            }
        }
    }

    /// Sum of contact force magnitudes on each particle at the last evaluation (N): the
    /// "force factor" of the colour channels.
    pub fn force_factor(&self) -> Vec<f64> {
        let mut ff = vec![0.0; self.len()];
        for (c, r) in self.frozen.contacts.iter().zip(&self.frozen.results) {
            let mag = (r.law.normal * r.law.normal + r.law.tangential * r.law.tangential).sqrt();
            for b in [c.v, c.e] {
                if let BodyRef::Particle(i) = b {
                    ff[i as usize] += mag;
                }
            }
        }
        ff
    }

    /// Resultant contact wrench of the particles on each main-system body of the view, in the
    /// order of [`Contactable::contact_bodies`], at the last evaluation (N, N m, per thickness).
    pub fn body_reactions(&self, nbodies: usize) -> Vec<Wrench2> {
        let mut w = vec![Wrench2::ZERO; nbodies];
        for (c, r) in self.frozen.contacts.iter().zip(&self.frozen.results) {
            for (b, g) in [(c.v, r.on_v), (c.e, r.on_e())] {
                if let BodyRef::Body(k) = b
                    && (k as usize) < nbodies
                {
                    w[k as usize] += Wrench2 {
                        force: Vec2::new(g[0], g[1]),
                        moment: g[2],
                    };
                }
            }
        }
        w
    }

    /// Number of particle–particle pairs in contact (with at least one loaded point), and the
    /// mean coordination number `2 pairs / particles`.
    pub fn coordination(&self) -> (usize, f64) {
        let mut pairs: Vec<(u32, u32)> = self
            .frozen
            .contacts
            .iter()
            .zip(&self.frozen.results)
            .filter(|(_, r)| r.law.normal > 0.0)
            .filter_map(|(c, _)| match (c.v, c.e) {
                (BodyRef::Particle(a), BodyRef::Particle(b)) => Some((a.min(b), a.max(b))),
                _ => None,
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let n = self.len().max(1);
        (pairs.len(), 2.0 * pairs.len() as f64 / n as f64)
    }

    /// Number of contact points carrying force at the last evaluation.
    pub fn loaded_contacts(&self) -> usize {
        self.frozen
            .results
            .iter()
            .filter(|r| r.law.normal > 0.0)
            .count()
    }
}

impl Ballast {
    /// Number of contact points carrying force on each main-system body of the view, in the
    /// order of [`Contactable::contact_bodies`], at the last evaluation.
    pub fn body_contacts(&self, nbodies: usize) -> Vec<usize> {
        let mut n = vec![0usize; nbodies];
        for (c, r) in self.frozen.contacts.iter().zip(&self.frozen.results) {
            if r.law.normal <= 0.0 {
                continue;
            }
            for b in [c.v, c.e] {
                if let BodyRef::Body(k) = b
                    && (k as usize) < nbodies
                {
                    n[k as usize] += 1;
                }
            }
        }
        n
    }
}
