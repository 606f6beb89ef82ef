//! Integration methods and step statistics; one file per family of methods.
//!
//! * [`explicit`]: symplectic Euler and velocity Verlet, whose step is limited by the stiffest
//!   contact;
//! * [`multistep`]: implicit Euler, BDF2 and Park's method, solved by Newton iterations;
//! * [`step_control`]: one accepted step, halving on failure, the adaptive step;
//! * [`stability`]: where an explicit method stops being stable on a damped linear mode;
//! * [`history`]: the past points of the multistep formulas and their interpolation.
//!
//! The implicit methods are linear multistep formulas applied to both `q' = v` and `v' = a`:
//! `x_{n+1} = sum_i alpha_i x_{n-i} + beta h x'_{n+1}`. With the acceleration `a` at
//! `t_{n+1}` as the unknown, `v = A_v + beta h a` and `q = A_q + beta h v`, and Newton solves
//! `r(a) = M a - f(q, v, t) = 0` with the matrix `M + beta h R + (beta h)^2 K`.
//!
//! | method | alpha | beta | order |
//! |---|---|---|---|
//! | implicit Euler (BDF1) | 1 | 1 | 1 |
//! | BDF2 | 4/3, -1/3 | 2/3 | 2 |
//! | Park (stiffly stable) | 3/2, -3/5, 1/10 | 3/5 | 2 |
//!
//! Park's formula `x'_{n+1} = (10 x_{n+1} - 15 x_n + 6 x_{n-1} - x_{n-2}) / (6 h)` is the one of
//! K. C. Park, "An improved stiffly stable method for direct integration of nonlinear
//! structural dynamic equations", J. Appl. Mech. 42 (1975). Multistep methods start (and restart
//! after a change of step or topology) with the lower-order formulas while history builds up.

use serde::{Deserialize, Serialize};

pub mod explicit;
pub mod history;
pub mod multistep;
pub mod stability;
pub mod step_control;

/// An integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Symplectic (semi-implicit) Euler: `v += h a(q, v)`, then `q += h v`. Explicit, order 1.
    SymplecticEuler,
    /// Velocity Verlet (kick-drift-kick). Explicit, order 2 for velocity-independent forces.
    VelocityVerlet,
    /// Implicit Euler (BDF1), Newton iterations.
    ImplicitEuler,
    /// Second-order backward differentiation formula, Newton iterations.
    #[default]
    Bdf2,
    /// Park's stiffly stable method, Newton iterations.
    Park,
}

impl Method {
    /// True for the explicit methods.
    pub fn is_explicit(self) -> bool {
        matches!(self, Method::SymplecticEuler | Method::VelocityVerlet)
    }

    /// Number of past states the full-order formula needs (besides the current one).
    pub fn history_len(self) -> usize {
        match self {
            Method::Bdf2 => 1,
            Method::Park => 2,
            _ => 0,
        }
    }

    /// Name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::SymplecticEuler => "symplectic-euler",
            Method::VelocityVerlet => "velocity-verlet",
            Method::ImplicitEuler => "implicit-euler",
            Method::Bdf2 => "bdf2",
            Method::Park => "park",
        }
    }

    /// All methods.
    pub const ALL: [Method; 5] = [
        Method::SymplecticEuler,
        Method::VelocityVerlet,
        Method::ImplicitEuler,
        Method::Bdf2,
        Method::Park,
    ];
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown method \"{s}\"; expected one of {}",
                    Method::ALL.map(|m| m.name()).join(", ")
                )
            })
    }
}

/// `(alpha, beta)` of the multistep formula using `k` steps of history (1 ..= 3).
pub fn multistep_coefficients(k: usize) -> (&'static [f64], f64) {
    match k {
        1 => (&[1.0], 1.0),
        2 => (&[4.0 / 3.0, -1.0 / 3.0], 2.0 / 3.0),
        _ => (&[1.5, -0.6, 0.1], 0.6),
    }
}

/// What one accepted step took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepStats {
    /// The accepted step size (s).
    pub h: f64,
    /// Newton iterations of the accepted attempt.
    pub newton_iterations: u32,
    /// Jacobian factorizations over all attempts.
    pub jacobian_updates: u32,
    /// Attempts rejected (halvings) before acceptance.
    pub rejected: u32,
    /// Force evaluations over all attempts.
    pub evaluations: u32,
}

/// Totals over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Accepted steps.
    pub steps: u64,
    /// Newton iterations over accepted steps.
    pub newton_iterations: u64,
    /// Jacobian factorizations.
    pub jacobian_updates: u64,
    /// Rejected attempts.
    pub rejected: u64,
    /// Force evaluations.
    pub evaluations: u64,
    /// Smallest accepted step (s).
    pub min_step: f64,
    /// Largest accepted step (s).
    pub max_step: f64,
}

impl RunStats {
    /// Adds one step.
    pub fn add(&mut self, s: &StepStats) {
        if self.steps == 0 {
            self.min_step = s.h;
            self.max_step = s.h;
        }
        self.steps += 1;
        self.newton_iterations += s.newton_iterations as u64;
        self.jacobian_updates += s.jacobian_updates as u64;
        self.rejected += s.rejected as u64;
        self.evaluations += s.evaluations as u64;
        self.min_step = self.min_step.min(s.h);
        self.max_step = self.max_step.max(s.h);
    }

    /// Mean Newton iterations per accepted step.
    pub fn iterations_per_step(&self) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            self.newton_iterations as f64 / self.steps as f64
        }
    }
}
