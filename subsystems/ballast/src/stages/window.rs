//! A named rectangle of the medium in which a stage measures the local porosity: the
//! manual's `Xb, Xe, Yb, Ye`, in box coordinates (`u` from the box's centre line, `w` above
//! the box bottom), moving with the box.

use serde::{Deserialize, Serialize};

/// A porosity window (m, box coordinates).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// Name, used in the series' column `porosity_<name>`.
    pub name: String,
    /// Left edge (m).
    pub xb: f64,
    /// Right edge (m).
    pub xe: f64,
    /// Bottom edge (m above the box bottom).
    pub yb: f64,
    /// Top edge (m above the box bottom).
    pub ye: f64,
}

impl Window {
    /// Checks the edges: finite, `xe > xb`, `ye > yb`, and a name fit for a column.
    pub fn validate(&self) -> Result<(), String> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(format!(
                "the name \"{}\" must be letters, digits, '_' or '-'",
                self.name
            ));
        }
        let all = [self.xb, self.xe, self.yb, self.ye];
        if !all.iter().all(|x| x.is_finite()) {
            return Err("the edges must be finite".into());
        }
        if !(self.xe > self.xb && self.ye > self.yb) {
            return Err(format!(
                "needs xe > xb and ye > yb, got x from {} to {} m and y from {} to {} m",
                self.xb, self.xe, self.yb, self.ye
            ));
        }
        Ok(())
    }
}
