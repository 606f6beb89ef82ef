//! `[[forces]]`: named force elements. Each kind of element has its own table, a struct
//! below; `kind` picks it. A new kind is its struct and one line in [`ForceKind`]'s table
//! (then its compile step in `compile/forces/`).

use super::kinds::kind_enum;
use mbs_core::force::ForceFrame;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;

/// `[[forces]]`: a named force element.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceDef {
    /// Unique name (`"gravity"` is reserved).
    pub name: String,
    /// The element and its attachments.
    pub kind: ForceKind,
}

kind_enum! {
    /// The kinds of force element, each with the table of its parameters.
    pub enum ForceKind {
        /// `kind = "joint_spring_damper"`: a spring-damper on one joint coordinate.
        "joint_spring_damper" => JointSpringDamper(JointSpringDamperDef),
        /// `kind = "point_spring_damper"`: a spring-damper between two points.
        "point_spring_damper" => PointSpringDamper(PointSpringDamperDef),
        /// `kind = "body_force"`: a force and a moment on a body.
        "body_force" => BodyForce(BodyForceDef),
        /// `kind = "body_damping"`: viscous damping of a body's absolute motion.
        "body_damping" => BodyDamping(BodyDampingDef),
        /// `kind = "plugin"`: an element from a dynamic library.
        "plugin" => Plugin(PluginDef),
    }
}

/// `kind = "joint_spring_damper"`: `f = -stiffness (q - free_value) - damping q' + preload` on
/// one joint coordinate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpringDamperDef {
    /// The coordinate (a dof name).
    pub dof: String,
    /// Stiffness (N/m or N m/rad), >= 0; default 0.
    #[serde(default)]
    pub stiffness: f64,
    /// Damping (N s/m or N m s/rad), >= 0; default 0.
    #[serde(default)]
    pub damping: f64,
    /// Relaxed value of the coordinate (m or rad); default 0.
    #[serde(default)]
    pub free_value: f64,
    /// Constant force or torque added (N or N m); default 0.
    #[serde(default)]
    pub preload: f64,
}

/// `kind = "point_spring_damper"`: a linear spring-damper between two points; the tension
/// `k (L - free_length) + c L' + preload` pulls the points together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpringDamperDef {
    /// Body A, or `"base"`.
    pub body_a: String,
    /// Attachment on A in A's body frame (m); absolute for the base. Default `[0, 0]`.
    #[serde(default, deserialize_with = "super::pair::one")]
    pub point_a: [f64; 2],
    /// Body B, or `"base"`.
    pub body_b: String,
    /// Attachment on B in B's body frame (m); absolute for the base. Default `[0, 0]`.
    #[serde(default, deserialize_with = "super::pair::one")]
    pub point_b: [f64; 2],
    /// Stiffness (N/m), >= 0; default 0.
    #[serde(default)]
    pub stiffness: f64,
    /// Damping (N s/m), >= 0; default 0.
    #[serde(default)]
    pub damping: f64,
    /// Free length (m), >= 0; default: the distance of the points at t = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_length: Option<f64>,
    /// Constant tension added (N); default 0.
    #[serde(default)]
    pub preload: f64,
}

/// `kind = "body_force"`: a force and a moment on a body, optionally scaled by a drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyForceDef {
    /// The body.
    pub body: String,
    /// Force `[u, w]` (N), in `frame`; default `[0, 0]`.
    #[serde(default, deserialize_with = "super::pair::one")]
    pub force: [f64; 2],
    /// Moment (N m); default 0.
    #[serde(default)]
    pub moment: f64,
    /// Point of application in the body frame (m); default: the centre of mass.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional"
    )]
    pub point: Option<[f64; 2]>,
    /// Frame of `force`: `"world"` (default) or `"body"` (turns with the body).
    #[serde(default)]
    pub frame: ForceFrame,
    /// Optional drive name: force and moment are multiplied by its value (dimensionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<String>,
}

/// `kind = "body_damping"`: `F = -linear v`, `M = -angular omega` on the body's absolute
/// motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDampingDef {
    /// The body.
    pub body: String,
    /// Translational damping (N s/m), >= 0; default 0.
    #[serde(default)]
    pub linear: f64,
    /// Rotational damping (N m s/rad), >= 0; default 0.
    #[serde(default)]
    pub angular: f64,
}

/// `kind = "plugin"`: an element from a dynamic library.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PluginDef {
    /// Library: a path (relative to the model file) or a bare name such as
    /// `"hysteretic_spring"`, searched in the plugin directories.
    pub library: String,
    /// Name of the element inside the library.
    pub element: String,
    /// Attachments in the element's port order.
    pub attach: Vec<Attach>,
    /// Named parameters (units as the element documents).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
}

// what a required key of a force's table means, for "needs" messages
pub(super) fn needs(key: &str) -> String {
    let what = match key {
        "dof" => "the name of a joint coordinate",
        "body_a" | "body_b" => "a body name or \"base\"",
        "body" => "a body name",
        "library" => "a path or a bare library name",
        "element" => "the element's name in the library",
        "attach" => {
            return "`attach = [{ dof = \"...\" }, ...]` in the element's port order".into();
        }
        _ => return format!("`{key}`"),
    };
    format!("`{key}` ({what})")
}

impl Serialize for ForceDef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.kind.write(&self.name, s)
    }
}

impl<'de> Deserialize<'de> for ForceDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // `kind` may come anywhere in the table: the table is read whole, then by its kind
        let mut table = toml::Table::deserialize(d)?;
        let name = table.remove("name");
        let kind = table.remove("kind");
        super::force_read::read(name, kind, toml::Value::Table(table))
            .map_err(|(_, e)| serde::de::Error::custom(e.message()))
    }
}

/// One attachment of a plugin element: `{ dof = "x" }` or `{ body = "arm" }` (`"base"` allowed).
#[derive(Clone, Debug, PartialEq)]
pub enum Attach {
    /// A joint coordinate, by its dof name.
    Dof(String),
    /// A body, by name, or `"base"`.
    Body(String),
}

#[derive(Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlatAttach {
    #[serde(skip_serializing_if = "Option::is_none")]
    dof: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body: Option<String>,
}

impl Serialize for Attach {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Attach::Dof(d) => FlatAttach {
                dof: Some(d.clone()),
                body: None,
            },
            Attach::Body(b) => FlatAttach {
                dof: None,
                body: Some(b.clone()),
            },
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Attach {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match FlatAttach::deserialize(d)? {
            FlatAttach {
                dof: Some(x),
                body: None,
            } => Ok(Attach::Dof(x)),
            FlatAttach {
                dof: None,
                body: Some(b),
            } => Ok(Attach::Body(b)),
            _ => Err(serde::de::Error::custom(
                "an attachment is `{ dof = \"name\" }` or `{ body = \"name\" }` (exactly one key)",
            )),
        }
    }
}
