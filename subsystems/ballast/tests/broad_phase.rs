//! Sweep-and-prune against a brute-force O(N^2) overlap test.

use mbs_ballast::broad_phase::{Aabb, StripedSweepAndPrune, SweepAndPrune};
use mbs_core::{Rng, Vec2};
use proptest::prelude::*;
use std::collections::BTreeSet;

fn brute_force(boxes: &[Aabb]) -> BTreeSet<(u32, u32)> {
    let mut s = BTreeSet::new();
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            if boxes[i].overlaps(&boxes[j]) {
                s.insert((i as u32, j as u32));
            }
        }
    }
    s
}

fn pair_set(sap: &SweepAndPrune) -> BTreeSet<(u32, u32)> {
    let s: BTreeSet<(u32, u32)> = sap.pairs().iter().copied().collect();
    assert_eq!(s.len(), sap.pairs().len(), "duplicate pairs");
    s
}

// the pairs as the counting sort orders them, and as a comparison sort does
fn ordered(sap: &SweepAndPrune) -> Vec<(u32, u32)> {
    let (mut out, mut counts) = (vec![(7, 7)], Vec::new());
    sap.ordered_pairs_into(&mut out, &mut counts);
    out
}

fn sorted(sap: &SweepAndPrune) -> Vec<(u32, u32)> {
    let mut v = sap.pairs().to_vec();
    v.sort_unstable();
    v
}

fn random_box(rng: &mut Rng, extent: f64, size: f64) -> Aabb {
    let c = Vec2::new(rng.range(0.0, extent), rng.range(0.0, extent));
    let h = Vec2::new(rng.range(0.1, 1.0) * size, rng.range(0.1, 1.0) * size);
    // snap some coordinates to a coarse grid so that ties (touching boxes) happen
    let snap = |x: f64| {
        if rng_tie(x) {
            (x / size).round() * size
        } else {
            x
        }
    };
    let (x0, x1) = (snap(c.x - h.x), snap(c.x + h.x));
    let (y0, y1) = (snap(c.y - h.y), snap(c.y + h.y));
    Aabb {
        min: Vec2::new(x0.min(x1), y0.min(y1)),
        max: Vec2::new(x0.max(x1), y0.max(y1)),
    }
}

fn rng_tie(x: f64) -> bool {
    (x * 1e6) as i64 % 3 == 0
}

// moves a third of the boxes a little (by up to `reach` on each axis) and a few anywhere;
// returns the moves in the order they were made
fn scattered_moves(
    rng: &mut Rng,
    boxes: &mut [Aabb],
    (extent, size): (f64, f64),
    reach: Vec2,
) -> Vec<(usize, Aabb)> {
    let mut moves = Vec::new();
    for (i, bi) in boxes.iter_mut().enumerate() {
        let r = rng.uniform();
        let b = if r < 0.3 {
            let d = Vec2::new(rng.range(-reach.x, reach.x), rng.range(-reach.y, reach.y));
            Aabb {
                min: bi.min + d,
                max: bi.max + d,
            }
        } else if r < 0.35 {
            random_box(rng, extent, size)
        } else {
            continue;
        };
        *bi = b;
        moves.push((i, b));
    }
    moves
}

// a batch: most boxes drift together by up to `drift` with some jitter, a few jump
fn drifting_batch(rng: &mut Rng, boxes: &mut [Aabb], drift: Vec2) -> Vec<(usize, Aabb)> {
    let mut batch = Vec::new();
    let common = Vec2::new(rng.range(-drift.x, drift.x), rng.range(-drift.y, drift.y));
    for (i, bi) in boxes.iter_mut().enumerate() {
        let r = rng.uniform();
        let d = if r < 0.05 {
            Vec2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0))
        } else {
            common + Vec2::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05))
        };
        if r < 0.8 {
            *bi = Aabb {
                min: bi.min + d,
                max: bi.max + d,
            };
            batch.push((i, *bi));
        }
    }
    batch
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn sap_pairs_equal_brute_force_after_rebuild_moves_and_insertions(seed in any::<u64>(), n in 2usize..120) {
        let mut rng = Rng::new(seed);
        let extent = 10.0;
        let size = 0.6;
        let mut boxes: Vec<Aabb> = (0..n).map(|_| random_box(&mut rng, extent, size)).collect();
        let mut sap = SweepAndPrune::new();
        sap.rebuild(&boxes);
        prop_assert_eq!(pair_set(&sap), brute_force(&boxes));
        for round in 0..20 {
            // small moves of some boxes, large jumps of a few
            for (i, b) in scattered_moves(&mut rng, &mut boxes, (extent, size), Vec2::new(0.2, 0.2)) {
                sap.update(i, b);
            }
            if round % 5 == 0 {
                let b = random_box(&mut rng, extent, size);
                boxes.push(b);
                prop_assert_eq!(sap.push(b), boxes.len() - 1);
            }
            if round % 7 == 3 && boxes.len() > 2 {
                let p = rng.below(boxes.len() as u64) as usize;
                boxes.swap_remove(p);
                sap.swap_remove(p);
            }
            prop_assert_eq!(pair_set(&sap), brute_force(&boxes), "round {}", round);
            // a batch of moves: all boxes drift together, some jitter, a few jump
            let batch = drifting_batch(&mut rng, &mut boxes, Vec2::new(0.3, 0.3));
            sap.update_many(&batch);
            prop_assert_eq!(pair_set(&sap), brute_force(&boxes), "batch of round {}", round);
        }
    }
}

fn brute_force_sorted(boxes: &[Aabb]) -> Vec<(u32, u32)> {
    brute_force(boxes).into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    // strips two mean boxes wide from 8 proxies on: boxes cross strip boundaries at nearly
    // every move, come back to strips they left, and dead entries are compacted
    #[test]
    fn striped_pairs_equal_brute_force_after_rebuild_moves_insertions_batches_and_removals(seed in any::<u64>(), n in 2usize..150) {
        let sap = StripedSweepAndPrune::with_layout(2.0, 8);
        check_striped_against_brute_force(seed, n, sap, true)?;
    }

    // the same with the parallel paths taken from 4 boxes on (strip updates, layouts, and
    // the pair list sorted in two halves), in strips and in one strip
    #[test]
    fn striped_pairs_on_two_threads_equal_brute_force(seed in any::<u64>(), n in 2usize..150) {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        pool.install(|| {
            let strips = StripedSweepAndPrune::with_layout(2.0, 8).with_parallel_from(4);
            check_striped_against_brute_force(seed, n, strips, true)?;
            let one = StripedSweepAndPrune::with_layout(1e9, usize::MAX).with_parallel_from(4);
            check_striped_against_brute_force(seed, n, one, false)
        })?;
    }
}

// random moves, insertions, batches and removals, the pairs checked after each
fn check_striped_against_brute_force(
    seed: u64,
    n: usize,
    mut sap: StripedSweepAndPrune,
    split: bool,
) -> Result<(), TestCaseError> {
    let mut rng = Rng::new(seed);
    let (extent, size) = (10.0, 0.6);
    let mut boxes: Vec<Aabb> = (0..n).map(|_| random_box(&mut rng, extent, size)).collect();
    sap.rebuild(&boxes);
    prop_assert!(
        !split || n < 8 || sap.strip_count() > 1,
        "{} strips",
        sap.strip_count()
    );
    prop_assert_eq!(sap.pairs(), brute_force_sorted(&boxes));
    for round in 0..20 {
        for (i, b) in scattered_moves(&mut rng, &mut boxes, (extent, size), Vec2::new(0.4, 0.2)) {
            sap.update(i, b);
        }
        if round % 3 == 0 {
            let b = random_box(&mut rng, extent, size);
            boxes.push(b);
            prop_assert_eq!(sap.push(b), boxes.len() - 1);
        }
        // batches small and large: pushed box by box, or sorted in with a new layout
        if round % 4 == 1 {
            let k = 1 + rng.below(if round % 8 == 1 { 3 } else { 60 }) as usize;
            let batch: Vec<Aabb> = (0..k).map(|_| random_box(&mut rng, extent, size)).collect();
            boxes.extend_from_slice(&batch);
            sap.push_many(&batch);
            prop_assert_eq!(sap.len(), boxes.len());
        }
        if round % 7 == 3 && boxes.len() > 2 {
            let p = rng.below(boxes.len() as u64) as usize;
            boxes.swap_remove(p);
            sap.swap_remove(p);
        }
        prop_assert_eq!(sap.pairs(), brute_force_sorted(&boxes), "round {}", round);
        let batch = drifting_batch(&mut rng, &mut boxes, Vec2::new(0.5, 0.3));
        sap.update_many(&batch);
        prop_assert_eq!(
            sap.pairs(),
            brute_force_sorted(&boxes),
            "batch of round {}",
            round
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn ordered_pairs_equal_a_comparison_sort_of_the_pairs(seed in any::<u64>(), n in 2usize..150) {
        let mut rng = Rng::new(seed);
        let mut boxes: Vec<Aabb> = (0..n).map(|_| random_box(&mut rng, 6.0, 0.6)).collect();
        let mut sap = SweepAndPrune::new();
        sap.rebuild(&boxes);
        prop_assert_eq!(ordered(&sap), sorted(&sap));
        // moves one at a time leave the pairs in the order they were found, not sorted
        for _ in 0..10 {
            for i in 0..boxes.len() {
                if rng.uniform() < 0.4 {
                    let b = random_box(&mut rng, 6.0, 0.6);
                    boxes[i] = b;
                    sap.update(i, b);
                }
            }
            prop_assert_eq!(ordered(&sap), sorted(&sap));
        }
    }
}

#[test]
fn touching_boxes_are_a_pair() {
    let a = Aabb {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(1.0, 1.0),
    };
    let b = Aabb {
        min: Vec2::new(1.0, 0.5),
        max: Vec2::new(2.0, 2.0),
    };
    let mut sap = SweepAndPrune::new();
    sap.rebuild(&[a, b]);
    assert_eq!(sap.pairs(), &[(0, 1)]);
    // and moving apart by a hair separates them
    let b2 = Aabb {
        min: Vec2::new(1.0 + 1e-12, 0.5),
        max: Vec2::new(2.0, 2.0),
    };
    sap.update(1, b2);
    assert!(sap.pairs().is_empty());
}

#[test]
fn incremental_insertion_of_many_proxies_equals_rebuild() {
    let mut rng = Rng::new(5);
    let boxes: Vec<Aabb> = (0..300).map(|_| random_box(&mut rng, 20.0, 0.8)).collect();
    let mut inc = SweepAndPrune::new();
    for b in &boxes {
        inc.push(*b);
    }
    let mut bulk = SweepAndPrune::new();
    bulk.rebuild(&boxes);
    assert_eq!(pair_set(&inc), pair_set(&bulk));
}

#[test]
fn serialized_broad_phase_continues_identically() {
    let mut rng = Rng::new(9);
    let boxes: Vec<Aabb> = (0..200).map(|_| random_box(&mut rng, 10.0, 0.5)).collect();
    let mut a = SweepAndPrune::new();
    a.rebuild(&boxes);
    let bytes = postcard::to_stdvec(&a).unwrap();
    let mut b: SweepAndPrune = postcard::from_bytes(&bytes).unwrap();
    b.reindex();
    for i in 0..200 {
        let d = Vec2::new(0.05 * (i % 7) as f64, -0.03 * (i % 5) as f64);
        let nb = Aabb {
            min: boxes[i].min + d,
            max: boxes[i].max + d,
        };
        a.update(i, nb);
        b.update(i, nb);
    }
    assert_eq!(a.pairs(), b.pairs(), "same pairs in the same order");
}

#[test]
fn pair_change_count_moves_only_when_the_pair_set_changes() {
    let unit = |x: f64| Aabb {
        min: Vec2::new(x, 0.0),
        max: Vec2::new(x + 1.0, 1.0),
    };
    let mut sap = SweepAndPrune::new();
    sap.rebuild(&[unit(0.0), unit(0.5), unit(5.0)]);
    let at_rebuild = sap.pair_changes();
    assert_eq!(pair_set(&sap), BTreeSet::from([(0, 1)]));
    // a move that keeps every overlap leaves the count (and the pair list) as it was
    sap.update(1, unit(0.6));
    assert_eq!(sap.pair_changes(), at_rebuild);
    // a move that creates an overlap changes it, and so does one that ends it
    sap.update(2, unit(1.2));
    let after_add = sap.pair_changes();
    assert!(after_add > at_rebuild);
    assert_eq!(pair_set(&sap), BTreeSet::from([(0, 1), (1, 2)]));
    sap.update(2, unit(5.0));
    assert!(sap.pair_changes() > after_add);
    assert_eq!(pair_set(&sap), BTreeSet::from([(0, 1)]));
}

#[test]
fn striped_pairs_do_not_depend_on_the_strip_width() {
    let mut rng = Rng::new(21);
    let boxes: Vec<Aabb> = (0..600).map(|_| random_box(&mut rng, 30.0, 0.5)).collect();
    let expected = brute_force_sorted(&boxes);
    for strip_boxes in [0.5, 1.0, 3.0, 24.0, 1e6] {
        let mut sap = StripedSweepAndPrune::with_layout(strip_boxes, 2);
        sap.rebuild(&boxes);
        assert_eq!(sap.pairs(), expected, "strips {strip_boxes} boxes wide");
    }
}

#[test]
fn a_box_far_outside_every_strip_lands_in_an_outer_strip_and_keeps_its_pairs() {
    let mut rng = Rng::new(3);
    let mut boxes: Vec<Aabb> = (0..300).map(|_| random_box(&mut rng, 10.0, 0.5)).collect();
    let mut sap = StripedSweepAndPrune::with_layout(2.0, 8);
    sap.rebuild(&boxes);
    let strips = sap.strip_count();
    // two boxes thrown far to the left overlap each other there; a third spans everything
    let far = |x: f64| Aabb {
        min: Vec2::new(x, 1.0),
        max: Vec2::new(x + 1.0, 2.0),
    };
    let wide = Aabb {
        min: Vec2::new(-1e9, 4.0),
        max: Vec2::new(1e9, 4.5),
    };
    for (i, b) in [(0, far(-1e6)), (1, far(-1e6 + 0.5)), (2, wide)] {
        boxes[i] = b;
        sap.update(i, b);
    }
    assert_eq!(sap.strip_count(), strips, "moves never change the layout");
    assert_eq!(sap.pairs(), brute_force_sorted(&boxes));
}

// a lattice of unit boxes `width` columns wide and 40 rows high, whose boxes are refreshed
// like those of a falling medium: each batch moves a third of them down by up to two rows;
// returns the swaps per moved box
fn swaps_per_move_in_a_falling_lattice(width: usize, striped: bool) -> f64 {
    let mut rng = Rng::new(17);
    let mut boxes: Vec<Aabb> = (0..width * 40)
        .map(|k| {
            let c = Vec2::new((k % width) as f64, (k / width) as f64);
            Aabb {
                min: c - Vec2::new(0.4, 0.4),
                max: c + Vec2::new(0.4, 0.4),
            }
        })
        .collect();
    let mut plain = SweepAndPrune::new();
    let mut strips = StripedSweepAndPrune::new();
    if striped {
        strips.rebuild(&boxes);
    } else {
        plain.rebuild(&boxes);
    }
    let (mut moves, mut batch) = (0usize, Vec::new());
    for _ in 0..20 {
        batch.clear();
        for (i, b) in boxes.iter_mut().enumerate() {
            if rng.uniform() < 1.0 / 3.0 {
                let d = Vec2::new(0.0, -rng.range(0.0, 2.0));
                *b = Aabb {
                    min: b.min + d,
                    max: b.max + d,
                };
                batch.push((i, *b));
            }
        }
        moves += batch.len();
        if striped {
            strips.update_many(&batch);
        } else {
            plain.update_many(&batch);
        }
    }
    let swaps = if striped { strips.swaps } else { plain.swaps };
    swaps as f64 / moves as f64
}

#[test]
fn striped_swaps_per_moving_box_do_not_grow_with_the_width_of_the_medium() {
    // (strips are about 38 columns wide: 100 columns make 3 of them, 1,000 make 27)
    let (narrow, wide) = (
        swaps_per_move_in_a_falling_lattice(100, true),
        swaps_per_move_in_a_falling_lattice(1000, true),
    );
    assert!(
        wide < 1.3 * narrow,
        "striped: {narrow:.1} swaps per move 100 wide, {wide:.1} 1,000 wide"
    );
    eprintln!("striped: {narrow:.1} swaps per move 100 wide, {wide:.1} 1,000 wide");
    // one sweep-and-prune over the whole width does ten times the work
    let (narrow, wide) = (
        swaps_per_move_in_a_falling_lattice(30, false),
        swaps_per_move_in_a_falling_lattice(300, false),
    );
    eprintln!("plain: {narrow:.1} swaps per move 30 wide, {wide:.1} 300 wide");
    assert!(
        wide > 5.0 * narrow,
        "plain: {narrow:.1} swaps per move 30 wide, {wide:.1} 300 wide"
    );
}

#[test]
fn a_large_batch_is_sorted_in_at_once_and_a_small_one_box_by_box() {
    let mut rng = Rng::new(8);
    let boxes: Vec<Aabb> = (0..5000)
        .map(|_| random_box(&mut rng, 100.0, 0.5))
        .collect();
    let mut sap = StripedSweepAndPrune::new();
    sap.push_many(&boxes);
    assert_eq!(
        sap.swaps, 0,
        "a first batch is sorted, not swapped into place"
    );
    assert!(sap.strip_count() > 1);
    let few: Vec<Aabb> = (0..10).map(|_| random_box(&mut rng, 100.0, 0.5)).collect();
    sap.push_many(&few);
    assert!(sap.swaps > 0, "ten boxes are pushed one by one");
    let all: Vec<Aabb> = boxes.iter().chain(&few).copied().collect();
    assert_eq!(sap.pairs(), brute_force_sorted(&all));
}

// A strip's dead entries pile up in `swap_remove` without a compaction; the next move in
// that strip compacted it, and its fresh lists' change count could equal the old lists' count,
// so that the pair set changed while `pair_changes` stayed (found in review).
#[test]
fn a_compaction_after_removals_does_not_hide_a_change_of_the_pairs() {
    let bx = |x0: f64, x1: f64| Aabb {
        min: Vec2::new(x0, 0.0),
        max: Vec2::new(x1, 1.0),
    };
    // 0 and 1 overlap, 2 stands apart, 17 more far away
    let mut boxes = vec![bx(0.0, 1.0), bx(0.5, 1.5), bx(5.0, 6.0)];
    boxes.extend((0..17).map(|i| bx(100.0 + 10.0 * i as f64, 101.0 + 10.0 * i as f64)));
    let mut sap = StripedSweepAndPrune::new();
    sap.rebuild(&boxes);
    for _ in 0..17 {
        sap.swap_remove(sap.len() - 1);
    }
    assert_eq!(sap.pairs(), vec![(0, 1)]);
    let before = sap.pair_changes();
    // 0 leaves 1 for 2 in the same strip: a move only, which compacts the strip
    sap.update(0, bx(5.5, 6.5));
    assert_eq!(sap.pairs(), vec![(0, 2)]);
    assert!(
        sap.pair_changes() > before,
        "the pairs changed, the count did not"
    );
}
