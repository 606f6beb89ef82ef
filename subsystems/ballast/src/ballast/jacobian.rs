//! The Jacobian of the particles' loads: `c_m M` and the ground layer's damping on the
//! diagonal, plus, per contact, the exact 6x6 blocks `c_k K + c_r R + c_s S` (block-diagonal
//! keeps the 3x3 diagonal blocks; `full` keeps the couplings; `S`, the sticking springs as
//! springs on the tangential motion, only for a linear analysis).

use super::Ballast;
use super::contacts::{BodyRef, Contact};
use super::loads::{Ground, body_states, twist};
use crate::contact;
use mbs_core::{Contactable, Coords, DofMap, JacobianSink, KrmCoeffs, Mat3, StepContext};
use rayon::prelude::*;

impl Ballast {
    /// Adds the blocks of the particles' loads at `x` to `sink`, the particles' coordinates
    /// starting at `offset`.
    pub(super) fn add_jacobian(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) {
        self.add_diagonal(x, &Ground::of(env), c, offset, sink);
        if c.ck == 0.0 && c.cr == 0.0 && c.cs == 0.0 {
            return;
        }
        self.update_poses(x.q, ctx.point);
        self.add_contact_blocks(ctx.h, x, env, c, offset, sink);
    }

    // mass and ground layer (on `ground`): diagonal; the drag's derivative by the particle's own
    // velocity is its damping whatever the bottom's motion, which is prescribed (no dofs); the
    // dependence on the particle's position through a rotating bottom's velocity field is left
    // out (the box only translates)
    fn add_diagonal(
        &self,
        x: Coords<'_>,
        ground: &Ground,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) {
        let layer = self.model.params.ground_layer.clone();
        let p = &self.particles;
        for i in 0..self.len() {
            let mut d = [c.cm * p.mass[i], c.cm * p.mass[i], c.cm * p.inertia[i]];
            if let Some(l) = &layer
                && ground.holds(x.q[3 * i + 1], l.height)
            {
                d[0] += c.cr * l.damping;
                d[1] += c.cr * l.damping;
                d[2] += c.cr * l.angular_damping;
            }
            for k in 0..3 {
                sink.add(offset + 3 * i + k, offset + 3 * i + k, d[k]);
            }
        }
    }

    // each contact's blocks for the step h (s), mapped to the particles' coordinates and the
    // main-system bodies' columns
    fn add_contact_blocks(
        &self,
        h: f64,
        x: Coords<'_>,
        env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) {
        let bodies = env.contact_bodies();
        let body_state = body_states(env);
        let law = &*self.model.law;
        let full = sink.is_full();
        let poses = &self.poses.poses;
        let state = |r: BodyRef| match r {
            BodyRef::Particle(i) => (poses[i as usize], twist(x.v, i as usize)),
            BodyRef::Body(b) => body_state[b as usize],
        };
        let blocks_of = |ct: &Contact| {
            let (pv, tv) = state(ct.v);
            let (pe, te) = state(ct.e);
            let (mut k, mut r) = ([0.0; 36], [0.0; 36]);
            contact::jacobian(
                law,
                &self.contact_constants(ct),
                &ct.geometry,
                &pv,
                &pe,
                &tv,
                &te,
                ct.history,
                h,
                &mut k,
                &mut r,
            );
            let mut s = [0.0; 36];
            if c.cs != 0.0 {
                contact::history_stiffness(
                    law,
                    &self.contact_constants(ct),
                    &ct.geometry,
                    &pv,
                    &pe,
                    &tv,
                    &te,
                    ct.history,
                    h,
                    &mut s,
                );
            }
            let blk = |r0: usize, c0: usize| {
                Mat3::from_fn(|i, j| {
                    let at = (r0 + i) * 6 + c0 + j;
                    c.ck * k[at] + c.cr * r[at] + c.cs * s[at]
                })
            };
            [blk(0, 0), blk(0, 3), blk(3, 0), blk(3, 3)]
        };
        let contacts = &self.frozen.contacts;
        let blocks: Vec<[Mat3; 4]> = if self.parallel.parallel(contacts.len()) {
            contacts
                .par_iter()
                .with_min_len(self.parallel.min_chunk(512))
                .map(blocks_of)
                .collect()
        } else {
            contacts.iter().map(blocks_of).collect()
        };
        let map = |b: BodyRef| match b {
            BodyRef::Particle(i) => DofMap::Dofs(offset + 3 * i as usize),
            BodyRef::Body(k) => DofMap::Columns(&bodies[k as usize].columns),
        };
        for (ct, bl) in contacts.iter().zip(&blocks) {
            let (mv, me) = (map(ct.v), map(ct.e));
            sink.add_mapped(mv, mv, &bl[0]);
            sink.add_mapped(me, me, &bl[3]);
            if full {
                sink.add_mapped(mv, me, &bl[1]);
                sink.add_mapped(me, mv, &bl[2]);
            }
        }
    }
}
