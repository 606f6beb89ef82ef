//! `ballast play`: a recording's frames to PNG, an animated GIF and an MP4 (`mbs_io::record`).

use super::{Failure, colouring, frame_pick, input, write_summary};
use crate::cli::PlayArgs;
use anyhow::anyhow;
use mbs_io::record::{PlayOptions, PlayReport, play as play_recording};
use std::path::PathBuf;

/// The result of `ballast play`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlaySummary {
    /// The recording played.
    pub record: PathBuf,
    /// What playback wrote.
    pub report: PlayReport,
}

impl std::fmt::Display for PlaySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(f, "recording   {}", self.record.display())?;
        writeln!(
            f,
            "played      {} frames from t = {:.4} s to {:.4} s; colours: force factor 0 to {:.3e} N",
            r.frames, r.span_s.0, r.span_s.1, r.force_scale_n
        )?;
        if let (Some(first), Some(last)) = (r.pngs.first(), r.pngs.last()) {
            writeln!(f, "wrote       {} ... {}", first.display(), last.display())?;
        }
        writeln!(f, "wrote       {}", r.gif.display())?;
        match (&r.mp4, &r.mp4_note) {
            (Some(p), _) => writeln!(f, "wrote       {}", p.display())?,
            (None, Some(note)) => writeln!(f, "note        {note}")?,
            (None, None) => {}
        }
        Ok(())
    }
}

/// `ballast play`.
pub fn play(args: &PlayArgs) -> Result<PlaySummary, Failure> {
    let pick = frame_pick(&args.frames)?;
    if !(args.fps > 0.0 && args.fps.is_finite()) {
        return Err(Failure::Input(anyhow!(
            "--fps {}: the frame rate must be positive",
            args.fps
        )));
    }
    if !(16..=8192).contains(&args.width) {
        return Err(Failure::Input(anyhow!(
            "--width {}: give 16 to 8192 pixels",
            args.width
        )));
    }
    let options = PlayOptions {
        increment: pick.increment,
        from: pick.from,
        to: pick.to,
        width: args.width,
        fps: args.fps,
        colouring: colouring(&args.colours)?,
        areas: !args.colours.no_areas,
    };
    let report = input(play_recording(&args.record, &args.out, &options))?;
    if let Some(note) = &report.mp4_note {
        eprintln!("note: {note}");
    }
    let summary = PlaySummary {
        record: args.record.clone(),
        report,
    };
    write_summary(&args.out, &summary)?;
    Ok(summary)
}
