//! URDF import: links become bodies, joints become chains of elementary transformations, and
//! collision geometry is projected onto the model plane. The result is our schema
//! ([`BodyDef`], [`JointDef`]), never the core model directly; see the crate docs
//! ("URDF import") for the rules and for the fields that are ignored.
//!
//! Sketch, with `u`, `w` the plane's axes and `n = u x w` its normal (so that a positive planar
//! angle turns `u` towards `w`):
//! 1. every link frame must be the root's frame turned about `n` only: a joint origin's `rpy`
//!    must be a rotation about `n`, and moving joints must turn about `n` or slide in the plane;
//! 2. a joint becomes `tc u`, `tc w` (its origin's `xyz` projected; the normal component is
//!    dropped), `rc` (its origin's angle about `n`) and then its motion;
//! 3. a link's mass is kept, its inertia is `n^T (R I R^T) n` with `R` the inertial frame's
//!    rotation in the world at q = 0, and its centre of mass is `inertial.origin.xyz` projected;
//! 4. its outline is the convex hull (Andrew's monotone chain) of its projected collision
//!    geometry, counter-clockwise.
//!
//! One step per file: the link tree (`tree.rs`), joint chains (`joints.rs`), link bodies
//! (`links.rs`) and their outlines (`outline.rs`), and mesh files ([`mesh`]).

mod error;
mod joints;
mod links;
pub mod mesh;
mod outline;
mod scan;
mod tree;

pub use error::{UrdfElement, UrdfImportError};

use crate::schema::{BodyDef, JointDef};
use mbs_core::Plane;
use nalgebra::{Rotation3, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Number of points on a sampled circle (cylinder rims, spheres, capsule ends).
pub const CIRCLE_SAMPLES: usize = 32;

/// Tolerance on the sine of the angle between a joint axis and the plane normal (or plane).
pub const AXIS_TOLERANCE: f64 = 1e-6;

/// How an imported robot is attached and named.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// Prefix added to every body, joint and dof name.
    pub prefix: String,
    /// The body the root link is fixed to, or `"base"`.
    pub parent: String,
    /// Position `[u, w]` of the root link's frame in the parent's frame (m).
    pub offset: [f64; 2],
    /// Rotation of the root link's frame relative to the parent's (rad).
    pub angle: f64,
    /// Directory of the URDF file: relative mesh paths and unknown packages resolve from it.
    pub base_dir: PathBuf,
    /// Package directories for `package://NAME/...` (already absolute or relative to the cwd).
    pub package_paths: BTreeMap<String, PathBuf>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            prefix: String::new(),
            parent: "base".into(),
            offset: [0.0, 0.0],
            angle: 0.0,
            base_dir: PathBuf::from("."),
            package_paths: BTreeMap::new(),
        }
    }
}

/// The bodies and joints of an imported robot, in our schema.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedRobot {
    /// One body per link, in the URDF's link order.
    pub bodies: Vec<BodyDef>,
    /// The root's mount joint first, then one joint per URDF joint, in the URDF's order.
    pub joints: Vec<JointDef>,
    /// The URDF link (or joint) each body (or joint) came from, for messages.
    pub link_of_body: Vec<String>,
    /// The URDF joint each joint came from (the mount joint names the root link).
    pub joint_of_joint: Vec<String>,
}

/// Reads a URDF file without any ROS helper (`package://` is resolved by [`resolve_uri`]).
pub fn read(path: &Path) -> Result<urdf_rs::Robot, UrdfImportError> {
    read_with_text(path).map(|(robot, _)| robot)
}

/// Reads a URDF file, and returns its text too (to locate the errors of importing it with
/// [`located`]). A fault of the XML is told with its line.
pub fn read_with_text(path: &Path) -> Result<(urdf_rs::Robot, String), UrdfImportError> {
    let text = std::fs::read_to_string(path).map_err(|e| UrdfImportError::Read {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let parse = |line, message| UrdfImportError::Parse {
        file: path.to_path_buf(),
        line: Some(line),
        message,
    };
    if let Some(line) = scan::too_deep(&text, scan::MAX_URDF_DEPTH) {
        return Err(parse(
            line,
            format!(
                "elements nest deeper than {} levels (a robot needs a handful)",
                scan::MAX_URDF_DEPTH
            ),
        ));
    }
    if let Some((line, message)) = scan::structure_fault(&text) {
        return Err(parse(line, message));
    }
    match urdf_rs::read_from_string(&text) {
        Ok(robot) => Ok((robot, text)),
        Err(e) => {
            let message = e.to_string();
            // the parser says what, not where: a number that is not one is found in the text
            let number = ["float", "element count", "integer", "number"]
                .iter()
                .any(|w| message.contains(w));
            Err(match scan::bad_number(&text).filter(|_| number) {
                Some((line, m)) => parse(line, format!("{m} ({message})")),
                None => UrdfImportError::Parse {
                    file: path.to_path_buf(),
                    line: None,
                    message,
                },
            })
        }
    }
}

/// `error` of importing the URDF file `file` whose text is `text`, with the line of the link
/// or joint it is about when it is about one.
pub fn located(error: UrdfImportError, file: &Path, text: &str) -> UrdfImportError {
    let line = error
        .element()
        .and_then(|el| scan::element_line(text, el.kind, &el.name, el.nth));
    match line {
        Some(line) => UrdfImportError::At {
            file: file.to_path_buf(),
            line,
            error: Box::new(error),
        },
        None => error,
    }
}

/// Resolves a file name from a URDF or a model file: `package://NAME/rest` through
/// `package_paths`, falling back to `base_dir/rest` and `base_dir/NAME/rest`; `file://` and
/// relative paths against `base_dir`.
pub fn resolve_uri(
    uri: &str,
    base_dir: &Path,
    package_paths: &BTreeMap<String, PathBuf>,
) -> Result<PathBuf, UrdfImportError> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, rel) = rest.split_once('/').unwrap_or((rest, ""));
        if let Some(dir) = package_paths.get(package) {
            return Ok(dir.join(rel));
        }
        let tried = vec![base_dir.join(rel), base_dir.join(package).join(rel)];
        return tried.iter().find(|p| p.exists()).cloned().ok_or_else(|| {
            UrdfImportError::Package {
                uri: uri.to_string(),
                package: package.to_string(),
                tried,
            }
        });
    }
    let plain = uri.strip_prefix("file://").unwrap_or(uri);
    let p = Path::new(plain);
    Ok(if p.is_absolute() {
        p.to_path_buf()
    } else {
        base_dir.join(p)
    })
}

/// The plane's axes in 3-D: `u`, `w` and the normal `n = u x w`.
pub fn plane_axes(plane: Plane) -> [Vector3<f64>; 3] {
    let [iu, iw, _] = plane.axes();
    let mut u = Vector3::zeros();
    u[iu] = 1.0;
    let mut w = Vector3::zeros();
    w[iw] = 1.0;
    [u, w, u.cross(&w)]
}

// the rotation of a URDF origin's roll, pitch and yaw (rad)
fn rotation(rpy: &urdf_rs::Vec3) -> Rotation3<f64> {
    // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

// a URDF vector as nalgebra's
fn v3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// Imports a robot into `plane`: bodies and joints of our schema.
pub fn import(
    robot: &urdf_rs::Robot,
    plane: Plane,
    options: &ImportOptions,
) -> Result<ImportedRobot, UrdfImportError> {
    let prefix = &options.prefix;
    let tree = tree::LinkTree::new(robot)?;
    let joints::Chains { link_rot, chains } = joints::chains(robot, &tree, plane, prefix)?;
    let bodies = robot
        .links
        .iter()
        .zip(&link_rot)
        .map(|(l, rot)| links::link_body(l, rot, plane, options))
        .collect::<Result<Vec<_>, _>>()?;

    // the root is fixed to the parent; then the URDF's joints
    let root_name = &robot.links[tree.root].name;
    let mut joints = vec![JointDef {
        name: format!("{prefix}{root_name}_mount"),
        body: format!("{prefix}{root_name}"),
        parent: options.parent.clone(),
        chain: joints::mount(options),
    }];
    let mut joint_of_joint = vec![root_name.clone()];
    for (j, chain) in robot.joints.iter().zip(chains) {
        joints.push(JointDef {
            name: format!("{prefix}{}", j.name),
            body: format!("{prefix}{}", j.child.link),
            parent: format!("{prefix}{}", j.parent.link),
            chain,
        });
        joint_of_joint.push(j.name.clone());
    }
    Ok(ImportedRobot {
        bodies,
        joints,
        link_of_body: robot.links.iter().map(|l| l.name.clone()).collect(),
        joint_of_joint,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_normals_are_u_cross_w() {
        assert_eq!(plane_axes(Plane::YZ)[2], Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(plane_axes(Plane::XZ)[2], Vector3::new(0.0, -1.0, 0.0));
        assert_eq!(plane_axes(Plane::XY)[2], Vector3::new(0.0, 0.0, 1.0));
    }

    #[test]
    fn package_uri_prefers_package_paths_then_falls_back() {
        let mut pp = BTreeMap::new();
        pp.insert("arm".to_string(), PathBuf::from("/opt/arm"));
        assert_eq!(
            resolve_uri("package://arm/meshes/a.stl", Path::new("/x"), &pp).unwrap(),
            PathBuf::from("/opt/arm/meshes/a.stl")
        );
        assert!(matches!(
            resolve_uri("package://nope/a.stl", Path::new("/nonexistent"), &pp),
            Err(UrdfImportError::Package { .. })
        ));
        assert_eq!(
            resolve_uri("m/a.stl", Path::new("/x"), &pp).unwrap(),
            PathBuf::from("/x/m/a.stl")
        );
    }
}
