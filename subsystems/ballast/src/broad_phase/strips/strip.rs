//! One strip of the striped broad phase: a sweep-and-prune over the boxes that reach the strip,
//! numbered locally, whose entries die when their box leaves and come back when it returns.

use super::super::pairs::PairHasher;
use super::super::{Aabb, SweepAndPrune};
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

type IndexMap = HashMap<u32, u32, BuildHasherDefault<PairHasher>>;

/// One strip: a sweep-and-prune over its members, numbered locally.
#[derive(Clone, Debug, Default)]
pub(super) struct Strip {
    pub(super) sap: SweepAndPrune,
    // local -> global proxy (u32::MAX for an entry of a proxy that was removed)
    pub(super) global: Vec<u32>,
    // local -> a member now (dead entries keep their last box in the lists)
    pub(super) alive: Vec<bool>,
    // global -> local, for live and dead entries (empty while `identity`)
    pub(super) local_of: IndexMap,
    pub(super) dead: usize,
    // every entry is live and local l is global l (a medium of one strip): no map is kept,
    // and the strip's pairs are the global pairs
    pub(super) identity: bool,
    // this update's work, by global proxy (scratch)
    pub(super) leaving: Vec<u32>,
    pub(super) entering: Vec<(u32, Aabb)>,
    pub(super) moving: Vec<(u32, Aabb)>,
    // the same, by local proxy (scratch)
    local_moves: Vec<(usize, Aabb)>,
}

impl Strip {
    pub(super) fn from_members(members: &[u32], boxes: &[Aabb]) -> Strip {
        let local_boxes: Vec<Aabb> = members.iter().map(|&g| boxes[g as usize]).collect();
        let mut sap = SweepAndPrune::new();
        sap.rebuild(&local_boxes);
        let mut strip = Strip {
            sap,
            global: members.to_vec(),
            alive: vec![true; members.len()],
            identity: true,
            ..Strip::default()
        };
        if !members.iter().enumerate().all(|(l, &g)| g as usize == l) {
            strip.leave_identity();
        }
        strip
    }

    // the local entry of global proxy `g`, live or dead
    pub(super) fn local(&self, g: u32) -> Option<u32> {
        if self.identity {
            ((g as usize) < self.global.len()).then_some(g)
        } else {
            self.local_of.get(&g).copied()
        }
    }

    // starts keeping the map from global to local proxies
    pub(super) fn leave_identity(&mut self) {
        if self.identity {
            self.identity = false;
            self.local_of = self
                .global
                .iter()
                .enumerate()
                .filter(|&(_, &g)| g != u32::MAX)
                .map(|(l, &g)| (g, l as u32))
                .collect();
        }
    }

    pub(super) fn has_work(&self) -> bool {
        !(self.leaving.is_empty() && self.entering.is_empty() && self.moving.is_empty())
    }

    // applies this update's work; returns the swaps done and whether the strip's effective
    // pair set may have changed
    pub(super) fn apply(&mut self) -> (u64, bool) {
        let before = (self.sap.pair_changes(), self.sap.swaps);
        let mut membership_changed = false;
        if !self.leaving.is_empty() {
            self.leave_identity();
        }
        for &g in &self.leaving {
            let l = self.local_of[&g] as usize;
            debug_assert!(self.alive[l], "proxy {g} left a strip twice");
            self.alive[l] = false;
            self.dead += 1;
            membership_changed = true;
        }
        self.leaving.clear();
        let mut moves = std::mem::take(&mut self.local_moves);
        moves.clear();
        for k in 0..self.moving.len() {
            let (g, b) = self.moving[k];
            let l = self.local(g).expect("a moving member has an entry");
            moves.push((l as usize, b));
        }
        self.moving.clear();
        // a box coming back to a strip it once left moves from where it was left
        let mut fresh = 0;
        for k in 0..self.entering.len() {
            let (g, b) = self.entering[k];
            if let Some(l) = self.local(g) {
                self.alive[l as usize] = true;
                self.dead -= 1;
                moves.push((l as usize, b));
            } else {
                self.entering[fresh] = (g, b);
                fresh += 1;
            }
            membership_changed = true;
        }
        self.entering.truncate(fresh);
        // many moves: one sorting pass; a few: one proxy at a time
        if moves.len() > self.sap.len() / 8 {
            self.sap.update_many(&moves);
        } else {
            for &(l, b) in &moves {
                self.sap.update(l, b);
            }
        }
        self.local_moves = moves;
        for k in 0..self.entering.len() {
            let (g, b) = self.entering[k];
            let l = self.sap.push(b) as u32;
            self.global.push(g);
            self.alive.push(true);
            if l != g {
                self.leave_identity();
            }
            if !self.identity {
                self.local_of.insert(g, l);
            }
        }
        self.entering.clear();
        // judged before a compaction, whose fresh lists count their changes from scratch
        let changed = membership_changed || self.sap.pair_changes() != before.0;
        if self.dead > 16 + (self.global.len() - self.dead) / 4 {
            self.compact();
        }
        (self.sap.swaps - before.1, changed)
    }

    // rebuilds the strip from its live entries, in their local order
    fn compact(&mut self) {
        let boxes = self.sap.boxes();
        let live: Vec<(u32, Aabb)> = (0..self.global.len())
            .filter(|&l| self.alive[l])
            .map(|l| (self.global[l], boxes[l]))
            .collect();
        let local_boxes: Vec<Aabb> = live.iter().map(|&(_, b)| b).collect();
        let swaps = self.sap.swaps;
        self.sap = SweepAndPrune::new();
        self.sap.rebuild(&local_boxes);
        self.sap.swaps = swaps;
        self.global = live.iter().map(|&(g, _)| g).collect();
        self.alive = vec![true; live.len()];
        self.dead = 0;
        self.identity = true;
        self.local_of.clear();
        if !self
            .global
            .iter()
            .enumerate()
            .all(|(l, &g)| g as usize == l)
        {
            self.leave_identity();
        }
    }

    // the strip's live pairs, in global proxies with the lower one first
    pub(super) fn live_pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.sap.pairs().iter().filter_map(|&(a, b)| {
            let (a, b) = (a as usize, b as usize);
            (self.alive[a] && self.alive[b]).then(|| {
                let (ga, gb) = (self.global[a], self.global[b]);
                (ga.min(gb), ga.max(gb))
            })
        })
    }
}
