//! Ballast parameters: the box (or a container of the model's bodies), the infill, feeding,
//! the ground layer, contact constants and compaction. They are what a `.blt` file (TOML)
//! holds, and what a model's `[ballast]` section holds inline or by reference; the geometry
//! statistics come from a `.bst` file.
//!
//! Coordinates: the box interior spans `u` in `[shift - width/2, shift + width/2]` and `w` in
//! `[0, height]`; the walls are `wall_thickness` thick outside it and the bottom's top face is
//! at `w = 0`. The infill is centred at `u = 0`. A container ([`crate::container`]) gives its
//! interior `[u_lo, u_hi] x [bottom, top]` itself; its infill is centred on the interior and
//! its heights count from the interior's bottom.

pub use crate::container::{ContainerConfig, Interior};
use crate::law::{PairConstants, automatic_constants};
pub use crate::limits::{BYTES_PER_PARTICLE, LENGTH_RANGE, machine_memory};
pub use crate::limits::{MAX_DAMPING, MAX_FREQUENCY, MAX_K_C, MAX_SPEED, MAX_STIFFNESS};
pub(crate) use crate::limits::{
    at_most, invalid, length, length_or_zero, non_negative, particle_count, positive,
    positive_at_most,
};
use mbs_core::SurfaceTag;
use serde::{Deserialize, Serialize};

/// The kinds of main-system surface the medium touches, each with its own contact constants
/// (the `[ballast.contact]` tables); a body's outline names its kind by the surface tag of
/// the model file's `contact` key.
///
/// Serialized as the core's former enum was (variant index in this order), so contact
/// records keep their bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceRole {
    /// An external object such as a sleeper or a tamping tine (`contact = "external"`).
    #[default]
    External,
    /// A vertical wall, the side of a box (`"vertical_wall"`).
    VerticalWall,
    /// A horizontal wall, the bottom of a box or a base (`"horizontal_wall"`).
    HorizontalWall,
}

impl SurfaceRole {
    /// Every role, with its tag.
    pub const ALL: [(SurfaceRole, &'static str); 3] = [
        (SurfaceRole::External, "external"),
        (SurfaceRole::VerticalWall, "vertical_wall"),
        (SurfaceRole::HorizontalWall, "horizontal_wall"),
    ];

    /// The tags the Ballast subsystem knows, in the order of [`SurfaceRole::ALL`].
    pub const TAGS: [&'static str; 3] = ["external", "vertical_wall", "horizontal_wall"];

    /// The role a surface tag names, if the medium knows it; an empty tag (a model file's
    /// outline without `contact`) is the default, external.
    pub fn from_tag(tag: &SurfaceTag) -> Option<SurfaceRole> {
        if tag.as_str().is_empty() {
            return Some(SurfaceRole::External);
        }
        Self::ALL
            .iter()
            .find(|(_, name)| *name == tag.as_str())
            .map(|(role, _)| *role)
    }

    /// The surface tag of this role.
    pub fn tag(self) -> SurfaceTag {
        let name = Self::ALL
            .iter()
            .find(|(role, _)| *role == self)
            .map_or("external", |(_, name)| name);
        SurfaceTag::new(name)
    }
}

/// Why ballast parameters are invalid; each variant names the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value is out of its range.
    #[error("{path}: {message}")]
    Invalid {
        /// Dotted path of the parameter, e.g. `contact.particle.damping_ratio`.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// The hard box: three bodies (left wall, right wall, bottom).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxConfig {
    /// Width `w` of the filled area (m).
    pub width: f64,
    /// Height `h` of the filled area, i.e. of the walls above the bottom (m).
    pub height: f64,
    /// Thickness `d` of the walls and the bottom (m).
    pub wall_thickness: f64,
    /// Horizontal shift `c` of the box relative to the medium (m).
    #[serde(default)]
    pub shift: f64,
}

/// Shape of the initial placement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InfillMethod {
    /// Row by row inside a rectangle.
    #[default]
    Rectangle,
    /// The same with a sinusoidal lower boundary.
    Sinusoidal,
}

/// The initial placement of the particles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfillConfig {
    /// Rectangle or sinusoidal lower boundary.
    #[serde(default)]
    pub method: InfillMethod,
    /// Number of particles `m`.
    pub count: usize,
    /// Width `a` of the infill, centred at `u = 0` in a box, on the interior's centre line in
    /// a container (m).
    pub width: f64,
    /// Initial height `b` of the lowest particles above the bottom (`w = 0` in a box, the
    /// interior's bottom in a container) (m).
    #[serde(default)]
    pub bottom: f64,
    /// Top of the infill area above the bottom (m); default: unbounded in a box (particles
    /// above the box are fed from above), the interior's top in a container.
    #[serde(default)]
    pub top: Option<f64>,
    /// Space between neighbouring bounding boxes (m).
    #[serde(default)]
    pub gap: f64,
    /// Vertical translation of the whole set (m).
    #[serde(default)]
    pub vertical_translation: f64,
    /// Amplitude of the sinusoidal lower boundary (m).
    #[serde(default)]
    pub amplitude: f64,
    /// Wavelength of the sinusoidal lower boundary (m).
    #[serde(default)]
    pub wavelength: Option<f64>,
}

/// Feeding: particles above the drop height feel no gravity and keep falling at the feed speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedingConfig {
    /// Height above the bottom below which gravity acts on a particle for good (m).
    pub drop_height: f64,
    /// Initial downward speed of the particles above the drop height (m/s).
    #[serde(default)]
    pub feed_speed: f64,
}

/// The viscous top ground layer: `F = -damping v`, `M = -angular_damping omega` on particles
/// whose centre is below `height` above the bottom.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundLayerConfig {
    /// Linear damping coefficient (kg/s, per unit thickness).
    pub damping: f64,
    /// Angular damping coefficient (kg m^2/s, per unit thickness).
    pub angular_damping: f64,
    /// Height of the layer above the bottom (m).
    pub height: f64,
}

/// Contact constants of one pair type.
///
/// Either automatic, from the partial contact frequency and the damping ratio
/// (`c = m_eff k_c^2`, `mu = 2 beta sqrt(c m_eff)`), or manual (`stiffness`, `damping`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PairConfig {
    /// Partial contact frequency `k_c / (2 pi)` (Hz) (automatic mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Partial contact frequency `k_c` (rad/s) (automatic mode; alternative to `frequency`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_c: Option<f64>,
    /// Damping ratio `beta` (dimensionless, automatic mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    /// Normal stiffness `c` (N/m, per unit thickness) (manual mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Normal damping `mu` (N s/m) (manual mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Coefficient of sliding friction `f`.
    #[serde(default)]
    pub friction: f64,
    /// Tangential stiffness relative to the normal one, `c_t / c` (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stick_stiffness_ratio: Option<f64>,
    /// Tangential damping relative to the normal one, `mu_t / mu` (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stick_damping_ratio: Option<f64>,
}

impl PairConfig {
    /// Automatic constants from a frequency (Hz), a damping ratio and a friction coefficient.
    pub fn automatic(frequency_hz: f64, damping_ratio: f64, friction: f64) -> Self {
        Self {
            frequency: Some(frequency_hz),
            damping_ratio: Some(damping_ratio),
            friction,
            ..Default::default()
        }
    }

    /// Checks that exactly one mode is given with valid values.
    pub fn validate(&self, path: &str) -> Result<(), ConfigError> {
        let auto = self.frequency.is_some() || self.k_c.is_some() || self.damping_ratio.is_some();
        let manual = self.stiffness.is_some() || self.damping.is_some();
        match (auto, manual) {
            (true, true) => {
                return Err(invalid(
                    path,
                    "give either frequency (or k_c) and damping_ratio, or stiffness and damping, not both",
                ));
            }
            (false, false) => {
                return Err(invalid(
                    path,
                    "give frequency (or k_c) and damping_ratio, or stiffness and damping",
                ));
            }
            (true, false) => {
                match (self.frequency, self.k_c) {
                    (Some(_), Some(_)) => {
                        return Err(invalid(path, "give frequency or k_c, not both"));
                    }
                    (Some(f), None) => {
                        positive_at_most(&format!("{path}.frequency"), f, MAX_FREQUENCY, "Hz")?
                    }
                    (None, Some(k)) => {
                        positive_at_most(&format!("{path}.k_c"), k, MAX_K_C, "rad/s")?
                    }
                    (None, None) => return Err(invalid(path, "missing frequency (or k_c)")),
                }
                let b = self
                    .damping_ratio
                    .ok_or_else(|| invalid(path, "missing damping_ratio"))?;
                if !(0.0..1.0).contains(&b) {
                    return Err(invalid(
                        &format!("{path}.damping_ratio"),
                        format!("must be in [0, 1), got {}", crate::limits::shown(b)),
                    ));
                }
            }
            (false, true) => {
                positive_at_most(
                    &format!("{path}.stiffness"),
                    self.stiffness
                        .ok_or_else(|| invalid(path, "missing stiffness"))?,
                    MAX_STIFFNESS,
                    "N/m",
                )?;
                at_most(
                    &format!("{path}.damping"),
                    self.damping
                        .ok_or_else(|| invalid(path, "missing damping"))?,
                    MAX_DAMPING,
                    "N s/m",
                )?;
            }
        }
        non_negative(&format!("{path}.friction"), self.friction)?;
        if let Some(r) = self.stick_stiffness_ratio {
            non_negative(&format!("{path}.stick_stiffness_ratio"), r)?;
        }
        if let Some(r) = self.stick_damping_ratio {
            non_negative(&format!("{path}.stick_damping_ratio"), r)?;
        }
        Ok(())
    }

    /// The partial contact frequency `k_c` (rad/s) in automatic mode.
    pub fn k_c(&self) -> Option<f64> {
        self.k_c
            .or(self.frequency.map(|f| 2.0 * std::f64::consts::PI * f))
    }

    /// The constants of a contact whose effective mass is `m_eff` (kg).
    pub fn constants(&self, m_eff: f64) -> PairConstants {
        let (c, mu) = match (self.k_c(), self.stiffness) {
            (Some(k), _) => automatic_constants(m_eff, k, self.damping_ratio.unwrap_or(0.0)),
            (None, Some(c)) => (c, self.damping.unwrap_or(0.0)),
            (None, None) => (0.0, 0.0),
        };
        PairConstants {
            stiffness: c,
            damping: mu,
            stick_stiffness: c * self.stick_stiffness_ratio.unwrap_or(1.0),
            stick_damping: mu * self.stick_damping_ratio.unwrap_or(1.0),
            friction: self.friction,
        }
    }
}

/// Contact constants of the four pair types.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Particle–particle contacts.
    pub particle: PairConfig,
    /// Particle–vertical wall contacts (default: as particle–particle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical_wall: Option<PairConfig>,
    /// Particle–horizontal wall (bottom) contacts (default: as particle–particle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizontal_wall: Option<PairConfig>,
    /// Particle–external body (sleeper, tool) contacts (default: as particle–particle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub external: Option<PairConfig>,
}

/// Vibrocompaction of the box: `u(t) = A_h sin(2 pi f_h t)`, `w(t) = A_v sin(2 pi f_v t)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CompactionConfig {
    /// Horizontal amplitude `A_h` (m).
    #[serde(default)]
    pub horizontal_amplitude: f64,
    /// Horizontal frequency `f_h` (Hz).
    #[serde(default)]
    pub horizontal_frequency: f64,
    /// Vertical amplitude `A_v` (m).
    #[serde(default)]
    pub vertical_amplitude: f64,
    /// Vertical frequency `f_v` (Hz).
    #[serde(default)]
    pub vertical_frequency: f64,
}

/// When the filling stage considers the medium at rest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestConfig {
    /// Largest particle speed still counted as rest (m/s).
    pub max_speed: f64,
    /// How long the speed must stay below `max_speed` (s).
    pub hold_time: f64,
}

impl Default for RestConfig {
    fn default() -> Self {
        Self {
            max_speed: 0.01,
            hold_time: 0.05,
        }
    }
}

/// All ballast parameters: what a `.blt` file holds. The geometry statistics come from a `.bst`
/// file named by `geometry_file` or are given inline as `[geometry]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallastParams {
    /// Format version of a `.blt` file (1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<u32>,
    /// A `.bst` file with the geometry statistics, relative to the file that names it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry_file: Option<String>,
    /// The geometry statistics inline (instead of `geometry_file`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<crate::bst::GeometryStats>,
    /// Out-of-plane thickness of the particles (m): masses and forces are per this thickness
    /// (default 1 m, the plane-strain convention).
    #[serde(default = "one")]
    pub thickness: f64,
    /// Seed of the random generator (particle shapes, orientations).
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// The hard box (`[box]`); exactly one of it and `container` is given.
    #[serde(rename = "box", default, skip_serializing_if = "Option::is_none")]
    pub box_: Option<BoxConfig>,
    /// A container of the model's bodies (`[container]`), instead of the box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub container: Option<ContainerConfig>,
    /// The initial placement.
    pub infill: InfillConfig,
    /// Feeding from above (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feeding: Option<FeedingConfig>,
    /// The viscous ground layer (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_layer: Option<GroundLayerConfig>,
    /// Contact constants.
    pub contact: ContactConfig,
    /// Vibrocompaction (default none).
    #[serde(default)]
    pub compaction: CompactionConfig,
    /// The rest criterion of the filling stage.
    #[serde(default)]
    pub rest: RestConfig,
    /// Fattening margin of the bounding boxes, relative to each particle's radius.
    #[serde(default = "default_margin")]
    pub aabb_margin: f64,
}

fn one() -> f64 {
    1.0
}
fn one_u64() -> u64 {
    1
}
fn default_margin() -> f64 {
    0.2
}

impl BallastParams {
    /// Checks every value, naming the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(v) = self.version
            && v != 1
        {
            return Err(invalid(
                "version",
                format!("this program reads version 1, found {v}"),
            ));
        }
        if self.geometry.is_some() && self.geometry_file.is_some() {
            return Err(invalid(
                "geometry",
                "give either geometry_file or an inline [geometry] table, not both",
            ));
        }
        length("thickness", self.thickness)?;
        match (&self.box_, &self.container) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "container",
                    "give either [box] (the hard box) or [container] (bodies of the model), not both",
                ));
            }
            (None, None) => {
                return Err(invalid(
                    "box",
                    "missing: give [box] (the hard box: width, height, wall_thickness) or [container] (bodies of the model and the interior)",
                ));
            }
            (Some(b), None) => {
                length("box.width", b.width)?;
                length("box.height", b.height)?;
                length("box.wall_thickness", b.wall_thickness)?;
                if !(b.shift.abs() <= LENGTH_RANGE.1) {
                    return Err(invalid(
                        "box.shift",
                        format!(
                            "must be within {:e} m of 0, got {} m",
                            LENGTH_RANGE.1,
                            crate::limits::shown(b.shift)
                        ),
                    ));
                }
            }
            (None, Some(c)) => c.validate(self)?,
        }
        let i = &self.infill;
        particle_count("infill.count", i.count)?;
        length("infill.width", i.width)?;
        length_or_zero("infill.bottom", i.bottom)?;
        length_or_zero("infill.gap", i.gap)?;
        if !i.vertical_translation.is_finite() {
            return Err(invalid("infill.vertical_translation", "must be finite"));
        }
        // (an infill of no particles places nothing: programs fill their media themselves)
        if let Some(b) = &self.box_
            && i.count > 0
            && let Some(m) = infill_outside_box(b, i.width)
        {
            return Err(invalid("infill.width", m));
        }
        if let Some(top) = i.top
            && !(top > i.bottom && top.is_finite())
        {
            return Err(invalid(
                "infill.top",
                format!("must be above infill.bottom ({}), got {top}", i.bottom),
            ));
        }
        if i.method == InfillMethod::Sinusoidal {
            non_negative("infill.amplitude", i.amplitude)?;
            positive(
                "infill.wavelength",
                i.wavelength.ok_or_else(|| {
                    invalid("infill.wavelength", "required for a sinusoidal infill")
                })?,
            )?;
        }
        if let Some(f) = &self.feeding {
            length("feeding.drop_height", f.drop_height)?;
            at_most("feeding.feed_speed", f.feed_speed, MAX_SPEED, "m/s")?;
        }
        if let Some(g) = &self.ground_layer {
            at_most("ground_layer.damping", g.damping, MAX_DAMPING, "kg/s")?;
            at_most(
                "ground_layer.angular_damping",
                g.angular_damping,
                MAX_DAMPING,
                "kg m^2/s",
            )?;
            length_or_zero("ground_layer.height", g.height)?;
        }
        self.contact.particle.validate("contact.particle")?;
        for (name, p) in [
            ("contact.vertical_wall", &self.contact.vertical_wall),
            ("contact.horizontal_wall", &self.contact.horizontal_wall),
            ("contact.external", &self.contact.external),
        ] {
            if let Some(p) = p {
                p.validate(name)?;
            }
        }
        let c = &self.compaction;
        length_or_zero("compaction.horizontal_amplitude", c.horizontal_amplitude)?;
        at_most(
            "compaction.horizontal_frequency",
            c.horizontal_frequency,
            MAX_FREQUENCY,
            "Hz",
        )?;
        length_or_zero("compaction.vertical_amplitude", c.vertical_amplitude)?;
        at_most(
            "compaction.vertical_frequency",
            c.vertical_frequency,
            MAX_FREQUENCY,
            "Hz",
        )?;
        positive_at_most("rest.max_speed", self.rest.max_speed, MAX_SPEED, "m/s")?;
        non_negative("rest.hold_time", self.rest.hold_time)?;
        non_negative("aabb_margin", self.aabb_margin)?;
        Ok(())
    }

    /// The constants of a pair type (walls and external bodies default to particle–particle).
    pub fn pair(&self, role: Option<SurfaceRole>) -> &PairConfig {
        use SurfaceRole::*;
        let c = &self.contact;
        match role {
            None => &c.particle,
            Some(VerticalWall) => c.vertical_wall.as_ref().unwrap_or(&c.particle),
            Some(HorizontalWall) => c.horizontal_wall.as_ref().unwrap_or(&c.particle),
            Some(External) => c.external.as_ref().unwrap_or(&c.particle),
        }
    }
}

// why an infill `width` wide, centred at u = 0, does not fit in the box's interior, if it does
// not: its grains would start inside a wall
fn infill_outside_box(b: &BoxConfig, width: f64) -> Option<String> {
    let (lo, hi) = (b.shift - b.width / 2.0, b.shift + b.width / 2.0);
    let half = width / 2.0;
    // round-off of the box's own arithmetic is no overlap
    let slack = 1e-12 * b.width;
    (-half < lo - slack || half > hi + slack).then(|| {
        format!(
            "the infill, {width} m wide and centred at u = 0, does not fit in the box, whose interior spans u from {lo} to {hi} m (box.width {}, box.shift {}): its grains would start inside a wall",
            b.width, b.shift
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_constants_give_the_partial_frequency_for_any_mass() {
        let p = PairConfig::automatic(996.0, 0.4, 0.5);
        p.validate("contact.particle").unwrap();
        for m in [1e-3, 0.3, 40.0] {
            let k = p.constants(m);
            let w = (k.stiffness / m).sqrt();
            assert!((w - 2.0 * std::f64::consts::PI * 996.0).abs() < 1e-9 * w);
            assert!((k.damping / (2.0 * (k.stiffness * m).sqrt()) - 0.4).abs() < 1e-12);
        }
    }

    #[test]
    fn mixed_modes_are_rejected_naming_the_pair() {
        let p = PairConfig {
            frequency: Some(100.0),
            damping_ratio: Some(0.1),
            stiffness: Some(1e5),
            ..Default::default()
        };
        let e = p.validate("contact.external").unwrap_err();
        assert!(e.to_string().starts_with("contact.external:"), "{e}");
    }
}
