//! Subsystems by typed handle, and the edit API: a running simulation grows (new dofs of a
//! subsystem, new main-system bodies) in place, and checkpoints taken before or after an edit
//! continue to the bits of the uninterrupted edited run.

mod common;

use common::beads::Beads;
use common::*;
use mbs_core::*;
use std::sync::Arc;

// the hanging block with two beads after it
fn block_and_beads(method: Method) -> (Simulation, Handle<Beads>) {
    let mut sim = hanging_block(method, 1e-3, JacobianPolicy::Full);
    let h = sim.add(Beads::new(&[0.0, 0.5]));
    (sim, h)
}

// a free sleeper of 10 kg appended to `model`, 0.2 m to the right of the base, at rest
fn with_sleeper(model: &Model) -> Arc<Model> {
    let (nb, nq, nj) = (model.bodies.len(), model.nq(), model.joints.len());
    let more = ModelParts {
        bodies: vec![body("sleeper", 10.0, 0.5)],
        joints: vec![Joint {
            name: "sleeper_free".into(),
            parent: None,
            child: BodyId(nb),
            chain: Elementary::planar(
                Motion::Dof(DofId(nq)),
                Motion::Dof(DofId(nq + 1)),
                Motion::Dof(DofId(nq + 2)),
            ),
        }],
        dofs: vec![
            dof("sleeper_u", nj, DofKind::Translation, 0.2, 0.0),
            dof("sleeper_w", nj, DofKind::Translation, 0.0, 0.0),
            dof("sleeper_phi", nj, DofKind::Rotation, 0.0, 0.0),
        ],
        ..Default::default()
    };
    Arc::new(model.extend(more).expect("a valid extension"))
}

// the edit of these tests: a sleeper and a bead join the running simulation
fn edit(sim: &mut Simulation) {
    let extended = with_sleeper(sim.model());
    sim.extend_model(extended).unwrap();
    let beads = sim.find::<Beads>().expect("the beads");
    sim.edit(beads, |b, c| b.add(c, &[1.0])).unwrap();
}

#[test]
fn a_handle_reaches_its_subsystem_as_its_own_type_and_a_foreign_one_is_refused() {
    let (mut sim, h) = block_and_beads(Method::Bdf2);
    assert_eq!(h.index(), 1);
    assert_eq!(sim.find::<Beads>(), Some(h));
    assert_eq!(sim.get(h).rest, [0.0, 0.5]);
    sim.get_mut(h).rest[1] = 0.6;
    assert_eq!(sim.with_coords(h).0.rest, [0.0, 0.6]);
    assert_eq!(sim.with_coords(h).1.q, [0.1, 0.6]);
    let lone = hanging_block(Method::Bdf2, 1e-3, JacobianPolicy::Full);
    assert!(lone.find::<Beads>().is_none());
    assert!(matches!(
        lone.try_get(h),
        Err(CoreError::Handle { index: 1, .. })
    ));
}

#[test]
fn an_edit_grows_the_state_in_place_and_keeps_every_other_coordinate() {
    let (mut sim, h) = block_and_beads(Method::VelocityVerlet);
    sim.run_until(0.05, &mut ()).unwrap();
    let before = sim.state().clone();
    sim.edit(h, |b, c| b.add(c, &[1.0, 2.0])).unwrap();
    let after = sim.state();
    assert_eq!(after.layout, [3, 4]);
    assert_eq!(after.q[..5], before.q[..5]);
    assert_eq!(after.v[..5], before.v[..5]);
    assert_eq!(after.q[5..], [1.1, 2.1]);
    assert_eq!(after.v[5..], [0.0, 0.0]);
    assert!(
        after.history.accel.is_none(),
        "an edit restarts the history"
    );
    assert_eq!(after.t, before.t);
}

#[test]
fn an_edit_that_leaves_coordinates_and_dofs_unequal_is_refused() {
    let (mut sim, h) = block_and_beads(Method::Bdf2);
    let e = sim
        .edit(h, |b, _| b.rest.push(3.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("an edit left 2 coordinates for 3 degrees of freedom"),
        "{e}"
    );
}

#[test]
fn a_body_added_to_a_running_model_falls_freely_from_where_it_was_placed() {
    let (mut sim, _) = block_and_beads(Method::VelocityVerlet);
    sim.run_until(0.05, &mut ()).unwrap();
    let block: Vec<f64> = sim.state().q[..3].to_vec();
    let t1 = sim.time();
    edit(&mut sim);
    assert_eq!(sim.state().layout, [6, 3]);
    assert_eq!(sim.state().q[..3], block[..]);
    assert_eq!(sim.state().q[3..6], [0.2, 0.0, 0.0]);
    sim.run_until(0.15, &mut ()).unwrap();
    // velocity Verlet is exact for a constant acceleration
    let dt = sim.time() - t1;
    let w = sim.state().q[4];
    let expected = -0.5 * 9.81 * dt * dt;
    assert!((w - expected).abs() < 1e-12, "w = {w}, expected {expected}");
    assert_eq!(sim.model().body_id("sleeper"), Some(BodyId(1)));
}

#[test]
fn an_extension_that_does_not_keep_the_old_model_first_is_refused() {
    let sim = hanging_block(Method::Bdf2, 1e-3, JacobianPolicy::Full);
    let other = double_pendulum(Method::Bdf2, 1e-3, JacobianPolicy::Full);
    let e = other.model().extends(sim.model()).unwrap_err();
    assert_eq!(e, "bodies 0 differs from the old model's");
    let e = sim.model().extends(other.model()).unwrap_err();
    assert_eq!(e, "the new model has fewer bodies (1 < 2)");
}

#[test]
fn checkpoints_before_and_after_an_edit_continue_to_the_bits_of_the_uninterrupted_edited_run() {
    for method in Method::ALL {
        // uninterrupted: run, edit at 50 ms, run on
        let (mut whole, _) = block_and_beads(method);
        whole.run_until(0.05, &mut ()).unwrap();
        edit(&mut whole);
        let after_edit = whole.snapshot().to_bytes();
        whole.run_until(0.1, &mut ()).unwrap();

        // a checkpoint before the edit, restored under the old model and edited the same way
        let (mut first, _) = block_and_beads(method);
        first.run_until(0.05, &mut ()).unwrap();
        let before = State::from_bytes(&first.snapshot().to_bytes()).unwrap();
        let fresh = hanging_block(method, 1e-3, JacobianPolicy::Full);
        let mut resumed = Simulation::restore(
            fresh.model().clone(),
            *fresh.options(),
            vec![Box::new(Beads::default())],
            before,
        )
        .unwrap();
        edit(&mut resumed);
        assert_eq!(resumed.snapshot().to_bytes(), after_edit, "{method:?}");
        resumed.run_until(0.1, &mut ()).unwrap();
        assert_eq!(
            resumed.state_hash(),
            whole.state_hash(),
            "{method:?} before"
        );

        // a checkpoint after the edit, restored under the extended model
        let state = State::from_bytes(&after_edit).unwrap();
        let extended = with_sleeper(fresh.model());
        let mut resumed = Simulation::restore(
            extended,
            *fresh.options(),
            vec![Box::new(Beads::default())],
            state,
        )
        .unwrap();
        resumed.run_until(0.1, &mut ()).unwrap();
        assert_eq!(resumed.state_hash(), whole.state_hash(), "{method:?} after");
        assert_eq!(resumed.motion_hash(), whole.motion_hash());
    }
}
