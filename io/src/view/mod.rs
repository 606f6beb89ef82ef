//! A recording as one self-contained web page (`view.html`): the frames asked for embedded
//! as compact data, the viewer's script and style inline, nothing fetched from anywhere, so
//! that the file opens in a browser from the disk. [`serve`] also hands it to a browser over
//! HTTP on the loopback address.
//!
//! The page plays, pauses and scrubs the frames, zooms and pans, colours the particles by
//! force factor, speed, fraction or vertex count (the presets of `ballast play`, on the
//! scales it takes), names the particle under the pointer, and plots under the animation the
//! curves computed from the frames (kinetic energy, mean speed, contacts) and the columns of
//! a series file found beside the recording, with a cursor at the frame shown.
//! `docs/viewer.md` describes it.
//!
//! The frames are read one at a time and written straight into the page, so a long recording
//! is never held in memory whole; only the frames asked for (every `increment`-th between two
//! times) are embedded, and the page says how many of how many.

mod data;
mod series;
mod serve;
#[cfg(test)]
mod tests;

pub use series::MAX_FILE_POINTS;
pub use serve::serve;

use crate::atomic::write_atomic_with;
use crate::error::IoError;
use crate::record::RecordReader;
use std::path::{Path, PathBuf};

/// The page's markup and style; the data and the script go where its markers are.
const PAGE: &str = include_str!("viewer.html");
/// The viewer's scripts, in the order they run: the plots, then the viewer that uses them.
const SCRIPTS: [&str; 2] = [include_str!("plot.js"), include_str!("viewer.js")];
/// Where the embedded data goes in [`PAGE`].
const DATA_MARKER: &str = "<!--RECORD-->";
/// Where the scripts go in [`PAGE`].
const SCRIPT_MARKER: &str = "<!--VIEWER-->";
/// The file names of a series looked for beside a recording, in turn: a stage's series and
/// the fill command's.
pub const SERIES_FILES: [&str; 2] = ["series.csv", "fill.csv"];
/// A page larger than this many bytes gets a note: a browser reads the frames' text into one
/// string, and Chromium's longest string is about 512 MiB.
pub const LARGE_PAGE: u64 = 300 << 20;

/// What to embed.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// Every this many frames (1: all).
    pub increment: usize,
    /// From this model time (s).
    pub from: Option<f64>,
    /// To this model time (s).
    pub to: Option<f64>,
}

/// What was written.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ViewReport {
    /// The page.
    pub page: PathBuf,
    /// Frames embedded.
    pub frames: usize,
    /// Frames in the recording.
    pub frames_in_record: usize,
    /// Model time of the first and last frame embedded (s).
    pub span_s: (f64, f64),
    /// Size of the page (bytes).
    pub bytes: u64,
    /// The series file plotted, when one was found beside the recording.
    pub series: Option<PathBuf>,
    /// Things worth knowing: a series file that could not be read, a page that is large.
    pub notes: Vec<String>,
}

/// The frames of `r` that `o` asks for: every `increment`-th of those between the two times.
pub fn pick(r: &RecordReader, o: &ViewOptions) -> Result<Vec<usize>, IoError> {
    r.pick(&crate::record::FramePick {
        increment: o.increment,
        from: o.from,
        to: o.to,
    })
}

/// Writes the page of the recording at `record` as `out/view.html`, atomically.
pub fn write_view(record: &Path, out: &Path, o: &ViewOptions) -> Result<ViewReport, IoError> {
    let mut r = RecordReader::open(record)?;
    let picked = pick(&r, o)?;
    let span = (
        r.time(picked[0]).unwrap_or(0.0),
        r.time(picked[picked.len() - 1]).unwrap_or(0.0),
    );
    let mut notes = Vec::new();
    let beside = record.parent().unwrap_or(Path::new("."));
    let series_path = SERIES_FILES
        .iter()
        .map(|n| beside.join(n))
        .find(|p| p.is_file());
    let (file_curves, series_file) = match &series_path {
        Some(p) => match series::file_curves(p, span.0, span.1) {
            Ok((c, rows)) => (c, Some((file_name(p), rows))),
            Err(e) => {
                notes.push(format!("{e}: not plotted"));
                (Vec::new(), None)
            }
        },
        None => (Vec::new(), None),
    };
    let series_path = series_file.as_ref().and(series_path);
    let page = out.join("view.html");
    let (head, rest) = PAGE.split_once(DATA_MARKER).unwrap_or((PAGE, ""));
    let (middle, tail) = rest.split_once(SCRIPT_MARKER).unwrap_or((rest, ""));
    let frames_in_record = r.len();
    // the writer's failures are the page's; a failure to read the recording is kept whole
    let mut failure = None;
    let written = write_atomic_with(&page, |w| {
        let body = || -> Result<(), IoError> {
            let io = |e| IoError::file("writing", &page, e);
            w.write_all(head.as_bytes()).map_err(io)?;
            w.write_all(b"<script id=\"frames\" type=\"application/json\">")
                .map_err(io)?;
            let g = data::write_frames(w, &mut r, &picked, &page)?;
            let doc = data::document(
                r.header(),
                &file_name(record),
                frames_in_record,
                o.increment.max(1),
                g,
                file_curves,
                series_file,
                picked.len(),
            );
            w.write_all(b"</script>\n<script id=\"record\" type=\"application/json\">")
                .map_err(io)?;
            w.write_all(data::json(&doc, &page)?.as_bytes())
                .map_err(io)?;
            w.write_all(b"</script>").map_err(io)?;
            w.write_all(middle.as_bytes()).map_err(io)?;
            for script in SCRIPTS {
                w.write_all(b"<script>\n").map_err(io)?;
                w.write_all(script.as_bytes()).map_err(io)?;
                w.write_all(b"</script>\n").map_err(io)?;
            }
            w.write_all(tail.as_bytes()).map_err(io)
        };
        body().map_err(|e| {
            let text = e.to_string();
            failure = Some(e);
            std::io::Error::other(text)
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    written.map_err(|e| IoError::file("writing", &page, e))?;
    let bytes = std::fs::metadata(&page)
        .map_err(|e| IoError::file("reading", &page, e))?
        .len();
    if bytes > LARGE_PAGE {
        notes.push(format!(
            "the page is {:.0} MB: past about 500 MB a browser cannot read its frames (Chromium's longest string is 512 MiB); embed fewer with --increment, --from and --to",
            bytes as f64 / 1e6
        ));
    }
    Ok(ViewReport {
        page,
        frames: picked.len(),
        frames_in_record,
        span_s: span,
        bytes,
        series: series_path,
        notes,
    })
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}
