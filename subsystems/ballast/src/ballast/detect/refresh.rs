//! The broad phase's refresh: one pass over the particles makes their poses, finds the fat
//! boxes that no longer hold their particle and the particles near a main-system body, and
//! the sweep-and-prune updates its pairs for the moved boxes.

use super::bodies::PlacedBodies;
use crate::ballast::Ballast;
use crate::ballast::poses::update_pose;
use crate::broad_phase::Aabb;
use crate::contact::Pose;
use mbs_core::{Coords, StepContext, Vec2};
use rayon::prelude::*;

// a refreshed box is stretched along the velocity by the travel of this many steps
const STEPS_AHEAD: f64 = 8.0;

impl Ballast {
    /// Refreshes the fat boxes that no longer contain their particle at `x`: the box is the
    /// tight one grown by the margin and stretched along the velocity by the travel of a few
    /// steps, so that fast particles are re-sorted less often. The same pass makes the poses
    /// of the evaluation point and lists the particles whose box (as it is after the refresh)
    /// overlaps one of the `bodies`.
    pub(super) fn refresh_boxes(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        bodies: &PlacedBodies,
    ) {
        let n = self.len();
        let margin = self.model.params.aabb_margin;
        let body_boxes = bodies.boxes.as_slice();
        self.poses.fit(n);
        let boxes = self.state.broad.boxes();
        let hot = &self.particles.hot;
        // one pass over the particles (from `start` on, as many as `poses` holds)
        let check = |start: usize,
                     poses: &mut [Pose<f64>],
                     phis: &mut [f64],
                     out: &mut Vec<(usize, Aabb)>,
                     near: &mut Vec<u32>| {
            for (k, (p, phi)) in poses.iter_mut().zip(phis).enumerate() {
                let i = start + k;
                update_pose(&hot[i], &x.q[3 * i..3 * i + 3], phi, p);
                let c = Vec2::new(x.q[3 * i], x.q[3 * i + 1]);
                let r = Vec2::new(hot[i].radius, hot[i].radius);
                let tight = Aabb {
                    min: c - r,
                    max: c + r,
                };
                let mut now = boxes[i];
                // a position that is not finite keeps its box (the step is refused when
                // it ends, and the sweep-and-prune never sorts a NaN)
                if !now.contains(&tight) && c.x.is_finite() && c.y.is_finite() {
                    let mut fat = tight.inflated(margin * hot[i].radius);
                    let travel = Vec2::new(x.v[3 * i], x.v[3 * i + 1]) * (STEPS_AHEAD * ctx.h);
                    if travel.x.is_finite() && travel.y.is_finite() {
                        fat.min += travel.inf(&Vec2::zeros());
                        fat.max += travel.sup(&Vec2::zeros());
                    }
                    out.push((i, fat));
                    now = fat;
                }
                if body_boxes.iter().any(|b| now.overlaps(b)) {
                    near.push(i as u32);
                }
            }
        };
        let work = &mut self.work;
        let (poses, phis) = (&mut self.poses.poses, &mut self.poses.phi);
        work.moved.clear();
        work.near_bodies.clear();
        if self.parallel.parallel(n) {
            // in chunks on all threads, joined in particle order
            let size = (n / (4 * rayon::current_num_threads())).max(self.parallel.min_chunk(4096));
            work.moved_parts.resize_with(n.div_ceil(size), Vec::new);
            work.near_parts.resize_with(n.div_ceil(size), Vec::new);
            poses
                .par_chunks_mut(size)
                .zip(phis.par_chunks_mut(size))
                .zip(work.moved_parts.par_iter_mut())
                .zip(work.near_parts.par_iter_mut())
                .enumerate()
                .for_each(|(k, (((poses, phis), out), near))| {
                    out.clear();
                    near.clear();
                    check(k * size, poses, phis, out, near);
                });
            for (p, b) in work.moved_parts.iter().zip(&work.near_parts) {
                work.moved.extend_from_slice(p);
                work.near_bodies.extend_from_slice(b);
            }
        } else {
            check(0, poses, phis, &mut work.moved, &mut work.near_bodies);
        }
        self.poses.point = ctx.point;
        self.state.broad.update_many(&self.work.moved);
    }
}
