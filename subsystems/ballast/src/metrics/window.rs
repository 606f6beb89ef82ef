//! Local porosity: in a world rectangle, and in named windows that move with the box.

use super::MeasureError;
use super::area::clipped_area;
use super::frame::{BoxFrame, box_frame};
use crate::ballast::Ballast;
use mbs_core::{Handle, Simulation, Vec2};
use serde::{Deserialize, Serialize};

/// A named rectangle for the local porosity (the manual's `Xb, Xe, Yb, Ye`), in box
/// coordinates: `u` (m) from the box's centre line, `w` (m) above the box's bottom, both where
/// the box is now, so the window moves with a vibrating box.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// The window's name (a report's column or key).
    pub name: String,
    /// Left edge `Xb` (m from the box's centre line).
    pub xb: f64,
    /// Right edge `Xe` (m from the box's centre line), greater than `xb`.
    pub xe: f64,
    /// Lower edge `Yb` (m above the box's bottom).
    pub yb: f64,
    /// Upper edge `Ye` (m above the box's bottom), greater than `yb`.
    pub ye: f64,
}

impl Window {
    /// Checks that the edges are finite and the rectangle has positive width and height;
    /// the message names the edges at fault.
    pub fn validate(&self) -> Result<(), String> {
        for (key, value) in [
            ("xb", self.xb),
            ("xe", self.xe),
            ("yb", self.yb),
            ("ye", self.ye),
        ] {
            if !value.is_finite() {
                return Err(format!("{key} = {value} is not a finite number of metres"));
            }
        }
        if self.xe <= self.xb {
            return Err(format!(
                "xe = {} m must be greater than xb = {} m",
                self.xe, self.xb
            ));
        }
        if self.ye <= self.yb {
            return Err(format!(
                "ye = {} m must be greater than yb = {} m",
                self.ye, self.yb
            ));
        }
        Ok(())
    }

    /// The window's lower-left and upper-right corners in the world (m) for the box placed
    /// at `frame`.
    pub fn world(&self, frame: &BoxFrame) -> (Vec2, Vec2) {
        (
            frame.to_world(Vec2::new(self.xb, self.yb)),
            frame.to_world(Vec2::new(self.xe, self.ye)),
        )
    }
}

/// Local porosity in the world rectangle `[lo, hi]` (m): `1 - particle area inside /
/// rectangle area`.
pub fn local_porosity(b: &Ballast, q: &[f64], lo: Vec2, hi: Vec2) -> f64 {
    let area = (hi.x - lo.x) * (hi.y - lo.y);
    let inside: f64 = (0..b.len())
        .map(|i| clipped_area(&b.shapes()[i], q, i, lo, hi))
        .sum();
    1.0 - inside / area
}

/// Local porosity of the particles at `q` in `window`, for the box placed at `frame`.
///
/// # Errors
/// [`MeasureError::Window`] when the window is not valid ([`Window::validate`]).
pub fn local_porosity_in(
    b: &Ballast,
    q: &[f64],
    frame: &BoxFrame,
    window: &Window,
) -> Result<f64, MeasureError> {
    window.validate().map_err(|message| MeasureError::Window {
        name: window.name.clone(),
        message,
    })?;
    let (lo, hi) = window.world(frame);
    Ok(local_porosity(b, q, lo, hi))
}

/// Local porosity of the medium `ballast` of `sim` in `window`, where the box is now
/// ([`local_porosity_in`] at [`box_frame`]).
///
/// # Errors
/// As [`local_porosity_in`].
///
/// # Panics
/// As [`Simulation::get`], for a handle of another simulation.
pub fn local_porosity_in_box(
    sim: &Simulation,
    ballast: Handle<Ballast>,
    window: &Window,
) -> Result<f64, MeasureError> {
    let frame = box_frame(sim, ballast);
    let (b, x) = sim.with_coords(ballast);
    local_porosity_in(b, x.q, &frame, window)
}
