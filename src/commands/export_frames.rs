//! `ballast export-frames`: a recording's frames, or a checkpoint's state as one frame, as VTK
//! PolyData with ParaView collections and as CSV tables (`mbs_io::export`).

use super::modes::restore_checkpoint;
use super::{Failure, frame_pick, input, load};
use crate::cli::{ExportFramesArgs, IntegratorArgs};
use anyhow::anyhow;
use mbs_ballast::record::MediumFrames;
use mbs_io::checkpoint::{self, CHECKPOINT_MAGIC};
use mbs_io::export::{ExportOptions, ExportReport, export_recording, export_state};
use mbs_io::record::{RECORD_MAGIC, ShapeRecord};
use mbs_stages::recording::FrameSource;
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The result of `ballast export-frames`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ExportFramesSummary {
    /// The recording or checkpoint exported.
    pub input: PathBuf,
    /// What it is: `recording` or `checkpoint`.
    pub kind: &'static str,
    /// What the export wrote.
    pub report: ExportReport,
}

impl std::fmt::Display for ExportFramesSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(f, "{:<11} {}", self.kind, self.input.display())?;
        writeln!(
            f,
            "exported    {} frames from t = {:.4} s to {:.4} s",
            r.frames, r.span_s.0, r.span_s.1
        )?;
        for p in &r.collections {
            writeln!(f, "wrote       {}", p.display())?;
        }
        if let (Some(first), Some(last)) = (r.files.first(), r.files.last()) {
            writeln!(
                f,
                "wrote       {} frame files: {} ... {}",
                r.files.len(),
                first.display(),
                last.display()
            )?;
        }
        Ok(())
    }
}

/// `ballast export-frames`.
pub fn export_frames(args: &ExportFramesArgs) -> Result<ExportFramesSummary, Failure> {
    let pick = frame_pick(&args.frames)?;
    let options = ExportOptions {
        increment: pick.increment,
        from: pick.from,
        to: pick.to,
        vtk: args.vtk.clone(),
        csv: args.csv.clone(),
    };
    let path = &args.input;
    let (kind, report) = match magic(path)? {
        m if m == *RECORD_MAGIC => ("recording", input(export_recording(path, &options))?),
        m if m == *CHECKPOINT_MAGIC => ("checkpoint", checkpoint_frame(args, &options)?),
        _ => {
            return Err(Failure::Input(anyhow!(
                "{}: neither a recording (.xva) nor a checkpoint (.mbs)",
                path.display()
            )));
        }
    };
    Ok(ExportFramesSummary {
        input: path.clone(),
        kind,
        report,
    })
}

// the first eight bytes of the file (zeros when it is shorter)
fn magic(path: &Path) -> Result<[u8; 8], Failure> {
    let mut m = [0u8; 8];
    let mut f =
        input(std::fs::File::open(path).map_err(|e| mbs_io::IoError::file("reading", path, e)))?;
    let mut at = 0;
    while at < m.len() {
        match input(
            f.read(&mut m[at..])
                .map_err(|e| mbs_io::IoError::file("reading", path, e)),
        )? {
            0 => break,
            k => at += k,
        }
    }
    Ok(m)
}

// the checkpoint's state, restored under its model, exported as one frame
fn checkpoint_frame(args: &ExportFramesArgs, o: &ExportOptions) -> Result<ExportReport, Failure> {
    let path = &args.input;
    let model = args.model.as_ref().ok_or_else(|| {
        Failure::Input(anyhow!(
            "{}: a checkpoint does not name its model: give it with --model MODEL",
            path.display()
        ))
    })?;
    let integrator = IntegratorArgs {
        plugin_dirs: args.plugin_dirs.clone(),
        ..Default::default()
    };
    let loaded = input(load(model, &integrator))?;
    let c = input(checkpoint::read(path))?;
    let stage = c.stage.as_ref().map(|s| s.name.clone()).unwrap_or_default();
    let mut sim = restore_checkpoint(path, c, &loaded, model)?;
    let source = MediumFrames;
    let header = source.header(&sim);
    // a checkpoint holds no contact forces: they are evaluated at its state, which the
    // export leaves as it was
    let frame = input(
        sim.with_forces_evaluated(|s| source.frame(s, &stage, true))
            .map_err(|e| anyhow!("{}: evaluating the contact forces: {e}", path.display())),
    )?;
    let shapes: HashMap<u64, ShapeRecord> = frame
        .id
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, source.shape(&sim, i)))
        .collect();
    input(export_state(
        path,
        &header,
        &|id| shapes.get(&id).cloned(),
        &frame,
        o,
    ))
}
