//! URDF joints become chains: the origin's in-plane translation and its turn about the plane
//! normal, then the joint's motion (a rotational or a translational dof, or none for a fixed
//! joint). The mount joint fixes the root link to the include's parent.

use super::tree::LinkTree;
use super::{
    AXIS_TOLERANCE, ImportOptions, UrdfElement, UrdfImportError, plane_axes, rotation, v3,
};
use crate::schema::{Axis, ChainElement};
use mbs_core::Plane;
use nalgebra::{Rotation3, Vector3};
use std::collections::VecDeque;

/// The chains of the URDF's joints and the turn of every link frame.
pub(super) struct Chains {
    /// The world rotation of every link frame at q = 0, in URDF order (the root's is the
    /// identity).
    pub(super) link_rot: Vec<Rotation3<f64>>,
    /// The chain of every joint, in URDF order.
    pub(super) chains: Vec<Vec<ChainElement>>,
}

/// The chains of the URDF's joints and the rotations of the link frames, found breadth first
/// from the root.
pub(super) fn chains(
    robot: &urdf_rs::Robot,
    tree: &LinkTree<'_>,
    plane: Plane,
    prefix: &str,
) -> Result<Chains, UrdfImportError> {
    let mut link_rot: Vec<Option<Rotation3<f64>>> = vec![None; robot.links.len()];
    link_rot[tree.root] = Some(Rotation3::identity());
    let mut queue = VecDeque::from([tree.root]);
    let mut joint_chains: Vec<Option<Vec<ChainElement>>> = vec![None; robot.joints.len()];
    while let Some(l) = queue.pop_front() {
        let parent_rot = link_rot[l].unwrap_or_else(Rotation3::identity);
        for &ji in &tree.children[l] {
            let j = &robot.joints[ji];
            let (chain, child_rot) = chain(j, &parent_rot, plane, prefix)?;
            joint_chains[ji] = Some(chain);
            if let Some(&c) = tree.link_index.get(j.child.link.as_str()) {
                link_rot[c] = Some(child_rot);
                queue.push_back(c);
            }
        }
    }
    if let Some(unreached) = (0..robot.links.len()).find(|&l| link_rot[l].is_none()) {
        return Err(UrdfImportError::NotATree {
            message: format!(
                "link \"{}\" is not connected to the root link \"{}\" (the joints form a loop)",
                robot.links[unreached].name, robot.links[tree.root].name
            ),
            element: Some(UrdfElement::link(&robot.links[unreached].name)),
        });
    }
    let link_rot = link_rot
        .into_iter()
        .map(|r| r.unwrap_or_else(Rotation3::identity))
        .collect();
    let chains = joint_chains
        .into_iter()
        .map(Option::unwrap_or_default)
        .collect();
    Ok(Chains { link_rot, chains })
}

// the chain of one joint whose parent link's frame is turned by `parent_rot` in the world,
// and the world rotation of its child link's frame
fn chain(
    j: &urdf_rs::Joint,
    parent_rot: &Rotation3<f64>,
    plane: Plane,
    prefix: &str,
) -> Result<(Vec<ChainElement>, Rotation3<f64>), UrdfImportError> {
    let [u, w, n] = plane_axes(plane);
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
    let xyz = v3(&j.origin.xyz);
    if let Some(m) = xyz.iter().find_map(|&x| crate::limits::coordinate_error(x)) {
        return Err(UrdfImportError::BadJoint {
            joint: j.name.clone(),
            message: format!("a coordinate of its origin {m} m"),
        });
    }
    let mut chain = Vec::new();
    for (axis, value) in [(Axis::U, xyz.dot(&u)), (Axis::W, xyz.dot(&w))] {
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
    motion(j, &child_rot, plane, prefix, &mut chain)?;
    if chain.is_empty() {
        chain.push(ChainElement::Tc {
            axis: Axis::U,
            value: 0.0,
        });
    }
    Ok((chain, child_rot))
}

// the joint's motion, appended to its chain; the axis is in the child link's frame, which
// `child_rot` turns into the world
fn motion(
    j: &urdf_rs::Joint,
    child_rot: &Rotation3<f64>,
    plane: Plane,
    prefix: &str,
    chain: &mut Vec<ChainElement>,
) -> Result<(), UrdfImportError> {
    let [u, w, n] = plane_axes(plane);
    let dof = Some(format!("{prefix}{}", j.name));
    let axis_local = v3(&j.axis.xyz);
    let axis_world: Vector3<f64> = child_rot * axis_local;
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
    let slide = |axis, dof| ChainElement::Tv {
        axis,
        dof,
        initial: 0.0,
        rate: 0.0,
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
            let alpha = axis_local.dot(&w).atan2(axis_local.dot(&u));
            if alpha.abs() < 1e-12 {
                chain.push(slide(Axis::U, dof));
            } else if (alpha - std::f64::consts::FRAC_PI_2).abs() < 1e-12 {
                chain.push(slide(Axis::W, dof));
            } else {
                // slide along the turned u axis, then turn back
                chain.push(ChainElement::Rc { angle: alpha });
                chain.push(slide(Axis::U, dof));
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
    Ok(())
}

/// The chain that fixes the root link to the include's parent: its `offset` and `angle`.
pub(super) fn mount(options: &ImportOptions) -> Vec<ChainElement> {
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
    mount
}
