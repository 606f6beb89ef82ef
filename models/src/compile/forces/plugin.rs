//! Plugin elements: the attachments are resolved, the library makes the element
//! ([`crate::plugin`]), and its ports are checked against the attachments.

use super::{Compiled, ForceCx};
use crate::error::ModelError;
use crate::plugin;
use crate::schema::{Attach, PluginDef};
use mbs_core::{BodyId, DofId, Port, PortKind};

impl ForceCx<'_, '_> {
    // an element made by a dynamic library
    pub(super) fn plugin(&self, d: &PluginDef) -> Result<Compiled, ModelError> {
        // attachments first: they are checked without the library
        let ports = self.attachments(&d.attach)?;
        let mut values = Vec::with_capacity(d.params.len());
        for (name, v) in &d.params {
            if !v.is_finite() {
                return Err(self.c.invalid(
                    &self.key("params").key(name),
                    format!("parameter `{name}` must be finite, got {v}"),
                ));
            }
            values.push((name.clone(), *v));
        }
        let elem = plugin::create_force(
            self.c.plugins,
            &plugin::PluginRequest {
                library: &d.library,
                element: &d.element,
                params: &values,
                search_dirs: &self.c.options.plugin_dirs,
                model_dir: &self.c.dir,
            },
        )
        .map_err(|e| ModelError::Plugin {
            at: self.c.at(&self.key(match e.fault {
                plugin::Fault::Library => "library",
                plugin::Fault::Element => "element",
                plugin::Fault::Params => "params",
            })),
            library: d.library.clone(),
            message: e.message,
        })?;
        self.check_ports(&d.element, &ports, &elem.port_kinds())?;
        Ok((ports, elem))
    }

    // the ports of `attach = [{ dof = .. }, { body = .. }]`, in order
    fn attachments(&self, attach: &[Attach]) -> Result<Vec<Port>, ModelError> {
        let st = self.st;
        let mut ports = Vec::with_capacity(attach.len());
        for (k, a) in attach.iter().enumerate() {
            let ap = self.key("attach").index(k);
            ports.push(match a {
                Attach::Dof(name) => {
                    Port::Dof(DofId(*st.dof_index.get(name).ok_or_else(|| {
                        self.c.unknown(
                            &ap.clone().key("dof"),
                            "dof",
                            name,
                            st.parts.dofs.iter().map(|d| d.name.clone()),
                        )
                    })?))
                }
                Attach::Body(name) if name == "base" => Port::Ground,
                Attach::Body(name) => {
                    Port::Body(BodyId(*st.body_index.get(name).ok_or_else(|| {
                        self.c.unknown(
                            &ap.clone().key("body"),
                            "body",
                            name,
                            st.parts.bodies.iter().map(|b| b.name.clone()),
                        )
                    })?))
                }
            });
        }
        Ok(ports)
    }

    // the element's ports against the attachments: as many, of the same kinds
    fn check_ports(
        &self,
        element: &str,
        ports: &[Port],
        kinds: &[PortKind],
    ) -> Result<(), ModelError> {
        let describe = |k: &PortKind| match k {
            PortKind::Body => "a body",
            PortKind::Dof => "a dof",
        };
        if kinds.len() != ports.len() {
            return Err(self.c.invalid(
                &self.key("attach"),
                format!(
                    "element \"{element}\" takes {} attachment(s) ({}), got {}",
                    kinds.len(),
                    kinds.iter().map(describe).collect::<Vec<_>>().join(", "),
                    ports.len()
                ),
            ));
        }
        for (k, (port, kind)) in ports.iter().zip(kinds).enumerate() {
            let ok = matches!(
                (port, kind),
                (Port::Dof(_), PortKind::Dof) | (Port::Body(_) | Port::Ground, PortKind::Body)
            );
            if !ok {
                return Err(self.c.invalid(
                    &self.key("attach").index(k),
                    format!(
                        "attachment {k} of element \"{element}\" must be {}",
                        describe(kind)
                    ),
                ));
            }
        }
        Ok(())
    }
}
