//! The pose cache: each particle's position and the sine and cosine of its angle, made once
//! per evaluation point and shared by the detection and the force evaluations.

use super::Ballast;
use super::particles::HotParticle;
use crate::contact::Pose;
use crate::dual::V2;
use crate::narrow;
use mbs_core::Vec2;
use rayon::prelude::*;

/// The poses of the particles (workspace: rebuilt from the coordinates).
#[derive(Default)]
pub(super) struct PoseCache {
    /// The pose of each particle (m; a disk's rotation is left out).
    pub(super) poses: Vec<Pose<f64>>,
    /// The angle each pose was made from (rad; NaN: none), so that the sine and cosine are
    /// computed only when it changes.
    pub(super) phi: Vec<f64>,
    /// The evaluation point the poses were made at (`StepContext::point`; 0: none).
    pub(super) point: u64,
}

impl PoseCache {
    /// Forgets the evaluation point: the next update compares the coordinates.
    pub(super) fn invalidate(&mut self) {
        self.point = 0;
    }

    /// Forgets every pose (they may belong to other shapes after a restore).
    pub(super) fn forget(&mut self) {
        self.phi.clear();
        self.point = 0;
    }

    /// Sizes the cache for `n` particles; a new entry matches no coordinates (NaN angle).
    pub(super) fn fit(&mut self, n: usize) {
        if self.poses.len() != n || self.phi.len() != n {
            self.poses.clear();
            self.poses.resize(n, Pose::new(f64::NAN, f64::NAN, 0.0));
            self.phi.clear();
            self.phi.resize(n, f64::NAN);
        }
    }

    /// The placement of particle `i` for the narrow phase (its cached rotation).
    #[inline]
    pub(super) fn frame(&self, i: usize) -> narrow::Frame {
        let p = &self.poses[i];
        narrow::Frame {
            pos: Vec2::new(p.pos.x, p.pos.y),
            sin: p.s,
            cos: p.c,
        }
    }
}

/// Makes the pose `p` of a particle at its coordinates `now` (u, w, phi); `phi` is the angle
/// its pose was made from, and the sine and cosine are computed only when the angle has
/// changed.
#[inline]
pub(super) fn update_pose(hot: &HotParticle, now: &[f64], phi: &mut f64, p: &mut Pose<f64>) {
    let (x, y, angle) = (now[0], now[1], now[2]);
    if hot.disk {
        // a disk's contact geometry never uses its rotation
        *p = Pose {
            pos: V2::new(x, y),
            c: 1.0,
            s: 0.0,
        };
    } else if phi.to_bits() == angle.to_bits() {
        p.pos = V2::new(x, y);
    } else {
        *p = Pose::new(x, y, angle);
    }
    *phi = angle;
}

impl Ballast {
    // the poses at q: one sine and cosine per particle per evaluation point (the detection,
    // which makes them in its pass over the boxes, and the force evaluation of an explicit
    // step share them), and none for a particle whose angle has not changed
    pub(super) fn update_poses(&mut self, q: &[f64], point: u64) {
        let n = self.len();
        let cache = &mut self.poses;
        // a second call at the same point (the forces after the detection) finds the poses
        // made; without a point, it compares the coordinates with those of the poses, bit for
        // bit (0.0 and -0.0 give other sines)
        if point != 0 && point == cache.point && cache.poses.len() == n {
            return;
        }
        cache.point = point;
        cache.fit(n);
        let par = self.parallel;
        let (poses, phis) = (&cache.poses, &cache.phi);
        let same = |i: usize| {
            let p = &poses[i];
            p.pos.x.to_bits() == q[3 * i].to_bits()
                && p.pos.y.to_bits() == q[3 * i + 1].to_bits()
                && phis[i].to_bits() == q[3 * i + 2].to_bits()
        };
        if point == 0
            && if par.parallel(n) {
                (0..n)
                    .into_par_iter()
                    .with_min_len(par.min_chunk(8192))
                    .all(same)
            } else {
                (0..n).all(same)
            }
        {
            return;
        }
        // one pass (on all threads for large media)
        let (parallel, chunk) = (par.parallel(n), par.min_chunk(2048));
        let hot = &self.particles.hot;
        let update = |(i, (p, phi)): (usize, (&mut Pose<f64>, &mut f64))| {
            update_pose(&hot[i], &q[3 * i..3 * i + 3], phi, p);
        };
        if parallel {
            cache
                .poses
                .par_iter_mut()
                .zip(cache.phi.par_iter_mut())
                .enumerate()
                .with_min_len(chunk)
                .for_each(update);
        } else {
            cache
                .poses
                .iter_mut()
                .zip(cache.phi.iter_mut())
                .enumerate()
                .for_each(update);
        }
    }
}
