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
//!
//! The files: `strip.rs` holds one strip with its live and dead entries, `ordered.rs` the
//! gathering of every strip's pairs in ascending order.

mod ordered;
mod strip;

pub use ordered::PairScratch;

use super::Aabb;
use rayon::prelude::*;
use strip::Strip;

/// The width of a strip, in mean box widths: wide enough that few boxes lie on a boundary and
/// that the issue's 30-grain column is one strip (whose pairs need no merging: 24 boxes cost
/// it 5-10 %), narrow enough that a vertical list holds a few dozen boxes per height (24 and
/// 48 give the same cost at 300 grains across).
pub const STRIP_BOXES: f64 = 48.0;

/// No layout has more strips than this (a medium of outliers keeps a bounded structure).
const MAX_STRIPS: usize = 4096;

/// Below this many proxies one strip does (more would only add boundaries).
pub const SPLIT_FROM: usize = 256;

/// Sweep-and-prune in vertical strips: the pair set of [`SweepAndPrune`](super::SweepAndPrune),
/// at a cost per moving box that does not grow with the width of the medium.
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
    /// moves sorts them in one pass
    /// ([`SweepAndPrune::update_many`](super::SweepAndPrune::update_many)), one with a few
    /// moves them one at a time.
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
