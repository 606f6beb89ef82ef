//! `[[forces]]`: named force elements.

use super::help::one_of;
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

/// The kinds of force element and their parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceKind {
    /// `kind = "joint_spring_damper"`: `f = -stiffness (q - free_value) - damping q' + preload`
    /// on one joint coordinate.
    JointSpringDamper {
        /// The coordinate (a dof name).
        dof: String,
        /// Stiffness (N/m or N m/rad), >= 0; default 0.
        stiffness: f64,
        /// Damping (N s/m or N m s/rad), >= 0; default 0.
        damping: f64,
        /// Relaxed value of the coordinate (m or rad); default 0.
        free_value: f64,
        /// Constant force or torque added (N or N m); default 0.
        preload: f64,
    },
    /// `kind = "point_spring_damper"`: a linear spring-damper between two points; the tension
    /// `k (L - free_length) + c L' + preload` pulls the points together.
    PointSpringDamper {
        /// Body A, or `"base"`.
        body_a: String,
        /// Attachment on A in A's body frame (m); absolute for the base. Default `[0, 0]`.
        point_a: [f64; 2],
        /// Body B, or `"base"`.
        body_b: String,
        /// Attachment on B in B's body frame (m); absolute for the base. Default `[0, 0]`.
        point_b: [f64; 2],
        /// Stiffness (N/m), >= 0; default 0.
        stiffness: f64,
        /// Damping (N s/m), >= 0; default 0.
        damping: f64,
        /// Free length (m), >= 0; default: the distance of the points at t = 0.
        free_length: Option<f64>,
        /// Constant tension added (N); default 0.
        preload: f64,
    },
    /// `kind = "body_force"`: a force and a moment on a body, optionally scaled by a drive.
    BodyForce {
        /// The body.
        body: String,
        /// Force `[u, w]` (N), in `frame`; default `[0, 0]`.
        force: [f64; 2],
        /// Moment (N m); default 0.
        moment: f64,
        /// Point of application in the body frame (m); default: the centre of mass.
        point: Option<[f64; 2]>,
        /// Frame of `force`: `"world"` (default) or `"body"` (turns with the body).
        frame: ForceFrame,
        /// Optional drive name: force and moment are multiplied by its value (dimensionless).
        drive: Option<String>,
    },
    /// `kind = "body_damping"`: `F = -linear v`, `M = -angular omega` on the body's absolute
    /// motion.
    BodyDamping {
        /// The body.
        body: String,
        /// Translational damping (N s/m), >= 0; default 0.
        linear: f64,
        /// Rotational damping (N m s/rad), >= 0; default 0.
        angular: f64,
    },
    /// `kind = "plugin"`: an element from a dynamic library.
    Plugin {
        /// Library: a path (relative to the model file) or a bare name such as
        /// `"hysteretic_spring"`, searched in the plugin directories.
        library: String,
        /// Name of the element inside the library.
        element: String,
        /// Attachments in the element's port order.
        attach: Vec<Attach>,
        /// Named parameters (units as the element documents).
        params: BTreeMap<String, f64>,
    },
}

impl ForceKind {
    /// The kind as written in files.
    pub fn kind(&self) -> &'static str {
        match self {
            ForceKind::JointSpringDamper { .. } => "joint_spring_damper",
            ForceKind::PointSpringDamper { .. } => "point_spring_damper",
            ForceKind::BodyForce { .. } => "body_force",
            ForceKind::BodyDamping { .. } => "body_damping",
            ForceKind::Plugin { .. } => "plugin",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ForceTag {
    JointSpringDamper,
    PointSpringDamper,
    BodyForce,
    BodyDamping,
    Plugin,
}

/// The keys each force kind takes, besides `name` and `kind`.
pub(crate) const FORCE_KEYS: [(&str, &[&str]); 5] = [
    (
        "joint_spring_damper",
        &["dof", "stiffness", "damping", "free_value", "preload"],
    ),
    (
        "point_spring_damper",
        &[
            "body_a",
            "point_a",
            "body_b",
            "point_b",
            "stiffness",
            "damping",
            "free_length",
            "preload",
        ],
    ),
    (
        "body_force",
        &["body", "force", "moment", "point", "frame", "drive"],
    ),
    ("body_damping", &["body", "linear", "angular"]),
    ("plugin", &["library", "element", "attach", "params"]),
];

#[derive(Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlatForce {
    name: String,
    kind: ForceTag,
    #[serde(skip_serializing_if = "Option::is_none")]
    dof: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body_a: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    point_a: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    body_b: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    point_b: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stiffness: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    free_value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    free_length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    preload: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    force: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    moment: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    point: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frame: Option<ForceFrame>,
    #[serde(skip_serializing_if = "Option::is_none")]
    drive: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    linear: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    angular: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    library: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    element: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    attach: Option<Vec<Attach>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    params: Option<BTreeMap<String, f64>>,
}

impl FlatForce {
    fn empty(name: String, kind: ForceTag) -> Self {
        FlatForce {
            name,
            kind,
            dof: None,
            body: None,
            body_a: None,
            point_a: None,
            body_b: None,
            point_b: None,
            stiffness: None,
            damping: None,
            free_value: None,
            free_length: None,
            preload: None,
            force: None,
            moment: None,
            point: None,
            frame: None,
            drive: None,
            linear: None,
            angular: None,
            library: None,
            element: None,
            attach: None,
            params: None,
        }
    }
}

impl TryFrom<FlatForce> for ForceDef {
    type Error = String;
    fn try_from(f: FlatForce) -> Result<Self, String> {
        let kind = match f.kind {
            ForceTag::JointSpringDamper => "joint_spring_damper",
            ForceTag::PointSpringDamper => "point_spring_damper",
            ForceTag::BodyForce => "body_force",
            ForceTag::BodyDamping => "body_damping",
            ForceTag::Plugin => "plugin",
        };
        let present: Vec<&str> = [
            ("dof", f.dof.is_some()),
            ("body", f.body.is_some()),
            ("body_a", f.body_a.is_some()),
            ("point_a", f.point_a.is_some()),
            ("body_b", f.body_b.is_some()),
            ("point_b", f.point_b.is_some()),
            ("stiffness", f.stiffness.is_some()),
            ("damping", f.damping.is_some()),
            ("free_value", f.free_value.is_some()),
            ("free_length", f.free_length.is_some()),
            ("preload", f.preload.is_some()),
            ("force", f.force.is_some()),
            ("moment", f.moment.is_some()),
            ("point", f.point.is_some()),
            ("frame", f.frame.is_some()),
            ("drive", f.drive.is_some()),
            ("linear", f.linear.is_some()),
            ("angular", f.angular.is_some()),
            ("library", f.library.is_some()),
            ("element", f.element.is_some()),
            ("attach", f.attach.is_some()),
            ("params", f.params.is_some()),
        ]
        .into_iter()
        .filter(|(_, on)| *on)
        .map(|(k, _)| k)
        .collect();
        let allowed = FORCE_KEYS
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(&[][..], |(_, a)| *a);
        if let Some(bad) = present.iter().find(|k| !allowed.contains(k)) {
            return Err(format!(
                "`{bad}` does not belong to a `{kind}` force; it takes {}",
                one_of(allowed)
            ));
        }
        let need = |v: Option<String>, key: &str, what: &str| {
            v.ok_or_else(|| format!("a `{kind}` force needs `{key}` ({what})"))
        };
        let kind = match f.kind {
            ForceTag::JointSpringDamper => ForceKind::JointSpringDamper {
                dof: need(f.dof, "dof", "the name of a joint coordinate")?,
                stiffness: f.stiffness.unwrap_or(0.0),
                damping: f.damping.unwrap_or(0.0),
                free_value: f.free_value.unwrap_or(0.0),
                preload: f.preload.unwrap_or(0.0),
            },
            ForceTag::PointSpringDamper => ForceKind::PointSpringDamper {
                body_a: need(f.body_a, "body_a", "a body name or \"base\"")?,
                point_a: f.point_a.unwrap_or([0.0, 0.0]),
                body_b: need(f.body_b, "body_b", "a body name or \"base\"")?,
                point_b: f.point_b.unwrap_or([0.0, 0.0]),
                stiffness: f.stiffness.unwrap_or(0.0),
                damping: f.damping.unwrap_or(0.0),
                free_length: f.free_length,
                preload: f.preload.unwrap_or(0.0),
            },
            ForceTag::BodyForce => ForceKind::BodyForce {
                body: need(f.body, "body", "a body name")?,
                force: f.force.unwrap_or([0.0, 0.0]),
                moment: f.moment.unwrap_or(0.0),
                point: f.point,
                frame: f.frame.unwrap_or_default(),
                drive: f.drive,
            },
            ForceTag::BodyDamping => ForceKind::BodyDamping {
                body: need(f.body, "body", "a body name")?,
                linear: f.linear.unwrap_or(0.0),
                angular: f.angular.unwrap_or(0.0),
            },
            ForceTag::Plugin => ForceKind::Plugin {
                library: need(f.library, "library", "a path or a bare library name")?,
                element: need(f.element, "element", "the element's name in the library")?,
                attach: f.attach.ok_or_else(|| {
                    "a `plugin` force needs `attach = [{ dof = \"...\" }, ...]` in the element's \
                     port order"
                        .to_string()
                })?,
                params: f.params.unwrap_or_default(),
            },
        };
        Ok(ForceDef { name: f.name, kind })
    }
}

impl From<&ForceDef> for FlatForce {
    fn from(d: &ForceDef) -> Self {
        let tag = match d.kind {
            ForceKind::JointSpringDamper { .. } => ForceTag::JointSpringDamper,
            ForceKind::PointSpringDamper { .. } => ForceTag::PointSpringDamper,
            ForceKind::BodyForce { .. } => ForceTag::BodyForce,
            ForceKind::BodyDamping { .. } => ForceTag::BodyDamping,
            ForceKind::Plugin { .. } => ForceTag::Plugin,
        };
        let mut f = FlatForce::empty(d.name.clone(), tag);
        match &d.kind {
            ForceKind::JointSpringDamper {
                dof,
                stiffness,
                damping,
                free_value,
                preload,
            } => {
                f.dof = Some(dof.clone());
                f.stiffness = Some(*stiffness);
                f.damping = Some(*damping);
                f.free_value = Some(*free_value);
                f.preload = Some(*preload);
            }
            ForceKind::PointSpringDamper {
                body_a,
                point_a,
                body_b,
                point_b,
                stiffness,
                damping,
                free_length,
                preload,
            } => {
                f.body_a = Some(body_a.clone());
                f.point_a = Some(*point_a);
                f.body_b = Some(body_b.clone());
                f.point_b = Some(*point_b);
                f.stiffness = Some(*stiffness);
                f.damping = Some(*damping);
                f.free_length = *free_length;
                f.preload = Some(*preload);
            }
            ForceKind::BodyForce {
                body,
                force,
                moment,
                point,
                frame,
                drive,
            } => {
                f.body = Some(body.clone());
                f.force = Some(*force);
                f.moment = Some(*moment);
                f.point = *point;
                f.frame = Some(*frame);
                f.drive = drive.clone();
            }
            ForceKind::BodyDamping {
                body,
                linear,
                angular,
            } => {
                f.body = Some(body.clone());
                f.linear = Some(*linear);
                f.angular = Some(*angular);
            }
            ForceKind::Plugin {
                library,
                element,
                attach,
                params,
            } => {
                f.library = Some(library.clone());
                f.element = Some(element.clone());
                f.attach = Some(attach.clone());
                f.params = Some(params.clone());
            }
        }
        f
    }
}

impl Serialize for ForceDef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        FlatForce::from(self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for ForceDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = FlatForce::deserialize(d)?;
        ForceDef::try_from(f).map_err(serde::de::Error::custom)
    }
}
