//! Playback of a recording: every `increment`-th frame between two times rendered to PNG,
//! gathered into an animated GIF, and into an MP4 when `ffmpeg` is on the machine.
//!
//! The particles are coloured as [`Colouring`] says (by force factor unless asked otherwise),
//! a quantity's default scale the same for the whole animation (its largest 98th percentile
//! over the frames played), so that colours compare between frames;
//! the window holds the bodies and the particles of the first and the last frame played.

use super::colour::{Colouring, Scales, colour_of, describe, legend_of};
use super::frame::{AreaKind, Frame, RecordHeader, ShapeRecord};
use super::pick::FramePick;
use super::reader::RecordReader;
use super::render::{Window, render};
use crate::atomic::{write_atomic, write_atomic_with};
use crate::error::IoError;
use crate::picture::{Canvas, ramp};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What to play.
#[derive(Clone, Debug)]
pub struct PlayOptions {
    /// Every this many frames (1: all).
    pub increment: usize,
    /// From this model time (s).
    pub from: Option<f64>,
    /// To this model time (s).
    pub to: Option<f64>,
    /// Picture width (pixels).
    pub width: u32,
    /// Frames per second of the GIF and the MP4.
    pub fps: f64,
    /// How the particles are coloured.
    pub colouring: Colouring,
    /// Whether the frames' occupied area (red) and porosity windows (green) are marked.
    pub areas: bool,
}

/// What playback wrote.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PlayReport {
    /// Frames played.
    pub frames: usize,
    /// Model time of the first and last frame played (s).
    pub span_s: (f64, f64),
    /// The force factor at the top of the default colour scale (N).
    pub force_scale_n: f64,
    /// The speed at the top of the default colour scale (m/s).
    pub speed_scale_m_s: f64,
    /// The PNG of each frame.
    pub pngs: Vec<PathBuf>,
    /// The animated GIF.
    pub gif: PathBuf,
    /// The MP4, when `ffmpeg` made one.
    pub mp4: Option<PathBuf>,
    /// Why there is no MP4, when there is none.
    pub mp4_note: Option<String>,
}

/// Plays the recording at `path` into `out` (`frames/frame-NNNNN.png`, `animation.gif`,
/// `animation.mp4`).
pub fn play(path: &Path, out: &Path, o: &PlayOptions) -> Result<PlayReport, IoError> {
    let mut r = RecordReader::open(path)?;
    let bad = |m: String| IoError::Record {
        path: path.to_path_buf(),
        message: m,
    };
    let picked = r.pick(&FramePick {
        increment: o.increment,
        from: o.from,
        to: o.to,
    })?;
    let (first, last) = (picked[0], picked[picked.len() - 1]);
    let (f0, f1) = (r.frame(first)?, r.frame(last)?);
    let shape = |id: u64| r.shape(id).cloned();
    let window = Window::of(r.header(), &[&f0, &f1], &shape)
        .ok_or_else(|| bad("the frames hold nothing to draw".into()))?;
    let mut scales = Scales::default();
    for &k in &picked {
        scales.include(&r.frame(k)?);
    }
    let (pngs, gif) = write_frames(&mut r, &picked, out, window, o, &scales)?;
    let (mp4, mp4_note) = match mp4(out, o.fps) {
        Ok(p) => (Some(p), None),
        Err(note) => (None, Some(note)),
    };
    Ok(PlayReport {
        frames: picked.len(),
        span_s: (f0.t, f1.t),
        force_scale_n: scales.force,
        speed_scale_m_s: scales.speed,
        pngs,
        gif,
        mp4,
        mp4_note,
    })
}

// the PNG of every frame picked, and the animated GIF of them all, streamed frame by frame
fn write_frames(
    r: &mut RecordReader,
    picked: &[usize],
    out: &Path,
    window: Window,
    o: &PlayOptions,
    scales: &Scales,
) -> Result<(Vec<PathBuf>, PathBuf), IoError> {
    let frames_dir = out.join("frames");
    std::fs::create_dir_all(&frames_dir).map_err(|e| IoError::file("creating", &frames_dir, e))?;
    let gif = out.join("animation.gif");
    let mut pngs = Vec::new();
    let delay = (100.0 / o.fps.max(1.0)).round().max(2.0) as u16;
    let (cw, ch) = crate::picture::Canvas::new(window.lo, window.hi, o.width)
        .map(|c| c.size())
        .unwrap_or((o.width, o.width));
    write_atomic_with(&gif, |w| {
        let mut enc =
            gif::Encoder::new(w, cw as u16, ch as u16, &[]).map_err(std::io::Error::other)?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(std::io::Error::other)?;
        for (n, &k) in picked.iter().enumerate() {
            let f = r.frame(k).map_err(std::io::Error::other)?;
            let look = Look {
                colouring: &o.colouring,
                width: o.width,
                areas: o.areas,
                scales,
            };
            let canvas = picture(r.header(), &|id| r.shape(id).cloned(), &f, window, &look)
                .ok_or_else(|| std::io::Error::other("a frame with nothing to draw"))?;
            let png = frames_dir.join(format!("frame-{n:05}.png"));
            write_atomic(&png, &canvas.png().map_err(std::io::Error::other)?)?;
            pngs.push(png);
            let mut rgba = canvas.rgba();
            let mut frame = gif::Frame::from_rgba_speed(cw as u16, ch as u16, &mut rgba, 10);
            frame.delay = delay;
            enc.write_frame(&frame).map_err(std::io::Error::other)?;
        }
        Ok(())
    })
    .map_err(|e| IoError::file("writing", &gif, e))?;
    Ok((pngs, gif))
}

/// The picture of one frame on its own (a stage's `final.png`): its window and its colour
/// scales are the frame's, coloured as `colouring` says, its areas marked with `areas`,
/// `width` pixels wide. `None` when the frame holds nothing to draw.
pub fn still(
    header: &RecordHeader,
    shape: &dyn Fn(u64) -> Option<ShapeRecord>,
    frame: &Frame,
    colouring: &Colouring,
    width: u32,
    areas: bool,
) -> Option<Canvas> {
    let window = Window::of(header, &[frame], shape)?;
    let mut scales = Scales::default();
    scales.include(frame);
    let look = Look {
        colouring,
        width,
        areas,
        scales: &scales,
    };
    picture(header, shape, frame, window, &look)
}

// how the frames of an animation, or a still, are drawn
struct Look<'a> {
    colouring: &'a Colouring,
    width: u32,
    areas: bool,
    scales: &'a Scales,
}

// one frame's picture: coloured as asked, with its time, stage and model
fn picture(
    header: &RecordHeader,
    shape: &dyn Fn(u64) -> Option<ShapeRecord>,
    f: &Frame,
    window: Window,
    look: &Look<'_>,
) -> Option<Canvas> {
    let legend = legend_of(look.colouring, look.scales);
    let mut caption = format!(
        "t = {:.3} s   {}\n{}",
        f.t,
        if f.stage.is_empty() { "-" } else { &f.stage },
        header.model
    );
    if legend.is_none() {
        caption.push_str(&format!("\ncolours: {}", describe(look.colouring)));
    }
    if look.areas && !f.areas.is_empty() {
        caption.push_str(&areas_caption(f));
    }
    let colour = |i: usize| colour_of(look.colouring, f, i, look.scales);
    let legend = legend.as_ref().map(|(t, lo, hi)| {
        (
            &ramp as &dyn Fn(f64) -> crate::picture::Rgb,
            t.as_str(),
            lo.as_str(),
            hi.as_str(),
        )
    });
    render(
        header, shape, f, window, look.width, &colour, &caption, legend, look.areas,
    )
}

/// The caption lines that say what the marked areas are.
pub fn areas_caption(f: &Frame) -> String {
    let mut lines = String::new();
    if f.areas.iter().any(|a| a.kind == AreaKind::Occupied) {
        lines.push_str("\nred: area occupied by the medium");
    }
    let windows: Vec<&str> = f
        .areas
        .iter()
        .filter(|a| a.kind == AreaKind::Window)
        .map(|a| a.name.as_str())
        .collect();
    if !windows.is_empty() {
        lines.push_str(&format!("\ngreen: porosity windows {}", windows.join(", ")));
    }
    lines
}

// the MP4 of the frames by ffmpeg, or why there is none
fn mp4(out: &Path, fps: f64) -> Result<PathBuf, String> {
    let target = out.join("animation.mp4");
    let status = Command::new("ffmpeg")
        .args(["-y", "-loglevel", "error", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-i")
        .arg(out.join("frames/frame-%05d.png"))
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
        ])
        .arg(&target)
        .status();
    match status {
        Ok(s) if s.success() => Ok(target),
        Ok(s) => Err(format!("ffmpeg failed ({s}): no MP4")),
        Err(_) => Err(
            "ffmpeg is not on this machine, so there is no MP4: `bash scripts/install-ffmpeg.sh` installs Debian's ffmpeg package"
                .into(),
        ),
    }
}
