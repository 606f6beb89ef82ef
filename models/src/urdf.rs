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

use crate::schema::{Axis, BodyDef, ChainElement, JointDef};
use mbs_core::Plane;
use mbs_core::math::Vec2;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::path::{Path, PathBuf};

/// Number of points on a sampled circle (cylinder rims, spheres, capsule ends).
pub const CIRCLE_SAMPLES: usize = 32;

/// Tolerance on the sine of the angle between a joint axis and the plane normal (or plane).
pub const AXIS_TOLERANCE: f64 = 1e-6;

/// Why a URDF cannot be imported into the plane. Every variant names the URDF element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfImportError {
    /// The URDF (or a mesh) file cannot be read.
    #[error("cannot read {}: {message}", .file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The URDF is not valid XML or not a valid URDF.
    #[error("{}: invalid URDF: {message}", .file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A joint's axis does not fit the plane: a revolute or continuous axis must be parallel to
    /// the plane normal, a prismatic axis must lie in the plane.
    #[error(
        "joint \"{joint}\" ({joint_type}): axis ({:.6}, {:.6}, {:.6}) {requirement} (normal of plane {plane}: ({:.0}, {:.0}, {:.0}))",
        .axis[0], .axis[1], .axis[2], .normal[0], .normal[1], .normal[2]
    )]
    NonPlanarJoint {
        /// The joint's name.
        joint: String,
        /// "revolute", "continuous" or "prismatic".
        joint_type: String,
        /// The axis, in the world at q = 0.
        axis: [f64; 3],
        /// What the axis must be.
        requirement: &'static str,
        /// The plane.
        plane: Plane,
        /// The plane normal `u x w`.
        normal: [f64; 3],
    },
    /// A joint type that has no planar counterpart here.
    #[error(
        "joint \"{joint}\": type {joint_type} cannot be imported into a plane (only revolute, continuous, prismatic and fixed)"
    )]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its type.
        joint_type: String,
    },
    /// A joint origin whose rotation is not about the plane normal.
    #[error(
        "joint \"{joint}\": origin rpy ({:.6}, {:.6}, {:.6}) is not a rotation about the normal of plane {plane}; the link frames must stay in the plane",
        .rpy[0], .rpy[1], .rpy[2]
    )]
    OffPlaneOrigin {
        /// The joint's name.
        joint: String,
        /// Its origin's roll, pitch and yaw (rad).
        rpy: [f64; 3],
        /// The plane.
        plane: Plane,
    },
    /// The links and joints do not form a tree.
    #[error("the links and joints do not form a tree: {message}")]
    NotATree {
        /// What is wrong, naming links and joints.
        message: String,
    },
    /// A link's inertial data are unusable.
    #[error("link \"{link}\": {message}")]
    BadInertial {
        /// The link's name.
        link: String,
        /// What is wrong.
        message: String,
    },
    /// A link's projected collision geometry has no area.
    #[error(
        "link \"{link}\": its collision geometry projects onto plane {plane} with no area; remove the collision or give it extent in the plane"
    )]
    DegenerateOutline {
        /// The link's name.
        link: String,
        /// The plane.
        plane: Plane,
    },
    /// A mesh that cannot be used.
    #[error("link \"{link}\": mesh \"{filename}\": {message}")]
    Mesh {
        /// The link's name.
        link: String,
        /// The mesh file name as written.
        filename: String,
        /// What is wrong.
        message: String,
    },
    /// A `package://` URI whose package is unknown.
    #[error(
        "cannot resolve \"{uri}\": add `package_paths = {{ {package} = \"dir\" }}` to the [[urdf]] entry (tried {})",
        .tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    Package {
        /// The URI.
        uri: String,
        /// The package name.
        package: String,
        /// Paths tried.
        tried: Vec<PathBuf>,
    },
}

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
    let text = std::fs::read_to_string(path).map_err(|e| UrdfImportError::Read {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    urdf_rs::read_from_string(&text).map_err(|e| UrdfImportError::Parse {
        file: path.to_path_buf(),
        message: e.to_string(),
    })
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

fn rotation(rpy: &urdf_rs::Vec3) -> Rotation3<f64> {
    // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

fn v3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// Imports a robot into `plane`: bodies and joints of our schema.
pub fn import(
    robot: &urdf_rs::Robot,
    plane: Plane,
    options: &ImportOptions,
) -> Result<ImportedRobot, UrdfImportError> {
    let [u, w, n] = plane_axes(plane);
    let proj = |p: &Vector3<f64>| [p.dot(&u), p.dot(&w)];
    let prefix = &options.prefix;

    // tree: every link is a child at most once, exactly one root, all reachable
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(UrdfImportError::NotATree {
                message: format!("link \"{}\" is defined twice", l.name),
            });
        }
    }
    if robot.links.is_empty() {
        return Err(UrdfImportError::NotATree {
            message: "the robot has no links".into(),
        });
    }
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let find = |name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| UrdfImportError::NotATree {
                    message: format!("joint \"{}\" names an unknown link \"{name}\"", j.name),
                })
        };
        let p = find(&j.parent.link)?;
        let c = find(&j.child.link)?;
        if let Some(prev) = parent_joint[c] {
            return Err(UrdfImportError::NotATree {
                message: format!(
                    "link \"{}\" is the child of both joint \"{}\" and joint \"{}\"",
                    j.child.link, robot.joints[prev].name, j.name
                ),
            });
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(UrdfImportError::NotATree {
                message: "every link is a child: the joints form a loop".into(),
            });
        }
        many => {
            return Err(UrdfImportError::NotATree {
                message: format!(
                    "several root links ({}); a URDF has exactly one",
                    many.iter()
                        .map(|&l| format!("\"{}\"", robot.links[l].name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
    };

    // world rotations of the link frames at q = 0 (the root is the identity), breadth first
    let mut link_rot: Vec<Option<Rotation3<f64>>> = vec![None; robot.links.len()];
    link_rot[root] = Some(Rotation3::identity());
    let mut queue = VecDeque::from([root]);
    let mut joint_chains: Vec<Option<Vec<ChainElement>>> = vec![None; robot.joints.len()];
    while let Some(l) = queue.pop_front() {
        let parent_rot = link_rot[l].unwrap_or_else(Rotation3::identity);
        for &ji in &children[l] {
            let j = &robot.joints[ji];
            let origin_rot = rotation(&j.origin.rpy);
            // the origin must turn about n only (n is the same vector in every link frame)
            if (origin_rot * n - n).norm() > AXIS_TOLERANCE {
                return Err(UrdfImportError::OffPlaneOrigin {
                    joint: j.name.clone(),
                    rpy: *j.origin.rpy,
                    plane,
                });
            }
            let ru = origin_rot * u;
            let origin_angle = ru.dot(&w).atan2(ru.dot(&u));
            let xyz = proj(&v3(&j.origin.xyz));
            let mut chain = Vec::new();
            for (axis, value) in [(Axis::U, xyz[0]), (Axis::W, xyz[1])] {
                if value != 0.0 {
                    chain.push(ChainElement::Tc { axis, value });
                }
            }
            if origin_angle != 0.0 {
                chain.push(ChainElement::Rc {
                    angle: origin_angle,
                });
            }
            let child_rot = parent_rot * origin_rot;
            let dof = Some(format!("{prefix}{}", j.name));
            let axis_local = v3(&j.axis.xyz);
            let axis_world = child_rot * axis_local;
            let norm = axis_local.norm();
            let joint_type = format!("{:?}", j.joint_type).to_lowercase();
            let non_planar = |requirement| UrdfImportError::NonPlanarJoint {
                joint: j.name.clone(),
                joint_type: joint_type.clone(),
                axis: [axis_world.x, axis_world.y, axis_world.z],
                requirement,
                plane,
                normal: [n.x, n.y, n.z],
            };
            match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    if !(norm > 0.0) || axis_local.cross(&n).norm() > AXIS_TOLERANCE * norm {
                        return Err(non_planar("is not parallel to the plane normal"));
                    }
                    // an axis against n turns the other way: the dof still counts about +n
                    chain.push(ChainElement::Rv {
                        dof,
                        initial: 0.0,
                        rate: 0.0,
                    });
                }
                urdf_rs::JointType::Prismatic => {
                    if !(norm > 0.0) || axis_local.dot(&n).abs() > AXIS_TOLERANCE * norm {
                        return Err(non_planar("does not lie in the plane"));
                    }
                    let a = proj(&axis_local);
                    let alpha = a[1].atan2(a[0]);
                    if alpha.abs() < 1e-12 {
                        chain.push(ChainElement::Tv {
                            axis: Axis::U,
                            dof,
                            initial: 0.0,
                            rate: 0.0,
                        });
                    } else if (alpha - std::f64::consts::FRAC_PI_2).abs() < 1e-12 {
                        chain.push(ChainElement::Tv {
                            axis: Axis::W,
                            dof,
                            initial: 0.0,
                            rate: 0.0,
                        });
                    } else {
                        // slide along the turned u axis, then turn back
                        chain.push(ChainElement::Rc { angle: alpha });
                        chain.push(ChainElement::Tv {
                            axis: Axis::U,
                            dof,
                            initial: 0.0,
                            rate: 0.0,
                        });
                        chain.push(ChainElement::Rc { angle: -alpha });
                    }
                }
                urdf_rs::JointType::Fixed => {}
                _ => {
                    return Err(UrdfImportError::UnsupportedJoint {
                        joint: j.name.clone(),
                        joint_type,
                    });
                }
            }
            if chain.is_empty() {
                chain.push(ChainElement::Tc {
                    axis: Axis::U,
                    value: 0.0,
                });
            }
            joint_chains[ji] = Some(chain);
            if let Some(&c) = link_index.get(j.child.link.as_str()) {
                link_rot[c] = Some(child_rot);
                queue.push_back(c);
            }
        }
    }
    if let Some(unreached) = (0..robot.links.len()).find(|&l| link_rot[l].is_none()) {
        return Err(UrdfImportError::NotATree {
            message: format!(
                "link \"{}\" is not connected to the root link \"{}\" (the joints form a loop)",
                robot.links[unreached].name, robot.links[root].name
            ),
        });
    }

    // links become bodies
    let mut bodies = Vec::with_capacity(robot.links.len());
    for (li, l) in robot.links.iter().enumerate() {
        let rot = link_rot[li].unwrap_or_else(Rotation3::identity);
        let inertial = &l.inertial;
        let mass = inertial.mass.value;
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(UrdfImportError::BadInertial {
                link: l.name.clone(),
                message: format!("mass must be finite and non-negative, got {mass} kg"),
            });
        }
        let i = &inertial.inertia;
        let tensor = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let r = (rot * rotation(&inertial.origin.rpy)).into_inner();
        let world = r * tensor * r.transpose();
        let inertia = n.dot(&(world * n));
        if !(inertia.is_finite() && inertia >= -1e-12 * tensor.norm()) {
            return Err(UrdfImportError::BadInertial {
                link: l.name.clone(),
                message: format!(
                    "the inertia about the plane normal is {inertia} kg m^2; it must be finite and non-negative"
                ),
            });
        }
        let com = proj(&v3(&inertial.origin.xyz));
        let outline = link_outline(l, plane, options)?;
        bodies.push(BodyDef {
            name: format!("{prefix}{}", l.name),
            mass,
            inertia: inertia.max(0.0),
            com,
            outline,
            contact: None,
        });
    }

    // the root is fixed to the parent; then the URDF's joints
    let root_name = &robot.links[root].name;
    let mut mount = Vec::new();
    for (axis, value) in [(Axis::U, options.offset[0]), (Axis::W, options.offset[1])] {
        if value != 0.0 {
            mount.push(ChainElement::Tc { axis, value });
        }
    }
    if options.angle != 0.0 {
        mount.push(ChainElement::Rc {
            angle: options.angle,
        });
    }
    if mount.is_empty() {
        mount.push(ChainElement::Tc {
            axis: Axis::U,
            value: 0.0,
        });
    }
    let mut joints = vec![JointDef {
        name: format!("{prefix}{root_name}_mount"),
        body: format!("{prefix}{root_name}"),
        parent: options.parent.clone(),
        chain: mount,
    }];
    let mut joint_of_joint = vec![root_name.clone()];
    for (ji, j) in robot.joints.iter().enumerate() {
        joints.push(JointDef {
            name: format!("{prefix}{}", j.name),
            body: format!("{prefix}{}", j.child.link),
            parent: format!("{prefix}{}", j.parent.link),
            chain: joint_chains[ji].take().unwrap_or_default(),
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

// the convex hull of a link's projected collision geometry, in its body frame
fn link_outline(
    link: &urdf_rs::Link,
    plane: Plane,
    options: &ImportOptions,
) -> Result<Option<Vec<[f64; 2]>>, UrdfImportError> {
    if link.collision.is_empty() {
        return Ok(None);
    }
    let [u, w, _] = plane_axes(plane);
    let proj = |p: &Vector3<f64>| Vec2::new(p.dot(&u), p.dot(&w));
    let circle = |c: Vec2, r: f64, out: &mut Vec<Vec2>| {
        for k in 0..CIRCLE_SAMPLES {
            let a = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SAMPLES as f64;
            out.push(c + r * Vec2::new(a.cos(), a.sin()));
        }
    };
    let mut pts: Vec<Vec2> = Vec::new();
    for c in &link.collision {
        let rot = rotation(&c.origin.rpy);
        let pos = v3(&c.origin.xyz);
        let place = |p: Vector3<f64>| proj(&(rot * p + pos));
        match &c.geometry {
            urdf_rs::Geometry::Box { size } => {
                let h = v3(size) / 2.0;
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            pts.push(place(Vector3::new(sx * h.x, sy * h.y, sz * h.z)));
                        }
                    }
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                // two rims about the local z axis
                for z in [-length / 2.0, length / 2.0] {
                    for k in 0..CIRCLE_SAMPLES {
                        let a = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SAMPLES as f64;
                        pts.push(place(Vector3::new(radius * a.cos(), radius * a.sin(), z)));
                    }
                }
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                // the shadow of a capsule is the hull of the shadows of its two end spheres
                for z in [-length / 2.0, length / 2.0] {
                    circle(place(Vector3::new(0.0, 0.0, z)), *radius, &mut pts);
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                circle(place(Vector3::zeros()), *radius, &mut pts);
            }
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let path = resolve_uri(filename, &options.base_dir, &options.package_paths)?;
                let s = scale.map_or(Vector3::new(1.0, 1.0, 1.0), |s| v3(&s));
                let vertices =
                    mesh::read_vertices(&path).map_err(|message| UrdfImportError::Mesh {
                        link: link.name.clone(),
                        filename: filename.clone(),
                        message,
                    })?;
                pts.extend(vertices.iter().map(|v| place(v.component_mul(&s))));
            }
        }
    }
    if pts.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(UrdfImportError::BadInertial {
            link: link.name.clone(),
            message: "collision geometry has non-finite dimensions".into(),
        });
    }
    // round-off of the sampled circles (sin(pi) = 1.2e-16) is snapped to zero
    let size = mbs_core::geometry::bounding_diagonal(&pts);
    let snap = |x: f64| if x.abs() <= 1e-12 * size { 0.0 } else { x };
    let pts: Vec<Vec2> = pts
        .iter()
        .map(|p| Vec2::new(snap(p.x), snap(p.y)))
        .collect();
    let hull = mbs_core::geometry::convex_hull(&pts);
    if hull.len() < 3 || mbs_core::Polygon::new(hull.clone()).is_err() {
        return Err(UrdfImportError::DegenerateOutline {
            link: link.name.clone(),
            plane,
        });
    }
    Ok(Some(hull.iter().map(|p| [p.x, p.y]).collect()))
}

/// Vertices of STL (binary or ASCII) and Wavefront OBJ meshes, without extra crates.
pub mod mesh {
    use nalgebra::Vector3;
    use std::path::Path;

    /// Reads the vertices of a `.stl` or `.obj` file (m, mesh frame); other formats are an error.
    pub fn read_vertices(path: &Path) -> Result<Vec<Vector3<f64>>, String> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let v = match ext.as_str() {
            "stl" => stl(&bytes)?,
            "obj" => obj(&String::from_utf8_lossy(&bytes))?,
            _ => {
                return Err(format!(
                    "unsupported mesh format \"{ext}\" (only .stl and .obj meshes are read)"
                ));
            }
        };
        if v.is_empty() {
            return Err("the mesh has no vertices".into());
        }
        Ok(v)
    }

    fn stl(bytes: &[u8]) -> Result<Vec<Vector3<f64>>, String> {
        // binary: 80-byte header, u32 count, 50 bytes per triangle
        if bytes.len() >= 84 {
            let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
            if bytes.len() == 84 + 50 * count {
                let f = |o: usize| {
                    f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
                };
                let mut out = Vec::with_capacity(3 * count);
                for t in 0..count {
                    let base = 84 + 50 * t + 12;
                    for k in 0..3 {
                        let o = base + 12 * k;
                        out.push(Vector3::new(f(o), f(o + 4), f(o + 8)));
                    }
                }
                return Ok(out);
            }
        }
        // ascii: "vertex x y z" lines
        let text = String::from_utf8_lossy(bytes);
        if !text.trim_start().starts_with("solid") {
            return Err("neither a binary nor an ASCII STL file".into());
        }
        let mut out = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            if it.next() == Some("vertex") {
                out.push(three(it, i + 1)?);
            }
        }
        Ok(out)
    }

    fn obj(text: &str) -> Result<Vec<Vector3<f64>>, String> {
        let mut out = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            if it.next() == Some("v") {
                out.push(three(it, i + 1)?);
            }
        }
        Ok(out)
    }

    fn three<'a>(
        mut it: impl Iterator<Item = &'a str>,
        line: usize,
    ) -> Result<Vector3<f64>, String> {
        let mut c = [0.0; 3];
        for x in &mut c {
            *x = it
                .next()
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| format!("line {line}: expected three numbers"))?;
        }
        Ok(Vector3::new(c[0], c[1], c[2]))
    }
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
