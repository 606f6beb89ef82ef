//! Pictures of a recording's frames: the main-system bodies in grey where their poses put
//! them, each particle's outline at its pose, filled by a colour the caller chooses, with a
//! caption and a colour legend.

use super::frame::{AreaKind, AreaRecord, Frame, RecordHeader, ShapeRecord};
use crate::picture::{Canvas, Rgb};
use mbs_core::{Pose2, Vec2};

/// A fixed world window for every frame of an animation (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Lower left corner (m).
    pub lo: Vec2,
    /// Upper right corner (m).
    pub hi: Vec2,
}

impl Window {
    /// The window that holds the bodies' outlines, the particles and the areas of `frames`,
    /// padded by 5 %.
    pub fn of(
        header: &RecordHeader,
        frames: &[&Frame],
        shape: &dyn Fn(u64) -> Option<ShapeRecord>,
    ) -> Option<Window> {
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        let mut grow = |p: Vec2, r: f64| {
            lo = Vec2::new(lo.x.min(p.x - r), lo.y.min(p.y - r));
            hi = Vec2::new(hi.x.max(p.x + r), hi.y.max(p.y + r));
        };
        for f in frames {
            for (outline, pose) in header.outlines.iter().zip(&f.bodies) {
                let frame = Pose2::new(Vec2::new(pose[0], pose[1]), pose[2]);
                for v in outline {
                    grow(frame.transform_point(Vec2::new(v[0], v[1])), 0.0);
                }
            }
            for (i, p) in f.pose.iter().enumerate() {
                let r = shape(f.id[i]).map_or(0.0, |s| radius(&s));
                grow(Vec2::new(p[0], p[1]), r);
            }
            for p in f.areas.iter().flat_map(|a| &a.outline) {
                grow(Vec2::new(p[0], p[1]), 0.0);
            }
        }
        let span = hi - lo;
        if !(span.x > 0.0 && span.y > 0.0 && span.x.is_finite() && span.y.is_finite()) {
            return None;
        }
        let pad = 0.05 * span.x.max(span.y);
        Some(Window {
            lo: lo - Vec2::new(pad, pad),
            hi: hi + Vec2::new(pad, pad),
        })
    }
}

fn radius(s: &ShapeRecord) -> f64 {
    match s {
        ShapeRecord::Disk { radius } | ShapeRecord::Polygon { radius, .. } => *radius,
    }
}

/// A colour bar: the ramp, its title and the labels of its two ends.
pub type Legend<'a> = (&'a dyn Fn(f64) -> Rgb, &'a str, &'a str, &'a str);

/// The picture of `frame` in `window`, `width` pixels wide, particle `i` filled with
/// `colour(i)`, the `caption` at the top left (its first line large, the others smaller) and,
/// with `legend`, a titled colour bar labelled with its two ends, at the right under the caption. With
/// `areas`, the frame's occupied area is filled in red under the grains and its porosity
/// windows in green, as the manual's animation window marks them, the windows' bounds drawn
/// over the grains.
pub fn render(
    header: &RecordHeader,
    shape: &dyn Fn(u64) -> Option<ShapeRecord>,
    frame: &Frame,
    window: Window,
    width: u32,
    colour: &dyn Fn(usize) -> Rgb,
    caption: &str,
    legend: Option<Legend<'_>>,
    areas: bool,
) -> Option<Canvas> {
    let mut c = Canvas::new(window.lo, window.hi, width)?;
    // the occupied area and the windows under the grains, so that their pores show them
    let world =
        |a: &AreaRecord| -> Vec<Vec2> { a.outline.iter().map(|p| Vec2::new(p[0], p[1])).collect() };
    if areas {
        for kind in [AreaKind::Occupied, AreaKind::Window] {
            for a in frame.areas.iter().filter(|a| a.kind == kind) {
                // a window shows green alone, not over the occupied area's red
                if kind == AreaKind::Window {
                    c.area(&world(a), [255, 255, 255], 255, 0.0);
                }
                c.area(&world(a), area_colour(kind), 150, 0.0);
            }
        }
    }
    for (outline, pose) in header.outlines.iter().zip(&frame.bodies) {
        if outline.len() < 3 {
            continue;
        }
        let f = Pose2::new(Vec2::new(pose[0], pose[1]), pose[2]);
        let w: Vec<Vec2> = outline
            .iter()
            .map(|v| f.transform_point(Vec2::new(v[0], v[1])))
            .collect();
        c.polygon(&w, [110, 110, 110], [60, 60, 60]);
    }
    for (i, p) in frame.pose.iter().enumerate() {
        let pose = Pose2::new(Vec2::new(p[0], p[1]), p[2]);
        match shape(frame.id[i]) {
            Some(ShapeRecord::Disk { radius }) => c.disk(pose, radius, colour(i), [40, 40, 40]),
            Some(ShapeRecord::Polygon { vertices, .. }) => {
                let w: Vec<Vec2> = vertices
                    .iter()
                    .map(|v| pose.transform_point(Vec2::new(v[0], v[1])))
                    .collect();
                c.polygon(&w, colour(i), [40, 40, 40]);
            }
            None => {}
        }
    }
    // the windows' bounds over the grains
    if areas {
        for a in frame.areas.iter().filter(|a| a.kind == AreaKind::Window) {
            c.area(&world(a), area_colour(a.kind), 0, 2.0);
        }
    }
    let size = (width as f32 / 45.0).clamp(11.0, 28.0);
    for (k, line) in caption.lines().enumerate() {
        let size = if k == 0 { size } else { (size * 0.8).max(10.0) };
        c.text(6.0, 4.0 + k as f32 * (size + 6.0), size, line, [0, 0, 0]);
    }
    if let Some((ramp, title, low, high)) = legend {
        // under the caption, so that a long caption line never runs under it
        let lines = caption.lines().count().max(1) as f32;
        let w = width as f32 * 0.25;
        let small = (size * 0.8).max(10.0);
        let bottom = 4.0 + (lines - 1.0) * (small + 6.0) + if lines > 1.0 { small } else { size };
        let (x, y) = (width as f32 - w - 10.0, bottom + 8.0);
        c.text(x, y, small, title, [0, 0, 0]);
        c.legend((x, y + small + 3.0, w, small * 0.6), ramp, low, high);
    }
    Some(c)
}

/// The colour an area is marked with: red for the occupied area, green for a window.
pub fn area_colour(kind: AreaKind) -> Rgb {
    match kind {
        AreaKind::Occupied => [235, 80, 70],
        AreaKind::Window => [60, 190, 75],
    }
}
