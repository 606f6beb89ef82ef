//! Sweep-and-prune in vertical strips (a "multi-SAP"), so that no sorted list is wider than a
//! strip.
//!
//! One sweep-and-prune over a whole medium sorts every box on the vertical axis: a box that
//! moves up or down passes the endpoints of every box at the heights it crosses, across the
//! whole width. In a medium 300 grains wide that is ten times the work of one 30 wide, so
//! the cost per particle grows with the width. Here the plane is cut into vertical strips a
//! few dozen boxes wide, each with its own two-axis sweep-and-prune:
//!
//! ```text
//!        strip 0      strip 1      strip 2            a box is a member of every strip its
//!   -inf ... | x0 + w ...  | x0 + 2w ... +inf         x interval reaches; two boxes that
//!        [a]      [b][c]  [d]     [e]                 overlap share the strip that holds
//!                     [   f   ]                       their common part, so the union of
//!   members:  {a, b}    {c, d, f}    {e, f}           the strips' pairs is the pair set
//! ```
//!
//! The first strip reaches to -infinity and the last to +infinity, so any box belongs to one
//! or more strips. A pair that shares two strips is found twice and counted once.
//!
//! A box that leaves a strip is not taken out of that strip's lists (which costs a pass over
//! them): its entry is marked dead, stays where it is, and comes back to life if the box
//! returns, which is what a box jittering on a strip boundary does. A strip whose dead
//! entries outnumber sixteen plus a quarter of its live ones is rebuilt from the live ones.
//!
//! The pair set is a function of the boxes alone (every strip keeps exactly its overlapping
//! members), so neither the strip layout nor the order of updates changes it, and the ordered
//! pairs handed to the narrow phase are the same on any number of threads. The layout is
//! workspace: it is chosen again from the boxes whenever the medium has doubled since the
//! last choice, and after a restore.

use super::{Aabb, PairHasher, SweepAndPrune};
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// The width of a strip, in mean box widths: wide enough that few boxes lie on a boundary and
/// that the issue's 30-grain column is one strip (whose pairs need no merging: 24 boxes cost
/// it 5-10 %), narrow enough that a vertical list holds a few dozen boxes per height (24 and
/// 48 give the same cost at 300 grains across).
pub const STRIP_BOXES: f64 = 48.0;

/// No layout has more strips than this (a medium of outliers keeps a bounded structure).
const MAX_STRIPS: usize = 4096;

/// Below this many proxies one strip does (more would only add boundaries).
pub const SPLIT_FROM: usize = 256;

type IndexMap = HashMap<u32, u32, BuildHasherDefault<PairHasher>>;

/// One strip: a sweep-and-prune over its members, numbered locally.
#[derive(Clone, Debug, Default)]
struct Strip {
    sap: SweepAndPrune,
    // local -> global proxy (u32::MAX for an entry of a proxy that was removed)
    global: Vec<u32>,
    // local -> a member now (dead entries keep their last box in the lists)
    alive: Vec<bool>,
    // global -> local, for live and dead entries (empty while `identity`)
    local_of: IndexMap,
    dead: usize,
    // every entry is live and local l is global l (a medium of one strip): no map is kept,
    // and the strip's pairs are the global pairs
    identity: bool,
    // this update's work, by global proxy (scratch)
    leaving: Vec<u32>,
    entering: Vec<(u32, Aabb)>,
    moving: Vec<(u32, Aabb)>,
    // the same, by local proxy (scratch)
    local_moves: Vec<(usize, Aabb)>,
}

impl Strip {
    fn from_members(members: &[u32], boxes: &[Aabb]) -> Strip {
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
    fn local(&self, g: u32) -> Option<u32> {
        if self.identity {
            ((g as usize) < self.global.len()).then_some(g)
        } else {
            self.local_of.get(&g).copied()
        }
    }

    // starts keeping the map from global to local proxies
    fn leave_identity(&mut self) {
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

    fn has_work(&self) -> bool {
        !(self.leaving.is_empty() && self.entering.is_empty() && self.moving.is_empty())
    }

    // applies this update's work; returns the swaps done and whether the strip's effective
    // pair set may have changed
    fn apply(&mut self) -> (u64, bool) {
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
    fn live_pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.sap.pairs().iter().filter_map(|&(a, b)| {
            let (a, b) = (a as usize, b as usize);
            (self.alive[a] && self.alive[b]).then(|| {
                let (ga, gb) = (self.global[a], self.global[b]);
                (ga.min(gb), ga.max(gb))
            })
        })
    }
}

/// Scratch of [`StripedSweepAndPrune::ordered_pairs_into`] (workspace kept between steps).
#[derive(Clone, Debug, Default)]
pub struct PairScratch {
    counts: Vec<u32>,
    gathered: Vec<(u32, u32)>,
    // when two threads sort: what each gathered with a first proxy in the lower and in the
    // upper half, and the upper half's counts and sorted pairs
    halves: [[Vec<(u32, u32)>; 2]; 2],
    upper_counts: Vec<u32>,
    upper_out: Vec<(u32, u32)>,
}

/// Sweep-and-prune in vertical strips: the pair set of [`SweepAndPrune`], at a cost per
/// moving box that does not grow with the width of the medium.
#[derive(Clone, Debug)]
pub struct StripedSweepAndPrune {
    boxes: Vec<Aabb>,
    // the first and the last strip of each proxy
    span: Vec<(u32, u32)>,
    // strip k covers [origin + k width, origin + (k + 1) width), the first from -infinity
    // and the last to +infinity (m)
    origin: f64,
    width: f64,
    strips: Vec<Strip>,
    // the number of proxies when the layout was chosen
    laid_out_at: usize,
    // strip width in mean box widths, and the fewest proxies that are split into strips
    strip_boxes: f64,
    split_from: usize,
    // the fewest proxies that are worked on by several threads
    parallel_from: usize,
    pair_changes: u64,
    /// Swaps done by every strip since the counter was last reset (for the benchmark).
    pub swaps: u64,
}

impl Default for StripedSweepAndPrune {
    fn default() -> Self {
        Self::with_layout(STRIP_BOXES, SPLIT_FROM)
    }
}

impl StripedSweepAndPrune {
    /// An empty broad phase with strips [`STRIP_BOXES`] mean box widths wide, split from
    /// [`SPLIT_FROM`] proxies on.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty broad phase with strips `strip_boxes` mean box widths wide, split when it
    /// holds at least `split_from` proxies (narrow strips and small media make tests cross
    /// boundaries often).
    pub fn with_layout(strip_boxes: f64, split_from: usize) -> Self {
        assert!(strip_boxes > 0.0, "strips need a positive width");
        StripedSweepAndPrune {
            boxes: Vec::new(),
            span: Vec::new(),
            origin: 0.0,
            width: 1.0,
            strips: vec![Strip::default()],
            laid_out_at: 0,
            strip_boxes,
            split_from,
            parallel_from: crate::ballast::PARALLEL_MIN,
            pair_changes: 0,
            swaps: 0,
        }
    }

    /// Number of proxies.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// True without proxies.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Number of strips in the current layout.
    pub fn strip_count(&self) -> usize {
        self.strips.len()
    }

    /// Counts every change of the pair set since this value was created: while it stays the
    /// same, the pairs are the same (it may also move when they have not changed).
    pub fn pair_changes(&self) -> u64 {
        self.pair_changes
    }

    /// The current (fattened) boxes, one per proxy.
    pub fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }

    /// The overlapping pairs `(a, b)` with `a < b`, in ascending order.
    pub fn pairs(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        self.ordered_pairs_into(&mut out, &mut PairScratch::default());
        out
    }

    /// Writes the pairs into `out` in ascending order, each once.
    ///
    /// The strips' live pairs are gathered in global proxies, then sorted by counting on the
    /// first index with an insertion sort of each proxy's few partners, and the pairs found in
    /// two strips are dropped: linear in the pairs and the proxies. A large medium sorts the
    /// pairs of the lower and the upper half of the first indices on two threads (the same
    /// list). A medium of one strip sorts that strip's pairs directly.
    pub fn ordered_pairs_into(&self, out: &mut Vec<(u32, u32)>, scratch: &mut PairScratch) {
        let n = self.boxes.len();
        let identity = matches!(self.strips.as_slice(), [strip] if strip.identity);
        if !self.parallel_from_reached() {
            if identity {
                self.strips[0]
                    .sap
                    .ordered_pairs_into(out, &mut scratch.counts);
            } else {
                let gathered = &mut scratch.gathered;
                gathered.clear();
                for strip in &self.strips {
                    gathered.extend(strip.live_pairs());
                }
                super::sort_pairs(&[gathered], 0..n, out, &mut scratch.counts);
                // a pair found in two strips is now twice in a row
                out.dedup();
            }
            return;
        }
        // two threads gather half of the pairs each, parted by whether their first proxy
        // is in the lower or the upper half; then each sorts one half of the first proxies
        let mid = n / 2;
        let part = |pairs: &mut dyn Iterator<Item = (u32, u32)>, [lo, hi]: &mut [Vec<_>; 2]| {
            lo.clear();
            hi.clear();
            for p in pairs {
                if (p.0 as usize) < mid {
                    lo.push(p);
                } else {
                    hi.push(p);
                }
            }
        };
        let PairScratch {
            counts,
            halves: [first, second],
            upper_counts,
            upper_out,
            ..
        } = scratch;
        if identity {
            let pairs = self.strips[0].sap.pairs();
            let (a, b) = pairs.split_at(pairs.len() / 2);
            rayon::join(
                || part(&mut a.iter().copied(), first),
                || part(&mut b.iter().copied(), second),
            );
        } else {
            let (a, b) = self.strips.split_at(self.strips.len() / 2);
            rayon::join(
                || part(&mut a.iter().flat_map(Strip::live_pairs), first),
                || part(&mut b.iter().flat_map(Strip::live_pairs), second),
            );
        }
        let sorted = |parts: [&[(u32, u32)]; 2], range, out: &mut Vec<_>, counts: &mut Vec<_>| {
            super::sort_pairs(&parts, range, out, counts);
            if !identity {
                out.dedup();
            }
        };
        rayon::join(
            || sorted([&first[0], &second[0]], 0..mid, out, counts),
            || sorted([&first[1], &second[1]], mid..n, upper_out, upper_counts),
        );
        out.extend_from_slice(upper_out);
    }

    /// Replaces every proxy by `boxes` (proxy `i` is `boxes[i]`) and chooses the strips
    /// from them: one sort and one sweep per strip.
    pub fn rebuild(&mut self, boxes: &[Aabb]) {
        debug_assert!(boxes.iter().all(Aabb::is_ordered));
        self.boxes = boxes.to_vec();
        self.lay_out();
    }

    // chooses the strips from the current boxes and fills them
    fn lay_out(&mut self) {
        let n = self.boxes.len();
        let finite = self
            .boxes
            .iter()
            .filter(|b| b.min.x.is_finite() && b.max.x.is_finite());
        let (mut lo, mut hi, mut widths, mut counted) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
        for b in finite {
            lo = lo.min(b.min.x);
            hi = hi.max(b.max.x);
            widths += b.max.x - b.min.x;
            counted += 1;
        }
        let mean_width = if counted > 0 {
            widths / counted as f64
        } else {
            0.0
        };
        let strip_width = self.strip_boxes * mean_width;
        let count = if n < self.split_from.max(2) || strip_width <= 0.0 || hi <= lo {
            1
        } else {
            (((hi - lo) / strip_width).ceil() as usize).clamp(1, MAX_STRIPS)
        };
        self.origin = if count > 1 { lo } else { 0.0 };
        self.width = if count > 1 {
            (hi - lo) / count as f64
        } else {
            1.0
        };
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); count];
        self.span.clear();
        for p in 0..n {
            let span = self.span_of(&self.boxes[p], count);
            for m in &mut members[span.0 as usize..=span.1 as usize] {
                m.push(p as u32);
            }
            self.span.push(span);
        }
        let boxes = &self.boxes;
        let parallel = count > 1 && self.parallel_from_reached();
        self.strips = if parallel {
            members
                .par_iter()
                .map(|m| Strip::from_members(m, boxes))
                .collect()
        } else {
            members
                .iter()
                .map(|m| Strip::from_members(m, boxes))
                .collect()
        };
        self.laid_out_at = n;
        self.pair_changes += 1;
    }

    fn parallel(&self) -> bool {
        self.strips.len() > 1 && self.parallel_from_reached()
    }

    // enough proxies to share the work among threads, and more than one thread
    fn parallel_from_reached(&self) -> bool {
        self.boxes.len() >= self.parallel_from && rayon::current_num_threads() > 1
    }

    /// The same broad phase, working on several threads from `parallel_from` proxies on
    /// rather than [`crate::ballast::PARALLEL_MIN`] (so that tests reach the parallel paths
    /// with small media).
    pub fn with_parallel_from(mut self, parallel_from: usize) -> Self {
        self.parallel_from = parallel_from;
        self
    }

    // the first and the last strip that the box's x interval reaches, of `count` strips
    fn span_of(&self, b: &Aabb, count: usize) -> (u32, u32) {
        let last = (count - 1) as f64;
        // `as` saturates and sends NaN to 0: any box gets a valid span
        let at = |x: f64| ((x - self.origin) / self.width).floor().clamp(0.0, last) as u32;
        (at(b.min.x), at(b.max.x))
    }

    /// Adds a proxy with box `b` and returns its index. When the medium has doubled since
    /// the strips were chosen, they are chosen again.
    pub fn push(&mut self, b: Aabb) -> usize {
        let p = self.boxes.len();
        self.boxes.push(b);
        if p + 1 >= self.split_from.max(2 * self.laid_out_at).max(2) {
            self.lay_out();
            return p;
        }
        let span = self.span_of(&b, self.strips.len());
        self.span.push(span);
        for s in span.0..=span.1 {
            self.strips[s as usize].entering.push((p as u32, b));
        }
        self.apply_strip_work();
        p
    }

    /// Adds proxies with boxes `new` (they take the next indices). A batch of more than an
    /// eighth of the medium is sorted in with the rest ([`Self::rebuild`]'s cost, not a pass
    /// of each box through the lists from their far end); a small one is pushed box by box.
    pub fn push_many(&mut self, new: &[Aabb]) {
        if new.len() > self.split_from.min(self.boxes.len() / 8) {
            self.boxes.extend_from_slice(new);
            self.lay_out();
        } else {
            for &b in new {
                self.push(b);
            }
        }
    }

    /// Moves proxy `p` to box `b`.
    pub fn update(&mut self, p: usize, b: Aabb) {
        self.update_many(&[(p, b)]);
    }

    /// Moves many proxies at once (each at most once): each strip the boxes leave, enter or
    /// move in is updated by itself, on several threads for large media. A strip with many
    /// moves sorts them in one pass ([`SweepAndPrune::update_many`]), one with a few moves
    /// them one at a time.
    pub fn update_many(&mut self, updates: &[(usize, Aabb)]) {
        if updates.is_empty() {
            return;
        }
        let count = self.strips.len();
        for &(p, b) in updates {
            debug_assert!(b.is_ordered(), "inverted box {b:?}");
            self.boxes[p] = b;
            let (old, new) = (self.span[p], self.span_of(&b, count));
            self.span[p] = new;
            let g = p as u32;
            for s in old.0.min(new.0)..=old.1.max(new.1) {
                let (was, is) = ((old.0..=old.1).contains(&s), (new.0..=new.1).contains(&s));
                let strip = &mut self.strips[s as usize];
                match (was, is) {
                    (true, true) => strip.moving.push((g, b)),
                    (true, false) => strip.leaving.push(g),
                    (false, true) => strip.entering.push((g, b)),
                    (false, false) => {}
                }
            }
        }
        self.apply_strip_work();
    }

    // every strip with work applies it; the swaps and the strips whose pairs changed add up
    // (integer sums: the same on any number of threads), with no list per call
    fn apply_strip_work(&mut self) {
        let work = |s: &mut Strip| {
            if s.has_work() {
                let (swaps, changed) = s.apply();
                (swaps, changed as u64)
            } else {
                (0, 0)
            }
        };
        let add = |a: (u64, u64), b: (u64, u64)| (a.0 + b.0, a.1 + b.1);
        let (swaps, changes) = if self.parallel() {
            self.strips.par_iter_mut().map(work).reduce(|| (0, 0), add)
        } else {
            self.strips.iter_mut().map(work).fold((0, 0), add)
        };
        self.swaps += swaps;
        self.pair_changes += changes;
    }

    /// Removes proxy `p`: the last proxy takes its index (as in `Vec::swap_remove`).
    pub fn swap_remove(&mut self, p: usize) {
        let last = self.boxes.len() - 1;
        let (gp, glast) = (p as u32, last as u32);
        for s in &mut self.strips {
            // p's entries die for good; the last proxy's entries, live or dead, are renamed
            if s.local(gp).is_some() || s.local(glast).is_some() {
                s.leave_identity();
            }
            if let Some(l) = s.local_of.remove(&gp) {
                let l = l as usize;
                if s.alive[l] {
                    s.alive[l] = false;
                    s.dead += 1;
                }
                s.global[l] = u32::MAX;
            }
            if p != last
                && let Some(l) = s.local_of.remove(&glast)
            {
                s.local_of.insert(gp, l);
                s.global[l as usize] = gp;
            }
        }
        self.boxes.swap_remove(p);
        self.span.swap_remove(p);
        self.pair_changes += 1;
    }
}
