//! `ballast view`: a recording as a self-contained web page (`mbs_io::view`), and with
//! `--serve` that page served on the loopback address until the command is ended.

use super::{Failure, frame_pick, input, write_summary};
use crate::cli::ViewArgs;
use mbs_io::view::{ViewOptions, ViewReport, serve, write_view};
use std::io::Write;
use std::path::PathBuf;

/// The result of `ballast view`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ViewSummary {
    /// The recording shown.
    pub record: PathBuf,
    /// What was written.
    pub report: ViewReport,
}

impl std::fmt::Display for ViewSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(f, "recording   {}", self.record.display())?;
        writeln!(
            f,
            "embedded    {} of {} frames, t = {:.4} s to {:.4} s",
            r.frames, r.frames_in_record, r.span_s.0, r.span_s.1
        )?;
        if let Some(s) = &r.series {
            writeln!(f, "series      {}", s.display())?;
        }
        writeln!(
            f,
            "wrote       {} ({:.2} MB)",
            r.page.display(),
            r.bytes as f64 / 1e6
        )?;
        for note in &r.notes {
            writeln!(f, "note        {note}")?;
        }
        Ok(())
    }
}

/// `ballast view`: writes `DIR/view.html` and the summary; with `--serve`, prints the summary and the
/// page's address and serves it until the process is ended.
pub fn view(args: &ViewArgs) -> Result<ViewSummary, Failure> {
    let pick = frame_pick(&args.frames)?;
    let options = ViewOptions {
        increment: pick.increment,
        from: pick.from,
        to: pick.to,
    };
    let report = input(write_view(&args.record, &args.out, &options))?;
    let summary = ViewSummary {
        record: args.record.clone(),
        report,
    };
    write_summary(&args.out, &summary)?;
    if args.serve {
        let page = summary.report.page.clone();
        input(serve(&page, args.port, |address| {
            print!("{summary}");
            println!("serving     http://{address}/  (until the command is ended)");
            let _ = std::io::stdout().flush();
        }))?;
    }
    Ok(summary)
}
