//! Validation of geometry statistics: the accepted ranges, and the checks that name the first
//! offending element.

use super::error::BstError;
use super::schema::{BST_VERSION, Fraction, GeometryStats};

/// The largest vertex count of a polygon fraction (the corner cut may multiply it by up to 8).
pub const MAX_VERTICES: u32 = 256;

/// The largest ratio of the longer to the shorter side of a size cell with a positive rate.
pub const MAX_ASPECT_RATIO: f64 = 1000.0;

/// The largest accepted `min_corner_angle_deg` (degrees): each cut raises an angle `theta` to
/// `90 + theta / 2`, so three passes always reach 150 degrees.
pub const MAX_MIN_CORNER_ANGLE_DEG: f64 = 150.0;

/// The densities a fraction may have (kg/m^3): lighter than any foam, heavier than osmium;
/// outside, a grain's mass and the forces on it lose their digits or overflow.
pub const DENSITY_RANGE: (f64, f64) = (1e-3, 1e5);

/// The largest relative count of a fraction, or rate of a size cell: the shares are ratios
/// of their sums, which must stay finite.
pub const MAX_RATE: f64 = 1e12;

/// Bounds of `corner_cut` (fraction of the shorter adjacent edge): below the lower one the new
/// edges approach the polygon tolerance, above the upper one two cuts could meet on one edge.
pub const CORNER_CUT_RANGE: (f64, f64) = (1e-3, 0.45);

// number checks: NaN fails every one of them
fn positive(element: impl FnOnce() -> String, value: f64) -> Result<(), BstError> {
    if value.is_nan() || value <= 0.0 {
        return Err(BstError::NotPositive {
            element: element(),
            value,
        });
    }
    if value.is_infinite() {
        return Err(BstError::NotFinite {
            element: element(),
            value,
        });
    }
    Ok(())
}

fn non_negative(element: impl FnOnce() -> String, value: f64) -> Result<(), BstError> {
    if value.is_nan() || value < 0.0 {
        return Err(BstError::Negative {
            element: element(),
            value,
        });
    }
    if value.is_infinite() {
        return Err(BstError::NotFinite {
            element: element(),
            value,
        });
    }
    Ok(())
}

fn in_range(
    element: impl FnOnce() -> String,
    value: f64,
    min: f64,
    max: f64,
) -> Result<(), BstError> {
    if value.is_nan() || value < min || value > max {
        return Err(BstError::OutOfRange {
            element: element(),
            value,
            min,
            max,
        });
    }
    Ok(())
}

// the shape keys shared by the top level and the per-fraction overrides
fn validate_shape_keys(
    prefix: &str,
    irregularity: Option<f64>,
    min_corner_angle_deg: Option<f64>,
    corner_cut: Option<f64>,
    sa_depth_ratio: Option<f64>,
) -> Result<(), BstError> {
    let name = |key: &str| format!("{prefix}{key}");
    if let Some(v) = irregularity {
        non_negative(|| name("irregularity"), v)?;
    }
    if let Some(v) = min_corner_angle_deg {
        in_range(
            || name("min_corner_angle_deg"),
            v,
            0.0,
            MAX_MIN_CORNER_ANGLE_DEG,
        )?;
    }
    if let Some(v) = corner_cut {
        in_range(
            || name("corner_cut"),
            v,
            CORNER_CUT_RANGE.0,
            CORNER_CUT_RANGE.1,
        )?;
    }
    if let Some(v) = sa_depth_ratio {
        positive(|| name("sa_depth_ratio"), v)?;
        in_range(|| name("sa_depth_ratio"), v, 0.0, 1.0)?;
    }
    Ok(())
}

impl Fraction {
    fn validate(&self, i: usize) -> Result<(), BstError> {
        let name = |key: &str| format!("fractions[{i}].{key}");
        if !(3..=MAX_VERTICES).contains(&self.vertices) {
            return Err(BstError::VertexCount {
                element: name("vertices"),
                found: self.vertices,
                max: MAX_VERTICES,
            });
        }
        positive(|| name("ratio"), self.ratio)?;
        in_range(|| name("ratio"), self.ratio, 0.0, MAX_RATE)?;
        positive(|| name("density"), self.density)?;
        let (lo, hi) = DENSITY_RANGE;
        in_range(|| name("density"), self.density, lo, hi)?;
        for (key, sizes) in [
            ("horizontal_sizes", &self.horizontal_sizes),
            ("vertical_sizes", &self.vertical_sizes),
        ] {
            if sizes.is_empty() {
                return Err(BstError::NoSizes { element: name(key) });
            }
            for (k, &s) in sizes.iter().enumerate() {
                positive(|| format!("fractions[{i}].{key}[{k}]"), s)?;
                // a grain from a micrometre to a hundred kilometres (m), as every length
                let (lo, hi) = crate::limits::LENGTH_RANGE;
                in_range(|| format!("fractions[{i}].{key}[{k}]"), s, lo, hi)?;
            }
        }
        let (nv, nh) = (self.vertical_sizes.len(), self.horizontal_sizes.len());
        if self.rates.len() != nv {
            return Err(BstError::RateRows {
                element: name("rates"),
                expected: nv,
                found: self.rates.len(),
            });
        }
        let mut any_positive = false;
        for (r, row) in self.rates.iter().enumerate() {
            if row.len() != nh {
                return Err(BstError::RateColumns {
                    element: format!("fractions[{i}].rates[{r}]"),
                    expected: nh,
                    found: row.len(),
                });
            }
            for (c, &rate) in row.iter().enumerate() {
                let cell = || format!("fractions[{i}].rates[{r}][{c}]");
                non_negative(cell, rate)?;
                in_range(cell, rate, 0.0, MAX_RATE)?;
                if rate == 0.0 {
                    continue;
                }
                any_positive = true;
                let (w, h) = (self.horizontal_sizes[c], self.vertical_sizes[r]);
                // sizes are equal for a disk up to round-off in the file's decimal digits
                if self.circle && (w - h).abs() > 1e-9 * w.max(h) {
                    return Err(BstError::NonRoundCircle {
                        element: cell(),
                        width: w,
                        height: h,
                    });
                }
                if w.max(h) > MAX_ASPECT_RATIO * w.min(h) {
                    return Err(BstError::Elongated {
                        element: cell(),
                        width: w,
                        height: h,
                        max: MAX_ASPECT_RATIO,
                    });
                }
            }
        }
        if !any_positive {
            return Err(BstError::ZeroRates {
                element: name("rates"),
            });
        }
        validate_shape_keys(
            &format!("fractions[{i}]."),
            self.irregularity,
            self.min_corner_angle_deg,
            self.corner_cut,
            self.sa_depth_ratio,
        )
    }
}

impl GeometryStats {
    /// Checks every value; the error names the first offending element.
    pub fn validate(&self) -> Result<(), BstError> {
        if self.version != BST_VERSION {
            return Err(BstError::Version {
                found: self.version,
                expected: BST_VERSION,
            });
        }
        validate_shape_keys(
            "",
            Some(self.irregularity),
            Some(self.min_corner_angle_deg),
            Some(self.corner_cut),
            Some(self.sa_depth_ratio),
        )?;
        if self.fractions.is_empty() {
            return Err(BstError::NoFractions);
        }
        for (i, f) in self.fractions.iter().enumerate() {
            f.validate(i)?;
        }
        Ok(())
    }
}
