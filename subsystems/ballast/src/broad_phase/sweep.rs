//! Sweep-and-prune over both axes with persistent pairs, one sorted list per axis (the
//! algorithm of the module docs of [`crate::broad_phase`]).

use super::aabb::Aabb;
use super::endpoint::{Endpoint, key, less};
use super::pairs::{PairMap, pair_key, sort_pairs};
use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

/// Sweep-and-prune over both axes with persistent pairs.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SweepAndPrune {
    boxes: Vec<Aabb>,
    axes: [Vec<Endpoint>; 2],
    // where each endpoint sits: slot[axis][2 * proxy + is_end]
    slot: [Vec<u32>; 2],
    pairs: Vec<(u32, u32)>,
    #[serde(skip)]
    index: PairMap,
    /// Swaps done since the counter was last reset (for the benchmark).
    #[serde(skip)]
    pub swaps: u64,
    // pair insertions and removals so far (workspace: tells callers the set has changed)
    #[serde(skip)]
    pair_changes: u64,
}

impl SweepAndPrune {
    /// An empty broad phase.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of proxies.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// True without proxies.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Counts every change of the pair set (insertions, removals, rebuilds) since this value
    /// was created or deserialized: while it stays the same, [`Self::pairs`] holds the same
    /// pairs in the same order.
    pub fn pair_changes(&self) -> u64 {
        self.pair_changes
    }

    /// The current (fattened) boxes, one per proxy.
    pub fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }

    /// The overlapping pairs `(a, b)` with `a < b`.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Writes the pairs into `out` in ascending order, whatever order they were found in.
    ///
    /// A counting sort on the first index (`counts` is its scratch: one entry per proxy),
    /// then an insertion sort of each particle's few partners: linear in the pairs and the
    /// proxies, where a comparison sort of every pair cost a sixth of a step in a falling
    /// column of 10,000 disks, whose pair set changes at nearly every step.
    pub fn ordered_pairs_into(&self, out: &mut Vec<(u32, u32)>, counts: &mut Vec<u32>) {
        sort_pairs(&[&self.pairs], 0..self.boxes.len(), out, counts);
    }

    /// Rebuilds the index of pairs after deserialization.
    pub fn reindex(&mut self) {
        self.index.clear();
        for (i, &(a, b)) in self.pairs.iter().enumerate() {
            self.index.insert(pair_key(a, b), i as u32);
        }
    }

    /// Replaces every proxy by `boxes` (proxy `i` is `boxes[i]`): one sort and one sweep.
    pub fn rebuild(&mut self, boxes: &[Aabb]) {
        debug_assert!(boxes.iter().all(Aabb::is_ordered));
        self.boxes = boxes.to_vec();
        let n = boxes.len();
        for axis in 0..2 {
            let list = &mut self.axes[axis];
            list.clear();
            for (i, b) in boxes.iter().enumerate() {
                let (lo, hi) = if axis == 0 {
                    (b.min.x, b.max.x)
                } else {
                    (b.min.y, b.max.y)
                };
                list.push(Endpoint {
                    value: lo,
                    tag: (i as u32) << 1,
                });
                list.push(Endpoint {
                    value: hi,
                    tag: ((i as u32) << 1) | 1,
                });
            }
            list.sort_unstable_by(|a, b| {
                key(*a)
                    .partial_cmp(&key(*b))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            let slot = &mut self.slot[axis];
            slot.clear();
            slot.resize(2 * n, 0);
            for (k, e) in list.iter().enumerate() {
                slot[e.tag as usize] = k as u32;
            }
        }
        // sweep along u with an active set
        self.pair_changes += 1;
        self.pairs.clear();
        self.index.clear();
        let mut active: Vec<u32> = Vec::new();
        let mut where_active = vec![u32::MAX; n];
        for k in 0..self.axes[0].len() {
            let e = self.axes[0][k];
            let p = e.proxy();
            if e.is_end() {
                let at = where_active[p as usize] as usize;
                let last = *active.last().unwrap();
                active.swap_remove(at);
                if last != p {
                    where_active[last as usize] = at as u32;
                }
                where_active[p as usize] = u32::MAX;
            } else {
                let bp = self.boxes[p as usize];
                for &q in &active {
                    let bq = self.boxes[q as usize];
                    if bp.min.y <= bq.max.y && bq.min.y <= bp.max.y {
                        self.add_pair(p, q);
                    }
                }
                where_active[p as usize] = active.len() as u32;
                active.push(p);
            }
        }
    }

    /// Adds a proxy with box `b` and returns its index; its pairs are found by inserting its
    /// endpoints from the far end of each axis.
    pub fn push(&mut self, b: Aabb) -> usize {
        let p = self.boxes.len() as u32;
        // start as a point at +infinity that overlaps nothing, then move into place
        let far = Aabb {
            min: Vec2::new(f64::INFINITY, f64::INFINITY),
            max: Vec2::new(f64::INFINITY, f64::INFINITY),
        };
        self.boxes.push(far);
        for axis in 0..2 {
            let list = &mut self.axes[axis];
            let slot = &mut self.slot[axis];
            slot.push(list.len() as u32);
            list.push(Endpoint {
                value: f64::INFINITY,
                tag: p << 1,
            });
            slot.push(list.len() as u32);
            list.push(Endpoint {
                value: f64::INFINITY,
                tag: (p << 1) | 1,
            });
        }
        self.update(p as usize, b);
        p as usize
    }

    /// Moves proxy `p` to box `b`, updating the pairs by swap events.
    pub fn update(&mut self, p: usize, b: Aabb) {
        debug_assert!(b.is_ordered(), "inverted box {b:?}");
        for axis in 0..2 {
            let (lo, hi) = if axis == 0 {
                (b.min.x, b.max.x)
            } else {
                (b.min.y, b.max.y)
            };
            let old_lo = if axis == 0 {
                self.boxes[p].min.x
            } else {
                self.boxes[p].min.y
            };
            // the box on this axis changes now; the other axis keeps its current interval
            let bx = &mut self.boxes[p];
            if axis == 0 {
                bx.min.x = lo;
                bx.max.x = hi;
            } else {
                bx.min.y = lo;
                bx.max.y = hi;
            }
            let begin = 2 * p;
            let end = 2 * p + 1;
            // growing towards +: move the end first so the begin never passes its own end
            if lo > old_lo {
                self.set_and_move(axis, end, hi);
                self.set_and_move(axis, begin, lo);
            } else {
                self.set_and_move(axis, begin, lo);
                self.set_and_move(axis, end, hi);
            }
        }
    }

    /// Moves many proxies at once: all boxes take their new values, then one insertion-sort
    /// pass per axis finds the swaps. When boxes move together (a falling column, a shaking
    /// box) this sees only the net crossings, where one-at-a-time updates would swap each box
    /// past neighbours that have not moved yet and back again.
    ///
    /// The two axes are sorted independently (on two threads when a pool has them); each pass
    /// records its events against the final boxes, and the events are applied afterwards,
    /// removals of the u axis, then of the w axis, then additions in the same order. The pair
    /// set is the same: a pair changes status only if its intervals' order changes on some axis,
    /// an addition needs the final boxes to overlap, and a removal is only recorded for an axis
    /// on which the final intervals are apart; the order of the pairs depends on the events
    /// alone, not on the threads.
    pub fn update_many(&mut self, updates: &[(usize, Aabb)]) {
        if updates.is_empty() {
            return;
        }
        for &(p, b) in updates {
            debug_assert!(b.is_ordered(), "inverted box {b:?}");
            self.boxes[p] = b;
            for axis in 0..2 {
                let (lo, hi) = if axis == 0 {
                    (b.min.x, b.max.x)
                } else {
                    (b.min.y, b.max.y)
                };
                let kb = self.slot[axis][2 * p] as usize;
                self.axes[axis][kb].value = lo;
                let ke = self.slot[axis][2 * p + 1] as usize;
                self.axes[axis][ke].value = hi;
            }
        }
        let boxes = &self.boxes;
        let [ax, ay] = &mut self.axes;
        let [sx, sy] = &mut self.slot;
        // two threads only pay for long lists (see `crate::ballast::PARALLEL_MIN`)
        let ((ev_x, nx), (ev_y, ny)) =
            if ax.len() >= crate::ballast::PARALLEL_MIN && rayon::current_num_threads() > 1 {
                rayon::join(|| sort_axis(ax, sx, boxes), || sort_axis(ay, sy, boxes))
            } else {
                (sort_axis(ax, sx, boxes), sort_axis(ay, sy, boxes))
            };
        self.swaps += nx + ny;
        for ev in [&ev_x, &ev_y] {
            for &(a, b, add) in ev.iter() {
                if !add {
                    self.remove_pair(a, b);
                }
            }
        }
        for ev in [&ev_x, &ev_y] {
            for &(a, b, add) in ev.iter() {
                if add {
                    self.add_pair(a, b);
                }
            }
        }
    }

    // sets the value of endpoint `tag` on `axis` and moves it into place with swap events
    fn set_and_move(&mut self, axis: usize, tag: usize, value: f64) {
        let mut k = self.slot[axis][tag] as usize;
        self.axes[axis][k].value = value;
        let e = self.axes[axis][k];
        // leftwards
        while k > 0 && less(e, self.axes[axis][k - 1]) {
            let f = self.axes[axis][k - 1];
            self.swap_event(axis, e, f, true, true);
            self.axes[axis][k] = f;
            self.slot[axis][f.tag as usize] = k as u32;
            k -= 1;
        }
        // rightwards
        let n = self.axes[axis].len();
        while k + 1 < n && less(self.axes[axis][k + 1], e) {
            let f = self.axes[axis][k + 1];
            self.swap_event(axis, e, f, false, true);
            self.axes[axis][k] = f;
            self.slot[axis][f.tag as usize] = k as u32;
            k += 1;
        }
        self.axes[axis][k] = e;
        self.slot[axis][e.tag as usize] = k as u32;
    }

    // E (moving, on `axis`) passes F leftwards (`left`) or rightwards; `other_known` says that
    // the other axis still holds the intervals the pair set was built from (one-at-a-time
    // updates), so that only boxes overlapping there can have been a pair
    #[inline]
    fn swap_event(&mut self, axis: usize, e: Endpoint, f: Endpoint, left: bool, other_known: bool) {
        self.swaps += 1;
        if e.is_end() == f.is_end() {
            return;
        }
        let (a, b) = (e.proxy(), f.proxy());
        let starts = if left {
            // a begin moving before an end
            !e.is_end()
        } else {
            // an end moving after a begin
            e.is_end()
        };
        let (ba, bb) = (&self.boxes[a as usize], &self.boxes[b as usize]);
        if starts {
            if ba.overlaps(bb) {
                self.add_pair(a, b);
            }
        } else {
            // only boxes that overlap on the other axis can have been a pair
            let other = !other_known
                || if axis == 0 {
                    ba.min.y <= bb.max.y && bb.min.y <= ba.max.y
                } else {
                    ba.min.x <= bb.max.x && bb.min.x <= ba.max.x
                };
            if other {
                self.remove_pair(a, b);
            }
        }
    }

    fn add_pair(&mut self, a: u32, b: u32) {
        let k = pair_key(a, b);
        if let std::collections::hash_map::Entry::Vacant(v) = self.index.entry(k) {
            v.insert(self.pairs.len() as u32);
            self.pairs.push((a.min(b), a.max(b)));
            self.pair_changes += 1;
        }
    }

    fn remove_pair(&mut self, a: u32, b: u32) {
        if let Some(i) = self.index.remove(&pair_key(a, b)) {
            let i = i as usize;
            let last = self.pairs.len() - 1;
            self.pairs.swap_remove(i);
            self.pair_changes += 1;
            if i != last {
                let (x, y) = self.pairs[i];
                self.index.insert(pair_key(x, y), i as u32);
            }
        }
    }

    /// Removes proxy `p`: the last proxy takes its index (as in `Vec::swap_remove`).
    pub fn swap_remove(&mut self, p: usize) {
        let last = self.boxes.len() - 1;
        // drop the pairs of p
        let mine: Vec<(u32, u32)> = self
            .pairs
            .iter()
            .copied()
            .filter(|&(a, b)| a as usize == p || b as usize == p)
            .collect();
        for (a, b) in mine {
            self.remove_pair(a, b);
        }
        // remove its endpoints from both axes
        for axis in 0..2 {
            self.axes[axis].retain(|e| e.proxy() as usize != p);
        }
        self.boxes.swap_remove(p);
        if p != last {
            // renumber the last proxy to p, in endpoints and pairs
            for axis in 0..2 {
                for e in &mut self.axes[axis] {
                    if e.proxy() as usize == last {
                        e.tag = ((p as u32) << 1) | (e.tag & 1);
                    }
                }
            }
            let moved: Vec<usize> = self
                .pairs
                .iter()
                .enumerate()
                .filter(|(_, (a, b))| *a as usize == last || *b as usize == last)
                .map(|(i, _)| i)
                .collect();
            for i in moved {
                let (a, b) = self.pairs[i];
                self.index.remove(&pair_key(a, b));
                let ren = |x: u32| if x as usize == last { p as u32 } else { x };
                let (a, b) = (ren(a), ren(b));
                self.pairs[i] = (a.min(b), a.max(b));
                self.index.insert(pair_key(a, b), i as u32);
            }
            self.pair_changes += 1;
        }
        for axis in 0..2 {
            let slot = &mut self.slot[axis];
            slot.truncate(2 * self.boxes.len());
            for (k, e) in self.axes[axis].iter().enumerate() {
                slot[e.tag as usize] = k as u32;
            }
        }
    }
}

// one insertion-sort pass over an axis; returns the pair events `(a, b, add)` found against
// the final boxes, and the number of swaps
fn sort_axis(
    list: &mut [Endpoint],
    slot: &mut [u32],
    boxes: &[Aabb],
) -> (Vec<(u32, u32, bool)>, u64) {
    let mut events = Vec::new();
    let mut swaps = 0;
    for k in 1..list.len() {
        let e = list[k];
        if !less(e, list[k - 1]) {
            continue;
        }
        let mut j = k;
        while j > 0 && less(e, list[j - 1]) {
            let f = list[j - 1];
            swaps += 1;
            if e.is_end() != f.is_end() {
                let (a, b) = (e.proxy(), f.proxy());
                // e moves before f: a begin before an end starts an overlap on this axis
                if !e.is_end() {
                    if boxes[a as usize].overlaps(&boxes[b as usize]) {
                        events.push((a, b, true));
                    }
                } else {
                    events.push((a, b, false));
                }
            }
            list[j] = f;
            slot[f.tag as usize] = j as u32;
            j -= 1;
        }
        list[j] = e;
        slot[e.tag as usize] = j as u32;
    }
    (events, swaps)
}
