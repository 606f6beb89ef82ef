//! The workspace: scratch and caches of the step (offsets, blocks, the Newton matrix and its
//! factorization, force and Newton vectors), never saved, always rebuilt from model, options
//! and state; and the `setup` stage that keeps it in step with the subsystems' topology.

use crate::assembly::{JacobianPolicy, JacobianSink, LinearSolver};
use crate::simulation::Simulation;
use crate::subsystem::{BodyLoads, Subsystem};

/// Scratch and caches of the step; never saved, rebuilt from model and state.
#[derive(Default)]
pub(crate) struct Workspace {
    pub(crate) versions: Vec<u64>,
    pub(crate) layout: Vec<usize>,
    pub(crate) offsets: Vec<usize>,
    pub(crate) scales: Vec<f64>,
    pub(crate) sink: JacobianSink,
    pub(crate) solver: LinearSolver,
    pub(crate) loads: BodyLoads,
    pub(crate) f: Vec<f64>,
    pub(crate) r: Vec<f64>,
    pub(crate) a: Vec<f64>,
    pub(crate) da: Vec<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) v: Vec<f64>,
    pub(crate) aq: Vec<f64>,
    pub(crate) av: Vec<f64>,
    pub(crate) configured: bool,
    pub(crate) adaptive_next: Option<f64>,
    // every entry of `q` and `v` is known to be finite (set by an explicit attempt, taken by
    // `accept`)
    pub(crate) known_finite: bool,
}

impl Simulation {
    // rebuilds the global vectors: unchanged subsystems keep their values, changed ones
    // write theirs
    pub(crate) fn rebuild_coordinates(&mut self, all: bool) {
        let versions = self.current_versions();
        let layout = self.current_layout();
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
    pub(crate) fn configure(&mut self) {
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
        let full = self.options.jacobian == JacobianPolicy::Full;
        // the explicit methods never assemble a matrix
        if self.options.method.is_explicit() {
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
            if !self.options.method.is_explicit() {
                b.resize(n, 0.0);
            }
        }
        self.ws.configured = true;
    }

    // (setup) picks up topology changes made by end_step or by a stage
    pub(crate) fn setup(&mut self) {
        let versions = self.current_versions();
        let layout = self.current_layout();
        if versions != self.ws.versions || layout != self.state.layout {
            self.rebuild_coordinates(false);
        } else if !self.ws.configured {
            self.configure();
        }
    }
}
