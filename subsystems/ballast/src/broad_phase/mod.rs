//! Broad phase: sweep-and-prune on both axes with incremental insertion sorting.
//!
//! Every proxy (a particle's fattened bounding box) has a begin and an end endpoint on each
//! axis; each axis keeps its endpoints sorted by the key `(value, begin before end, proxy)`.
//! With this key, "the begin of A lies before the end of B on both axes" is exactly the
//! closed-interval overlap test, so the pair set can be maintained from swap events alone
//! (Baraff's and Cohen et al.'s "sort and sweep"; the UM manual's linked linear lists):
//!
//! ```text
//!   move endpoint E of A past endpoint F of B (one adjacent swap of the insertion sort):
//!     begin(A) moves before end(B), or end(A) after begin(B):  A, B may start overlapping
//!         -> add (A, B) if the two boxes overlap on both axes
//!     end(A) moves before begin(B), or begin(A) after end(B):   A, B separate on this axis
//!         -> remove (A, B)
//!     two begins or two ends:                                  nothing changes
//! ```
//!
//! Proxies are updated one at a time (both endpoints, both axes) while every other proxy is
//! sorted, so each swap sees consistent boxes and the pair set always equals the set of
//! overlapping boxes. Moving boxes a little per step costs a few swaps: the cost is linear in
//! the number of proxies plus the number of swaps. A bulk [`SweepAndPrune::rebuild`] sorts once
//! and sweeps. Everything is sequential and deterministic; the order of [`SweepAndPrune::pairs`]
//! is a function of the history of calls, and is saved with the rest of the state.
//!
//! The files: `aabb.rs` holds the box type, `endpoint.rs` the sorted endpoints and their key,
//! `pairs.rs` the pair keys and the ordering of found pairs, `sweep.rs` the plain
//! [`SweepAndPrune`], and `strips/` the [`StripedSweepAndPrune`] built from one of them per
//! vertical strip.

mod aabb;
mod endpoint;
mod pairs;
mod strips;
mod sweep;

pub use aabb::Aabb;
pub use strips::{PairScratch, SPLIT_FROM, STRIP_BOXES, StripedSweepAndPrune};
pub use sweep::SweepAndPrune;
