//! The ranges a model file's numbers may take besides being finite: beyond them the arithmetic
//! of a planar model loses its digits, or overflows (a weight of `1e308 kg * 9.81`), long
//! before the physics means anything. A subsystem's section checks its own values.

/// The largest coordinate of a point, a chain's constant translation or a dof's initial
/// translation (m): a hundred kilometres, as the Ballast subsystem's lengths.
pub const MAX_LENGTH: f64 = 1e5;

/// The largest mass of a body (kg): a million tonnes.
pub const MAX_MASS: f64 = 1e12;

/// The largest moment of inertia of a body (kg m^2): the largest mass at the largest length.
pub const MAX_INERTIA: f64 = MAX_MASS * MAX_LENGTH * MAX_LENGTH;

/// The longest model time a run may take (s): some thirty thousand years.
pub const MAX_TIME: f64 = 1e12;

/// The largest component of gravity (m/s^2): a hundred thousand g.
pub const MAX_GRAVITY: f64 = 1e6;

/// Why `x` is not a coordinate in `[-MAX_LENGTH, MAX_LENGTH]`, or `None` when it is one.
pub fn coordinate_error(x: f64) -> Option<String> {
    match x.is_finite() && x.abs() <= MAX_LENGTH {
        true => None,
        false => Some(format!(
            "must be finite and within {MAX_LENGTH:e} m of 0, got {}",
            shown(x)
        )),
    }
}

/// A number as a reader takes it in: plain when moderate, in exponent form when not.
pub(crate) fn shown(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_coordinate_is_finite_and_within_a_hundred_kilometres() {
        assert_eq!(coordinate_error(-1e5), None);
        assert_eq!(coordinate_error(0.25), None);
        for x in [1.0001e5, -1e300, f64::NAN, f64::INFINITY] {
            assert!(coordinate_error(x).is_some(), "{x}");
        }
        assert_eq!(
            coordinate_error(1e300).unwrap(),
            "must be finite and within 1e5 m of 0, got 1e300"
        );
    }
}
