//! `[output]`: what the time series records, resolved against the compiled model.

use super::Compiler;
use crate::error::ModelError;
use crate::loaded::OutputOptions;
use crate::source::ElemPath;
use mbs_core::{DofId, Model};
use std::collections::HashMap;

impl Compiler<'_> {
    // the recording interval, the dofs recorded and the energy columns
    pub(super) fn output(
        &self,
        model: &Model,
        dof_index: &HashMap<String, usize>,
    ) -> Result<OutputOptions, ModelError> {
        let o = &self.file.output;
        let p = ElemPath::root().key("output");
        let every = o.every.unwrap_or(1);
        if every == 0 {
            return Err(self.invalid(
                &p.clone().key("every"),
                "`every` must be at least 1 (record every n-th step)",
            ));
        }
        let dofs = match &o.dofs {
            None => (0..model.nq()).map(DofId).collect(),
            Some(names) => {
                let mut ids = Vec::with_capacity(names.len());
                for (k, name) in names.iter().enumerate() {
                    if let Some(body) = self.stages.dof_body.get(name)
                        && self.held_out(body)
                    {
                        return Err(self.invalid(
                            &p.clone().key("dofs").index(k),
                            format!(
                                "dof \"{name}\" is of body \"{body}\", which a stage adds: \
                                 [output] records dofs of the base model only"
                            ),
                        ));
                    }
                    let id = model.dof_id(name).filter(|_| dof_index.contains_key(name));
                    ids.push(id.ok_or_else(|| {
                        self.unknown(
                            &p.clone().key("dofs").index(k),
                            "dof",
                            name,
                            model.dofs.iter().map(|d| d.name.clone()),
                        )
                    })?);
                }
                ids
            }
        };
        Ok(OutputOptions {
            every,
            dofs,
            energy: o.energy.unwrap_or(false),
        })
    }
}
