//! The loops that run on several threads only for large media (from 32,768 particles in the
//! Ballast subsystem, from 196,608 coordinates in the core) give the bits of one thread.

use mbs_ballast::ballast::Ballast;
use mbs_ballast::scenes::PileScene;
use mbs_core::{CoreError, JacobianPolicy, Method, SimOptions, Vec2};

// runs `f` on a pool of `threads` threads
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

// the scene's grains with the odd rows thrown down onto the even ones (so that contacts open,
// carry force and close within a few steps)
fn thrown_rows(scene: &PileScene) -> Vec<mbs_ballast::ballast::NewParticle> {
    let mut grains = scene.grains();
    for (i, g) in grains.iter_mut().enumerate() {
        if (i / scene.per_row) % 2 == 1 {
            g.vel = Vec2::new(0.0, -4.0);
        }
    }
    grains
}

// the state hash and the loaded contacts after `steps` steps of a pile just large enough for
// every parallel loop
fn run(method: Method, steps: usize, threads: usize) -> (u64, usize) {
    on_threads(threads, || {
        let scene = PileScene::from_name("pile-disks-66000-row300").unwrap();
        assert!(3 * scene.n >= 196_608, "the core's loops must split");
        let grains = thrown_rows(&scene);
        let options = SimOptions {
            method,
            auto_step: Some(0.5),
            ..Default::default()
        };
        let mut sim = scene.simulation_of(scene.params(), grains, options);
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let b = sim.get(sim.find::<Ballast>().unwrap());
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

// the state hash and the contact list (bodies and features, in order, and the bits of each
// force) after `steps` steps of a small pile whose Ballast loops run on all threads from 64
// items on (with chunks shrunk in proportion): every parallel path of the subsystem, also
// those that large media reach only with tens of thousands of contacts. The list is compared
// itself because with two contacts or fewer per grain a different order gives the same sums.
fn run_small(
    method: Method,
    jacobian: JacobianPolicy,
    steps: usize,
    threads: usize,
) -> (u64, Vec<String>) {
    on_threads(threads, || {
        // five rows of 300: several strips of the broad phase
        let scene = PileScene::from_name("pile-pentagons-1500-row300").unwrap();
        let grains = thrown_rows(&scene);
        let options = SimOptions {
            method,
            jacobian,
            step: 4e-5,
            auto_step: method.is_explicit().then_some(0.5),
            ..Default::default()
        };
        let mut sim = scene.simulation_of(scene.params(), grains, options);
        let medium = sim.find::<Ballast>().unwrap();
        sim.get_mut(medium).set_parallel_threshold(64);
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let b = sim.get(sim.find::<Ballast>().unwrap());
        let contacts = b
            .contacts()
            .iter()
            .zip(b.contact_forces())
            .map(|(c, f)| {
                let bits: Vec<u64> = f.on_v.iter().map(|z| z.to_bits()).collect();
                format!("{:?} {:?} {} {} {bits:?}", c.v, c.e, c.vertex, c.edge)
            })
            .collect();
        (sim.state_hash(), contacts)
    })
}

#[test]
fn every_parallel_path_of_the_subsystem_gives_the_bits_of_one_thread_for_every_method() {
    // the explicit runs last until the thrown rows have hit each other (symplectic Euler's
    // step is 1.6 times velocity Verlet's: fewer steps for the same time)
    let runs = [
        (Method::SymplecticEuler, JacobianPolicy::BlockDiagonal, 82),
        (Method::VelocityVerlet, JacobianPolicy::BlockDiagonal, 120),
        (Method::ImplicitEuler, JacobianPolicy::Full, 160),
        (Method::Bdf2, JacobianPolicy::BlockDiagonal, 160),
        (Method::Park, JacobianPolicy::BlockDiagonal, 160),
    ];
    for (method, jacobian, steps) in runs {
        let one = run_small(method, jacobian, steps, 1);
        let two = run_small(method, jacobian, steps, 2);
        assert!(
            one.1.len() >= 4 * 64,
            "{}: {} contacts, too few for the contact loops to split",
            method.name(),
            one.1.len()
        );
        let first = one.1.iter().zip(&two.1).position(|(a, b)| a != b);
        assert!(
            one.1.len() == two.1.len() && first.is_none(),
            "{}: the contact lists differ (lengths {} and {}, first difference at {first:?})",
            method.name(),
            one.1.len(),
            two.1.len()
        );
        assert_eq!(one.0, two.0, "{}: state hashes", method.name());
    }
}

#[test]
fn a_velocity_that_is_not_finite_in_a_large_medium_stops_the_step_on_two_threads() {
    // the update loops' finiteness check on several threads: each chunk's answer must count
    for method in [Method::SymplecticEuler, Method::VelocityVerlet] {
        on_threads(2, || {
            let scene = PileScene::from_name("pile-disks-66000-row300").unwrap();
            let mut grains = scene.grains();
            grains[40_000].vel = Vec2::new(0.0, f64::NAN);
            let options = SimOptions {
                method,
                auto_step: Some(0.5),
                ..Default::default()
            };
            let mut sim = scene.simulation_of(scene.params(), grains, options);
            let before = (sim.time(), sim.state_hash());
            match sim.step() {
                Err(CoreError::NonFinite { dof, .. }) => {
                    assert!(
                        dof.starts_with("particle 40000 "),
                        "{}: {dof}",
                        method.name()
                    )
                }
                other => panic!("{}: {other:?}", method.name()),
            }
            assert_eq!((sim.time(), sim.state_hash()), before, "{}", method.name());
        });
    }
}
