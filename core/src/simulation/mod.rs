//! The simulation: model, options, subsystems, state and workspace.
//!
//! One step (each stage `(inputs) => (outputs)`; the order is declared in [`crate::pipeline`]
//! and driven by [`crate::integrator::step_control`]):
//! 1. `setup`: `(subsystem topology versions) => (offsets, blocks, global vectors)`; history
//!    restarts when a version changed.
//! 2. `predict`: `(q_n, v_n, history) => (q, v)` at `t + h`.
//! 3. `detect`: `(q, v) => frozen contact set` (once per step).
//! 4. `newton`: repeat `(q, v) => kinematics => forces f => residual r = M a - f =>
//!    Jacobian c_m M + c_r R + c_k K => solve => (q, v)` until the correction is below the
//!    tolerance; on failure the step is halved and retried.
//! 5. `accept`: `(q, v) => state`, history shift, subsystem `end_step` (contact histories,
//!    feeding), the non-finite check and the physical checks (depths, speeds, positions)
//!    before anything is committed.
//! 6. `observe`: observers read the state and may stop the run ([`Simulation::run_until`]).
//!
//! Explicit methods reuse 3, the force part of 4, and 5-6.
//!
//! Subsystems are reached by typed handles ([`Simulation::add`], [`Simulation::get`]); a
//! running simulation grows through the edit API ([`Simulation::edit`],
//! [`Simulation::extend_model`]).

mod edit;
mod handles;
mod physics_checks;
mod run;
mod schedule;

pub use edit::EditCoords;
pub use handles::Handle;
pub use run::{Ending, RunOutcome};

use crate::error::CoreError;
use crate::main_system::MainSystem;
use crate::model::Model;
use crate::options::SimOptions;
use crate::state::{History, State};
use crate::subsystem::{Coords, Subsystem};
use crate::workspace::Workspace;
use std::sync::Arc;

/// The most steps a run may take (a billion: about a day at a microsecond a step, years for a
/// medium of many grains); a step that would need more is refused before the run.
pub const MAX_STEPS: f64 = 1e9;

/// A running simulation.
pub struct Simulation {
    pub(crate) model: Arc<Model>,
    pub(crate) options: SimOptions,
    pub(crate) main: MainSystem,
    pub(crate) subsystems: Vec<Box<dyn Subsystem>>,
    pub(crate) state: State,
    pub(crate) ws: Workspace,
    // whether every accepted step is checked physically (see `physics_checks`)
    pub(crate) checks_physics: bool,
}

impl Simulation {
    /// A simulation at the model's initial configuration, run with `options`, with extra
    /// subsystems after the main system (more can be added with [`Simulation::add`]).
    pub fn new(
        model: Arc<Model>,
        options: SimOptions,
        subsystems: Vec<Box<dyn Subsystem>>,
    ) -> Result<Self, CoreError> {
        options.validate()?;
        let main = MainSystem::new(model.clone());
        let mut sim = Self {
            model,
            options,
            main,
            subsystems,
            state: State {
                t: 0.0,
                h: 0.0,
                q: Vec::new(),
                v: Vec::new(),
                layout: Vec::new(),
                history: History::default(),
                stats: Default::default(),
                subsystems: Vec::new(),
            },
            ws: Workspace::default(),
            checks_physics: true,
        };
        sim.rebuild_coordinates(true);
        sim.state.h = sim.nominal_step();
        Ok(sim)
    }

    /// Restores a simulation from a state made by [`Simulation::snapshot`] of the same model;
    /// `subsystems` are freshly built from the model, as for [`Simulation::new`].
    pub fn restore(
        model: Arc<Model>,
        options: SimOptions,
        subsystems: Vec<Box<dyn Subsystem>>,
        state: State,
    ) -> Result<Self, CoreError> {
        let mut sim = Simulation::new(model, options, subsystems)?;
        if state.subsystems.len() != 1 + sim.subsystems.len() {
            return Err(CoreError::Restore(format!(
                "the state has {} subsystems, the model {}",
                state.subsystems.len(),
                1 + sim.subsystems.len()
            )));
        }
        sim.main.restore(&state.subsystems[0])?;
        for (s, snap) in sim.subsystems.iter_mut().zip(&state.subsystems[1..]) {
            s.restore(snap)?;
        }
        let layout = sim.current_layout();
        if layout != state.layout
            || state.q.len() != layout.iter().sum::<usize>()
            || state.v.len() != state.q.len()
        {
            return Err(CoreError::Restore(format!(
                "the state's layout {:?} does not match the subsystems' dofs {:?}",
                state.layout, layout
            )));
        }
        sim.ws.versions = sim.current_versions();
        sim.state = state;
        sim.state.subsystems.clear();
        sim.configure();
        // the main system's kinematics at the restored state (its cache is the model's initial
        // configuration until the next step otherwise)
        let nq = sim.model.nq();
        let (q, v) = (&sim.state.q[..nq], &sim.state.v[..nq]);
        sim.main.update_kinematics(q, v, sim.state.t);
        Ok(sim)
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The options of the run.
    pub fn options(&self) -> &SimOptions {
        &self.options
    }

    /// Replaces the options (checked first). A change of method restarts the integrator's
    /// history, as a change of topology does.
    pub fn set_options(&mut self, options: SimOptions) -> Result<(), CoreError> {
        options.validate()?;
        if options.method != self.options.method {
            self.state.history.clear();
        }
        self.options = options;
        self.configure();
        Ok(())
    }

    /// The main system.
    pub fn main(&self) -> &MainSystem {
        &self.main
    }

    /// The extra subsystems, in order, as trait objects (for loops over all of them; a caller
    /// that knows a subsystem's type uses [`Simulation::get`]).
    pub fn subsystems(&self) -> &[Box<dyn Subsystem>] {
        &self.subsystems
    }

    /// The current state (subsystem snapshots are not filled; see [`Simulation::snapshot`]).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Global range of subsystem `i` (0 is the main system).
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        let o = self.ws.offsets[i];
        o..o + self.ws.layout[i]
    }

    /// The coordinates of subsystem `i` (0 is the main system).
    pub fn coords(&self, i: usize) -> Coords<'_> {
        let r = self.range(i);
        Coords {
            q: &self.state.q[r.clone()],
            v: &self.state.v[r],
        }
    }

    // puts every subsystem back to its snapshot in `state` (the coordinates are not touched)
    pub(crate) fn restore_subsystems(&mut self, state: &State) -> Result<(), CoreError> {
        self.main.restore(&state.subsystems[0])?;
        for (s, snap) in self.subsystems.iter_mut().zip(&state.subsystems[1..]) {
            s.restore(snap)?;
        }
        self.ws.configured = false;
        Ok(())
    }

    /// A complete copy of the state, with every subsystem's snapshot.
    pub fn snapshot(&self) -> State {
        let mut s = self.state.clone();
        s.subsystems = std::iter::once(self.main.save())
            .chain(self.subsystems.iter().map(|x| x.save()))
            .collect();
        s
    }

    /// Writes the bytes of `self.snapshot().to_bytes()` into `w` as they are produced: the
    /// subsystems stream their snapshots, so a checkpoint of a large medium never holds its
    /// payload whole.
    pub fn write_state(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        self.state
            .write_with_snapshots(w, 1 + self.subsystems.len(), |out| {
                self.main.stream_snapshot(out)?;
                self.subsystems
                    .iter()
                    .try_for_each(|s| s.stream_snapshot(out))
            })
    }

    /// The hash of the state, `self.snapshot().hash()`, without building the snapshot.
    pub fn state_hash(&self) -> u64 {
        crate::state::fnv1a_of(|w| self.write_state(w))
    }

    /// Evaluates the contacts and forces at the current state without changing it, so that
    /// what is read from them (contact counts, reactions on bodies, a picture coloured by
    /// contact forces) is that of this state. A restored simulation has none until its first
    /// step, and one that has stepped has those of its last evaluation, which velocity Verlet
    /// makes with a predicted velocity: a stage that starts observes, so that its first
    /// record is the same whether its start state was restored or not. The state, the
    /// integrator's history and so the trajectory are unchanged.
    pub fn observe(&mut self) -> Result<(), CoreError> {
        let (q, v) = (self.state.q.clone(), self.state.v.clone());
        let ctx = self.ctx(self.state.t, self.state.h);
        let mut f = vec![0.0; q.len()];
        for s in &mut self.subsystems {
            s.begin_observation();
        }
        let evaluated = self
            .prepare_all(&ctx, &q, &v)
            .and_then(|()| self.detect_all(&ctx, &q, &v))
            .and_then(|()| self.forces(&ctx, &q, &v, &mut f));
        for s in &mut self.subsystems {
            s.end_observation();
        }
        evaluated
    }

    /// The hash of the motion alone: the time, the coordinates and the velocities, bit for
    /// bit. Unlike [`Simulation::state_hash`] it does not change when the state's format
    /// gains or loses a record, so it compares trajectories across such changes.
    pub fn motion_hash(&self) -> u64 {
        self.state.motion_hash()
    }

    /// The step size the options ask for (s): fixed, or from the stiffest subsystem element.
    pub fn nominal_step(&self) -> f64 {
        let o = &self.options;
        if let Some(safety) = o.auto_step {
            let w = self
                .subsystems
                .iter()
                .filter_map(|s| s.max_frequency(self.options.method))
                .fold(0.0, f64::max);
            if w > 0.0 {
                return safety * 2.0 / w;
            }
        }
        o.step
    }

    /// The explicit stable step (s): `2 / omega_max` of the stiffest subsystem element, the
    /// automatic step at safety 1; `None` when no subsystem names a frequency.
    pub fn stable_step(&self) -> Option<f64> {
        self.stable_step_of(self.options.method)
    }

    /// [`Simulation::stable_step`] were the run to use `method` (what `check` compares the
    /// explicit methods with).
    pub fn stable_step_of(&self, method: crate::Method) -> Option<f64> {
        let w = self
            .subsystems
            .iter()
            .filter_map(|s| s.max_frequency(method))
            .fold(0.0, f64::max);
        (w > 0.0).then(|| 2.0 / w)
    }

    /// Checks the options' step before a run to `end_time` (s): a fixed explicit step must not
    /// exceed [`Simulation::stable_step`] (unless `allow_unstable`), a step must advance the
    /// time up to the end time, and the run must take at most [`MAX_STEPS`] steps.
    pub fn check_step(&self, end_time: f64, allow_unstable: bool) -> Result<(), CoreError> {
        let o = &self.options;
        let step = self.nominal_step();
        let t = end_time.max(self.state.t);
        if t + step == t {
            return Err(CoreError::StepTooSmall { step, t });
        }
        let steps = (t - self.state.t) / step;
        if steps > MAX_STEPS {
            // the element that sets the frequency, when the step is the automatic one
            let cause = o.auto_step.and_then(|_| {
                self.subsystems
                    .iter()
                    .find_map(|s| s.stiffest_element(self.options.method))
            });
            return Err(CoreError::TooManySteps {
                step,
                steps,
                end: t,
                max: MAX_STEPS,
                cause,
            });
        }
        if o.method.is_explicit()
            && o.auto_step.is_none()
            && o.adaptive.is_none()
            && !allow_unstable
            && let Some(stable) = self.stable_step()
            && step > stable
        {
            return Err(CoreError::UnstableStep { step, stable });
        }
        Ok(())
    }

    // the dofs of every subsystem now, main system first
    pub(crate) fn current_layout(&self) -> Vec<usize> {
        std::iter::once(self.main.ndof())
            .chain(self.subsystems.iter().map(|s| s.ndof()))
            .collect()
    }

    // the topology versions of every subsystem now, main system first
    pub(crate) fn current_versions(&self) -> Vec<u64> {
        std::iter::once(self.main.topology_version())
            .chain(self.subsystems.iter().map(|s| s.topology_version()))
            .collect()
    }
}
