//! The striped broad phase's pairs in ascending order: gathered from every strip, sorted, and
//! each pair found in two strips kept once.

use super::StripedSweepAndPrune;
use super::strip::Strip;
use crate::broad_phase::pairs::sort_pairs;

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

impl StripedSweepAndPrune {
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
                sort_pairs(&[gathered], 0..n, out, &mut scratch.counts);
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
            sort_pairs(&parts, range, out, counts);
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
}
