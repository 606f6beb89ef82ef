//! The evaluation pipeline, declared once: every stage of a step calls the subsystems in this
//! order, each with its own range of the global vectors.
//!
//! | stage | `(inputs) => (outputs)` |
//! |---|---|
//! | `prepare_all` | `(q, v) =>` kinematics of every subsystem |
//! | `detect_all` | `(q, v) =>` the frozen contact set (once per attempt at a step) |
//! | `forces` | `(q, v) => f`, reactions into the body loads, main system last |
//! | `accelerations` | `(q, v) => a = M^-1 f` (explicit methods, one pass where possible) |
//! | `jacobian` | `(q, v) =>` the factorized `c_m M + c_r R + c_k K` (`assemble` collects it) |
//! | `accept` | workspace `(q, v) =>` state, history shift, `end_step` of every subsystem |

use crate::assembly::KrmCoeffs;
use crate::error::CoreError;
use crate::parallel::{PARALLEL_MIN, zero};
use crate::simulation::Simulation;
use crate::subsystem::Subsystem;
use crate::subsystem::{Coords, StepContext};

impl Simulation {
    pub(crate) fn ctx(&self, t: f64, h: f64) -> StepContext {
        StepContext {
            t,
            t_start: self.state.t,
            h,
            gravity: self.model.gravity,
            policy: self.options.jacobian,
            point: StepContext::new_point(),
        }
    }

    // kinematics of every subsystem at (q, v)
    pub(crate) fn prepare_all(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
    ) -> Result<(), CoreError> {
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

    pub(crate) fn detect_all(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
    ) -> Result<(), CoreError> {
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
    pub(crate) fn forces(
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
    pub(crate) fn accelerations(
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

    pub(crate) fn jacobian(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
        c: KrmCoeffs,
    ) -> Result<(), CoreError> {
        let mut sink = std::mem::take(&mut self.ws.sink);
        let assembled = self.assemble(ctx, q, v, c, &mut sink);
        self.ws.sink = sink;
        assembled?;
        self.ws.solver.factor(&self.ws.sink)
    }

    // (q, v) => c_m M + c_r R + c_k K + c_s S into `sink` (cleared first), after `forces` at
    // the same point
    pub(crate) fn assemble(
        &mut self,
        ctx: &StepContext,
        q: &[f64],
        v: &[f64],
        c: KrmCoeffs,
        sink: &mut crate::assembly::JacobianSink,
    ) -> Result<(), CoreError> {
        let ws = &self.ws;
        sink.clear();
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
                sink,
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
            sink,
        )
    }

    pub(crate) fn mass_times(&self, q: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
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
    pub(crate) fn check_finite(&self, q: &[f64], v: &[f64]) -> Result<(), CoreError> {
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

    // (q, v) in the workspace => state; history shift; end_step of every subsystem
    pub(crate) fn accept(&mut self, h: f64, a: Vec<f64>) -> Result<(), CoreError> {
        // the explicit updates have checked their results on the way; a scan otherwise, and
        // to name the first non-finite coordinate
        if !std::mem::take(&mut self.ws.known_finite) {
            self.check_finite(&self.ws.q, &self.ws.v)?;
        }
        let ctx = StepContext {
            t: self.state.t + h,
            t_start: self.state.t,
            h,
            gravity: self.model.gravity,
            policy: self.options.jacobian,
            point: StepContext::new_point(),
        };
        self.check_physics_of_step(&ctx)?;
        self.shift_history(a);
        std::mem::swap(&mut self.state.q, &mut self.ws.q);
        std::mem::swap(&mut self.state.v, &mut self.ws.v);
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
}
