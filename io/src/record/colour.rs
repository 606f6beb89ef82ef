//! How a player colours the particles: a ramp of one quantity, the fraction palette, or, as
//! in the manual's animation window, three channels (red, green, blue) each driven by its own
//! source over its own range.
//!
//! A channel is written `SOURCE[:LO:HI]`: `force` (the force factor, N), `speed` (m/s),
//! `vertices` (the vertex count), `random` (a value in [0, 1) drawn from the particle's id, the
//! same in every frame) or `constant=V` (V in [0, 1]). Without a range, `force` and `speed`
//! run from 0 to their largest 98th percentile over the frames played, `vertices` from 3 to
//! 10, and `random` and `constant` from 0 to 1.

use super::frame::Frame;
use crate::picture::{Rgb, fraction_color, percentile, ramp};

/// What a channel (or a ramp) shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// The force factor (N).
    Force,
    /// The speed of the centre (m/s).
    Speed,
    /// The vertex count.
    Vertices,
    /// A value in [0, 1) from the particle's id.
    Random,
    /// A constant in [0, 1].
    Constant(f64),
}

/// One colour channel: its source and the range mapped to 0..255.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    /// What drives it.
    pub source: Source,
    /// The source's values at 0 and at full intensity; `None`: the default range.
    pub range: Option<(f64, f64)>,
}

/// How the particles are coloured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Colouring {
    /// The blue-to-red ramp of one source (`force` or `speed`, the presets "by force" and "by
    /// speed").
    Ramp(Source),
    /// The palette of the geometry fractions (the preset "by fraction").
    Fraction,
    /// Red, green and blue, each from its own channel.
    Channels([Channel; 3]),
}

impl std::str::FromStr for Source {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "force" => Ok(Source::Force),
            "speed" => Ok(Source::Speed),
            "vertices" => Ok(Source::Vertices),
            "random" => Ok(Source::Random),
            _ => match s.strip_prefix("constant=").map(str::parse::<f64>) {
                Some(Ok(v)) if (0.0..=1.0).contains(&v) => Ok(Source::Constant(v)),
                Some(_) => Err(format!("\"{s}\": a constant is a number from 0 to 1")),
                None => Err(format!(
                    "\"{s}\": expected force, speed, vertices, random or constant=V"
                )),
            },
        }
    }
}

impl std::str::FromStr for Channel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mut parts = s.split(':');
        let source: Source = parts.next().unwrap_or_default().parse()?;
        let range = match (parts.next(), parts.next(), parts.next()) {
            (None, _, _) => None,
            (Some(lo), Some(hi), None) => {
                let (lo, hi) = (lo.parse::<f64>(), hi.parse::<f64>());
                match (lo, hi) {
                    (Ok(lo), Ok(hi)) if lo < hi && lo.is_finite() && hi.is_finite() => {
                        Some((lo, hi))
                    }
                    _ => {
                        return Err(format!(
                            "\"{s}\": the range LO:HI needs numbers with LO < HI"
                        ));
                    }
                }
            }
            _ => return Err(format!("\"{s}\": write SOURCE or SOURCE:LO:HI")),
        };
        Ok(Channel { source, range })
    }
}

impl Colouring {
    /// A preset by name: `force`, `speed` or `fraction`.
    pub fn preset(name: &str) -> Result<Colouring, String> {
        match name {
            "force" => Ok(Colouring::Ramp(Source::Force)),
            "speed" => Ok(Colouring::Ramp(Source::Speed)),
            "fraction" => Ok(Colouring::Fraction),
            _ => Err(format!(
                "unknown colouring \"{name}\": expected force, speed or fraction (or give --red, --green and --blue)"
            )),
        }
    }

    /// The sources whose default range comes from the frames played.
    pub fn needs_scale(&self, source: Source) -> bool {
        match self {
            Colouring::Ramp(s) => *s == source,
            Colouring::Fraction => false,
            Colouring::Channels(c) => c.iter().any(|ch| ch.source == source && ch.range.is_none()),
        }
    }
}

/// The largest values the default ranges of `force` and `speed` run to, from some frames.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Scales {
    /// Force factor (N).
    pub force: f64,
    /// Speed (m/s).
    pub speed: f64,
}

impl Scales {
    /// Grows the scales by `frame`'s 98th percentiles.
    pub fn include(&mut self, frame: &Frame) {
        self.force = self.force.max(percentile(&frame.force_factor, 0.98));
        self.speed = self.speed.max(percentile(&speeds(frame), 0.98));
    }
}

fn speeds(f: &Frame) -> Vec<f64> {
    f.velocity.iter().map(|v| v[0].hypot(v[1])).collect()
}

// the value of `source` for particle i and its default range
fn value(f: &Frame, i: usize, source: Source, s: &Scales) -> (f64, (f64, f64)) {
    match source {
        Source::Force => (f.force_factor[i], (0.0, s.force.max(1e-300))),
        Source::Speed => (
            f.velocity[i][0].hypot(f.velocity[i][1]),
            (0.0, s.speed.max(1e-300)),
        ),
        Source::Vertices => (f.vertices[i] as f64, (3.0, 10.0)),
        Source::Random => {
            // splitmix64 of the id: the same value in every frame
            let mut z = f.id[i].wrapping_add(0x9e37_79b9_7f4a_7c15);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            ((z >> 11) as f64 / (1u64 << 53) as f64, (0.0, 1.0))
        }
        Source::Constant(v) => (v, (0.0, 1.0)),
    }
}

fn unit(x: f64, (lo, hi): (f64, f64)) -> f64 {
    ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
}

/// The colour of particle `i` of `frame`.
pub fn colour_of(c: &Colouring, frame: &Frame, i: usize, s: &Scales) -> Rgb {
    match c {
        Colouring::Ramp(src) => {
            let (x, r) = value(frame, i, *src, s);
            ramp(unit(x, r))
        }
        Colouring::Fraction => fraction_color(usize::from(frame.fraction[i])),
        Colouring::Channels(ch) => ch.map(|c| {
            let (x, r) = value(frame, i, c.source, s);
            (255.0 * unit(x, c.range.unwrap_or(r))).round() as u8
        }),
    }
}

/// The ramp's legend of a colouring: its title and the labels of its two ends.
pub fn legend_of(c: &Colouring, s: &Scales) -> Option<(String, String, String)> {
    match c {
        Colouring::Ramp(Source::Force) => Some((
            "force factor".into(),
            "0".into(),
            format!("{:.3e} N", s.force),
        )),
        Colouring::Ramp(Source::Speed) => {
            Some(("speed".into(), "0".into(), format!("{:.3} m/s", s.speed)))
        }
        _ => None,
    }
}

/// The colouring in words, for a caption.
pub fn describe(c: &Colouring) -> String {
    let name = |s: &Source| match s {
        Source::Force => "force".to_string(),
        Source::Speed => "speed".into(),
        Source::Vertices => "vertices".into(),
        Source::Random => "random".into(),
        Source::Constant(v) => format!("{v}"),
    };
    match c {
        Colouring::Ramp(s) => format!("by {}", name(s)),
        Colouring::Fraction => "by fraction (0 blue, 1 orange, 2 green, 3 red)".into(),
        Colouring::Channels([r, g, b]) => {
            format!(
                "R {}  G {}  B {}",
                name(&r.source),
                name(&g.source),
                name(&b.source)
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            id: vec![7, 8],
            fraction: vec![0, 1],
            vertices: vec![5, 0],
            pose: vec![[0.0; 3]; 2],
            velocity: vec![[0.3, 0.4, 0.0], [0.0, 0.0, 1.0]],
            acceleration: vec![[0.0; 3]; 2],
            force_factor: vec![50.0, 200.0],
            ..Default::default()
        }
    }

    #[test]
    fn channels_map_their_source_over_their_range_to_0_255() {
        let f = frame();
        let s = Scales {
            force: 100.0,
            speed: 1.0,
        };
        let c = Colouring::Channels([
            "force".parse().unwrap(),
            "speed:0:0.5".parse().unwrap(),
            "constant=0.2".parse().unwrap(),
        ]);
        // force 50 of 100, speed 0.5 of 0.5, constant 0.2; the second grain's force clamps
        assert_eq!(colour_of(&c, &f, 0, &s), [128, 255, 51]);
        assert_eq!(colour_of(&c, &f, 1, &s)[0], 255);
        // vertices over 3..10, random the same for an id in every frame and between ids apart
        let v = Colouring::Channels([
            "vertices".parse().unwrap(),
            "random".parse().unwrap(),
            "random".parse().unwrap(),
        ]);
        assert_eq!(colour_of(&v, &f, 0, &s)[0], 73);
        assert_eq!(colour_of(&v, &f, 0, &s), colour_of(&v, &frame(), 0, &s));
        assert_ne!(colour_of(&v, &f, 0, &s)[1], colour_of(&v, &f, 1, &s)[1]);
    }

    #[test]
    fn bad_channel_specs_and_presets_are_refused() {
        for bad in [
            "heat",
            "constant=2",
            "force:1",
            "force:2:1",
            "speed:a:b",
            "force:0:1:2",
        ] {
            assert!(bad.parse::<Channel>().is_err(), "{bad}");
        }
        assert!(Colouring::preset("rainbow").is_err());
        assert_eq!(Colouring::preset("fraction"), Ok(Colouring::Fraction));
    }
}
