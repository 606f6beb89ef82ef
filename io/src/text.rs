//! Text on a pixmap, in the DejaVu Sans font shipped in `io/fonts/` (the plots' font), so that
//! pictures do not depend on the fonts of the machine.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use tiny_skia::Pixmap;

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

fn font() -> Option<FontRef<'static>> {
    FontRef::try_from_slice(FONT).ok()
}

/// The width of `text` set `size` pixels high (pixels).
pub(crate) fn width(size: f32, text: &str) -> f32 {
    let Some(f) = font() else {
        return 0.0;
    };
    let s = f.as_scaled(PxScale::from(size));
    text.chars().map(|c| s.h_advance(s.glyph_id(c))).sum()
}

/// Draws `text` with its top left corner at `(x, y)` (pixels), over a white box.
pub(crate) fn draw(pix: &mut Pixmap, x: f32, y: f32, size: f32, text: &str, color: [u8; 3]) {
    let Some(f) = font() else {
        return;
    };
    let scaled = f.as_scaled(PxScale::from(size));
    let w = width(size, text);
    if let Some(r) = tiny_skia::Rect::from_xywh(x - 2.0, y - 1.0, w + 4.0, size + 2.0) {
        let mut white = tiny_skia::Paint::default();
        white.set_color_rgba8(255, 255, 255, 220);
        pix.fill_rect(r, &white, tiny_skia::Transform::identity(), None);
    }
    let (pw, ph) = (pix.width() as i32, pix.height() as i32);
    let mut pen = x;
    let data = pix.data_mut();
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        let glyph =
            id.with_scale_and_position(PxScale::from(size), point(pen, y + scaled.ascent()));
        pen += scaled.h_advance(id);
        let Some(outline) = f.outline_glyph(glyph) else {
            continue;
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, cov| {
            let (px, py) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
            if px < 0 || py < 0 || px >= pw || py >= ph {
                return;
            }
            let at = 4 * (py as usize * pw as usize + px as usize);
            // premultiplied RGBA: blend towards the colour by the coverage
            for k in 0..3 {
                let old = data[at + k] as f32;
                data[at + k] = (old + (color[k] as f32 - old) * cov).round() as u8;
            }
            data[at + 3] = data[at + 3].max((cov * 255.0) as u8);
        });
    }
}
