//! A small filling run: determinism across threads and repeats, save/restore continuation,
//! and the rest criterion.

mod common;
use common::*;
use mbs_ballast::bst::GeometryStats;
use mbs_ballast::config::*;
use mbs_ballast::hard_box::hard_box;
use mbs_ballast::stages;
use mbs_core::*;
use std::sync::Arc;

fn fill_params(count: usize) -> BallastParams {
    let mut p = params(PairConfig::automatic(200.0, 0.4, 0.5));
    p.box_ = Some(BoxConfig {
        width: 0.2,
        height: 0.3,
        wall_thickness: 0.05,
        shift: 0.0,
    });
    p.infill.count = count;
    p.infill.width = 0.18;
    p.infill.bottom = 0.005;
    p.infill.gap = 0.002;
    p.rest = RestConfig {
        max_speed: 0.02,
        hold_time: 0.02,
    };
    p.seed = 42;
    p
}

// the options of these fills: explicit methods at half the stable step
fn options(method: Method) -> SimOptions {
    SimOptions {
        method,
        step: 2e-4,
        auto_step: method.is_explicit().then_some(0.5),
        ..Default::default()
    }
}

fn build(method: Method, count: usize) -> (Arc<Model>, BallastParams, SimOptions) {
    let params = fill_params(count);
    let bx = hard_box(&params, &[], 0, 0);
    let parts = ModelParts {
        name: "small fill".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: bx.bodies,
        joints: bx.joints,
        drives: bx.drives,
        ..Default::default()
    };
    (
        Arc::new(Model::build(parts).unwrap()),
        params,
        options(method),
    )
}

fn new_sim(model: &Arc<Model>, params: &BallastParams, options: SimOptions) -> Simulation {
    let stats = GeometryStats::from_toml_str(PENTAGONS).unwrap();
    let b = mbs_ballast::ballast::medium(params.clone(), &stats).unwrap();
    Simulation::new(model.clone(), options, vec![Box::new(b)]).unwrap()
}

fn run_hash(threads: usize, method: Method, t: f64) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let (model, params, options) = build(method, 60);
        let mut sim = new_sim(&model, &params, options);
        sim.run_until(t, &mut ()).unwrap();
        sim.snapshot().hash()
    })
}

#[test]
fn small_fill_gives_the_same_state_hash_on_one_and_two_threads_and_on_repeats() {
    for method in [Method::SymplecticEuler, Method::Bdf2] {
        let a = run_hash(1, method, 0.05);
        let b = run_hash(2, method, 0.05);
        let c = run_hash(2, method, 0.05);
        eprintln!("{}: {a:016x} {b:016x} {c:016x}", method.name());
        assert_eq!(a, b, "{}: 1 vs 2 threads", method.name());
        assert_eq!(b, c, "{}: repeated run", method.name());
    }
}

// the 60-particle fill after `steps` steps
fn stepped(method: Method, steps: usize) -> Simulation {
    let (model, params, options) = build(method, 60);
    let mut sim = new_sim(&model, &params, options);
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

#[test]
fn a_streamed_checkpoint_is_the_snapshot_byte_for_byte() {
    // mid-fill, with contacts and their tangential histories (Park keeps past states too)
    let sim = stepped(Method::Park, 300);
    let snapshot = sim.snapshot();
    assert!(snapshot.subsystems[1].payload.len() > 60 * 100);
    let mut streamed = Vec::new();
    sim.write_state(&mut streamed).unwrap();
    assert!(streamed == snapshot.to_bytes(), "the streamed bytes differ");
    let mut written = Vec::new();
    snapshot.write_to(&mut written).unwrap();
    assert!(written == streamed);
    assert_eq!(sim.state_hash(), snapshot.hash());
}

// a disk that is full after `room` bytes
struct FullAfter(usize);

impl std::io::Write for FullAfter {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        if bytes.len() > self.0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "no space left on device",
            ));
        }
        self.0 -= bytes.len();
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_streamed_checkpoint_on_a_full_disk_fails_with_the_disks_error() {
    let sim = stepped(Method::SymplecticEuler, 50);
    let total = sim.snapshot().to_bytes().len();
    // in the state's head, in the main system's snapshot, in the medium's payload
    for room in [5, 40, total / 2, total - 1] {
        let e = sim.write_state(&mut FullAfter(room)).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::StorageFull, "{room}: {e}");
        assert!(e.to_string().contains("no space left"), "{room}: {e}");
    }
    assert!(sim.write_state(&mut FullAfter(total)).is_ok());
}

#[test]
fn fill_save_restore_continue_equals_uninterrupted() {
    for method in [Method::VelocityVerlet, Method::Park] {
        let (model, params, options) = build(method, 60);
        // split at a step boundary (the automatic explicit step is not a round number)
        let mut whole = new_sim(&model, &params, options);
        for _ in 0..400 {
            whole.step().unwrap();
        }
        let mut first = new_sim(&model, &params, options);
        for _ in 0..200 {
            first.step().unwrap();
        }
        let state = State::from_bytes(&first.snapshot().to_bytes()).unwrap();
        // a fresh medium of the same model; the snapshot replaces its particles
        let fresh = mbs_ballast::Ballast::new(params.clone()).unwrap();
        let mut second =
            Simulation::restore(model.clone(), options, vec![Box::new(fresh)], state).unwrap();
        for _ in 0..200 {
            second.step().unwrap();
        }
        assert_eq!(
            whole.snapshot().hash(),
            second.snapshot().hash(),
            "{}: restored run differs",
            method.name()
        );
    }
}

#[test]
fn fill_comes_to_rest_and_reports_a_plausible_medium() {
    let (model, params, options) = build(Method::Bdf2, 60);
    let mut sim = new_sim(&model, &params, options);
    let report = stages::fill(&mut sim, 2.0, &mut ()).unwrap();
    eprintln!("{report:#?}");
    assert!(
        matches!(report.stop, stages::FillStop::AtRest(_)),
        "{:?}",
        report.stop
    );
    assert_eq!(report.particles, 60);
    assert!(report.kinematics.max_speed < 0.02);
    assert!(report.structure.porosity > 0.05 && report.structure.porosity < 0.5);
    assert!(report.coordination > 2.0);
    // every particle is inside the box and above the bottom
    let (b, x) = sim.with_coords(sim.find::<mbs_ballast::Ballast>().unwrap());
    let q = x.q;
    for i in 0..b.len() {
        assert!(
            q[3 * i].abs() < 0.1 && q[3 * i + 1] > 0.0,
            "particle {i} escaped"
        );
    }
}
