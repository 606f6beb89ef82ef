//! Segregation: how the small grains are spread along the medium or with depth, as a profile
//! of bins and one index (for a heap poured against a wall, whose small grains stay near the
//! pour while the big ones roll down the slope).
//!
//! * A grain is **small** by [`Small`]: by default it belongs to the geometry fraction whose
//!   grains have the smallest mean equivalent radius `sqrt(A / pi)` in the medium (a fraction
//!   is a kind of particle of the geometry statistics, [`ParticleInfo::fraction`]), or its
//!   equivalent radius is below a given radius (for one fraction with a histogram of sizes).
//! * Its **coordinate** is, by [`Along`], the `u` of its centre (m, world), or its depth below
//!   the local surface: the highest point of any particle on the vertical line through its
//!   centre minus its centre's `w` (m).
//! * The **bins** divide the range of the coordinates over the grains into equal intervals; a
//!   grain belongs to the bin that holds its coordinate (the last bin is closed).
//! * The **index** is the correlation coefficient (Pearson's, over the grains, each counted
//!   once) between the coordinate and small-ness (1 for a small grain, 0 otherwise): in
//!   `[-1, 1]`, positive when the small grains lie further along the axis (at larger `u`, or
//!   deeper), negative when they lie before (at smaller `u`, or nearer the surface), about
//!   zero for a well-mixed medium, and exactly 0 when every grain or none is small or every
//!   coordinate is the same. It depends on no binning.
//!
//! [`ParticleInfo::fraction`]: crate::ballast::ParticleInfo::fraction

use super::MeasureError;
use super::surface::{column_width, columns, top_at};
use crate::ballast::Ballast;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The axis of a segregation profile.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Along {
    /// The horizontal position `u` of each grain's centre (m, world): along a heap.
    Position,
    /// The depth of each grain's centre below the local top surface (m).
    Depth,
}

/// Which grains are small.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Small {
    /// The grains of the geometry fraction with the smallest mean equivalent radius in the
    /// medium (the lowest fraction index on a tie).
    #[default]
    SmallestFraction,
    /// The grains whose equivalent radius `sqrt(A / pi)` is below this radius (m).
    RadiusBelow(f64),
}

/// One bin of a segregation profile.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SegregationBin {
    /// Lower end of the bin's coordinate interval (m).
    pub from: f64,
    /// Upper end of the bin's coordinate interval (m).
    pub to: f64,
    /// Number of grains in the bin.
    pub particles: usize,
    /// Share of small grains among them, in `[0, 1]` (0 for an empty bin).
    pub small_fraction: f64,
}

/// A segregation profile and its index (see the module's documentation).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Segregation {
    /// The axis of the profile.
    pub along: Along,
    /// The bins, in increasing coordinate.
    pub bins: Vec<SegregationBin>,
    /// The correlation between coordinate and small-ness, in `[-1, 1]`; 0 when well mixed.
    pub index: f64,
}

/// Which grains of the medium are small, one flag per particle.
///
/// # Errors
/// [`MeasureError::SmallRadius`] for a radius that is not finite and positive.
pub fn small_grains(b: &Ballast, small: Small) -> Result<Vec<bool>, MeasureError> {
    let radius: Vec<f64> = b
        .shapes()
        .iter()
        .map(|s| (s.area / std::f64::consts::PI).sqrt())
        .collect();
    match small {
        Small::RadiusBelow(r) => {
            if !(r.is_finite() && r > 0.0) {
                return Err(MeasureError::SmallRadius(r));
            }
            Ok(radius.iter().map(|&x| x < r).collect())
        }
        Small::SmallestFraction => {
            let mut sums: BTreeMap<u16, (f64, usize)> = BTreeMap::new();
            for (info, &r) in b.info().iter().zip(&radius) {
                let e = sums.entry(info.fraction).or_default();
                e.0 += r;
                e.1 += 1;
            }
            let mut smallest: Option<(u16, f64)> = None;
            for (&fraction, &(sum, count)) in &sums {
                let mean = sum / count as f64;
                if smallest.is_none_or(|(_, m)| mean < m) {
                    smallest = Some((fraction, mean));
                }
            }
            Ok(b.info()
                .iter()
                .map(|p| smallest.is_some_and(|(f, _)| p.fraction == f))
                .collect())
        }
    }
}

// the depth of each particle's centre below the top surface over its centre (m): the highest
// point of any particle on the vertical line through the centre, minus the centre's level
// (exact; columns of half a median radius find the particles that line can meet)
fn depths(b: &Ballast, q: &[f64]) -> Vec<f64> {
    let (n, shapes) = (b.len(), b.shapes());
    let Some(width) = column_width(shapes) else {
        return Vec::new();
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        lo = lo.min(q[3 * i] - shapes[i].radius);
        hi = hi.max(q[3 * i] + shapes[i].radius);
    }
    let (ncol, dx) = columns(lo, hi, width);
    let column = |u: f64| (((u - lo) / dx).floor().max(0.0) as usize).min(ncol - 1);
    let mut reaching: Vec<Vec<usize>> = vec![Vec::new(); ncol];
    for i in 0..n {
        let (c, r) = (q[3 * i], shapes[i].radius);
        for list in &mut reaching[column(c - r)..=column(c + r)] {
            list.push(i);
        }
    }
    (0..n)
        .map(|i| {
            let (u, w) = (q[3 * i], q[3 * i + 1]);
            let top = reaching[column(u)]
                .iter()
                .filter_map(|&j| top_at(&shapes[j], q, j, u))
                .fold(w, f64::max);
            top - w
        })
        .collect()
}

/// The segregation profile of the particles at `q` along `along` in `bins` bins, small grains
/// chosen by `small` (see the module's documentation).
///
/// # Errors
/// [`MeasureError::NoBins`] for `bins = 0`; [`MeasureError::SmallRadius`] as
/// [`small_grains`].
pub fn segregation(
    b: &Ballast,
    q: &[f64],
    along: Along,
    bins: usize,
    small: Small,
) -> Result<Segregation, MeasureError> {
    segregation_among(b, q, along, bins, small, &vec![true; b.len()])
}

/// The segregation profile of the grains flagged in `among` (one flag per particle: the
/// grains poured by a stage) at `q`, as [`segregation`] measures it over all of them: the
/// other particles are in no bin and not in the index, but they are part of the top surface
/// that depths are measured from, and [`Small::SmallestFraction`] is the smallest fraction of
/// the whole medium.
///
/// # Errors
/// As [`segregation`]; [`MeasureError::Selection`] unless `among` has one flag per particle.
pub fn segregation_among(
    b: &Ballast,
    q: &[f64],
    along: Along,
    bins: usize,
    small: Small,
    among: &[bool],
) -> Result<Segregation, MeasureError> {
    if bins == 0 {
        return Err(MeasureError::NoBins);
    }
    if among.len() != b.len() {
        return Err(MeasureError::Selection {
            flags: among.len(),
            particles: b.len(),
        });
    }
    let is_small = chosen(small_grains(b, small)?, among);
    let s = chosen(
        match along {
            Along::Position => (0..b.len()).map(|i| q[3 * i]).collect(),
            Along::Depth => depths(b, q),
        },
        among,
    );
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    let (lo, hi) = if s.is_empty() { (0.0, 0.0) } else { (lo, hi) };
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![(0usize, 0usize); bins];
    for (&x, &small) in s.iter().zip(&is_small) {
        let k = if width > 0.0 {
            (((x - lo) / width).floor().max(0.0) as usize).min(bins - 1)
        } else {
            0
        };
        counts[k].0 += 1;
        counts[k].1 += usize::from(small);
    }
    let bins = counts
        .iter()
        .enumerate()
        .map(|(k, &(n, m))| SegregationBin {
            from: lo + k as f64 * width,
            to: if k + 1 == bins {
                hi
            } else {
                lo + (k + 1) as f64 * width
            },
            particles: n,
            small_fraction: if n > 0 { m as f64 / n as f64 } else { 0.0 },
        })
        .collect();
    Ok(Segregation {
        along,
        bins,
        index: correlation(&s, &is_small),
    })
}

// the items whose flag is set
fn chosen<T>(items: Vec<T>, among: &[bool]) -> Vec<T> {
    items
        .into_iter()
        .zip(among)
        .filter_map(|(x, &keep)| keep.then_some(x))
        .collect()
}

// Pearson's correlation of the coordinates and the flags (0 where either does not vary)
fn correlation(s: &[f64], flags: &[bool]) -> f64 {
    let n = s.len() as f64;
    if s.is_empty() {
        return 0.0;
    }
    let ms = s.iter().sum::<f64>() / n;
    let mf = flags.iter().filter(|&&f| f).count() as f64 / n;
    let (mut cov, mut vs, mut vf) = (0.0, 0.0, 0.0);
    for (&x, &f) in s.iter().zip(flags) {
        let (dx, df) = (x - ms, f64::from(u8::from(f)) - mf);
        cov += dx * df;
        vs += dx * dx;
        vf += df * df;
    }
    if vs > 0.0 && vf > 0.0 {
        (cov / (vs * vf).sqrt()).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}
