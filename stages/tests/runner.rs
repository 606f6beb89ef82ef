//! The stage runner: series on a grid of steps, checkpoints with the stage's record, resume
//! to the same bits after a crash, the criterion's stop, and the failure state.

use mbs_core::force::JointSpringDamper;
use mbs_core::*;
use mbs_io::checkpoint;
use mbs_stages::{Stage, StageConfig, StageError, run_stage};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

// a unit mass on a damped spring (omega = 20 rad/s, damping ratio 0.05), released at 0.1 m
fn oscillator(method: Method, step: f64, stiffness: f64) -> Simulation {
    let parts = ModelParts {
        name: "oscillator".into(),
        gravity: Vec2::zeros(),
        bodies: vec![Body {
            name: "mass".into(),
            mass: 1.0,
            inertia: 1.0,
            com: Vec2::zeros(),
            surface: None,
        }],
        joints: vec![Joint {
            name: "slider".into(),
            parent: None,
            child: BodyId(0),
            chain: vec![Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: Motion::Dof(DofId(0)),
            }],
        }],
        dofs: vec![Dof {
            name: "x".into(),
            joint: 0,
            kind: DofKind::Translation,
            initial_value: 0.1,
            initial_rate: 0.0,
        }],
        forces: vec![ForceSlot {
            name: "spring".into(),
            ports: vec![Port::Dof(DofId(0))],
            element: Arc::new(JointSpringDamper {
                stiffness,
                damping: 2.0,
                free_value: 0.0,
                preload: 0.0,
            }),
        }],
        ..Default::default()
    };
    let options = SimOptions {
        method,
        step,
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

/// Settles: done once |x| < 1 mm for 0.25 s (most of a period) without interruption; the time it has been
/// settled since is its record.
#[derive(Default)]
struct Settle {
    since: Option<f64>,
    panic_at: Option<f64>,
}

impl Stage for Settle {
    fn kind(&self) -> &'static str {
        "settle"
    }
    fn columns(&self, _: &Simulation) -> Vec<String> {
        vec!["x_m".into(), "settled".into()]
    }
    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        out.push(sim.state().q[0]);
        out.push(self.since.is_some() as u8 as f64);
    }
    fn after_step(&mut self, sim: &Simulation, _: &StepStats) -> Flow {
        if let Some(t) = self.panic_at
            && sim.time() >= t
        {
            panic!("the process dies at t = {}", sim.time());
        }
        let t = sim.time();
        self.since = if sim.state().q[0].abs() < 1e-3 {
            Some(self.since.unwrap_or(t))
        } else {
            None
        };
        match self.since {
            Some(s) if t - s >= 0.25 => ControlFlow::Break(Stop::Done(format!("settled at {t}"))),
            _ => ControlFlow::Continue(()),
        }
    }
    fn save(&self) -> Vec<u8> {
        match self.since {
            Some(s) => s.to_le_bytes().to_vec(),
            None => Vec::new(),
        }
    }
    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        self.since = match payload.len() {
            0 => None,
            8 => Some(f64::from_le_bytes(payload.try_into().unwrap())),
            n => {
                return Err(StageError::Record {
                    kind: "settle".into(),
                    message: format!("{n} bytes"),
                });
            }
        };
        Ok(())
    }
}

fn config(dir: &Path) -> StageConfig {
    StageConfig {
        name: "settle".into(),
        out_dir: dir.to_path_buf(),
        series_file: "settle.csv".into(),
        checkpoint_file: "checkpoint.mbs".into(),
        end_time: 5.0,
        series_every: 7,
        checkpoint_every: Some(0.1),
        model: None,
        record: None,
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbs-stages-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn a_criterion_ends_the_stage_with_its_reason_a_final_row_and_a_checkpoint() {
    let dir = scratch("criterion");
    let mut sim = oscillator(Method::Bdf2, 1e-3, 400.0);
    let run = run_stage(
        &mut sim,
        &mut Settle::default(),
        &config(&dir),
        None,
        &mut |_| {},
    )
    .unwrap();
    let Ending::Stopped(reason) = &run.outcome.ending else {
        panic!(
            "the criterion did not stop the stage: {:?}",
            run.outcome.ending
        )
    };
    assert!(reason.starts_with("settled at"), "{reason}");
    assert!(sim.time() < 5.0 && sim.time() > 1.0, "t = {}", sim.time());
    let text = std::fs::read_to_string(dir.join("settle.csv")).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(last[0], sim.time(), "the final state has its row");
    assert!(text.starts_with("t_s,step,x_m,settled\n"));
    let ck = checkpoint::read(&dir.join("checkpoint.mbs")).unwrap();
    assert_eq!(ck.state.t, sim.time());
    let record = ck.stage.unwrap();
    assert_eq!((record.kind.as_str(), record.started_at), ("settle", 0.0));
    assert_eq!(record.payload.len(), 8, "the settled time is in the record");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_stage_killed_after_a_checkpoint_resumes_to_the_bits_of_an_uninterrupted_run() {
    for method in [Method::VelocityVerlet, Method::Park] {
        let whole_dir = scratch("whole");
        let mut whole = oscillator(method, 1e-3, 400.0);
        run_stage(
            &mut whole,
            &mut Settle::default(),
            &config(&whole_dir),
            None,
            &mut |_| {},
        )
        .unwrap();

        // the process dies between two checkpoints, once the settled timer has started
        let dir = scratch("killed");
        let died = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut sim = oscillator(method, 1e-3, 400.0);
            let mut stage = Settle {
                since: None,
                panic_at: Some(whole.time() - 0.02),
            };
            let _ = run_stage(&mut sim, &mut stage, &config(&dir), None, &mut |_| {});
        }));
        assert!(died.is_err());
        let ck = checkpoint::read(&dir.join("checkpoint.mbs")).unwrap();
        assert!(
            ck.stage.as_ref().unwrap().payload.len() == 8,
            "{method:?}: not yet settled"
        );
        let fresh = oscillator(method, 1e-3, 400.0);
        let mut sim =
            Simulation::restore(fresh.model().clone(), *fresh.options(), vec![], ck.state).unwrap();
        run_stage(
            &mut sim,
            &mut Settle::default(),
            &config(&dir),
            ck.stage.as_ref(),
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(sim.state_hash(), whole.state_hash(), "{method:?}");
        for file in ["settle.csv", "checkpoint.mbs"] {
            assert_eq!(
                std::fs::read(dir.join(file)).unwrap(),
                std::fs::read(whole_dir.join(file)).unwrap(),
                "{method:?}: {file}"
            );
        }
        std::fs::remove_dir_all(dir).ok();
        std::fs::remove_dir_all(whole_dir).ok();
    }
}

#[test]
fn a_failing_simulation_saves_its_last_good_state_with_the_stage_record() {
    let dir = scratch("failing");
    // an explicit step far above 2 / omega diverges
    let mut sim = oscillator(Method::SymplecticEuler, 1e-2, 1e6);
    let err = run_stage(
        &mut sim,
        &mut Settle::default(),
        &config(&dir),
        None,
        &mut |_| {},
    )
    .unwrap_err();
    let StageError::Simulation { source, saved } = &err else {
        panic!("{err}")
    };
    assert!(matches!(source, CoreError::NonFinite { .. }), "{source}");
    let saved = saved.as_ref().unwrap();
    assert_eq!(saved, &dir.join("failure-state.mbs"));
    let ck = checkpoint::read(saved).unwrap();
    assert!(ck.state.q.iter().all(|x| x.is_finite()));
    assert_eq!(ck.state.t, sim.time());
    assert_eq!(ck.stage.unwrap().kind, "settle");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_checkpoint_of_another_stage_kind_is_refused() {
    let dir = scratch("kind");
    let mut sim = oscillator(Method::Bdf2, 1e-3, 400.0);
    let record = mbs_io::StageRecord {
        kind: "fill".into(),
        name: "fill".into(),
        started_at: 0.0,
        payload: vec![],
    };
    let err = run_stage(
        &mut sim,
        &mut Settle::default(),
        &config(&dir),
        Some(&record),
        &mut |_| {},
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "the checkpoint's stage record is of a fill stage, not of a settle stage"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// Kicks the mass at the times it names (its velocity grows by 0.05 m/s at each, through
/// the edit API) and records when each kick happened; its record is the next kick's number.
struct Kicks {
    at: Vec<f64>,
    next: usize,
    done: Vec<f64>,
    // the process dies inside this kick, before it is made
    die_at: Option<usize>,
}

impl Kicks {
    fn new(at: &[f64]) -> Self {
        Kicks {
            at: at.to_vec(),
            next: 0,
            done: Vec::new(),
            die_at: None,
        }
    }
}

impl Stage for Kicks {
    fn kind(&self) -> &'static str {
        "kicks"
    }
    fn columns(&self, _: &Simulation) -> Vec<String> {
        vec!["x_m".into(), "kicks".into()]
    }
    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        out.push(sim.state().q[0]);
        out.push(self.next as f64);
    }
    fn next_edit(&self, _: &Simulation) -> Option<f64> {
        self.at.get(self.next).copied()
    }
    fn edit(&mut self, sim: &mut Simulation) -> Result<(), StageError> {
        if self.die_at == Some(self.next) {
            panic!("the process dies at kick {}", self.next);
        }
        sim.edit_main(|_, v| v[0] += 0.05);
        self.done.push(sim.time());
        self.next += 1;
        Ok(())
    }
    fn save(&self) -> Vec<u8> {
        (self.next as u64).to_le_bytes().to_vec()
    }
    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        let bytes: [u8; 8] = payload.try_into().map_err(|_| StageError::Record {
            kind: "kicks".into(),
            message: format!("{} bytes", payload.len()),
        })?;
        self.next = u64::from_le_bytes(bytes) as usize;
        Ok(())
    }
}

const KICKS: [f64; 4] = [0.0, 0.2005, 0.5, 0.77777];

fn kick_config(dir: &Path, checkpoint_every: f64) -> StageConfig {
    StageConfig {
        end_time: 1.0,
        checkpoint_every: Some(checkpoint_every),
        ..config(dir)
    }
}

#[test]
fn an_editing_stage_edits_between_steps_at_the_times_it_names() {
    let dir = scratch("kicks");
    let mut sim = oscillator(Method::VelocityVerlet, 1e-3, 400.0);
    let mut stage = Kicks::new(&KICKS);
    let run = run_stage(
        &mut sim,
        &mut stage,
        &kick_config(&dir, 0.1),
        None,
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(run.outcome.ending, Ending::EndTime);
    assert_eq!(stage.done.len(), KICKS.len());
    for (t, want) in stage.done.iter().zip(KICKS) {
        assert!((t - want).abs() < 1e-12, "kicked at {t} s for {want} s");
    }
    // the stretches between the edits add up to the run; the steps that reach a kick are
    // shortened to it and the others keep the nominal step
    assert_eq!(run.outcome.stats.steps, sim.state().stats.steps);
    assert!(run.outcome.stats.min_step < 1e-3 && run.outcome.stats.max_step <= 1e-3 + 1e-15);
    assert_eq!(sim.time(), 1.0);
    // a kick of 0.05 m/s at t = 0 from rest at 0.1 m: the mass moves faster than the free
    // oscillation would (its rate at the start is the kick)
    let text = std::fs::read_to_string(dir.join("settle.csv")).unwrap();
    let kicks: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        kicks.first(),
        Some(&0.0),
        "the first row is the state before the kick"
    );
    assert_eq!(kicks.last(), Some(&4.0));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn an_editing_stage_killed_at_an_edit_resumes_to_the_bits_of_an_uninterrupted_run() {
    for method in [Method::VelocityVerlet, Method::Park] {
        let whole_dir = scratch("kicks-whole");
        let mut whole = oscillator(method, 1e-2, 400.0);
        // a checkpoint after every step (of 10 ms): the one at the step that reaches a kick
        // holds the state before it
        let cfg = |d: &Path| kick_config(d, 1e-4);
        run_stage(
            &mut whole,
            &mut Kicks::new(&KICKS),
            &cfg(&whole_dir),
            None,
            &mut |_| {},
        )
        .unwrap();
        for die_at in [1, 3] {
            let dir = scratch("kicks-killed");
            let died = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let mut sim = oscillator(method, 1e-2, 400.0);
                let mut stage = Kicks::new(&KICKS);
                stage.die_at = Some(die_at);
                let _ = run_stage(&mut sim, &mut stage, &cfg(&dir), None, &mut |_| {});
            }));
            assert!(died.is_err());
            let ck = checkpoint::read(&dir.join("checkpoint.mbs")).unwrap();
            assert!((ck.state.t - KICKS[die_at]).abs() < 1e-12, "{}", ck.state.t);
            let fresh = oscillator(method, 1e-2, 400.0);
            let mut sim =
                Simulation::restore(fresh.model().clone(), *fresh.options(), vec![], ck.state)
                    .unwrap();
            let mut stage = Kicks::new(&KICKS);
            run_stage(
                &mut sim,
                &mut stage,
                &cfg(&dir),
                ck.stage.as_ref(),
                &mut |_| {},
            )
            .unwrap();
            assert_eq!(stage.done.len(), KICKS.len() - die_at, "{method:?}");
            assert_eq!(sim.state_hash(), whole.state_hash(), "{method:?} {die_at}");
            for file in ["settle.csv", "checkpoint.mbs"] {
                assert_eq!(
                    std::fs::read(dir.join(file)).unwrap(),
                    std::fs::read(whole_dir.join(file)).unwrap(),
                    "{method:?} {die_at}: {file}"
                );
            }
            std::fs::remove_dir_all(dir).ok();
        }
        std::fs::remove_dir_all(whole_dir).ok();
    }
}

/// Asks for its edit at the start again and again.
struct Stuck;

impl Stage for Stuck {
    fn kind(&self) -> &'static str {
        "stuck"
    }
    fn columns(&self, _: &Simulation) -> Vec<String> {
        Vec::new()
    }
    fn row(&self, _: &Simulation, _: &mut Vec<f64>) {}
    fn next_edit(&self, _: &Simulation) -> Option<f64> {
        Some(0.0)
    }
}

#[test]
fn a_stage_that_asks_for_the_same_edit_again_is_stopped_with_an_error() {
    let dir = scratch("stuck");
    let mut sim = oscillator(Method::VelocityVerlet, 1e-3, 400.0);
    let err = run_stage(
        &mut sim,
        &mut Stuck,
        &kick_config(&dir, 0.1),
        None,
        &mut |_| {},
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "the stuck stage asks for an edit at t = 0 s again after its edit at t = 0 s"
    );
    std::fs::remove_dir_all(dir).ok();
}
