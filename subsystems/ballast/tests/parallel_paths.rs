//! The loops that run on several threads only for large media (from 32,768 particles in the
//! Ballast subsystem, from 196,608 coordinates in the core) give the bits of one thread.

use mbs_ballast::scenes::PileScene;
use mbs_core::{Method, SimOptions, Vec2};

// the state hash and the loaded contacts after `steps` steps of a pile just large enough for
// every parallel loop, whose odd rows are thrown down onto the even ones (so that contacts
// open, carry force and close within a few steps)
fn run(method: Method, steps: usize, threads: usize) -> (u64, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let scene = PileScene::from_name("pile-disks-66000-row300").unwrap();
        assert!(3 * scene.n >= 196_608, "the core's loops must split");
        let mut grains = scene.grains();
        for (i, g) in grains.iter_mut().enumerate() {
            if (i / scene.per_row) % 2 == 1 {
                g.vel = Vec2::new(0.0, -4.0);
            }
        }
        let options = SimOptions {
            method,
            auto_step: Some(0.5),
            ..Default::default()
        };
        let mut sim = scene.simulation_of(scene.params(), grains, options);
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let (b, _) = mbs_ballast::stages::ballast(&sim).unwrap();
        (sim.state_hash(), b.loaded_contacts())
    })
}

#[test]
fn a_large_pile_gives_the_same_bits_on_one_and_two_threads_for_both_explicit_methods() {
    for method in [Method::SymplecticEuler, Method::VelocityVerlet] {
        let one = run(method, 80, 1);
        let two = run(method, 80, 2);
        assert!(one.1 > 1000, "{}: {} loaded contacts", method.name(), one.1);
        assert_eq!(one, two, "{}", method.name());
    }
}
