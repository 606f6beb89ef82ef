//! Bodies: mass, inertia and centre of mass checked, contact outlines made polygons.

use super::{Compiler, Entry, finite2, vec2};
use crate::error::ModelError;
use crate::limits::{MAX_INERTIA, MAX_MASS, coordinate_error, shown};
use crate::schema::BodyDef;
use mbs_core::{Body, ContactSurface, Polygon, SurfaceTag};
use std::collections::HashMap;

impl Compiler<'_> {
    // the bodies of the file and the URDF includes, with the index of each name
    pub(super) fn bodies(&self) -> Result<(Vec<Body>, HashMap<String, usize>), ModelError> {
        self.check_unique(
            "body",
            self.bodies
                .iter()
                .map(|e| (e.def.name.as_str(), self.name_path(&e.path, e.from_file))),
        )?;
        let mut body_index = HashMap::new();
        let mut bodies = Vec::with_capacity(self.bodies.len());
        for (i, e) in self.bodies.iter().enumerate() {
            bodies.push(self.body(e)?);
            body_index.insert(e.def.name.clone(), i);
        }
        Ok((bodies, body_index))
    }

    fn body(&self, e: &Entry<BodyDef>) -> Result<Body, ModelError> {
        let b = &e.def;
        if b.name == "base" {
            return Err(self.invalid(
                &self.name_path(&e.path, e.from_file),
                "\"base\" is the fixed base; a body cannot be called so",
            ));
        }
        for (key, value, unit, max) in [
            ("mass", b.mass, "kg", MAX_MASS),
            ("inertia", b.inertia, "kg m^2", MAX_INERTIA),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(self.invalid(
                    &e.path.clone().key(key),
                    format!("{key} must be finite and non-negative, got {value} {unit}"),
                ));
            }
            if value > max {
                return Err(self.invalid(
                    &e.path.clone().key(key),
                    format!(
                        "{key} must be at most {max:e} {unit}, got {} {unit}",
                        shown(value)
                    ),
                ));
            }
        }
        if !finite2(b.com) {
            return Err(self.invalid(&e.path.clone().key("com"), "com must be finite (m)"));
        }
        if let Some(m) = b.com.iter().find_map(|&x| coordinate_error(x)) {
            return Err(self.invalid(&e.path.clone().key("com"), format!("com {m} m")));
        }
        Ok(Body {
            name: b.name.clone(),
            mass: b.mass,
            inertia: b.inertia,
            com: vec2(b.com),
            surface: self.surface(e)?,
        })
    }

    // the contact outline, a counter-clockwise simple polygon, and its role
    fn surface(&self, e: &Entry<BodyDef>) -> Result<Option<ContactSurface>, ModelError> {
        let b = &e.def;
        let Some(outline) = &b.outline else {
            if b.contact.is_some() {
                return Err(self.invalid(
                    &e.path.clone().key("contact"),
                    "`contact` needs an `outline` to act on",
                ));
            }
            return Ok(None);
        };
        for (k, v) in outline.iter().enumerate() {
            if let Some(m) = v.iter().find_map(|&x| coordinate_error(x)) {
                return Err(self.invalid(
                    &e.path.clone().key("outline").index(k),
                    format!("a vertex's coordinate {m} m"),
                ));
            }
        }
        let poly = Polygon::new(outline.iter().map(|p| vec2(*p)).collect()).map_err(|source| {
            ModelError::Outline {
                at: self.at(&e.path.clone().key("outline")),
                error: source,
            }
        })?;
        let tag = match &b.contact {
            None => String::new(),
            Some(tag) => {
                let known = self.options.sections.surface_tags();
                if !known.contains(&tag.as_str()) {
                    return Err(self.invalid(
                        &e.path.clone().key("contact"),
                        if known.is_empty() {
                            format!("unknown surface \"{tag}\": no subsystem that knows surface tags is registered")
                        } else {
                            format!(
                                "unknown surface \"{tag}\"; the registered subsystems know {}",
                                known.join(", ")
                            )
                        },
                    ));
                }
                tag.clone()
            }
        };
        Ok(Some(ContactSurface {
            outline: poly,
            tag: SurfaceTag::new(tag),
        }))
    }
}
