//! The damped modes from the state-space form of the full linearization.
//!
//! With `x = L^T dq`, `M dq'' + R dq' + K dq = 0` becomes `x'' + B x' + A_K x = 0`,
//! `B = L^-1 R L^-T`, `A_K = L^-1 K L^-T` (the full, non-symmetric `K`), whose first-order form
//! `z' = [[0, I], [-A_K, -B]] z` has the eigenvalues `mu = -zeta omega +- i omega sqrt(1 -
//! zeta^2)`. Each undamped mode takes the unused eigenvalue with positive imaginary part whose
//! `|mu|` is nearest its `omega`: its damping ratio `zeta = -Re mu / |mu|` and damped frequency
//! `Im mu / 2 pi`.

use super::dense::to_dense;
use super::reduce::Reduced;
use super::{ModalError, Mode};
use crate::analysis::Linearization;
use faer::Mat;

/// Fills the damping ratio and damped frequency of `modes`.
pub(crate) fn attach(
    red: &Reduced,
    lin: &Linearization,
    modes: &mut [Mode],
) -> Result<(), ModalError> {
    let m = red.len();
    let ak = to_dense(&red.transform(&lin.stiffness)?);
    let b = to_dense(&red.transform(&lin.damping)?);
    let s = Mat::<f64>::from_fn(2 * m, 2 * m, |i, j| match (i < m, j < m) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - m == i)),
        (false, true) => -ak[(i - m, j)],
        (false, false) => -b[(i - m, j - m)],
    });
    let mu = s
        .eigenvalues()
        .map_err(|e| ModalError::Solver(format!("state-space eigenvalues: {e:?}")))?;
    let mut used = vec![false; mu.len()];
    for mode in modes.iter_mut() {
        let best = mu
            .iter()
            .enumerate()
            .filter(|(k, z)| !used[*k] && z.im > 0.0)
            .min_by(|(_, x), (_, y)| {
                let d = |z: &&faer::c64| (z.re.hypot(z.im) - mode.omega).abs();
                d(x).total_cmp(&d(y))
            });
        if let Some((k, z)) = best {
            used[k] = true;
            let r = z.re.hypot(z.im);
            mode.damping_ratio = Some(-z.re / r);
            mode.damped_frequency = Some(z.im / std::f64::consts::TAU);
        }
    }
    Ok(())
}
