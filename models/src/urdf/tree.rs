//! The URDF's links and joints as a tree: every link is the child of at most one joint, and
//! exactly one link, the root, is the child of none.

use super::{UrdfElement, UrdfImportError};
use std::collections::HashMap;

/// The links of a robot as a tree.
pub(super) struct LinkTree<'r> {
    /// The index of each link, by name.
    pub(super) link_index: HashMap<&'r str, usize>,
    /// The joints whose parent is each link, in URDF order.
    pub(super) children: Vec<Vec<usize>>,
    /// The root link.
    pub(super) root: usize,
}

impl<'r> LinkTree<'r> {
    /// The tree of `robot`, or why its links and joints do not form one.
    pub(super) fn new(robot: &'r urdf_rs::Robot) -> Result<Self, UrdfImportError> {
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(UrdfImportError::NotATree {
                    message: format!("link \"{}\" is defined twice", l.name),
                    element: Some(UrdfElement {
                        nth: 1,
                        ..UrdfElement::link(&l.name)
                    }),
                });
            }
        }
        if robot.links.is_empty() {
            return Err(UrdfImportError::NotATree {
                message: "the robot has no links".into(),
                element: Some(UrdfElement {
                    kind: "robot",
                    ..UrdfElement::link(&robot.name)
                }),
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
                        element: Some(UrdfElement::joint(&j.name)),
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
                    element: Some(UrdfElement::joint(&j.name)),
                });
            }
            parent_joint[c] = Some(ji);
            children[p].push(ji);
        }
        let root = root(robot, &parent_joint)?;
        Ok(LinkTree {
            link_index,
            children,
            root,
        })
    }
}

// the one link that is no joint's child
fn root(robot: &urdf_rs::Robot, parent_joint: &[Option<usize>]) -> Result<usize, UrdfImportError> {
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    match roots.as_slice() {
        [r] => Ok(*r),
        [] => Err(UrdfImportError::NotATree {
            message: "every link is a child: the joints form a loop".into(),
            element: robot.links.first().map(|l| UrdfElement::link(&l.name)),
        }),
        many => Err(UrdfImportError::NotATree {
            message: format!(
                "several root links ({}); a URDF has exactly one",
                many.iter()
                    .map(|&l| format!("\"{}\"", robot.links[l].name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            element: many
                .get(1)
                .map(|&l| UrdfElement::link(&robot.links[l].name)),
        }),
    }
}
