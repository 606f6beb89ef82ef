//! When the per-step loops run on all threads, and how their chunks' results are joined so
//! that every list is the same on any number of threads.

use super::Ballast;
use super::contacts::Contact;
use crate::buffers::reserve_with_room;
use rayon::prelude::*;

/// Below this many items a per-step loop runs on the calling thread: waking another thread for
/// a job of less than a few hundred microseconds costs more than it saves (measured on the
/// benchmark scenes: two threads were slower than one at 10,000 particles with a threshold of
/// 4,096). Results do not depend on the choice (every item is computed by the same pure
/// function and collected in order).
pub const PARALLEL_MIN: usize = 32_768;

/// The threshold of the parallel loops: [`PARALLEL_MIN`] but in tests.
#[derive(Clone, Copy, Debug)]
pub(super) struct Parallelism {
    // the loops run on all threads from this many items
    min: usize,
}

impl Default for Parallelism {
    fn default() -> Self {
        Parallelism { min: PARALLEL_MIN }
    }
}

impl Parallelism {
    /// Whether a loop over `n` items runs on all threads.
    #[inline]
    pub(super) fn parallel(self, n: usize) -> bool {
        n >= self.min && rayon::current_num_threads() > 1
    }

    /// The least chunk of a parallel loop, `c` items at the production threshold.
    #[inline]
    pub(super) fn min_chunk(self, c: usize) -> usize {
        if self.min >= PARALLEL_MIN {
            c
        } else {
            (c * self.min / PARALLEL_MIN).max(1)
        }
    }

    /// Appends to `out` the contacts that `each` finds in `items`: in chunks on all threads for
    /// many items (at least `least` per chunk at the production threshold, each chunk's list
    /// kept in `parts` from step to step), concatenated in item order, so that the list is the
    /// same on any number of threads.
    pub(super) fn chunked_contacts<T: Sync>(
        self,
        items: &[T],
        least: usize,
        parts: &mut Vec<Vec<Contact>>,
        out: &mut Vec<Contact>,
        each: impl Fn(&[T], &mut Vec<Contact>) + Sync,
    ) {
        if !self.parallel(items.len()) {
            each(items, out);
            return;
        }
        let size = (items.len() / (4 * rayon::current_num_threads())).max(self.min_chunk(least));
        parts.resize_with(items.len().div_ceil(size), Vec::new);
        items
            .par_chunks(size)
            .zip(parts.par_iter_mut())
            .for_each(|(chunk, part)| {
                part.clear();
                each(chunk, part);
            });
        reserve_with_room(out, parts.iter().map(Vec::len).sum());
        for p in parts.iter() {
            out.extend_from_slice(p);
        }
    }
}

impl Ballast {
    /// Runs the loops over particles, pairs and contacts on all threads from `items` on,
    /// rather than from [`PARALLEL_MIN`], with their chunks shrunk in proportion, and the
    /// broad phase likewise: for tests that check that the parallel paths give the bits of
    /// the serial ones on a medium small enough to simulate quickly. Results never depend on
    /// it.
    pub fn set_parallel_threshold(&mut self, items: usize) {
        let items = items.max(1);
        self.parallel = Parallelism { min: items };
        let broad = std::mem::take(&mut self.state.broad);
        self.state.broad = broad.with_parallel_from(items);
    }
}
