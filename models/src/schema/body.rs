//! `[[bodies]]`: the rigid bodies of the main system.

use serde::{Deserialize, Serialize};

/// `[[bodies]]`: a rigid body of the main system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDef {
    /// Unique name; `"base"` is reserved for the fixed base.
    pub name: String,
    /// Mass (kg), finite and >= 0; 0 for a massless (fictive) body.
    pub mass: f64,
    /// Moment of inertia about the centre of mass, about the plane normal (kg m^2), >= 0.
    pub inertia: f64,
    /// Centre of mass in the body frame `[u, w]` (m); default `[0, 0]`.
    #[serde(default, deserialize_with = "super::pair::one")]
    pub com: [f64; 2],
    /// Contact outline in the body frame: vertices `[u, w]` (m), counter-clockwise, simple.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional_list"
    )]
    pub outline: Option<Vec<[f64; 2]>>,
    /// What kind of surface the outline is, by a tag that a registered subsystem knows (the
    /// Ballast subsystem's: `"external"`, its default, `"vertical_wall"` or
    /// `"horizontal_wall"`). Needs an `outline`; without it the subsystems take their default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<String>,
}
