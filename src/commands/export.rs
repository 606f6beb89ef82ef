//! `ballast export`: a model's effective ballast parameters (`.blt`) and geometry statistics
//! (`.bst`), each a self-contained document.

use super::{Failure, input, load};
use crate::cli::{ExportArgs, IntegratorArgs};
use anyhow::anyhow;
use mbs_ballast::BallastSetup;
use mbs_io::IoError;
use std::fmt::Write as _;
use std::path::Path;

/// `ballast export`: writes the `.blt` and `.bst` asked for; the text says what was written.
pub fn export(args: &ExportArgs) -> Result<String, Failure> {
    let loaded = input(load(&args.model, &IntegratorArgs::default()))?;
    let setup = loaded.section::<BallastSetup>().ok_or_else(|| {
        Failure::Input(anyhow!(
            "{}: the model has no [ballast] section",
            args.model.display()
        ))
    })?;
    if args.blt.is_none() && args.bst.is_none() {
        return Err(Failure::Input(anyhow!("give --blt FILE and/or --bst FILE")));
    }
    let mut s = String::new();
    let mut write = |p: &Path, text: String| {
        input(
            mbs_io::write_atomic(p, text.as_bytes()).map_err(|e| IoError::file("writing", p, e)),
        )?;
        let _ = writeln!(s, "wrote {}", p.display());
        Ok::<(), Failure>(())
    };
    if let Some(p) = &args.blt {
        write(p, input(setup.blt_string())?)?;
    }
    if let Some(p) = &args.bst {
        write(p, input(setup.stats.to_toml_string())?)?;
    }
    Ok(s)
}
