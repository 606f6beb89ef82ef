//! The exact Jacobian blocks of one contact: the chain rule through the law's partial
//! derivatives, with the geometry differentiated by dual numbers.

use super::body::{Pose, Twist};
use super::forces::{evaluate, wrenches};
use super::geometry::{Geometry, frame};
use crate::dual::Dual6;
use crate::law::{ContactLaw, PairConstants};

/// `K = -dg/du` and `R = -dg/du'` of a contact, 6x6 row-major over `(u_V, u_E)` (rows: the
/// generalized forces on V then E; columns: V's then E's coordinates).
pub fn jacobian(
    law: &dyn ContactLaw,
    k: &PairConstants,
    g: &Geometry,
    pv: &Pose<f64>,
    pe: &Pose<f64>,
    tv: &Twist,
    te: &Twist,
    history: f64,
    h: f64,
    kmat: &mut [f64; 36],
    rmat: &mut [f64; 36],
) {
    kmat.fill(0.0);
    rmat.fill(0.0);
    let (dv, de) = (pv.dual(0), pe.dual(3));
    let f = frame(g, &dv, &de);
    if f.delta.v <= 0.0 {
        return;
    }
    let (rate, slip, out) = evaluate(law, k, &f, tv, te, history, h);
    if out.normal <= 0.0 {
        return;
    }
    // chain rule through the law's partials
    let mut dn = [0.0; 6];
    let mut dt = [0.0; 6];
    for j in 0..6 {
        dn[j] = out.dn_dpen * f.delta.d[j] + out.dn_drate * rate.d[j];
        dt[j] = out.dt_dpen * f.delta.d[j] + out.dt_drate * rate.d[j] + out.dt_dslip * slip.d[j];
    }
    let (gv, ge) = wrenches(
        &f,
        Dual6::with(out.normal, dn),
        Dual6::with(out.tangential, dt),
    );
    let rows = [gv[0], gv[1], gv[2], ge[0], ge[1], ge[2]];
    for (i, r) in rows.iter().enumerate() {
        for j in 0..6 {
            kmat[i * 6 + j] = -r.d[j];
        }
    }
    // velocity derivatives: g depends on u' only through N and F
    let (n, t, rv, re) = (f.n.val(), f.t.val(), f.r_v.val(), f.r_e.val());
    let cross = mbs_core::math::cross;
    let gn = [n.x, n.y, cross(rv, n), -n.x, -n.y, -cross(re, n)];
    let gt = [t.x, t.y, cross(rv, t), -t.x, -t.y, -cross(re, t)];
    // d Delta'/du' = -gn, d v_t/du' = gt
    for i in 0..6 {
        for j in 0..6 {
            let dn_dv = -out.dn_drate * gn[j];
            let dt_dv = -out.dt_drate * gn[j] + out.dt_dslip * gt[j];
            rmat[i * 6 + j] = -(gn[i] * dn_dv + gt[i] * dt_dv);
        }
    }
}

/// The history stiffness `S = -dg/ds ds/du` of a contact, 6x6 row-major over `(u_V, u_E)` as
/// in [`jacobian`]: the sticking spring `-dF/ds` on the relative tangential displacement,
/// whose small change is `ds = g_t . du` (the slip rate is `v_t = g_t . u'`), so
/// `S = -(dF/ds) g_t g_t^T`. Zero while sliding or apart. The linear analysis adds it to `K`;
/// the Newton iterations do not, the step's slip `h v_t` putting `h S` into `R` already.
pub fn history_stiffness(
    law: &dyn ContactLaw,
    k: &PairConstants,
    g: &Geometry,
    pv: &Pose<f64>,
    pe: &Pose<f64>,
    tv: &Twist,
    te: &Twist,
    history: f64,
    h: f64,
    smat: &mut [f64; 36],
) {
    smat.fill(0.0);
    let f = frame(g, pv, pe);
    if f.delta <= 0.0 {
        return;
    }
    let (_, _, out) = evaluate(law, k, &f, tv, te, history, h);
    if out.normal <= 0.0 || out.dt_dhistory == 0.0 {
        return;
    }
    let (t, rv, re) = (f.t.val(), f.r_v.val(), f.r_e.val());
    let cross = mbs_core::math::cross;
    let gt = [t.x, t.y, cross(rv, t), -t.x, -t.y, -cross(re, t)];
    for i in 0..6 {
        for j in 0..6 {
            smat[i * 6 + j] = -out.dt_dhistory * gt[i] * gt[j];
        }
    }
}
