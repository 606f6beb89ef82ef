//! Where an explicit method stops being stable on a linear mode.
//!
//! One step of a method on a linear mode of natural frequency `omega` maps the mode's state
//! (its displacement, velocity and, for methods that carry it, acceleration) by an
//! amplification matrix that depends on `x = h omega` alone; the step is stable while every
//! eigenvalue lies inside the unit circle (Hairer, Lubich & Wanner, "Geometric Numerical
//! Integration", I.5; Hughes, "The Finite Element Method", 9.1). The critical `x` of a damped
//! oscillator `u'' = -omega^2 u - 2 beta omega u'`, scaled to `omega = 1`:
//!
//! ```text
//!   symplectic Euler  v1 = v + x a(u, v),  u1 = u + x v1               x_crit = 2 (sqrt(1 + beta^2) - beta)
//!   velocity Verlet   u1 = u + x v + x^2/2 a,  v* = v + x a           (no closed form: the root of the
//!                     a1 = a(u1, v*),  v1 = v + x/2 (a + a1)           Jury conditions, found by bisection)
//! ```
//!
//! Velocity Verlet's velocity-dependent forces see the predicted end velocity `v*`, as the
//! code runs them, which makes the damping less stable than symplectic Euler's: 0.961 at
//! beta = 0.4 against 1.354.

use super::Method;

/// A step's amplification matrix on the state `(displacement, velocity, acceleration)` of a
/// linear mode (a method without an acceleration state leaves its row and column zero).
pub type Amplification = [[f64; 3]; 3];

/// The radius the eigenvalues may reach: an undamped mode of a symplectic method stays on the
/// unit circle (round-off must not make it unstable).
const RADIUS: f64 = 1.0 + 1e-12;

/// True when every eigenvalue of `m` lies within [`RADIUS`] of the origin: the Jury
/// conditions on its characteristic polynomial `l^3 + a2 l^2 + a1 l + a0`, scaled to that
/// radius (Jury, "Theory and Application of the z-Transform Method", 1964).
pub fn contracts(m: &Amplification) -> bool {
    let trace = m[0][0] + m[1][1] + m[2][2];
    let minors = m[0][0] * m[1][1] - m[0][1] * m[1][0] + m[0][0] * m[2][2] - m[0][2] * m[2][0]
        + m[1][1] * m[2][2]
        - m[1][2] * m[2][1];
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    // roots of p(l) scaled by the radius: l = r z
    let r = RADIUS;
    let (a2, a1, a0) = (-trace / r, minors / (r * r), -det / (r * r * r));
    let p_plus = 1.0 + a2 + a1 + a0;
    let p_minus = 1.0 - a2 + a1 - a0;
    p_plus >= 0.0
        && p_minus >= 0.0
        && a0.abs() <= 1.0
        && (a0 * a0 - 1.0).abs() >= (a0 * a2 - a1).abs()
}

/// The first `x` in `(0, 4]` at which `stable(x)` fails, to the last bits (`None` when it
/// holds all the way): a scan in steps of 0.01, then bisection. The stable set of these
/// families is an interval from 0, so the first failure is its end.
pub fn critical_x(stable: impl Fn(f64) -> bool) -> Option<f64> {
    const SCAN: f64 = 0.01;
    let mut lo = 0.0;
    let mut hi = None;
    for k in 1..=400 {
        let x = k as f64 * SCAN;
        if !stable(x) {
            hi = Some(x);
            break;
        }
        lo = x;
    }
    let mut hi = hi?;
    while hi - lo > 1e-15 * hi {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// One step of `method` on the damped oscillator of damping ratio `beta` at `x = h omega`
/// (module docs); `None` for the implicit methods, which have no such limit.
pub fn oscillator_amplification(method: Method, x: f64, beta: f64) -> Option<Amplification> {
    // the acceleration of the mode at displacement u and velocity v: -u - 2 beta v
    match method {
        Method::SymplecticEuler => {
            let v1 = [-x, 1.0 - 2.0 * beta * x, 0.0];
            Some([[1.0 + x * v1[0], x * v1[1], 0.0], v1, [0.0; 3]])
        }
        Method::VelocityVerlet => {
            let u1 = [1.0, x, 0.5 * x * x];
            let v_pred = [0.0, 1.0, x];
            let a1: [f64; 3] = std::array::from_fn(|k| -u1[k] - 2.0 * beta * v_pred[k]);
            let v1: [f64; 3] = std::array::from_fn(|k| [0.0, 1.0, 0.5 * x][k] + 0.5 * x * a1[k]);
            Some([u1, v1, a1])
        }
        _ => None,
    }
}

impl Method {
    /// The largest `h lambda` at which this explicit method is stable on a viscous rate
    /// `v' = -lambda v`: 2 for symplectic Euler (`v1 = (1 - h lambda) v`); 1 for velocity
    /// Verlet, whose acceleration carried from the last step was evaluated at its predicted
    /// velocity (on `(v, h a)` the step has trace `1 - 3 y / 2` and determinant `-y / 2`, with
    /// `y = h lambda`, inside the Jury conditions up to `y = 1`). `None` for the implicit
    /// methods.
    pub fn critical_damping_step(self) -> Option<f64> {
        match self {
            Method::SymplecticEuler => Some(2.0),
            Method::VelocityVerlet => Some(1.0),
            _ => None,
        }
    }

    /// The critical `x = h omega` of this explicit method on a damped linear oscillator of
    /// damping ratio `beta` (>= 0): closed for symplectic Euler, and kept in the rationalized
    /// form beyond `beta = 1`, where the difference loses its digits; bisected for velocity
    /// Verlet. `None` for the implicit methods.
    pub fn critical_x(self, beta: f64) -> Option<f64> {
        match self {
            Method::SymplecticEuler => {
                let root = (1.0 + beta * beta).sqrt();
                Some(if beta <= 1.0 {
                    2.0 * (root - beta)
                } else {
                    2.0 / (root + beta)
                })
            }
            Method::VelocityVerlet => critical_x(|x| {
                oscillator_amplification(self, x, beta).is_some_and(|m| contracts(&m))
            }),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bisected_limit_of_symplectic_euler_is_its_closed_form() {
        for beta in [0.0, 0.05, 0.3, 0.4, 0.7, 1.0] {
            let closed = Method::SymplecticEuler.critical_x(beta).unwrap();
            let bisected = critical_x(|x| {
                contracts(&oscillator_amplification(Method::SymplecticEuler, x, beta).unwrap())
            })
            .unwrap();
            assert!(
                (bisected / closed - 1.0).abs() < 1e-6,
                "{beta}: {bisected} {closed}"
            );
        }
    }

    #[test]
    fn velocity_verlet_is_undamped_stable_to_two_and_loses_more_to_damping_than_symplectic_euler() {
        let vv = |b| Method::VelocityVerlet.critical_x(b).unwrap();
        assert!((vv(0.0) - 2.0).abs() < 1e-6);
        for (beta, expected) in [(0.1, 1.6396), (0.3, 1.1324), (0.4, 0.9612)] {
            assert!((vv(beta) - expected).abs() < 1e-4, "{beta}: {}", vv(beta));
            assert!(vv(beta) < Method::SymplecticEuler.critical_x(beta).unwrap());
        }
        assert_eq!(Method::Park.critical_x(0.4), None);
    }

    // the viscous limits, iterated: the speed decays just below them and grows just above
    #[test]
    fn a_viscous_rate_is_stable_to_h_lambda_2_under_symplectic_euler_and_1_under_velocity_verlet() {
        for method in [Method::SymplecticEuler, Method::VelocityVerlet] {
            let y_crit = method.critical_damping_step().unwrap();
            let run = |y: f64| {
                // unit rate, step y: a = -v
                let (mut v, mut a) = (1.0f64, -1.0f64);
                for _ in 0..20_000 {
                    match method {
                        Method::SymplecticEuler => v -= y * v,
                        _ => {
                            let a1 = -(v + y * a);
                            v += 0.5 * y * (a + a1);
                            a = a1;
                        }
                    }
                }
                v.abs()
            };
            assert!(run(0.999 * y_crit) < 1.0, "{method:?}");
            assert!(run(1.001 * y_crit) > 1.0, "{method:?}");
        }
    }

    // the scheme itself, iterated: an amplitude that decays just below the critical x and
    // grows just above it
    #[test]
    fn velocity_verlet_iterated_on_the_oscillator_turns_unstable_at_its_critical_x() {
        let beta = 0.3;
        let x_crit = Method::VelocityVerlet.critical_x(beta).unwrap();
        let run = |x: f64| {
            let (mut u, mut v) = (1.0f64, 0.0f64);
            let mut a = -u - 2.0 * beta * v;
            for _ in 0..20_000 {
                let u1 = u + x * v + 0.5 * x * x * a;
                let v_pred = v + x * a;
                let a1 = -u1 - 2.0 * beta * v_pred;
                v += 0.5 * x * (a + a1);
                (u, a) = (u1, a1);
            }
            u.abs() + v.abs()
        };
        assert!(run(0.999 * x_crit) < 1.0, "{}", run(0.999 * x_crit));
        assert!(run(1.001 * x_crit) > 1.0, "{}", run(1.001 * x_crit));
    }
}
