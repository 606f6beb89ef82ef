//! The implicit multistep methods (implicit Euler, BDF2, Park) solved by Newton iterations on
//! the acceleration at the end of the step; see [`super`] for the formulas.

use super::history::{HistoryValue, history_value};
use super::multistep_coefficients;
use super::step_control::Attempt;
use crate::assembly::{JacobianPolicy, KrmCoeffs};
use crate::error::CoreError;
use crate::integrator::StepStats;
use crate::options::JacobianUpdate;
use crate::simulation::Simulation;
use crate::subsystem::StepContext;

/// The vectors of one Newton solve (global size), taken from the workspace for the attempt
/// and handed back after it.
struct NewtonVectors {
    /// Forces at the iterate (N, N m).
    f: Vec<f64>,
    /// Residual `M a - f`.
    r: Vec<f64>,
    /// The unknown: accelerations at `t + h`.
    a: Vec<f64>,
    /// Newton correction of `a`.
    da: Vec<f64>,
    /// Positions and velocities of the iterate.
    q: Vec<f64>,
    v: Vec<f64>,
    /// The history parts `A_q`, `A_v` of the formula.
    aq: Vec<f64>,
    av: Vec<f64>,
}

// v = A_v + beta h a, q = A_q + beta h v
fn update(bh: f64, nv: &mut NewtonVectors) {
    for i in 0..nv.a.len() {
        nv.v[i] = nv.av[i] + bh * nv.a[i];
        nv.q[i] = nv.aq[i] + bh * nv.v[i];
    }
}

impl Simulation {
    pub(crate) fn implicit_attempt(&mut self, h: f64) -> Result<Attempt, CoreError> {
        let mut nv = self.take_newton_vectors();
        let bh = self.predict(h, &mut nv);
        let mut stats = StepStats::default();
        let result = self.newton(h, bh, &mut nv, &mut stats);
        let adaptive_reject = match &result {
            Ok(None) => self.adaptive_estimate(h, &nv.q),
            _ => None,
        };
        let a_out = nv.a.clone();
        self.put_newton_vectors(nv);
        match result? {
            None => match adaptive_reject {
                Some(reason) => Ok(Attempt::Rejected { reason, stats }),
                None => Ok(Attempt::Accepted { a: a_out, stats }),
            },
            Some(reason) => Ok(Attempt::Rejected { reason, stats }),
        }
    }

    fn take_newton_vectors(&mut self) -> NewtonVectors {
        let n = self.state.q.len();
        let ws = &mut self.ws;
        let mut nv = NewtonVectors {
            f: std::mem::take(&mut ws.f),
            r: std::mem::take(&mut ws.r),
            a: std::mem::take(&mut ws.a),
            da: std::mem::take(&mut ws.da),
            q: std::mem::take(&mut ws.q),
            v: std::mem::take(&mut ws.v),
            aq: std::mem::take(&mut ws.aq),
            av: std::mem::take(&mut ws.av),
        };
        for b in [&mut nv.r, &mut nv.a, &mut nv.da, &mut nv.aq, &mut nv.av] {
            b.resize(n, 0.0);
        }
        nv
    }

    fn put_newton_vectors(&mut self, nv: NewtonVectors) {
        let ws = &mut self.ws;
        (ws.f, ws.r, ws.a, ws.da) = (nv.f, nv.r, nv.a, nv.da);
        (ws.q, ws.v, ws.aq, ws.av) = (nv.q, nv.v, nv.aq, nv.av);
    }

    // (predict) the history parts A_q, A_v of the formula of as many steps as the history
    // reaches (exact past points or Hermite interpolation), the last acceleration as the
    // first iterate; returns beta h
    fn predict(&self, h: f64, nv: &mut NewtonVectors) -> f64 {
        let n = self.state.q.len();
        let wanted = self.options.method.history_len();
        let mut back: Vec<HistoryValue<'_>> = Vec::new();
        for j in 1..=wanted {
            match history_value(&self.state, self.state.t - j as f64 * h, h) {
                Some(x) => back.push(x),
                None => break,
            }
        }
        let (alpha, beta) = multistep_coefficients(1 + back.len());
        for i in 0..n {
            nv.aq[i] = alpha[0] * self.state.q[i];
            nv.av[i] = alpha[0] * self.state.v[i];
        }
        for (j, &al) in alpha.iter().enumerate().skip(1) {
            let (pq, pv) = (&*back[j - 1].0, &*back[j - 1].1);
            for i in 0..n {
                nv.aq[i] += al * pq[i];
                nv.av[i] += al * pv[i];
            }
        }
        match &self.state.history.accel {
            Some(acc) => nv.a.copy_from_slice(acc),
            None => nv.a.fill(0.0),
        }
        let bh = beta * h;
        update(bh, nv);
        bh
    }

    // (detect, newton) the iterations on r(a) = M a - f = 0 from the predicted iterate:
    // None when they converged (the forces then are those of the last iterate), or why not
    fn newton(
        &mut self,
        h: f64,
        bh: f64,
        nv: &mut NewtonVectors,
        stats: &mut StepStats,
    ) -> Result<Option<String>, CoreError> {
        let opts = self.options;
        let n = nv.a.len();
        let mut ctx = self.ctx(self.state.t + h, h);
        let coeffs = match opts.jacobian {
            JacobianPolicy::None => KrmCoeffs {
                cm: 1.0,
                cr: 0.0,
                ck: 0.0,
                cs: 0.0,
            },
            _ => KrmCoeffs {
                cm: 1.0,
                cr: bh,
                ck: bh * bh,
                cs: 0.0,
            },
        };
        let every_iteration = opts.jacobian_update == JacobianUpdate::EveryIteration;
        self.prepare_all(&ctx, &nv.q, &nv.v)?;
        self.detect_all(&ctx, &nv.q, &nv.v)?;
        let mut converged = false;
        let mut prev_err = f64::INFINITY;
        let mut last_err = f64::NAN;
        for it in 0..=opts.newton.max_iterations {
            if it > 0 {
                // the coordinates have moved with the Newton correction
                ctx.point = StepContext::new_point();
                self.prepare_all(&ctx, &nv.q, &nv.v)?;
            }
            self.forces(&ctx, &nv.q, &nv.v, &mut nv.f)?;
            stats.evaluations += 1;
            if converged {
                return Ok(None);
            }
            if it == opts.newton.max_iterations {
                break;
            }
            self.mass_times(&nv.q, &nv.v, &nv.a, &mut nv.r);
            for i in 0..n {
                nv.r[i] -= nv.f[i];
            }
            if it == 0 || every_iteration {
                if let Err(e) = self.jacobian(&ctx, &nv.q, &nv.v, coeffs) {
                    return Ok(Some(format!("Newton matrix: {e}")));
                }
                stats.jacobian_updates += 1;
            }
            for i in 0..n {
                nv.da[i] = -nv.r[i];
            }
            self.ws.solver.solve(&self.ws.sink, &mut nv.da);
            let mut err: f64 = 0.0;
            for i in 0..n {
                nv.a[i] += nv.da[i];
                err = err.max((bh * bh * nv.da[i]).abs() / self.ws.scales[i]);
            }
            update(bh, nv);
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
    }

    // the adaptive step's local error estimate, corrector minus a Taylor predictor: why the
    // step is rejected, or None with the next step planned in the workspace
    fn adaptive_estimate(&mut self, h: f64, q: &[f64]) -> Option<String> {
        let (Some(ad), Some(an)) = (self.options.adaptive, self.state.history.accel.as_ref())
        else {
            return None;
        };
        let mut err: f64 = 0.0;
        for i in 0..q.len() {
            let pred = self.state.q[i] + h * self.state.v[i] + 0.5 * h * h * an[i];
            err = err.max((q[i] - pred).abs() / self.ws.scales[i]);
        }
        let ratio = err / ad.tolerance;
        let factor = (0.9 * ratio.max(1e-12).powf(-1.0 / 3.0)).clamp(0.25, 2.0);
        if ratio > 1.0 && h > ad.min_step {
            return Some(format!(
                "local error {err:.3e} above the tolerance {:.1e}",
                ad.tolerance
            ));
        }
        let next = if !(1.0..=1.2).contains(&factor) {
            h * factor
        } else {
            h
        };
        self.ws.adaptive_next = Some(next.clamp(ad.min_step, ad.max_step));
        None
    }
}
