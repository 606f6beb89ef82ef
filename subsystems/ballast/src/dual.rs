//! Scalars for the contact geometry: `f64` for forces, [`Dual6`] for their exact derivatives.
//!
//! The contact Jacobians are the exact derivatives of the very code that computes the forces,
//! obtained by forward-mode automatic differentiation: every position-level quantity carries
//! its gradient with respect to the six pose coordinates of the pair `(u, w, phi)` of the
//! vertex body and of the edge body (Griewank & Walther, "Evaluating Derivatives", 2nd ed.,
//! ch. 3). Finite differences are only the test oracle.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the generic contact geometry needs.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// A constant.
    fn cst(x: f64) -> Self;
    /// The value without derivatives.
    fn val(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline]
    fn val(self) -> f64 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// A value with its gradient over six coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual6 {
    /// The value.
    pub v: f64,
    /// The partial derivatives.
    pub d: [f64; 6],
}

impl Dual6 {
    /// The `k`-th independent variable with value `v`.
    #[inline]
    pub fn var(v: f64, k: usize) -> Self {
        let mut d = [0.0; 6];
        d[k] = 1.0;
        Self { v, d }
    }

    /// A value with a given gradient.
    #[inline]
    pub fn with(v: f64, d: [f64; 6]) -> Self {
        Self { v, d }
    }
}

impl Scalar for Dual6 {
    #[inline]
    fn cst(x: f64) -> Self {
        Self { v: x, d: [0.0; 6] }
    }
    #[inline]
    fn val(self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        let k = 0.5 / r;
        Self {
            v: r,
            d: self.d.map(|x| x * k),
        }
    }
}

macro_rules! zip {
    ($a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
        let (a, b) = ($a, $b);
        [
            {
                let ($x, $y) = (a[0], b[0]);
                $e
            },
            {
                let ($x, $y) = (a[1], b[1]);
                $e
            },
            {
                let ($x, $y) = (a[2], b[2]);
                $e
            },
            {
                let ($x, $y) = (a[3], b[3]);
                $e
            },
            {
                let ($x, $y) = (a[4], b[4]);
                $e
            },
            {
                let ($x, $y) = (a[5], b[5]);
                $e
            },
        ]
    }};
}

impl Add for Dual6 {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: zip!(self.d, o.d, |x, y| x + y),
        }
    }
}

impl Sub for Dual6 {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: zip!(self.d, o.d, |x, y| x - y),
        }
    }
}

impl Mul for Dual6 {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let (a, b) = (self.v, o.v);
        Self {
            v: a * b,
            d: zip!(self.d, o.d, |x, y| x * b + a * y),
        }
    }
}

impl Div for Dual6 {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let (a, b) = (self.v, o.v);
        let ib = 1.0 / b;
        let q = a * ib;
        Self {
            v: q,
            d: zip!(self.d, o.d, |x, y| (x - q * y) * ib),
        }
    }
}

impl Neg for Dual6 {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: self.d.map(|x| -x),
        }
    }
}

impl Add<f64> for Dual6 {
    type Output = Self;
    #[inline]
    fn add(self, o: f64) -> Self {
        Self {
            v: self.v + o,
            d: self.d,
        }
    }
}

impl Sub<f64> for Dual6 {
    type Output = Self;
    #[inline]
    fn sub(self, o: f64) -> Self {
        Self {
            v: self.v - o,
            d: self.d,
        }
    }
}

impl Mul<f64> for Dual6 {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        Self {
            v: self.v * o,
            d: self.d.map(|x| x * o),
        }
    }
}

/// A planar vector of scalars.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V2<S> {
    /// Horizontal component.
    pub x: S,
    /// Vertical component.
    pub y: S,
}

impl<S: Scalar> V2<S> {
    /// A vector.
    #[inline]
    pub fn new(x: S, y: S) -> Self {
        Self { x, y }
    }
    /// A constant vector.
    #[inline]
    pub fn cst(v: mbs_core::Vec2) -> Self {
        Self {
            x: S::cst(v.x),
            y: S::cst(v.y),
        }
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Self) -> S {
        self.x * o.x + self.y * o.y
    }
    /// 2-D cross product.
    #[inline]
    pub fn cross(self, o: Self) -> S {
        self.x * o.y - self.y * o.x
    }
    /// Rotated by +90 degrees.
    #[inline]
    pub fn perp(self) -> Self {
        Self {
            x: -self.y,
            y: self.x,
        }
    }
    /// Scaled.
    #[inline]
    pub fn scale(self, k: S) -> Self {
        Self {
            x: self.x * k,
            y: self.y * k,
        }
    }
    /// Rotation of a body-frame vector by the rotation `(cos, sin)`.
    #[inline]
    pub fn rotated(v: mbs_core::Vec2, c: S, s: S) -> Self {
        Self {
            x: c * v.x - s * v.y,
            y: s * v.x + c * v.y,
        }
    }
    /// Values only.
    #[inline]
    pub fn val(self) -> mbs_core::Vec2 {
        mbs_core::Vec2::new(self.x.val(), self.y.val())
    }
}

impl<S: Scalar> Add for V2<S> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y)
    }
}

impl<S: Scalar> Sub for V2<S> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y)
    }
}

impl<S: Scalar> Neg for V2<S> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_derivatives_of_a_rational_expression_match_the_closed_form() {
        // f(x, y) = x y / sqrt(x^2 + y^2)
        let (x, y) = (Dual6::var(0.3, 0), Dual6::var(-0.7, 1));
        let f = x * y / (x * x + y * y).sqrt();
        let r = (0.3f64 * 0.3 + 0.7 * 0.7).sqrt();
        let dfdx = -0.7 / r - 0.3 * -0.7 * 0.3 / (r * r * r);
        let dfdy = 0.3 / r - 0.3 * -0.7 * -0.7 / (r * r * r);
        assert!((f.d[0] - dfdx).abs() < 1e-14);
        assert!((f.d[1] - dfdy).abs() < 1e-14);
        assert_eq!(f.d[2], 0.0);
    }
}
