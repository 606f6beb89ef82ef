//! The machine's streaming memory bandwidth per thread count: the ceiling of loops that read
//! more than they compute, which is what most of a contact step is.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The memory bandwidth of one streaming loop at one working-set size and thread count.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BandwidthResult {
    /// Bytes the loop streams through per pass (three arrays of `f64`).
    pub working_set_bytes: usize,
    /// Worker threads.
    pub threads: usize,
    /// Bytes read and written per second, best of the passes (GB/s, 1e9 bytes).
    pub gigabytes_per_second: f64,
    /// This thread count's bandwidth over the first thread count's at the same size.
    pub speedup: f64,
}

/// The working sets of the bandwidth probe: inside a core's private cache, inside the shared
/// cache, and far beyond it (bytes).
pub const BANDWIDTH_SETS: [usize; 3] = [1_500_000, 24_000_000, 240_000_000];

/// Measures the streaming triad `a = b + s c` (McCalpin's STREAM) on each working set and
/// thread count: the ceiling of a loop that does a few flops per value it reads, which is what
/// most of a contact step is. Each figure is the best of passes of at least 0.1 s each.
pub fn bandwidth(thread_counts: &[usize]) -> Result<(Vec<BandwidthResult>, String)> {
    use rayon::prelude::*;
    let mut results: Vec<BandwidthResult> = Vec::new();
    for &bytes in &BANDWIDTH_SETS {
        let n = bytes / 24;
        let mut first = None;
        for &threads in thread_counts {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads.max(1))
                .build()
                .context("building a thread pool")?;
            let best = pool.install(|| {
                // the arrays are filled by the threads that stream them
                const CHUNK: usize = 1 << 14;
                let (mut a, mut b, mut c) = (vec![0.0f64; n], vec![0.0f64; n], vec![0.0f64; n]);
                a.par_chunks_mut(CHUNK)
                    .zip(b.par_chunks_mut(CHUNK))
                    .zip(c.par_chunks_mut(CHUNK))
                    .enumerate()
                    .for_each(|(k, ((a, b), c))| {
                        for (i, ((a, b), c)) in a.iter_mut().zip(b).zip(c).enumerate() {
                            (*a, *b, *c) = (0.0, (k * CHUNK + i) as f64, 1.0);
                        }
                    });
                let mut best = 0.0f64;
                for _ in 0..3 {
                    let started = Instant::now();
                    let mut passes = 0usize;
                    while started.elapsed().as_secs_f64() < 0.1 {
                        a.par_chunks_mut(CHUNK)
                            .zip(b.par_chunks(CHUNK))
                            .zip(c.par_chunks(CHUNK))
                            .for_each(|((a, b), c)| {
                                for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                                    *a = b + 0.5 * c;
                                }
                            });
                        passes += 1;
                    }
                    let seconds = started.elapsed().as_secs_f64();
                    best = best.max((24 * n * passes) as f64 / seconds / 1e9);
                }
                // the result is read, so the loop cannot be dropped
                std::hint::black_box(a[n / 2]);
                best
            });
            let reference = *first.get_or_insert(best);
            results.push(BandwidthResult {
                working_set_bytes: 24 * n,
                threads,
                gigabytes_per_second: best,
                speedup: best / reference,
            });
        }
    }
    let mut table = String::from("working set  threads    GB/s  speedup\n");
    for r in &results {
        table.push_str(&format!(
            "{:>8.1} MB {:>8} {:>7.1} {:>8.2}\n",
            r.working_set_bytes as f64 / 1e6,
            r.threads,
            r.gigabytes_per_second,
            r.speedup
        ));
    }
    Ok((results, table))
}
