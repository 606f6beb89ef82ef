//! `[[urdf]]` includes: each URDF file is read and imported ([`crate::urdf`]), and its bodies
//! and joints join the file's, located by the include and the URDF link or joint.

use super::{Compiler, Entry, finite2};
use crate::error::ModelError;
use crate::limits::coordinate_error;
use crate::source::ElemPath;
use crate::urdf::{self, ImportOptions, ImportedRobot};
use std::path::{Path, PathBuf};

impl Compiler<'_> {
    // imports every include, in include order
    pub(super) fn import_urdfs(&mut self) -> Result<Vec<ImportedRobot>, ModelError> {
        let mut out = Vec::new();
        for (k, inc) in self.file.urdf.iter().enumerate() {
            let p = ElemPath::root().key("urdf").index(k);
            let package_paths = inc
                .package_paths
                .iter()
                .map(|(name, dir)| (name.clone(), self.dir.join(dir)))
                .collect();
            let file = urdf::resolve_uri(&inc.file, &self.dir, &package_paths).map_err(|e| {
                ModelError::Urdf {
                    at: self.at(&p.clone().key("file")),
                    error: Box::new(e),
                }
            })?;
            if !file.is_file() {
                return Err(ModelError::Io {
                    at: self.at(&p.clone().key("file")),
                    file,
                    message: "no such file (paths are relative to the model file)".into(),
                });
            }
            let (robot, text) = urdf::read_with_text(&file).map_err(|e| ModelError::Urdf {
                at: self.at(&p.clone().key("file")),
                error: Box::new(e),
            })?;
            let angle = match (inc.angle, inc.angle_deg) {
                (Some(_), Some(_)) => {
                    return Err(self.invalid(
                        &p.clone().key("angle_deg"),
                        "`angle` and `angle_deg` both given: write the angle once",
                    ));
                }
                (Some(a), None) => a,
                (None, Some(d)) => d.to_radians(),
                (None, None) => 0.0,
            };
            if !finite2(inc.offset) {
                return Err(self.invalid(&p.clone().key("offset"), "`offset` must be finite (m)"));
            }
            if let Some(m) = inc.offset.iter().find_map(|&x| coordinate_error(x)) {
                return Err(self.invalid(&p.clone().key("offset"), format!("`offset` {m} m")));
            }
            if !angle.is_finite() {
                let key = match inc.angle {
                    Some(_) => "angle",
                    None => "angle_deg",
                };
                return Err(self.invalid(&p.clone().key(key), format!("`{key}` must be finite")));
            }
            let opts = ImportOptions {
                prefix: inc.prefix.clone(),
                parent: inc.parent.clone(),
                offset: inc.offset,
                angle,
                base_dir: file
                    .parent()
                    .map(Path::to_path_buf)
                    .unwrap_or_else(|| PathBuf::from(".")),
                package_paths,
            };
            let robot = urdf::import(&robot, self.file.model.plane, &opts).map_err(|e| {
                ModelError::Urdf {
                    at: self.at(&p),
                    error: Box::new(urdf::located(e, &file, &text)),
                }
            })?;
            for (b, link) in robot.bodies.iter().zip(&robot.link_of_body) {
                self.bodies.push(Entry {
                    def: b.clone(),
                    path: p.clone().label(format!("link \"{link}\"")),
                    from_file: false,
                });
            }
            for (i, (j, name)) in robot.joints.iter().zip(&robot.joint_of_joint).enumerate() {
                // the mount joint's parent is written in the include
                let path = if i == 0 {
                    p.clone().label(format!("mount of link \"{name}\""))
                } else {
                    p.clone().label(format!("joint \"{name}\""))
                };
                self.joints.push(Entry {
                    def: j.clone(),
                    path,
                    from_file: false,
                });
            }
            out.push(robot);
        }
        Ok(out)
    }
}
