//! The hard box as three main-system bodies (left wall, right wall, bottom), fixed or moved by
//! the vibrocompaction drives `u(t) = A_h sin(2 pi f_h t)`, `w(t) = A_v sin(2 pi f_v t)`.
//!
//! The bodies' frames coincide with the world at rest; their outlines are the wall rectangles
//! in world coordinates (see [`crate::config`] for the box geometry). Their motion is
//! prescribed, so the Ballast subsystem treats them as walls of infinite mass.

use crate::config::BallastParams;
use crate::config::SurfaceRole;
use mbs_core::{
    Body, BodyId, ContactSurface, Drive, DriveId, Elementary, ElementaryAxis, Joint, Motion,
    NamedDrive, Polygon, Vec2,
};

/// Names of the three box bodies.
pub const BOX_BODIES: [&str; 3] = ["box.left", "box.right", "box.bottom"];

/// Bodies, joints and drives of the box, to append to a model's parts.
#[derive(Debug, Clone)]
pub struct BoxParts {
    /// The three bodies.
    pub bodies: Vec<Body>,
    /// Their joints (children index the appended bodies).
    pub joints: Vec<Joint>,
    /// The compaction drives, if any.
    pub drives: Vec<NamedDrive>,
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
    Polygon::new(vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ])
    .expect("a rectangle with positive sides is a valid polygon")
}

/// The box motion of one vibrocompaction stage: `A sin(2 pi f tau)` horizontally and / or
/// vertically from the stage's start (`tau = 0`), ramped in and out over `ramp` seconds, to
/// `stop`; the drives are named `box.<stage>.u` and `box.<stage>.w`.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxVibration {
    /// The stage's name.
    pub stage: String,
    /// Horizontal amplitude (m); 0: none.
    pub horizontal: f64,
    /// Vertical amplitude (m); 0: none.
    pub vertical: f64,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Duration of the ramp-in and ramp-out of the amplitude (s); 0: none.
    pub ramp: f64,
    /// End of the vibration in the stage's time (s).
    pub stop: f64,
}

impl BoxVibration {
    /// The names of the drives of this stage's box motion, horizontal first.
    pub fn drive_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        if self.horizontal > 0.0 {
            v.push(format!("box.{}.u", self.stage));
        }
        if self.vertical > 0.0 {
            v.push(format!("box.{}.w", self.stage));
        }
        v
    }
}

/// The box for `params`, moved by the `[ballast.compaction]` drives (on model time) and by
/// the drives of its vibrocompaction stages (each held until its stage runs it: the chain's
/// schedule); body indices start at `first_body`, drive indices at `first_drive`. Parameters
/// with a container instead of a box give no parts.
pub fn hard_box(
    params: &BallastParams,
    vibrations: &[BoxVibration],
    first_body: usize,
    first_drive: usize,
) -> BoxParts {
    let Some(b) = &params.box_ else {
        return BoxParts {
            bodies: Vec::new(),
            joints: Vec::new(),
            drives: Vec::new(),
        };
    };
    let (l, r) = (b.shift - 0.5 * b.width, b.shift + 0.5 * b.width);
    let d = b.wall_thickness;
    let outlines = [
        (rect(l - d, -d, l, b.height), SurfaceRole::VerticalWall),
        (rect(r, -d, r + d, b.height), SurfaceRole::VerticalWall),
        (rect(l - d, -d, r + d, 0.0), SurfaceRole::HorizontalWall),
    ];
    let c = &params.compaction;
    let mut drives = Vec::new();
    let mut chain = Vec::new();
    for (amp, freq, axis, name) in [
        (
            c.horizontal_amplitude,
            c.horizontal_frequency,
            ElementaryAxis::TranslateU,
            "box.horizontal_vibration",
        ),
        (
            c.vertical_amplitude,
            c.vertical_frequency,
            ElementaryAxis::TranslateW,
            "box.vertical_vibration",
        ),
    ] {
        if amp > 0.0 && freq > 0.0 {
            chain.push(Elementary {
                axis,
                motion: Motion::Driven(DriveId(first_drive + drives.len())),
            });
            drives.push(NamedDrive {
                name: name.into(),
                drive: Drive::Sine {
                    amplitude: amp,
                    frequency: freq,
                    phase: 0.0,
                    offset: 0.0,
                },
            });
        }
    }
    for v in vibrations {
        for (amp, axis, name) in [
            (
                v.horizontal,
                ElementaryAxis::TranslateU,
                format!("box.{}.u", v.stage),
            ),
            (
                v.vertical,
                ElementaryAxis::TranslateW,
                format!("box.{}.w", v.stage),
            ),
        ] {
            if amp > 0.0 {
                chain.push(Elementary {
                    axis,
                    motion: Motion::Driven(DriveId(first_drive + drives.len())),
                });
                drives.push(NamedDrive {
                    name,
                    drive: Drive::Vibration {
                        amplitude: amp,
                        frequency: v.frequency,
                        phase: 0.0,
                        ramp: v.ramp,
                        stop: Some(v.stop),
                    },
                });
            }
        }
    }
    if chain.is_empty() {
        // a single constant transformation fixes the body
        chain.push(Elementary {
            axis: ElementaryAxis::TranslateU,
            motion: Motion::Constant(0.0),
        });
    }
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for (k, (outline, role)) in outlines.into_iter().enumerate() {
        bodies.push(Body {
            name: BOX_BODIES[k].into(),
            mass: 0.0,
            inertia: 0.0,
            com: Vec2::zeros(),
            surface: Some(ContactSurface {
                outline,
                tag: role.tag(),
            }),
        });
        joints.push(Joint {
            name: format!("{}.joint", BOX_BODIES[k]),
            parent: None,
            child: BodyId(first_body + k),
            chain: chain.clone(),
        });
    }
    BoxParts {
        bodies,
        joints,
        drives,
    }
}
