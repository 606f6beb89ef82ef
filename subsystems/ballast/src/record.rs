//! The medium's frames for recordings (`mbs_stages::recording`): every particle's id,
//! fraction, vertex count, pose, velocity, acceleration and force factor, the main-system
//! bodies' poses and, when asked, the contact network with its normal forces.
//!
//! The acceleration is the one the integration method computed at the frame's state (velocity
//! Verlet and the implicit methods; symplectic Euler keeps that of the step's start, the
//! method's own), or zero before the first step.

use crate::ballast::{Ballast, BodyRef};
use crate::metrics::{self, Window};
use crate::shape::ShapeKind;
use mbs_core::Simulation;
use mbs_core::Vec2;
use mbs_io::record::{AreaKind, AreaRecord, ContactRecord, Frame, RecordHeader, ShapeRecord};
use mbs_stages::recording::FrameSource;

/// The frames of the simulation's medium.
#[derive(Clone, Copy, Debug, Default)]
pub struct MediumFrames;

fn medium(sim: &Simulation) -> Option<mbs_core::Handle<Ballast>> {
    sim.find::<Ballast>()
}

impl FrameSource for MediumFrames {
    fn header(&self, sim: &Simulation) -> RecordHeader {
        RecordHeader {
            model: sim.model().name.clone(),
            plane: sim.model().plane.to_string(),
            thickness: medium(sim).map_or(1.0, |h| sim.get(h).params().thickness),
            bodies: sim.model().bodies.iter().map(|b| b.name.clone()).collect(),
            outlines: sim
                .model()
                .bodies
                .iter()
                .map(|b| {
                    b.surface.as_ref().map_or_else(Vec::new, |s| {
                        s.outline.vertices().iter().map(|v| [v.x, v.y]).collect()
                    })
                })
                .collect(),
        }
    }

    fn frame(&self, sim: &Simulation, stage: &str, contacts: bool) -> Frame {
        let bodies = sim
            .main()
            .kinematics()
            .iter()
            .map(|k| [k.frame.pos.x, k.frame.pos.y, k.frame.angle])
            .collect();
        let mut f = Frame {
            t: sim.time(),
            step: sim.state().stats.steps,
            stage: stage.into(),
            bodies,
            ..Default::default()
        };
        let Some(h) = medium(sim) else {
            return f;
        };
        let r = sim.range(h.index());
        let (b, x) = sim.with_coords(h);
        let acc = sim.state().history.accel.as_ref().map(|a| &a[r]);
        let triple = |v: &[f64], i: usize| [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
        f.id = b.info().iter().map(|p| p.id).collect();
        f.fraction = b.info().iter().map(|p| p.fraction).collect();
        f.vertices = b
            .shapes()
            .iter()
            .map(|s| match s.kind {
                ShapeKind::Disk => 0,
                ShapeKind::Polygon => s.vertices().len() as u16,
            })
            .collect();
        f.pose = (0..b.len()).map(|i| triple(x.q, i)).collect();
        f.velocity = (0..b.len()).map(|i| triple(x.v, i)).collect();
        f.acceleration = (0..b.len())
            .map(|i| acc.map_or([0.0; 3], |a| triple(a, i)))
            .collect();
        f.force_factor = b.force_factor();
        f.areas.extend(occupied_area(sim, h));
        if contacts {
            let id = |r: BodyRef| match r {
                BodyRef::Particle(i) => i,
                BodyRef::Body(k) => u32::MAX - k,
            };
            f.contacts = b
                .contacts()
                .iter()
                .zip(b.contact_forces())
                .filter(|(_, r)| r.law.normal > 0.0)
                .map(|(c, r)| ContactRecord {
                    a: id(c.v),
                    b: id(c.e),
                    normal_force: r.law.normal,
                })
                .collect();
        }
        f
    }

    fn shape(&self, sim: &Simulation, i: usize) -> ShapeRecord {
        let Some(h) = medium(sim) else {
            return ShapeRecord::Disk { radius: 0.0 };
        };
        let s = &sim.get(h).shapes()[i];
        match s.kind {
            ShapeKind::Disk => ShapeRecord::Disk { radius: s.radius },
            ShapeKind::Polygon => ShapeRecord::Polygon {
                radius: s.radius,
                vertices: s.vertices().iter().map(|v| [v.x, v.y]).collect(),
            },
        }
    }
}

/// The area the medium `h` occupies now, `S` of its global porosity: the columns of its top
/// surface between the box's bottom and the envelope, as one staircase outline (world, m,
/// counter-clockwise). `None` for a medium without particles in the box.
pub fn occupied_area(sim: &Simulation, h: mbs_core::Handle<Ballast>) -> Option<AreaRecord> {
    let frame = metrics::box_frame(sim, h);
    let (b, x) = sim.with_coords(h);
    let top = metrics::top_surface(b, x.q, (frame.u_lo, frame.u_hi), frame.bottom)?;
    let surface = top.surface;
    let (first, last) = (surface.first()?, surface.last()?);
    let half = 0.5 * top.dx;
    let bottom = frame.bottom;
    // counter-clockwise: along the bottom to the right, then back to the left over the
    // columns' tops, a step at every column edge
    let mut outline = vec![[first.0 - half, bottom], [last.0 + half, bottom]];
    for &(u, top) in surface.iter().rev() {
        outline.push([u + half, bottom + top]);
        outline.push([u - half, bottom + top]);
    }
    Some(AreaRecord {
        kind: AreaKind::Occupied,
        name: "occupied".into(),
        outline,
    })
}

/// The porosity windows of a stage where the box puts them now (world rectangles, m).
pub fn window_areas(
    sim: &Simulation,
    h: mbs_core::Handle<Ballast>,
    windows: &[Window],
) -> Vec<AreaRecord> {
    let frame = metrics::box_frame(sim, h);
    windows
        .iter()
        .map(|w| {
            let (lo, hi): (Vec2, Vec2) = w.world(&frame);
            AreaRecord {
                kind: AreaKind::Window,
                name: w.name.clone(),
                outline: vec![[lo.x, lo.y], [hi.x, lo.y], [hi.x, hi.y], [lo.x, hi.y]],
            }
        })
        .collect()
}

/// The picture of the state as a recording's frame would show it (a stage's `final.png`):
/// the particles coloured as `colouring` says on the state's own scales, the main-system
/// bodies, the occupied area and the stage's `areas` (its porosity windows) marked when
/// `mark_areas`, `stage` in the caption; PNG bytes `width` pixels wide. An error when there
/// is nothing to draw.
pub fn still_png(
    sim: &Simulation,
    stage: &str,
    areas: &[AreaRecord],
    colouring: &mbs_io::record::colour::Colouring,
    width: u32,
    mark_areas: bool,
) -> Result<Vec<u8>, mbs_io::IoError> {
    let source = MediumFrames;
    let header = source.header(sim);
    let mut frame = source.frame(sim, stage, false);
    frame.areas.extend_from_slice(areas);
    let index: std::collections::HashMap<u64, usize> = frame
        .id
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, i))
        .collect();
    let shape = |id: u64| index.get(&id).map(|&i| source.shape(sim, i));
    let canvas = mbs_io::record::still(&header, &shape, &frame, colouring, width, mark_areas)
        .ok_or_else(|| mbs_io::IoError::Picture {
            message: format!("the state of stage {stage:?} holds nothing to draw"),
        })?;
    canvas.png()
}
