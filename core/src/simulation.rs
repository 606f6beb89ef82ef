//! The simulation: model, subsystems, state and workspace, and the step.
//!
//! One step (each stage `(inputs) => (outputs)`):
//! 1. `setup`: `(subsystem topology versions) => (offsets, blocks, global vectors)`; history
//!    restarts when a version changed.
//! 2. `predict`: `(q_n, v_n, history) => (q, v)` at `t + h`.
//! 3. `detect`: `(q, v) => frozen contact set` (once per step).
//! 4. `newton`: repeat `(q, v) => kinematics => forces f => residual r = M a - f =>
//!    Jacobian c_m M + c_r R + c_k K => solve => (q, v)` until the correction is below the
//!    tolerance; on failure the step is halved and retried.
//! 5. `accept`: `(q, v) => state`, history shift, subsystem `end_step` (contact histories,
//!    particle creation), non-finite check before anything is committed.
//! 6. `observe`: read-only observers (called by [`Simulation::run_until`]).
//!
//! Explicit methods reuse 3, the force part of 4, and 5-6.

use crate::assembly::{JacobianPolicy, JacobianSink, KrmCoeffs, LinearSolver};
use crate::error::CoreError;
use crate::integrate::{Method, StepStats, multistep_coefficients};
use crate::main_system::MainSystem;
use crate::model::Model;
use crate::observer::StepObserver;
use crate::state::{History, State};
use crate::subsystem::{BodyLoads, Coords, StepContext, Subsystem};
use std::borrow::Cow;
use std::sync::Arc;

/// Scratch and caches of the step; never saved, rebuilt from model and state.
#[derive(Default)]
struct Workspace {
    versions: Vec<u64>,
    layout: Vec<usize>,
    offsets: Vec<usize>,
    scales: Vec<f64>,
    sink: JacobianSink,
    solver: LinearSolver,
    loads: BodyLoads,
    f: Vec<f64>,
    r: Vec<f64>,
    a: Vec<f64>,
    da: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    aq: Vec<f64>,
    av: Vec<f64>,
    configured: bool,
    adaptive_next: Option<f64>,
    // every entry of `q` and `v` is known to be finite (set by an explicit attempt, taken by
    // `accept`)
    known_finite: bool,
}

/// Why an attempt at a step failed (the step is then halved).
enum Attempt {
    Accepted { a: Vec<f64>, stats: StepStats },
    Rejected { reason: String, stats: StepStats },
}

/// A running simulation.
pub struct Simulation {
    model: Arc<Model>,
    main: MainSystem,
    subsystems: Vec<Box<dyn Subsystem>>,
    state: State,
    ws: Workspace,
}

impl Simulation {
    /// A simulation at the model's initial configuration, with extra subsystems after the main
    /// system.
    pub fn new(model: Arc<Model>, subsystems: Vec<Box<dyn Subsystem>>) -> Result<Self, CoreError> {
        let o = model.options;
        if !(o.step > 0.0 && o.step.is_finite()) {
            return Err(CoreError::Options(format!(
                "the step must be positive, got {} s",
                o.step
            )));
        }
        if let Some(s) = o.auto_step
            && !(s > 0.0 && s <= 1.0)
        {
            return Err(CoreError::Options(format!(
                "the automatic step safety factor must be in (0, 1], got {s}"
            )));
        }
        if o.adaptive.is_some() && o.method.is_explicit() {
            return Err(CoreError::Options(format!(
                "the adaptive step needs an implicit method, not {}",
                o.method.name()
            )));
        }
        if let Some(ad) = o.adaptive
            && !(ad.tolerance > 0.0 && ad.min_step > 0.0 && ad.max_step >= ad.min_step)
        {
            return Err(CoreError::Options(
                "adaptive step: tolerance and min_step must be positive, max_step >= min_step"
                    .into(),
            ));
        }
        let main = MainSystem::new(model.clone());
        let mut sim = Self {
            model,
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
        };
        sim.rebuild_coordinates(true);
        sim.state.h = sim.nominal_step();
        Ok(sim)
    }

    /// Restores a simulation from a state made by [`Simulation::snapshot`] of the same model;
    /// `subsystems` are freshly built from the model, as for [`Simulation::new`].
    pub fn restore(
        model: Arc<Model>,
        subsystems: Vec<Box<dyn Subsystem>>,
        state: State,
    ) -> Result<Self, CoreError> {
        let mut sim = Simulation::new(model, subsystems)?;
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
        let layout: Vec<usize> = std::iter::once(sim.main.ndof())
            .chain(sim.subsystems.iter().map(|s| s.ndof()))
            .collect();
        if layout != state.layout
            || state.q.len() != layout.iter().sum::<usize>()
            || state.v.len() != state.q.len()
        {
            return Err(CoreError::Restore(format!(
                "the state's layout {:?} does not match the subsystems' dofs {:?}",
                state.layout, layout
            )));
        }
        sim.ws.versions = std::iter::once(sim.main.topology_version())
            .chain(sim.subsystems.iter().map(|s| s.topology_version()))
            .collect();
        sim.state = state;
        sim.state.subsystems.clear();
        sim.configure();
        Ok(sim)
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The main system.
    pub fn main(&self) -> &MainSystem {
        &self.main
    }

    /// The extra subsystems, in order.
    pub fn subsystems(&self) -> &[Box<dyn Subsystem>] {
        &self.subsystems
    }

    /// Mutable access to the extra subsystems, for stages between steps (adding particles,
    /// shifting a selection). A change of topology is picked up at the next step.
    pub fn subsystems_mut(&mut self) -> &mut [Box<dyn Subsystem>] {
        self.ws.configured = false;
        &mut self.subsystems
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

    /// The hash of the motion alone: the time, the coordinates and the velocities, bit for
    /// bit. Unlike [`Simulation::state_hash`] it does not change when the state's format
    /// gains or loses a record, so it compares trajectories across such changes.
    pub fn motion_hash(&self) -> u64 {
        crate::state::fnv1a_of(|w| {
            w.write_all(&self.state.t.to_le_bytes())?;
            for x in self.state.q.iter().chain(&self.state.v) {
                w.write_all(&x.to_le_bytes())?;
            }
            Ok(())
        })
    }

    /// The step size the options ask for (s): fixed, or from the stiffest subsystem element.
    pub fn nominal_step(&self) -> f64 {
        let o = &self.model.options;
        if let Some(safety) = o.auto_step {
            let w = self
                .subsystems
                .iter()
                .filter_map(|s| s.max_frequency())
                .fold(0.0, f64::max);
            if w > 0.0 {
                return safety * 2.0 / w;
            }
        }
        o.step
    }

    // rebuilds the global vectors: unchanged subsystems keep their values, changed ones
    // write theirs
    fn rebuild_coordinates(&mut self, all: bool) {
        let versions: Vec<u64> = std::iter::once(self.main.topology_version())
            .chain(self.subsystems.iter().map(|s| s.topology_version()))
            .collect();
        let layout: Vec<usize> = std::iter::once(self.main.ndof())
            .chain(self.subsystems.iter().map(|s| s.ndof()))
            .collect();
        let n: usize = layout.iter().sum();
        let mut q = vec![0.0; n];
        let mut v = vec![0.0; n];
        let mut at = 0;
        for i in 0..layout.len() {
            let keep = !all
                && self.ws.versions.get(i) == Some(&versions[i])
                && self.state.layout.get(i) == Some(&layout[i]);
            let dst = at..at + layout[i];
            if keep {
                let o: usize = self.state.layout[..i].iter().sum();
                q[dst.clone()].copy_from_slice(&self.state.q[o..o + layout[i]]);
                v[dst].copy_from_slice(&self.state.v[o..o + layout[i]]);
            } else if i == 0 {
                self.main
                    .write_coordinates(&mut q[dst.clone()], &mut v[dst]);
            } else {
                self.subsystems[i - 1].write_coordinates(&mut q[dst.clone()], &mut v[dst]);
            }
            at += layout[i];
        }
        let changed = self.state.layout != layout || self.ws.versions != versions;
        self.state.q = q;
        self.state.v = v;
        self.state.layout = layout;
        self.ws.versions = versions;
        if changed || all {
            self.state.history.clear();
        }
        self.configure();
    }

    // offsets, scales, blocks and buffers for the current layout
    fn configure(&mut self) {
        let layout = self.state.layout.clone();
        let n: usize = layout.iter().sum();
        self.ws.layout = layout.clone();
        self.ws.offsets.clear();
        let mut at = 0;
        for &l in &layout {
            self.ws.offsets.push(at);
            at += l;
        }
        self.ws.scales.resize(n, 1.0);
        let mut blocks = Vec::new();
        let mut sizes = Vec::new();
        for i in 0..layout.len() {
            let r = self.ws.offsets[i]..self.ws.offsets[i] + layout[i];
            sizes.clear();
            if i == 0 {
                self.main.dof_scales(&mut self.ws.scales[r.clone()]);
                self.main.diagonal_blocks(&mut sizes);
            } else {
                self.subsystems[i - 1].dof_scales(&mut self.ws.scales[r.clone()]);
                self.subsystems[i - 1].diagonal_blocks(&mut sizes);
            }
            let mut s = r.start;
            for &b in &sizes {
                blocks.push((s, b));
                s += b;
            }
            debug_assert_eq!(s, r.end, "diagonal blocks must cover the subsystem's dofs");
        }
        let full = self.model.options.jacobian == JacobianPolicy::Full;
        // the explicit methods never assemble a matrix
        if self.model.options.method.is_explicit() {
            self.ws.sink = JacobianSink::default();
        } else {
            self.ws.sink.configure(full, n, &blocks);
        }
        for b in [&mut self.ws.a, &mut self.ws.q, &mut self.ws.v] {
            b.clear();
            b.resize(n, 0.0);
        }
        // a fresh zeroed allocation: a subsystem whose accelerations need no force vector
        // never touches its part, whose pages then take no memory
        self.ws.f = vec![0.0; n];
        // the Newton vectors only for the implicit methods (implicit_attempt sizes them)
        for b in [
            &mut self.ws.r,
            &mut self.ws.da,
            &mut self.ws.aq,
            &mut self.ws.av,
        ] {
            b.clear();
            if !self.model.options.method.is_explicit() {
                b.resize(n, 0.0);
            }
        }
        self.ws.configured = true;
    }

    // (setup) picks up topology changes made by end_step or by a stage
    fn setup(&mut self) {
        let versions: Vec<u64> = std::iter::once(self.main.topology_version())
            .chain(self.subsystems.iter().map(|s| s.topology_version()))
            .collect();
        let layout: Vec<usize> = std::iter::once(self.main.ndof())
            .chain(self.subsystems.iter().map(|s| s.ndof()))
            .collect();
        if versions != self.ws.versions || layout != self.state.layout {
            self.rebuild_coordinates(false);
        } else if !self.ws.configured {
            self.configure();
        }
    }

    fn ctx(&self, t: f64, h: f64) -> StepContext {
        StepContext {
            t,
            t_start: self.state.t,
            h,
            gravity: self.model.gravity,
            policy: self.model.options.jacobian,
            point: StepContext::new_point(),
        }
    }

    // kinematics of every subsystem at (q, v)
    fn prepare_all(&mut self, ctx: &StepContext, q: &[f64], v: &[f64]) -> Result<(), CoreError> {
        let ws = &self.ws;
        let r0 = ws.offsets[0]..ws.offsets[0] + ws.layout[0];
        self.main.prepare(
            ctx,
            Coords {
                q: &q[r0.clone()],
                v: &v[r0],
            },
        )?;
        for (i, s) in self.subsystems.iter_mut().enumerate() {
            let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
            s.prepare(
                ctx,
                Coords {
                    q: &q[r.clone()],
                    v: &v[r],
                },
            )?;
        }
        Ok(())
    }

    fn detect_all(&mut self, ctx: &StepContext, q: &[f64], v: &[f64]) -> Result<(), CoreError> {
        let ws = &self.ws;
        for (i, s) in self.subsystems.iter_mut().enumerate() {
            let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
            s.detect(
                ctx,
                Coords {
                    q: &q[r.clone()],
                    v: &v[r],
                },
                &self.main,
            )?;
        }
        Ok(())
    }

    // (q, v) => f, after prepare_all
    fn forces(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
        f: &mut [f64],
    ) -> Result<(), CoreError> {
        zero(f);
        let ws = &mut self.ws;
        ws.loads.reset(self.model.bodies.len());
        for (i, s) in self.subsystems.iter_mut().enumerate() {
            let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
            s.load_forces(
                ctx,
                Coords {
                    q: &q[r.clone()],
                    v: &v[r.clone()],
                },
                &self.main,
                &mut f[r],
                &mut ws.loads,
            )?;
        }
        let r0 = ws.offsets[0]..ws.offsets[0] + ws.layout[0];
        self.main.load_forces(
            ctx,
            Coords {
                q: &q[r0.clone()],
                v: &v[r0.clone()],
            },
            &(),
            &mut f[r0],
            &mut ws.loads,
        )
    }

    // (q, v) => a = M^-1 f for the explicit methods, after prepare_all: each subsystem sums
    // and scales its own forces (in one pass where it can), then the main system, which takes
    // the subsystems' reactions; the bits of `forces` followed by `inverse_mass`
    fn accelerations(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
        f: &mut [f64],
        a: &mut [f64],
    ) -> Result<(), CoreError> {
        let ws = &mut self.ws;
        ws.loads.reset(self.model.bodies.len());
        for (i, s) in self.subsystems.iter_mut().enumerate() {
            let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
            s.accelerations(
                ctx,
                Coords {
                    q: &q[r.clone()],
                    v: &v[r.clone()],
                },
                &self.main,
                &mut f[r.clone()],
                &mut a[r],
                &mut ws.loads,
            )?;
        }
        let r0 = ws.offsets[0]..ws.offsets[0] + ws.layout[0];
        let x = Coords {
            q: &q[r0.clone()],
            v: &v[r0.clone()],
        };
        zero(&mut f[r0.clone()]);
        self.main
            .load_forces(ctx, x, &(), &mut f[r0.clone()], &mut ws.loads)?;
        self.main.apply_inverse_mass(x, &f[r0.clone()], &mut a[r0])
    }

    fn jacobian(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
        c: KrmCoeffs,
    ) -> Result<(), CoreError> {
        let ws = &mut self.ws;
        ws.sink.clear();
        for (i, s) in self.subsystems.iter_mut().enumerate() {
            let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
            s.load_jacobian(
                ctx,
                Coords {
                    q: &q[r.clone()],
                    v: &v[r.clone()],
                },
                &self.main,
                c,
                r.start,
                &mut ws.sink,
            )?;
        }
        let r0 = ws.offsets[0]..ws.offsets[0] + ws.layout[0];
        self.main.load_jacobian(
            ctx,
            Coords {
                q: &q[r0.clone()],
                v: &v[r0.clone()],
            },
            &(),
            c,
            r0.start,
            &mut ws.sink,
        )?;
        ws.solver.factor(&ws.sink)
    }

    fn mass_times(&self, q: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        let ws = &self.ws;
        for i in 0..ws.layout.len() {
            let r = ws.offsets[i]..ws.offsets[i] + ws.layout[i];
            let x = Coords {
                q: &q[r.clone()],
                v: &v[r.clone()],
            };
            if i == 0 {
                self.main.mass_times(x, &a[r.clone()], &mut out[r]);
            } else {
                self.subsystems[i - 1].mass_times(x, &a[r.clone()], &mut out[r]);
            }
        }
    }

    // names the first non-finite coordinate
    fn check_finite(&self, q: &[f64], v: &[f64]) -> Result<(), CoreError> {
        use rayon::prelude::*;
        let all_finite = |x: &[f64]| {
            if x.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
                x.par_iter()
                    .with_min_len(PARALLEL_MIN / 2)
                    .all(|z| z.is_finite())
            } else {
                x.iter().all(|z| z.is_finite())
            }
        };
        if all_finite(q) && all_finite(v) {
            return Ok(());
        }
        for (what, x) in [("position", q), ("velocity", v)] {
            if let Some(g) = x.iter().position(|z| !z.is_finite()) {
                let i = (0..self.ws.layout.len())
                    .rev()
                    .find(|&i| self.ws.offsets[i] <= g && self.ws.layout[i] > 0)
                    .unwrap_or(0);
                let local = g - self.ws.offsets[i];
                let (name, dof) = if i == 0 {
                    (self.main.name().to_string(), self.main.dof_name(local))
                } else {
                    let s = &self.subsystems[i - 1];
                    (s.name().to_string(), s.dof_name(local))
                };
                return Err(CoreError::NonFinite {
                    subsystem: name,
                    dof,
                    what,
                    t: self.state.t,
                });
            }
        }
        Ok(())
    }

    /// Advances by one accepted step. On error the time, the coordinates and the integrator
    /// history are the last good ones; a subsystem may have refreshed parts of its own state
    /// that change no later result (the Ballast subsystem's broad-phase boxes, which a failed
    /// attempt may have moved to where the particles were going).
    pub fn step(&mut self) -> Result<StepStats, CoreError> {
        self.step_limited(f64::INFINITY)
    }

    /// Advances by one accepted step of at most `h_max` (s).
    pub fn step_limited(&mut self, h_max: f64) -> Result<StepStats, CoreError> {
        self.setup();
        let method = self.model.options.method;
        let nominal = self.nominal_step();
        let planned = match self.model.options.adaptive {
            Some(ad) => self.state.h.min(ad.max_step),
            None => self.state.h.min(nominal),
        };
        let limited = h_max < planned;
        let mut h = planned.min(h_max);
        if !(h > 0.0) {
            return Err(CoreError::Options(format!("non-positive step {h} s")));
        }
        let mut total = StepStats::default();
        let mut halvings = 0;
        loop {
            let attempt = if method.is_explicit() {
                self.explicit_attempt(method, h)?
            } else {
                self.implicit_attempt(h)?
            };
            match attempt {
                Attempt::Accepted { a, stats } => {
                    total.newton_iterations = stats.newton_iterations;
                    total.jacobian_updates += stats.jacobian_updates;
                    total.evaluations += stats.evaluations;
                    total.rejected = halvings;
                    total.h = h;
                    let next_h = if limited && halvings == 0 {
                        // a step shortened to reach an end time leaves the plan unchanged
                        planned
                    } else {
                        self.next_step_size(h, halvings > 0, nominal)
                    };
                    self.accept(h, a)?;
                    self.state.h = next_h;
                    self.state.stats.add(&total);
                    return Ok(total);
                }
                Attempt::Rejected { reason, stats } => {
                    total.jacobian_updates += stats.jacobian_updates;
                    total.evaluations += stats.evaluations;
                    halvings += 1;
                    if halvings > self.model.options.newton.max_halvings {
                        return Err(CoreError::StepFailed {
                            t: self.state.t,
                            h,
                            halvings: halvings - 1,
                            reason,
                        });
                    }
                    h *= 0.5;
                }
            }
        }
    }

    // the step after an accepted one: grow back towards the nominal step after halvings, or
    // follow the adaptive controller (which has already set ws.q)
    fn next_step_size(&mut self, h: f64, halved: bool, nominal: f64) -> f64 {
        if self.model.options.adaptive.is_some() {
            return self.ws.adaptive_next.take().unwrap_or(h);
        }
        let hist = &mut self.state.history;
        if halved {
            hist.good_steps = 0;
            return h;
        }
        if h < nominal {
            hist.good_steps += 1;
            if hist.good_steps >= 4 {
                hist.good_steps = 0;
                return (2.0 * h).min(nominal);
            }
            return h;
        }
        nominal
    }

    fn explicit_attempt(&mut self, method: Method, h: f64) -> Result<Attempt, CoreError> {
        let mut f = std::mem::take(&mut self.ws.f);
        let mut a = std::mem::take(&mut self.ws.a);
        // the accepted acceleration leaves with the attempt; `accept` hands the one it
        // replaces back to the workspace (none after the first step)
        a.resize(self.state.q.len(), 0.0);
        let mut qn = std::mem::take(&mut self.ws.q);
        let mut vn = std::mem::take(&mut self.ws.v);
        let mut stats = StepStats::default();
        let t = self.state.t;
        // whether every new coordinate is finite, found by the update loops themselves
        let mut finite = false;
        let result = (|| {
            match method {
                Method::SymplecticEuler => {
                    let ctx = self.ctx(t, h);
                    // the current coordinates are read in place (taken out and put back)
                    let q = std::mem::take(&mut self.state.q);
                    let v = std::mem::take(&mut self.state.v);
                    let r = (|| {
                        self.prepare_all(&ctx, &q, &v)?;
                        self.detect_all(&ctx, &q, &v)?;
                        self.accelerations(&ctx, &q, &v, &mut f, &mut a)
                    })();
                    stats.evaluations += 1;
                    finite = par_update(&mut vn, &mut qn, |i, vn, qn| {
                        *vn = v[i] + h * a[i];
                        *qn = q[i] + h * *vn;
                    });
                    self.state.q = q;
                    self.state.v = v;
                    r?;
                }
                _ => {
                    // kick-drift-kick; the first step needs the acceleration at t_n (kept
                    // apart, so that a failed step leaves the state as it was)
                    let mut first = None;
                    if self.state.history.accel.is_none() {
                        let ctx = self.ctx(t, h);
                        let (q, v) = (self.state.q.clone(), self.state.v.clone());
                        self.prepare_all(&ctx, &q, &v)?;
                        self.detect_all(&ctx, &q, &v)?;
                        self.accelerations(&ctx, &q, &v, &mut f, &mut a)?;
                        stats.evaluations += 1;
                        first = Some(a.clone());
                    }
                    // drift with the half-step velocity; velocity-dependent forces see the
                    // second-order prediction v_n + h a_n of the end velocity
                    let an = first
                        .as_deref()
                        .or(self.state.history.accel.as_deref())
                        .unwrap();
                    let (q, v) = (&self.state.q, &self.state.v);
                    let positions_finite = par_update(&mut vn, &mut qn, |i, vn, qn| {
                        *qn = q[i] + h * (v[i] + 0.5 * h * an[i]);
                        *vn = v[i] + h * an[i];
                    });
                    let ctx = self.ctx(t + h, h);
                    self.prepare_all(&ctx, &qn, &vn)?;
                    self.detect_all(&ctx, &qn, &vn)?;
                    self.accelerations(&ctx, &qn, &vn, &mut f, &mut a)?;
                    stats.evaluations += 1;
                    let an = first
                        .as_deref()
                        .or(self.state.history.accel.as_deref())
                        .unwrap();
                    let v = &self.state.v;
                    finite =
                        par_map(&mut vn, |i| v[i] + 0.5 * h * (an[i] + a[i])) && positions_finite;
                }
            }
            Ok::<(), CoreError>(())
        })();
        self.ws.f = f;
        self.ws.q = qn;
        self.ws.v = vn;
        if let Err(e) = result {
            self.ws.a = a;
            return Err(e);
        }
        self.ws.known_finite = finite;
        Ok(Attempt::Accepted { a, stats })
    }

    fn implicit_attempt(&mut self, h: f64) -> Result<Attempt, CoreError> {
        let opts = self.model.options;
        let n = self.state.q.len();
        // values at t_n - j h from the history (exact points or Hermite interpolation)
        let wanted = opts.method.history_len();
        let mut back: Vec<HistoryValue<'_>> = Vec::new();
        for j in 1..=wanted {
            match history_value(&self.state, self.state.t - j as f64 * h, h) {
                Some(x) => back.push(x),
                None => break,
            }
        }
        let k = 1 + back.len();
        let (alpha, beta) = multistep_coefficients(k);
        let bh = beta * h;
        let mut f = std::mem::take(&mut self.ws.f);
        let mut r = std::mem::take(&mut self.ws.r);
        let mut a = std::mem::take(&mut self.ws.a);
        let mut da = std::mem::take(&mut self.ws.da);
        let mut q = std::mem::take(&mut self.ws.q);
        let mut v = std::mem::take(&mut self.ws.v);
        let mut aq = std::mem::take(&mut self.ws.aq);
        let mut av = std::mem::take(&mut self.ws.av);
        for b in [&mut r, &mut a, &mut da, &mut aq, &mut av] {
            b.resize(n, 0.0);
        }
        // A_q, A_v from the current state and the history
        for i in 0..n {
            aq[i] = alpha[0] * self.state.q[i];
            av[i] = alpha[0] * self.state.v[i];
        }
        for (j, &al) in alpha.iter().enumerate().skip(1) {
            let (pq, pv) = (&*back[j - 1].0, &*back[j - 1].1);
            for i in 0..n {
                aq[i] += al * pq[i];
                av[i] += al * pv[i];
            }
        }
        drop(back);
        // predictor: the last acceleration
        match &self.state.history.accel {
            Some(acc) => a.copy_from_slice(acc),
            None => a.fill(0.0),
        }
        let update = |a: &[f64], q: &mut [f64], v: &mut [f64], aq: &[f64], av: &[f64]| {
            for i in 0..a.len() {
                v[i] = av[i] + bh * a[i];
                q[i] = aq[i] + bh * v[i];
            }
        };
        update(&a, &mut q, &mut v, &aq, &av);
        let mut ctx = self.ctx(self.state.t + h, h);
        let coeffs = match opts.jacobian {
            JacobianPolicy::None => KrmCoeffs {
                cm: 1.0,
                cr: 0.0,
                ck: 0.0,
            },
            _ => KrmCoeffs {
                cm: 1.0,
                cr: bh,
                ck: bh * bh,
            },
        };
        let every_iteration =
            opts.jacobian_update == crate::integrate::JacobianUpdate::EveryIteration;
        let mut stats = StepStats::default();
        let result = (|| -> Result<Option<String>, CoreError> {
            self.prepare_all(&ctx, &q, &v)?;
            self.detect_all(&ctx, &q, &v)?;
            let mut converged = false;
            let mut prev_err = f64::INFINITY;
            let mut last_err = f64::NAN;
            for it in 0..=opts.newton.max_iterations {
                if it > 0 {
                    // the coordinates have moved with the Newton correction
                    ctx.point = StepContext::new_point();
                    self.prepare_all(&ctx, &q, &v)?;
                }
                self.forces(&ctx, &q, &v, &mut f)?;
                stats.evaluations += 1;
                if converged {
                    return Ok(None);
                }
                if it == opts.newton.max_iterations {
                    break;
                }
                self.mass_times(&q, &v, &a, &mut r);
                for i in 0..n {
                    r[i] -= f[i];
                }
                if it == 0 || every_iteration {
                    if let Err(e) = self.jacobian(&ctx, &q, &v, coeffs) {
                        return Ok(Some(format!("Newton matrix: {e}")));
                    }
                    stats.jacobian_updates += 1;
                }
                for i in 0..n {
                    da[i] = -r[i];
                }
                self.ws.solver.solve(&self.ws.sink, &mut da);
                let mut err: f64 = 0.0;
                for i in 0..n {
                    a[i] += da[i];
                    err = err.max((bh * bh * da[i]).abs() / self.ws.scales[i]);
                }
                update(&a, &mut q, &mut v, &aq, &av);
                stats.newton_iterations = it + 1;
                last_err = err;
                if !err.is_finite() {
                    return Ok(Some("the Newton correction is not finite".into()));
                }
                if err <= opts.newton.tolerance {
                    converged = true;
                } else if it >= 3 && err > 2.0 * prev_err {
                    return Ok(Some(format!(
                        "Newton iterations diverge (correction {err:.3e} after {prev_err:.3e})"
                    )));
                }
                prev_err = err;
            }
            Ok(Some(format!(
                "no convergence in {} Newton iterations (last relative correction {last_err:.3e}, tolerance {:.1e})",
                opts.newton.max_iterations, opts.newton.tolerance
            )))
        })();
        // local error estimate for the adaptive step: corrector minus a Taylor predictor
        let mut adaptive_reject = None;
        if let (Ok(None), Some(ad), Some(an)) =
            (&result, opts.adaptive, self.state.history.accel.as_ref())
        {
            let mut err: f64 = 0.0;
            for i in 0..n {
                let pred = self.state.q[i] + h * self.state.v[i] + 0.5 * h * h * an[i];
                err = err.max((q[i] - pred).abs() / self.ws.scales[i]);
            }
            let ratio = err / ad.tolerance;
            let factor = (0.9 * ratio.max(1e-12).powf(-1.0 / 3.0)).clamp(0.25, 2.0);
            if ratio > 1.0 && h > ad.min_step {
                adaptive_reject = Some(format!(
                    "local error {err:.3e} above the tolerance {:.1e}",
                    ad.tolerance
                ));
            } else {
                let next = if !(1.0..=1.2).contains(&factor) {
                    h * factor
                } else {
                    h
                };
                self.ws.adaptive_next = Some(next.clamp(ad.min_step, ad.max_step));
            }
        }
        let a_out = a.clone();
        self.ws.f = f;
        self.ws.r = r;
        self.ws.a = a;
        self.ws.da = da;
        self.ws.q = q;
        self.ws.v = v;
        self.ws.aq = aq;
        self.ws.av = av;
        match result? {
            None => match adaptive_reject {
                Some(reason) => Ok(Attempt::Rejected { reason, stats }),
                None => Ok(Attempt::Accepted { a: a_out, stats }),
            },
            Some(reason) => Ok(Attempt::Rejected { reason, stats }),
        }
    }

    // (q, v) in the workspace => state; history shift; end_step of every subsystem
    fn accept(&mut self, h: f64, a: Vec<f64>) -> Result<(), CoreError> {
        // the explicit updates have checked their results on the way; a scan otherwise, and
        // to name the first non-finite coordinate
        if !std::mem::take(&mut self.ws.known_finite) {
            self.check_finite(&self.ws.q, &self.ws.v)?;
        }
        let method = self.model.options.method;
        // keep enough past points to interpolate the history after a change of step
        let keep = if method.history_len() > 0 {
            2 * method.history_len()
        } else {
            0
        };
        let t_now = self.state.t;
        let hist = &mut self.state.history;
        if keep > 0 {
            // reuse the oldest point's buffers
            let mut point = if hist.past.len() >= keep {
                hist.past.pop().unwrap()
            } else {
                Default::default()
            };
            point.t = t_now;
            point.q.clear();
            point.q.extend_from_slice(&self.state.q);
            point.v.clear();
            point.v.extend_from_slice(&self.state.v);
            match (&mut point.a, &hist.accel) {
                (Some(pa), Some(acc)) => pa.copy_from_slice(acc),
                (slot, acc) => *slot = acc.clone(),
            }
            hist.past.insert(0, point);
        }
        if let Some(old) = hist.accel.replace(a)
            && self.ws.a.len() != old.len()
        {
            self.ws.a = old;
        }
        std::mem::swap(&mut self.state.q, &mut self.ws.q);
        std::mem::swap(&mut self.state.v, &mut self.ws.v);
        let ctx = StepContext {
            t: self.state.t + h,
            t_start: self.state.t,
            h,
            gravity: self.model.gravity,
            policy: self.model.options.jacobian,
            point: StepContext::new_point(),
        };
        self.state.t += h;
        let (q, v) = (
            std::mem::take(&mut self.state.q),
            std::mem::take(&mut self.state.v),
        );
        let result = (|| {
            self.prepare_all(&ctx, &q, &v)?;
            let ws = &self.ws;
            for (i, s) in self.subsystems.iter_mut().enumerate() {
                let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
                s.end_step(
                    &ctx,
                    Coords {
                        q: &q[r.clone()],
                        v: &v[r],
                    },
                    &self.main,
                )?;
            }
            let r0 = ws.offsets[0]..ws.offsets[0] + ws.layout[0];
            self.main.end_step(
                &ctx,
                Coords {
                    q: &q[r0.clone()],
                    v: &v[r0],
                },
                &(),
            )
        })();
        self.state.q = q;
        self.state.v = v;
        result
    }

    /// Steps until `t_end` (s), calling `observer` after every accepted step; the last step is
    /// shortened to end exactly at `t_end`.
    pub fn run_until(
        &mut self,
        t_end: f64,
        observer: &mut dyn StepObserver,
    ) -> Result<crate::integrate::RunStats, CoreError> {
        let mut run = crate::integrate::RunStats::default();
        let eps = 1e-12 * t_end.abs().max(1.0);
        while self.state.t < t_end - eps {
            // a step that lands on t_end up to round-off is taken whole, so that a run split
            // at a multiple of the step takes the same steps as an uninterrupted one
            let remaining = t_end - self.state.t;
            let h = match self.model.options.adaptive {
                Some(ad) => self.state.h.min(ad.max_step),
                None => self.state.h.min(self.nominal_step()),
            };
            let stats = if remaining < h * (1.0 - 1e-9) {
                self.step_limited(remaining)?
            } else {
                self.step()?
            };
            run.add(&stats);
            observer
                .after_step(self, &stats)
                .map_err(CoreError::Observer)?;
        }
        Ok(run)
    }

    /// Kinetic energy of all subsystems at the current state (J).
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = self.main.kinetic_energy(self.coords(0));
        for (i, s) in self.subsystems.iter().enumerate() {
            e += s.kinetic_energy(self.coords(i + 1));
        }
        e
    }

    /// Potential energy of the main system's force elements at the current state (J).
    pub fn potential_energy(&self) -> f64 {
        let c = self.coords(0);
        self.main.potential_energy(c.q, c.v)
    }

    /// Evaluates every force at the current state and returns the reaction wrench of each
    /// main-system body's joint (`M_b a_b - W_b`); for a driven body it is the force the drive
    /// exerts. Does not change the state.
    pub fn reactions(&mut self) -> Result<Vec<crate::math::Wrench2>, CoreError> {
        self.setup();
        let ctx = self.ctx(self.state.t, self.state.h);
        let (q, v) = (self.state.q.clone(), self.state.v.clone());
        let mut f = vec![0.0; q.len()];
        self.prepare_all(&ctx, &q, &v)?;
        self.forces(&ctx, &q, &v, &mut f)?;
        let nq = self.ws.layout[0];
        let mut qdd = vec![0.0; nq];
        self.main
            .apply_inverse_mass(self.coords(0), &f[..nq], &mut qdd)?;
        Ok(self.main.reactions(&qdd))
    }
}

/// Positions and velocities of one past time, borrowed or interpolated.
type HistoryValue<'a> = (Cow<'a, [f64]>, Cow<'a, [f64]>);

/// `(q, v)` at time `target` from the current state and the history: an exact point when one
/// lies within round-off of `target`, else cubic Hermite interpolation between the two points
/// around it (positions from `(q, v)`, velocities from `(v, a)` at both ends). `None` when the
/// history does not reach back that far.
fn history_value(state: &State, target: f64, h: f64) -> Option<HistoryValue<'_>> {
    let tol = 1e-9 * h;
    let hist = &state.history;
    // the chain of points, newest first: the current state, then the past
    let newest = (state.t, &state.q, &state.v, hist.accel.as_ref());
    let points = std::iter::once(newest)
        .chain(hist.past.iter().map(|p| (p.t, &p.q, &p.v, p.a.as_ref())))
        .collect::<Vec<_>>();
    for (i, p) in points.iter().enumerate().skip(1) {
        if (p.0 - target).abs() <= tol {
            let pp = &hist.past[i - 1];
            return Some((Cow::Borrowed(&pp.q[..]), Cow::Borrowed(&pp.v[..])));
        }
    }
    for w in points.windows(2) {
        let (t1, q1, v1, a1) = w[0];
        let (t0, q0, v0, a0) = w[1];
        if !(t0 < target && target < t1) {
            continue;
        }
        let (a0, a1) = (a0?, a1?);
        let dt = t1 - t0;
        let s = (target - t0) / dt;
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        let n = q0.len();
        let mut q = vec![0.0; n];
        let mut v = vec![0.0; n];
        for i in 0..n {
            q[i] = h00 * q0[i] + h10 * dt * v0[i] + h01 * q1[i] + h11 * dt * v1[i];
            v[i] = h00 * v0[i] + h10 * dt * a0[i] + h01 * v1[i] + h11 * dt * a1[i];
        }
        return Some((Cow::Owned(q), Cow::Owned(v)));
    }
    None
}

/// Vectors at least this long are updated on all threads (elementwise: the same bits). Below
/// it, splitting a loop of a few nanoseconds per entry moves half of vectors that one core has
/// just written to the other core's cache, which costs more than it saves: with 65,536, a
/// 30,000-particle pile (90,000 coordinates) spent twice as long outside its contacts on two
/// threads as on one.
const PARALLEL_MIN: usize = 196_608;

// sets every entry to zero (on all threads for long vectors: the implicit methods clear the
// force vector of a large medium at every evaluation)
fn zero(x: &mut [f64]) {
    use rayon::prelude::*;
    if x.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
        x.par_chunks_mut(PARALLEL_MIN / 2).for_each(|c| c.fill(0.0));
    } else {
        x.fill(0.0);
    }
}

// The parallel vector loops work on chunks of this many entries, each a plain loop in which
// the element function is inlined (called per element through rayon's adaptors, it was not,
// and the loop ran at half the serial speed per element).
const CHUNK: usize = PARALLEL_MIN / 4;

// x[i] = f(i), elementwise, on all threads for long vectors; true when every x[i] is finite
// (checked in the same pass, which spares the step another read of the vector)
fn par_map(x: &mut [f64], f: impl Fn(usize) -> f64 + Sync) -> bool {
    use rayon::prelude::*;
    let chunk = |start: usize, x: &mut [f64]| {
        let mut finite = true;
        for (k, x) in x.iter_mut().enumerate() {
            *x = f(start + k);
            finite &= x.is_finite();
        }
        finite
    };
    if x.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
        x.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(k, x)| chunk(k * CHUNK, x))
            .reduce(|| true, |a, b| a & b)
    } else {
        chunk(0, x)
    }
}

// (vn[i], qn[i]) = f(i), elementwise, on all threads for long vectors; true when every
// vn[i] and qn[i] is finite
fn par_update(
    vn: &mut [f64],
    qn: &mut [f64],
    f: impl Fn(usize, &mut f64, &mut f64) + Sync,
) -> bool {
    use rayon::prelude::*;
    let chunk = |start: usize, vn: &mut [f64], qn: &mut [f64]| {
        let mut finite = true;
        for (k, (v, q)) in vn.iter_mut().zip(qn.iter_mut()).enumerate() {
            f(start + k, v, q);
            finite &= v.is_finite() & q.is_finite();
        }
        finite
    };
    if vn.len() >= PARALLEL_MIN && rayon::current_num_threads() > 1 {
        vn.par_chunks_mut(CHUNK)
            .zip(qn.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(k, (vn, qn))| chunk(k * CHUNK, vn, qn))
            .reduce(|| true, |a, b| a & b)
    } else {
        chunk(0, vn, qn)
    }
}
