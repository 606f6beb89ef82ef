//! The axis-aligned bounding box that every broad phase sorts and pairs.

use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

/// An axis-aligned bounding box (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// Closed-interval overlap on both axes (touching boxes overlap).
    #[inline]
    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.min.x <= o.max.x
            && o.min.x <= self.max.x
            && self.min.y <= o.max.y
            && o.min.y <= self.max.y
    }

    /// True when `inner` lies inside this box (closed).
    #[inline]
    pub fn contains(&self, inner: &Aabb) -> bool {
        self.min.x <= inner.min.x
            && self.min.y <= inner.min.y
            && inner.max.x <= self.max.x
            && inner.max.y <= self.max.y
    }

    /// True when the lower corner is not above or right of the upper one (a box, not NaN).
    #[inline]
    pub fn is_ordered(&self) -> bool {
        self.min.x <= self.max.x && self.min.y <= self.max.y
    }

    /// The box grown by `margin` (m) on every side.
    #[inline]
    pub fn inflated(&self, margin: f64) -> Aabb {
        let m = Vec2::new(margin, margin);
        Aabb {
            min: self.min - m,
            max: self.max + m,
        }
    }
}
