//! Pair bookkeeping shared by the sweeps: the key of an unordered pair, the hasher of the map
//! from keys to places in the pair list, and the ordering of found pairs.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A fast, deterministic hasher for pair keys (the map is never iterated).
#[derive(Default)]
pub(super) struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ b as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (x ^ (x >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        self.0 ^= self.0 >> 32;
    }
}

pub(super) type PairMap = HashMap<u64, u32, BuildHasherDefault<PairHasher>>;

#[inline]
pub(super) fn pair_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    ((lo as u64) << 32) | hi as u64
}

/// Writes the pairs of `parts` (each `(a, b)` with `a < b` and `a` in `first`) into `out`
/// in ascending order: a counting sort on the first index (`counts` is its scratch), then an
/// insertion sort of each first index's few partners. Linear in the pairs and in the length
/// of `first`.
pub(super) fn sort_pairs(
    parts: &[&[(u32, u32)]],
    first: std::ops::Range<usize>,
    out: &mut Vec<(u32, u32)>,
    counts: &mut Vec<u32>,
) {
    let (start, n) = (first.start, first.len());
    counts.clear();
    counts.resize(n + 1, 0);
    for part in parts {
        for &(a, _) in *part {
            debug_assert!(first.contains(&(a as usize)));
            counts[a as usize - start + 1] += 1;
        }
    }
    for i in 0..n {
        counts[i + 1] += counts[i];
    }
    let total = counts[n] as usize;
    crate::buffers::clear_with_room(out, total);
    out.resize(total, (0, 0));
    // counts[a] runs from the start of a's run to its end while the run is filled
    for part in parts {
        for &(a, b) in *part {
            let at = &mut counts[a as usize - start];
            out[*at as usize] = (a, b);
            *at += 1;
        }
    }
    // counts[a] is now the end of a's run, which is where a + 1's run starts
    let mut run_start = 0;
    for &end in &counts[..n] {
        let run = &mut out[run_start..end as usize];
        for k in 1..run.len() {
            let mut j = k;
            while j > 0 && run[j - 1].1 > run[j].1 {
                run.swap(j - 1, j);
                j -= 1;
            }
        }
        run_start = end as usize;
    }
}
