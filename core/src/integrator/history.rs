//! The history of the multistep methods: past accepted points, the stored acceleration, and
//! values at times between them.

use crate::simulation::Simulation;
use crate::state::State;
use std::borrow::Cow;

/// Positions and velocities of one past time, borrowed or interpolated.
pub(crate) type HistoryValue<'a> = (Cow<'a, [f64]>, Cow<'a, [f64]>);

/// `(q, v)` at time `target` from the current state and the history: an exact point when one
/// lies within round-off of `target`, else cubic Hermite interpolation between the two points
/// around it (positions from `(q, v)`, velocities from `(v, a)` at both ends). `None` when the
/// history does not reach back that far.
pub(crate) fn history_value(state: &State, target: f64, h: f64) -> Option<HistoryValue<'_>> {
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

impl Simulation {
    // the history after an accepted step with acceleration `a`: the current point joins the
    // past (as many as the method needs to interpolate after a change of step), `a` becomes
    // the stored acceleration, and the one it replaces goes back to the workspace
    pub(crate) fn shift_history(&mut self, a: Vec<f64>) {
        let method = self.options.method;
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
    }
}
