//! Drives: unique names, and values checked with the offending key named (recursing into the
//! terms of sums).

use super::Compiler;
use crate::error::ModelError;
use crate::source::ElemPath;
use mbs_core::drive::DriveError;
use mbs_core::{Drive, NamedDrive};
use std::collections::HashMap;

impl Compiler<'_> {
    // the drives of the file, with the index of each name
    pub(super) fn drives(&self) -> Result<(Vec<NamedDrive>, HashMap<String, usize>), ModelError> {
        let root = ElemPath::root();
        self.check_unique(
            "drive",
            self.file.drives.iter().enumerate().map(|(i, d)| {
                (
                    d.name.as_str(),
                    root.clone().key("drives").index(i).key("name"),
                )
            }),
        )?;
        let mut drive_index = HashMap::new();
        let mut drives = Vec::new();
        for (i, d) in self.file.drives.iter().enumerate() {
            self.check_drive(&d.drive, &root.clone().key("drives").index(i))?;
            drive_index.insert(d.name.clone(), i);
            drives.push(NamedDrive {
                name: d.name.clone(),
                drive: d.drive.clone(),
            });
        }
        Ok((drives, drive_index))
    }

    // validates a drive, naming the offending key (recursing into sums)
    fn check_drive(&self, d: &Drive, path: &ElemPath) -> Result<(), ModelError> {
        if let Drive::Sum { terms } = d {
            if terms.is_empty() {
                return Err(
                    self.invalid(&path.clone().key("terms"), "a sum needs at least one term")
                );
            }
            for (j, t) in terms.iter().enumerate() {
                self.check_drive(t, &path.clone().key("terms").index(j))?;
            }
            return Ok(());
        }
        d.validate().map_err(|source| {
            let at = match &source {
                DriveError::EmptyInterval { .. } => path.clone().key("end"),
                DriveError::TableNotIncreasing { index } => {
                    path.clone().key("points").index(*index)
                }
                DriveError::EmptyTable => path.clone().key("points"),
                DriveError::NonFinite { name } => match *name {
                    "t" | "value" if matches!(d, Drive::Table { .. }) => path.clone().key("points"),
                    key => path.clone().key(key),
                },
                DriveError::NegativeFrequency(_) => path.clone().key("frequency"),
                _ => path.clone(),
            };
            ModelError::Drive {
                at: self.at(&at),
                error: source,
            }
        })
    }
}
