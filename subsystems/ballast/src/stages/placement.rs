//! Main-system bodies and the medium's surface: lowering an inserted sleeper onto the
//! grains under it, checking before a tamping phase runs that its tool stays above the box
//! floor, and the outlines a poured grain must stay clear of.

use crate::ballast::Ballast;
use crate::metrics;
use mbs_core::{
    BodyId, Contactable, DofId, ElementaryAxis, Handle, Model, Motion, Simulation, Vec2, kinematics,
};
use mbs_models::{ModelError, RawStage};
use mbs_stages::StageError;
use mbs_stages::chain::ChainContext;

/// The dof that moves `body` vertically: a `w` translation with a dof in its joint's chain.
pub fn vertical_dof(model: &Model, body: BodyId) -> Option<DofId> {
    model.joints[body.0]
        .chain
        .iter()
        .find_map(|e| match (e.axis, e.motion) {
            (ElementaryAxis::TranslateW, Motion::Dof(d)) => Some(d),
            _ => None,
        })
}

// the body's outline in the world at the current configuration
fn world_outline(sim: &Simulation, body: BodyId) -> Vec<Vec2> {
    let frame = sim.main().kinematics()[body.0].frame;
    sim.model().bodies[body.0]
        .surface
        .as_ref()
        .map(|s| {
            s.outline
                .vertices()
                .iter()
                .map(|&v| frame.transform_point(v))
                .collect()
        })
        .unwrap_or_default()
}

/// Moves body `name` vertically so that its lowest outline point is `clearance` (m) above
/// the highest grain under it, at rest.
pub fn place_on_surface(
    sim: &mut Simulation,
    ballast: Handle<Ballast>,
    name: &str,
    clearance: f64,
) -> Result<(), StageError> {
    let model = sim.model().clone();
    let body = model
        .body_id(name)
        .ok_or_else(|| StageError::Config(format!("no body \"{name}\" to place")))?;
    let dof = vertical_dof(&model, body).ok_or_else(|| {
        StageError::Config(format!("body \"{name}\" has no free vertical coordinate"))
    })?;
    let outline = world_outline(sim, body);
    let u0 = outline.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    let u1 = outline
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let low = outline.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let (b, x) = sim.with_coords(ballast);
    let surface = metrics::surface_under(b, x.q, u0, u1).ok_or_else(|| {
        StageError::Config(format!(
            "no grain lies under body \"{name}\" (u from {u0:.3} m to {u1:.3} m): nothing to place it on"
        ))
    })?;
    let lift = surface + clearance - low;
    let dofs: Vec<usize> = (0..model.nq())
        .filter(|&d| model.dofs[d].joint == body.0)
        .collect();
    sim.edit_main(|q, v| {
        q[dof.0] += lift;
        for d in dofs {
            v[d] = 0.0;
        }
    });
    Ok(())
}

/// Checks that `tool`, moved by the drives of the stage `cx` compiles (its `drives` key, run
/// from the stage's start; the other drives held where the stages before left them,
/// assuming each ran its full duration), keeps its outline `clearance` (m) above the box
/// floor (`w = 0`) over the stage's `duration`.
pub fn check_tool_path(
    raw: &RawStage,
    cx: &ChainContext<'_>,
    tool: BodyId,
    duration: f64,
    clearance: f64,
) -> Result<(), ModelError> {
    let model = cx.model;
    let nd = model.drives.len();
    // each drive's own time and whether it is running, stage by stage
    let mut tau = vec![0.0f64; nd];
    let mut running = vec![false; nd];
    let mut prev: Option<&Vec<String>> = None;
    let step = |names: &Vec<String>,
                dur: f64,
                tau: &mut Vec<f64>,
                running: &mut Vec<bool>,
                prev: Option<&Vec<String>>| {
        for (i, d) in model.drives.iter().enumerate() {
            let named = names.contains(&d.name);
            let before = prev.is_some_and(|p| p.contains(&d.name));
            if named {
                if !(running[i] && before) {
                    tau[i] = 0.0;
                }
                running[i] = true;
                tau[i] += dur;
            } else {
                running[i] = false;
            }
        }
    };
    for st in cx.earlier {
        step(&st.drives, st.duration, &mut tau, &mut running, prev);
        prev = Some(&st.drives);
    }
    let names = &cx.common.drives;
    let start: Vec<f64> = model
        .drives
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let continues = running[i] && prev.is_some_and(|p| p.contains(&d.name));
            match (names.contains(&d.name), continues) {
                (true, false) => 0.0,
                _ => tau[i],
            }
        })
        .collect();
    let q0: Vec<f64> = model.dofs.iter().map(|d| d.initial_value).collect();
    let v0 = vec![0.0; q0.len()];
    let outline = model.bodies[tool.0]
        .surface
        .as_ref()
        .map(|s| s.outline.vertices().to_vec())
        .unwrap_or_default();
    let mut kin = Vec::new();
    let samples = 400;
    for k in 0..=samples {
        let s = duration * k as f64 / samples as f64;
        let values: Vec<mbs_core::drive::DriveValue> = model
            .drives
            .iter()
            .enumerate()
            .map(|(i, d)| match names.contains(&d.name) {
                true => d.drive.eval(start[i] + s),
                false => mbs_core::drive::DriveValue {
                    value: d.drive.eval(start[i]).value,
                    ..Default::default()
                },
            })
            .collect();
        kinematics::compute_with_drives(model, &q0, &v0, &values, &mut kin);
        let frame = kin[tool.0].frame;
        let low = outline
            .iter()
            .map(|&v| frame.transform_point(v).y)
            .fold(f64::INFINITY, f64::min);
        if low < clearance {
            return Err(ModelError::InvalidValue {
                at: raw.locate("drives"),
                message: format!(
                    "the tool \"{}\" reaches w = {low:.4} m {s:.3} s into this stage: its path enters the box floor (w = 0; it must stay {clearance} m above it)",
                    model.bodies[tool.0].name
                ),
            });
        }
    }
    Ok(())
}

/// The outlines of the main-system bodies the medium touches (box walls and bottom, sleepers,
/// tools), in the world at the current state (m). The kinematics are evaluated here from the
/// state and the schedule's drive clocks: the main system's cache may hold another
/// configuration right after a restore, and a pour resumed there must see what an
/// uninterrupted one sees.
pub fn world_outlines(sim: &Simulation) -> Vec<Vec<Vec2>> {
    let model = sim.model();
    let main = sim.coords(0);
    let drives = sim.schedule().drive_values(model, sim.time());
    let mut kin = Vec::new();
    kinematics::compute_with_drives(model, main.q, main.v, &drives, &mut kin);
    sim.main()
        .contact_bodies()
        .iter()
        .filter_map(|cb| {
            let frame = kin.get(cb.body.0)?.frame;
            Some(
                cb.outline
                    .vertices()
                    .iter()
                    .map(|&v| frame.transform_point(v))
                    .collect(),
            )
        })
        .collect()
}

/// True when the disk of radius `r` (m) about `c` (m) lies outside the polygon `poly` (world
/// vertices, m) and does not reach its edges; an empty polygon is clear of everything.
pub fn clear_of(poly: &[Vec2], c: Vec2, r: f64) -> bool {
    if poly.is_empty() {
        return true;
    }
    if mbs_core::geometry::point_in_polygon(poly, c) {
        return false;
    }
    let n = poly.len();
    (0..n).all(|k| {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let d = b - a;
        let s = if d.norm_squared() > 0.0 {
            ((c - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + d * s - c).norm() >= r
    })
}
