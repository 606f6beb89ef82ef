//! The explicit methods: symplectic Euler and velocity Verlet (kick-drift-kick). Their step
//! is limited by the stiffest contact (`h <= safety 2 / omega_max`).

use super::Method;
use super::step_control::Attempt;
use crate::error::CoreError;
use crate::integrator::StepStats;
use crate::parallel::{par_map, par_update};
use crate::simulation::Simulation;

impl Simulation {
    pub(crate) fn explicit_attempt(
        &mut self,
        method: Method,
        h: f64,
    ) -> Result<Attempt, CoreError> {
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
}
