//! PNG pictures of a world window: filled polygons and disks with outlines, colour ramps
//! and palettes (tiny-skia). What to draw is the caller's: the Ballast subsystem draws its
//! medium and its sample sheets with these.

use mbs_core::{Pose2, Vec2};
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// A colour as RGB bytes.
pub type Rgb = [u8; 3];

// the closed path through world points, or none for fewer than two
fn closed_path(pts: &[Vec2]) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    for (i, p) in pts.iter().enumerate() {
        if i == 0 {
            pb.move_to(p.x as f32, p.y as f32);
        } else {
            pb.line_to(p.x as f32, p.y as f32);
        }
    }
    pb.close();
    pb.finish()
}

/// A picture of a world window `[lo, hi]` (m), `width` pixels wide.
pub struct Canvas {
    pixmap: Pixmap,
    transform: Transform,
    scale: f32,
}

impl Canvas {
    /// A white canvas for the world window `[lo, hi]` (m).
    pub fn new(lo: Vec2, hi: Vec2, width: u32) -> Option<Canvas> {
        let span = hi - lo;
        if !(span.x > 0.0 && span.y > 0.0) {
            return None;
        }
        let scale = width as f64 / span.x;
        let height = ((span.y * scale).ceil() as u32).clamp(16, 8192);
        let mut pixmap = Pixmap::new(width, height)?;
        pixmap.fill(Color::WHITE);
        // y up: pixel = (x - lo.x) s, H - (y - lo.y) s
        let transform = Transform::from_row(
            scale as f32,
            0.0,
            0.0,
            -scale as f32,
            (-lo.x * scale) as f32,
            (height as f64 + lo.y * scale) as f32,
        );
        Some(Canvas {
            pixmap,
            transform,
            scale: scale as f32,
        })
    }

    /// Fills a world polygon with an outline.
    pub fn polygon(&mut self, pts: &[Vec2], fill: Rgb, edge: Rgb) {
        if let Some(path) = closed_path(pts) {
            self.draw(&path, fill, edge);
        }
    }

    /// Marks a world area: fills the polygon `pts` with `fill` at opacity `alpha` (0 to 255)
    /// over what is drawn, and strokes its outline in `fill`, `edge_width` pixels wide (none
    /// for 0).
    pub fn area(&mut self, pts: &[Vec2], fill: Rgb, alpha: u8, edge_width: f32) {
        let Some(path) = closed_path(pts) else {
            return;
        };
        let mut paint = Paint {
            anti_alias: true,
            ..Default::default()
        };
        paint.set_color_rgba8(fill[0], fill[1], fill[2], alpha);
        self.pixmap
            .fill_path(&path, &paint, FillRule::Winding, self.transform, None);
        if edge_width > 0.0 {
            paint.set_color_rgba8(fill[0], fill[1], fill[2], 255);
            let stroke = Stroke {
                width: edge_width / self.scale,
                ..Default::default()
            };
            self.pixmap
                .stroke_path(&path, &paint, &stroke, self.transform, None);
        }
    }

    /// Fills a world disk with an outline and a radius mark (to see the rotation).
    pub fn disk(&mut self, pose: Pose2, r: f64, fill: Rgb, edge: Rgb) {
        if let Some(path) = PathBuilder::from_circle(pose.pos.x as f32, pose.pos.y as f32, r as f32)
        {
            self.draw(&path, fill, edge);
        }
        let tip = pose.transform_point(Vec2::new(r, 0.0));
        let mut pb = PathBuilder::new();
        pb.move_to(pose.pos.x as f32, pose.pos.y as f32);
        pb.line_to(tip.x as f32, tip.y as f32);
        if let Some(path) = pb.finish() {
            let mut paint = Paint {
                anti_alias: true,
                ..Default::default()
            };
            paint.set_color_rgba8(edge[0], edge[1], edge[2], 255);
            let stroke = Stroke {
                width: 0.7 / self.scale,
                ..Default::default()
            };
            self.pixmap
                .stroke_path(&path, &paint, &stroke, self.transform, None);
        }
    }

    /// An arrow from `from` to `to` (world), `width` pixels wide, its head a quarter of its
    /// length (at most 12 pixels).
    pub fn arrow(&mut self, from: Vec2, to: Vec2, color: Rgb, width: f32) {
        let d = to - from;
        let len = d.norm();
        if !(len > 0.0) {
            return;
        }
        let head = (0.25 * len).min(12.0 / self.scale as f64);
        let back = to - d * (head / len);
        let side = Vec2::new(-d.y, d.x) * (0.5 * head / len);
        let mut pb = PathBuilder::new();
        pb.move_to(from.x as f32, from.y as f32);
        pb.line_to(back.x as f32, back.y as f32);
        let mut paint = Paint {
            anti_alias: true,
            ..Default::default()
        };
        paint.set_color_rgba8(color[0], color[1], color[2], 255);
        if let Some(path) = pb.finish() {
            let stroke = Stroke {
                width: width / self.scale,
                ..Default::default()
            };
            self.pixmap
                .stroke_path(&path, &paint, &stroke, self.transform, None);
        }
        let mut tip = PathBuilder::new();
        tip.move_to(to.x as f32, to.y as f32);
        tip.line_to((back + side).x as f32, (back + side).y as f32);
        tip.line_to((back - side).x as f32, (back - side).y as f32);
        tip.close();
        if let Some(path) = tip.finish() {
            self.pixmap
                .fill_path(&path, &paint, FillRule::Winding, self.transform, None);
        }
    }

    fn draw(&mut self, path: &tiny_skia::Path, fill: Rgb, edge: Rgb) {
        let mut paint = Paint {
            anti_alias: true,
            ..Default::default()
        };
        paint.set_color_rgba8(fill[0], fill[1], fill[2], 255);
        self.pixmap
            .fill_path(path, &paint, FillRule::Winding, self.transform, None);
        paint.set_color_rgba8(edge[0], edge[1], edge[2], 255);
        let stroke = Stroke {
            width: 0.8 / self.scale,
            ..Default::default()
        };
        self.pixmap
            .stroke_path(path, &paint, &stroke, self.transform, None);
    }

    /// Width and height (pixels).
    pub fn size(&self) -> (u32, u32) {
        (self.pixmap.width(), self.pixmap.height())
    }

    /// The pixels, RGBA, row by row from the top.
    pub fn rgba(&self) -> Vec<u8> {
        self.pixmap
            .pixels()
            .iter()
            .flat_map(|p| {
                let c = p.demultiply();
                [c.red(), c.green(), c.blue(), c.alpha()]
            })
            .collect()
    }

    /// Writes `text` with its top left corner at pixel `(x, y)`, `size` pixels high, in the
    /// shipped DejaVu Sans font, over a white box that keeps it readable.
    pub fn text(&mut self, x: f32, y: f32, size: f32, text: &str, color: Rgb) {
        crate::text::draw(&mut self.pixmap, x, y, size, text, color);
    }

    /// A horizontal colour bar of `ramp` at pixel `(x, y)`, `w x h` pixels, labelled
    /// `low` at its left end and `high` at its right.
    pub fn legend(
        &mut self,
        (x, y, w, h): (f32, f32, f32, f32),
        ramp: impl Fn(f64) -> Rgb,
        low: &str,
        high: &str,
    ) {
        let steps = w.max(1.0) as u32;
        for i in 0..steps {
            let c = ramp(i as f64 / (steps - 1).max(1) as f64);
            if let Some(r) = tiny_skia::Rect::from_xywh(x + i as f32, y, 1.0, h) {
                let mut paint = Paint::default();
                paint.set_color_rgba8(c[0], c[1], c[2], 255);
                self.pixmap
                    .fill_rect(r, &paint, Transform::identity(), None);
            }
        }
        let size = (2.0 * h).max(10.0);
        self.text(x, y + h + 2.0, size, low, [0, 0, 0]);
        let width = crate::text::width(size, high);
        self.text(x + w - width, y + h + 2.0, size, high, [0, 0, 0]);
    }

    /// PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>, crate::IoError> {
        self.pixmap
            .encode_png()
            .map_err(|e| crate::IoError::Picture {
                message: format!("encoding the picture: {e}"),
            })
    }
}

/// The value below which the fraction `q` (0 to 1) of `x` lies, nearest rank (0 for no values):
/// the top of a colour scale that a few outliers would otherwise leave blank.
pub fn percentile(x: &[f64], q: f64) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let at = ((v.len() as f64 - 1.0) * q).round() as usize;
    v.get(at).copied().unwrap_or(0.0)
}

/// A colour ramp from pale blue (0) through yellow to dark red (1).
pub fn ramp(x: f64) -> Rgb {
    let x = x.clamp(0.0, 1.0);
    let stops: [(f64, Rgb); 4] = [
        (0.0, [198, 219, 239]),
        (0.4, [120, 170, 210]),
        (0.7, [250, 200, 80]),
        (1.0, [170, 30, 30]),
    ];
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if x <= b {
            let t = (x - a) / (b - a);
            let mix = |i: usize| (ca[i] as f64 + t * (cb[i] as f64 - ca[i] as f64)).round() as u8;
            return [mix(0), mix(1), mix(2)];
        }
    }
    stops[3].1
}

/// Distinct colours for fractions.
pub fn fraction_color(f: usize) -> Rgb {
    const P: [Rgb; 8] = [
        [141, 160, 203],
        [252, 141, 98],
        [102, 194, 165],
        [231, 138, 195],
        [166, 216, 84],
        [255, 217, 47],
        [229, 196, 148],
        [179, 179, 179],
    ];
    P[f % P.len()]
}
