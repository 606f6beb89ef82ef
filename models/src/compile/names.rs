//! Names: unique within their kind, and the element paths that name a body, a joint or its
//! parent (in the file, or in a URDF include).

use super::{Compiler, Entry};
use crate::error::ModelError;
use crate::schema::JointDef;
use crate::source::{ElemPath, Seg};
use std::collections::HashMap;

impl Compiler<'_> {
    // names are unique and not empty; a duplicate names the line of the first
    pub(super) fn check_unique<'n>(
        &self,
        what: &'static str,
        items: impl Iterator<Item = (&'n str, ElemPath)>,
    ) -> Result<(), ModelError> {
        let mut seen: HashMap<&str, ElemPath> = HashMap::new();
        for (name, path) in items {
            if name.is_empty() {
                return Err(self.invalid(&path, format!("a {what} name must not be empty")));
            }
            if let Some(first) = seen.get(name) {
                return Err(ModelError::DuplicateName {
                    at: self.at(&path),
                    what,
                    name: name.to_string(),
                    first_line: self.src.line_of(first),
                });
            }
            seen.insert(name, path);
        }
        Ok(())
    }

    // where an element's name is written
    pub(super) fn name_path(&self, path: &ElemPath, from_file: bool) -> ElemPath {
        if from_file {
            path.clone().key("name")
        } else {
            path.clone()
        }
    }

    // where a joint's parent is written
    pub(super) fn parent_path(&self, e: &Entry<JointDef>) -> ElemPath {
        if e.from_file {
            return e.path.clone().key("parent");
        }
        // the mount joint's parent is the include's `parent`
        match e.path.0.last() {
            Some(Seg::Label(l)) if l.starts_with("mount") => {
                let mut p = e.path.clone();
                p.0.pop();
                p.key("parent")
            }
            _ => e.path.clone(),
        }
    }
}
