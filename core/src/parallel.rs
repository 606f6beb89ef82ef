//! The core's vector loops on all threads for long vectors: elementwise, so the bits are
//! those of one thread.

/// Vectors at least this long are updated on all threads (elementwise: the same bits). Below
/// it, splitting a loop of a few nanoseconds per entry moves half of vectors that one core has
/// just written to the other core's cache, which costs more than it saves: with 65,536, a
/// 30,000-particle pile (90,000 coordinates) spent twice as long outside its contacts on two
/// threads as on one.
pub(crate) const PARALLEL_MIN: usize = 196_608;

// sets every entry to zero (on all threads for long vectors: the implicit methods clear the
// force vector of a large medium at every evaluation)
pub(crate) fn zero(x: &mut [f64]) {
    use rayon::prelude::*;
    if x.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
        x.par_chunks_mut(PARALLEL_MIN / 2).for_each(|c| c.fill(0.0));
    } else {
        x.fill(0.0);
    }
}

// The parallel vector loops work on chunks of this many entries, each a plain loop in which
// the element function is inlined (called per element through rayon's adaptors, it was not,
// and the loop ran at half the serial speed per element).
const CHUNK: usize = PARALLEL_MIN / 4;

// x[i] = f(start + i) over a chunk; true when every x[i] is finite (always inlined: the loop
// is the caller's, with `f` inlined into it)
#[inline(always)]
fn map_chunk(f: &impl Fn(usize) -> f64, start: usize, x: &mut [f64]) -> bool {
    let mut finite = true;
    for (k, x) in x.iter_mut().enumerate() {
        *x = f(start + k);
        finite &= x.is_finite();
    }
    finite
}

// x[i] = f(i), elementwise, on all threads for long vectors; true when every x[i] is finite
// (checked in the same pass, which spares the step another read of the vector)
#[inline]
pub(crate) fn par_map(x: &mut [f64], f: impl Fn(usize) -> f64 + Sync) -> bool {
    use rayon::prelude::*;
    if x.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
        x.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(k, x)| map_chunk(&f, k * CHUNK, x))
            .reduce(|| true, |a, b| a & b)
    } else {
        map_chunk(&f, 0, x)
    }
}

// (vn[i], qn[i]) = f(start + i) over a chunk; true when every value is finite (always
// inlined, as `map_chunk`)
#[inline(always)]
fn update_chunk(
    f: &impl Fn(usize, &mut f64, &mut f64),
    start: usize,
    vn: &mut [f64],
    qn: &mut [f64],
) -> bool {
    let mut finite = true;
    for (k, (v, q)) in vn.iter_mut().zip(qn.iter_mut()).enumerate() {
        f(start + k, v, q);
        finite &= v.is_finite() & q.is_finite();
    }
    finite
}

// (vn[i], qn[i]) = f(i), elementwise, on all threads for long vectors; true when every
// vn[i] and qn[i] is finite
#[inline]
pub(crate) fn par_update(
    vn: &mut [f64],
    qn: &mut [f64],
    f: impl Fn(usize, &mut f64, &mut f64) + Sync,
) -> bool {
    use rayon::prelude::*;
    if vn.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
        vn.par_chunks_mut(CHUNK)
            .zip(qn.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(k, (vn, qn))| update_chunk(&f, k * CHUNK, vn, qn))
            .reduce(|| true, |a, b| a & b)
    } else {
        update_chunk(&f, 0, vn, qn)
    }
}
