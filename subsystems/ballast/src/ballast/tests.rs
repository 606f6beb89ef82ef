//! Unit tests of the medium's internals (the integration tests in `tests/` use its public
//! interface).

use super::Contact;
use super::snapshot::SNAPSHOT_VERSION;
use super::{Ballast, BodyRef, Committed, NewParticle};
use crate::contact::ContactForces;
use crate::shape::Shape;
use mbs_core::{Coords, Pose2, StepContext, Subsystem, Vec2};

// the contact records are most of a dense medium's memory (docs/benchmarks.md)
#[test]
fn contact_records_and_their_forces_keep_their_documented_sizes() {
    assert!(std::mem::size_of::<Contact>() <= 96);
    assert!(std::mem::size_of::<ContactForces>() <= 104);
}

// docs/physics.md §3.3: the history survives a move of the vertex to a neighbouring edge of
// the other body, re-projected on the new tangent
#[test]
fn a_history_committed_on_a_neighbouring_edge_is_projected_on_the_new_tangent() {
    let params = crate::scenes::PileScene::from_name("pile-disks-1000")
        .expect("a benchmark scene")
        .params();
    let mut b = Ballast::new(params).expect("valid parameters");
    // a regular pentagon (edges turning by 72 degrees) with a flat bottom edge, and a
    // small square whose top corner presses up into the middle of that edge
    let r = 0.01;
    let pentagon: Vec<Vec2> = (0..5)
        .map(|k| {
            let a = -std::f64::consts::FRAC_PI_2
                + std::f64::consts::PI / 5.0
                + 2.0 * std::f64::consts::PI * k as f64 / 5.0;
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    let bottom = -r * (std::f64::consts::PI / 5.0).cos();
    let a = 0.004;
    let diamond = vec![
        Vec2::new(0.0, -a),
        Vec2::new(a, 0.0),
        Vec2::new(0.0, a),
        Vec2::new(-a, 0.0),
    ];
    // a shallow sensitivity depth on the pentagon, so that the corner in the middle of
    // one edge is not under its neighbours (whose kept edge would win by hysteresis)
    let new = |v: Vec<Vec2>, pos: Vec2, depth: f64| NewParticle {
        shape: Shape::polygon(v, depth).expect("a valid outline"),
        density: 2000.0,
        fraction: 0,
        pose: Pose2::new(pos, 0.0),
        vel: Vec2::zeros(),
        omega: 0.0,
    };
    b.place_particles(vec![
        new(pentagon, Vec2::zeros(), 0.05),
        new(diamond, Vec2::new(0.0005, bottom - a + 1e-4), 0.2),
    ]);
    let (mut q, mut v) = (vec![0.0; b.ndof()], vec![0.0; b.ndof()]);
    b.write_coordinates(&mut q, &mut v);
    let ctx = StepContext {
        t: 0.0,
        t_start: 0.0,
        h: 1e-5,
        gravity: Vec2::zeros(),
        policy: mbs_core::JacobianPolicy::BlockDiagonal,
        point: 0,
    };
    let x = Coords { q: &q, v: &v };
    b.prepare(&ctx, x).expect("prepared");
    b.detect(&ctx, x, &()).expect("detected");
    let first = *b
        .contacts()
        .iter()
        .find(|c| c.v == BodyRef::Particle(1))
        .expect("the square's corner presses into the pentagon");
    assert_eq!(first.history, 0.0);
    // a displacement committed along the next edge of the pentagon
    let old_edge = (first.edge + 1) % 5;
    let s = 3e-5;
    let key = b.contact_key(&first);
    b.set_history(vec![(
        key,
        Committed {
            s,
            edge: old_edge,
            stamp: b.state.stamp,
        },
    )]);
    b.detect(&ctx, x, &()).expect("detected");
    let again = b
        .contacts()
        .iter()
        .find(|c| c.v == BodyRef::Particle(1))
        .expect("the same contact");
    assert_eq!(again.edge, first.edge, "the corner is still under its edge");
    let es = &b.shapes()[0];
    let projected = s * es
        .edge_dir(old_edge as usize)
        .dot(&es.edge_dir(first.edge as usize));
    assert_eq!(again.history, projected);
    assert!((projected - s * (2.0 * std::f64::consts::PI / 5.0).cos()).abs() < 1e-12 * s);
}

#[test]
fn a_snapshot_of_an_earlier_layout_is_refused_with_a_message_that_says_so() {
    let params = crate::scenes::PileScene::from_name("pile-disks-1000")
        .expect("a benchmark scene")
        .params();
    let mut b = Ballast::new(params).expect("valid parameters");
    let mut snap = b.save();
    assert!(b.restore(&snap).is_ok());
    snap.version = SNAPSHOT_VERSION - 1;
    let e = b.restore(&snap).expect_err("an older layout").to_string();
    assert!(e.contains("earlier version"), "{e}");
}
