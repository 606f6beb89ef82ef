//! The plain run of a model with a medium (`ballast run`): the plain run's columns, its
//! energies always among them, then the medium's.

mod common;
use common::*;
use mbs_ballast::config::PairConfig;
use mbs_core::*;
use mbs_stages::{PlainRun, Stage};

// a disk above the floor
fn one_disk() -> Simulation {
    let disk = particle(
        mbs_ballast::Shape::disk(0.01, 0.2),
        2600.0,
        Vec2::new(0.0, 0.05),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    scene(
        true,
        Vec2::new(0.0, -9.81),
        params(PairConfig::automatic(100.0, 0.3, 0.5)),
        vec![disk],
        options(Method::VelocityVerlet, 1e-4),
    )
}

#[test]
fn a_plain_run_of_a_medium_records_the_energies_then_the_mediums_columns() {
    let sim = one_disk();
    let plain = PlainRun {
        dofs: Vec::new(),
        energy: false,
    };
    let stage = mbs_ballast::stages::plain_run(&sim, plain);
    let columns = stage.columns(&sim);
    assert_eq!(
        columns[..5],
        [
            "kinetic_J",
            "potential_J",
            "kinetic_energy_J",
            "max_speed_m_s",
            "contacts"
        ]
    );
    assert_eq!(columns.last().unwrap(), "floor_Fw_N");
    let mut row = Vec::new();
    stage.row(&sim, &mut row);
    assert_eq!(row.len(), columns.len());
    // the disk's weight at its height, with the main system's zero
    let m = ballast(&sim).masses()[0];
    assert_eq!(row[1], sim.potential_energy());
    assert!((row[1] - m * 9.81 * 0.05).abs() < 1e-12, "{}", row[1]);
}

#[test]
fn a_plain_run_without_a_medium_is_the_plain_run() {
    let sim = Simulation::new(
        model_over(Some(floor_body(1.0)), Vec2::new(0.0, -9.81)),
        options(Method::VelocityVerlet, 1e-4),
        Vec::new(),
    )
    .unwrap();
    let plain = PlainRun {
        dofs: Vec::new(),
        energy: false,
    };
    let stage = mbs_ballast::stages::plain_run(&sim, plain.clone());
    assert_eq!(stage.columns(&sim), plain.columns(&sim));
    assert!(stage.columns(&sim).is_empty());
}
