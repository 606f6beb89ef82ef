//! The loops that run on several threads only for large media (from 32,768 particles in the
//! Ballast subsystem, from 196,608 coordinates in the core) give the bits of one thread.

use mbs_ballast::scenes::PileScene;
use mbs_core::{Method, SimOptions};

// the state hash after `steps` steps of a pile just large enough for every parallel loop
fn hash_after(method: Method, steps: usize, threads: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let scene = PileScene::from_name("pile-disks-66000-row300").unwrap();
        let mut sim = scene.simulation(SimOptions {
            method,
            auto_step: Some(0.5),
            ..Default::default()
        });
        assert!(3 * scene.n >= 196_608, "the core's loops must split");
        for _ in 0..steps {
            sim.step().unwrap();
        }
        sim.state_hash()
    })
}

#[test]
fn a_large_pile_gives_the_same_bits_on_one_and_two_threads_for_both_explicit_methods() {
    for method in [Method::SymplecticEuler, Method::VelocityVerlet] {
        let one = hash_after(method, 40, 1);
        let two = hash_after(method, 40, 2);
        assert_eq!(one, two, "{}", method.name());
    }
}
