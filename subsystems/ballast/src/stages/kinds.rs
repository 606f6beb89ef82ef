//! The Ballast subsystem's stage kinds for a chain of stages in a model file: `fill`,
//! `vibrocompaction`, `run`, `insert`, `load`, `tamping`, `pour` ([`super::pour`]), and the
//! manual's tools `add_particles` and `shift_particles` ([`super::tools`]) ([`kinds`]
//! registers them).
//! Each compiles its `[[stages]]` entry, checked against the model, into a plan that the
//! chain runner ([`mbs_stages::run_chain`]) runs; every kind but the fill runs a
//! [`MediumStage`].

use super::medium::{CarriedWeight, LoadControl, LoadProbe, MediumStage};
use super::placement::{check_tool_path, place_on_surface, vertical_dof};
use super::vibration::MotionKeys;
use crate::ballast::Ballast;
use crate::config::RestConfig;
use crate::config::SurfaceRole;
use crate::metrics::Window;
use crate::section::BallastSetup;
use crate::stages::Fill;
use mbs_core::force::{BodyForce, DisplacementControl, ForceFrame};
use mbs_core::{BodyId, Drive, ForceSlot, Model, ModelParts, Port, Simulation, Vec2};
use mbs_models::{ModelError, RawStage};
use mbs_stages::chain::{ChainContext, StageKind, StageKinds, StagePlan};
use mbs_stages::{Stage, StageError};
use serde::Deserialize;
use std::sync::Arc;

/// The generic kinds with the Ballast subsystem's kinds added (its `run` records the
/// medium; a model without a `[ballast]` section gets the plain run).
pub fn kinds() -> StageKinds {
    StageKinds::generic()
        .with(FillKind)
        .with(VibrocompactionKind)
        .with(MediumRunKind)
        .with(InsertKind)
        .with(LoadKind)
        .with(TampingKind)
        .with(super::tools::AddParticlesKind)
        .with(super::tools::ShiftParticlesKind)
        .with(super::pour::PourKind)
}

pub(super) fn invalid(raw: &RawStage, key: &str, message: impl Into<String>) -> ModelError {
    ModelError::InvalidValue {
        at: raw.locate(key),
        message: message.into(),
    }
}

pub(super) fn check_windows(raw: &RawStage, windows: &[Window]) -> Result<(), ModelError> {
    for w in windows {
        w.validate()
            .map_err(|m| invalid(raw, "windows", format!("window \"{}\": {m}", w.name)))?;
    }
    Ok(())
}

pub(super) fn medium(sim: &Simulation) -> Result<mbs_core::Handle<Ballast>, StageError> {
    sim.find::<Ballast>()
        .ok_or_else(|| StageError::Config("the simulation has no Ballast medium".into()))
}

fn body_named(raw: &RawStage, key: &str, model: &Model, name: &str) -> Result<BodyId, ModelError> {
    model
        .body_id(name)
        .ok_or_else(|| ModelError::UnknownReference {
            at: raw.locate(key),
            what: "body",
            name: name.into(),
            known: model.bodies.iter().map(|b| b.name.clone()).collect(),
        })
}

// ---- fill -------------------------------------------------------------------------------

/// `kind = "fill"`: the generated medium falls into its box until it is at rest; the first
/// stage. Keys: `rest = { max_speed, hold_time }` (default `[ballast.rest]`); its duration
/// defaults to `[integrator].end_time`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FillKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FillKeys {
    #[serde(default)]
    rest: Option<RestConfig>,
}

struct FillPlan {
    duration: f64,
    rest: Option<RestConfig>,
}

impl StageKind for FillKind {
    fn kind(&self) -> &'static str {
        "fill"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        if cx.loaded.section::<BallastSetup>().is_none() {
            return Ok(None);
        }
        let keys: FillKeys = raw.deserialize()?;
        if cx.index != 0 {
            return Err(invalid(
                raw,
                "kind",
                "a fill starts from the medium generated at t = 0: it must be the first stage",
            ));
        }
        Ok(Some(Box::new(FillPlan {
            duration: cx.common.duration.unwrap_or(cx.loaded.options.end_time),
            rest: keys.rest,
        })))
    }
}

impl StagePlan for FillPlan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        let mut f = Fill::new(sim).map_err(|e| StageError::Config(e.to_string()))?;
        if let Some(r) = &self.rest {
            f = f.with_rest(r.clone());
        }
        Ok(Box::new(f))
    }
}

// ---- vibrocompaction ----------------------------------------------------------------------

/// `kind = "vibrocompaction"`: the box vibrates, `A sin(omega t)` from the stage's start
/// (see [`super::vibration`]). Keys: `direction`, `amplitude` (or `horizontal_amplitude`,
/// `vertical_amplitude`), `frequency`, `ramp_cycles`, `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct VibrocompactionKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VibroKeys {
    direction: super::vibration::Direction,
    #[serde(default)]
    amplitude: Option<f64>,
    #[serde(default)]
    horizontal_amplitude: Option<f64>,
    #[serde(default)]
    vertical_amplitude: Option<f64>,
    frequency: f64,
    #[serde(default)]
    ramp_cycles: f64,
    #[serde(default)]
    windows: Vec<Window>,
}

struct VibroPlan {
    duration: f64,
    drives: Vec<String>,
    windows: Vec<Window>,
    extra: serde_json::Map<String, serde_json::Value>,
}

impl StageKind for VibrocompactionKind {
    fn kind(&self) -> &'static str {
        "vibrocompaction"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let Some(setup) = cx.loaded.section::<BallastSetup>() else {
            return Ok(None);
        };
        if setup.params.box_.is_none() {
            return Err(invalid(
                raw,
                "",
                "a vibrocompaction stage moves the hard box, and this medium lies in a [ballast.container] of the model's own bodies: move them by their joints and drives in a `run` stage instead",
            ));
        }
        let k: VibroKeys = raw.deserialize()?;
        let motion = MotionKeys {
            direction: k.direction,
            amplitude: k.amplitude,
            horizontal_amplitude: k.horizontal_amplitude,
            vertical_amplitude: k.vertical_amplitude,
            frequency: k.frequency,
            ramp_cycles: k.ramp_cycles,
        };
        motion.check().map_err(|(key, m)| invalid(raw, key, m))?;
        check_windows(raw, &k.windows)?;
        let duration = cx
            .common
            .required_duration(raw, "how long the box vibrates (s)")?;
        let v = motion
            .box_vibration(&raw.name, duration)
            .ok_or_else(|| invalid(raw, "", "the vibration does not read"))?;
        let omega = 2.0 * std::f64::consts::PI * v.frequency;
        let g = cx.model.gravity.norm();
        let mut extra = serde_json::Map::new();
        let mut put = |key: &str, x: f64| {
            extra.insert(key.into(), serde_json::json!(x));
        };
        put("frequency_Hz", v.frequency);
        put("horizontal_amplitude_m", v.horizontal);
        put("vertical_amplitude_m", v.vertical);
        put(
            "peak_acceleration_horizontal_g",
            v.horizontal * omega * omega / g,
        );
        put(
            "peak_acceleration_vertical_g",
            v.vertical * omega * omega / g,
        );
        put("ramp_s", v.ramp);
        // the box's speed jumps by A omega at the start without a ramp
        let jump = if v.ramp > 0.0 {
            0.0
        } else {
            omega * v.horizontal.hypot(v.vertical)
        };
        put("velocity_jump_m_s", jump);
        put("vibration_stop_s", v.stop);
        Ok(Some(Box::new(VibroPlan {
            duration,
            drives: v.drive_names(),
            windows: k.windows,
            extra,
        })))
    }
}

impl StagePlan for VibroPlan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn drives(&self) -> Vec<String> {
        self.drives.clone()
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        let mut s = MediumStage::new("vibrocompaction", sim, medium(sim)?, self.windows.clone());
        s.extra = self.extra.clone();
        Ok(Box::new(s))
    }
}

// ---- run --------------------------------------------------------------------------------

/// `kind = "run"` on a model with a medium: plain integration recording the medium, ending
/// at rest when `rest` is given. Keys: `rest`, `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct MediumRunKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunKeys {
    #[serde(default)]
    rest: Option<RestConfig>,
    #[serde(default)]
    windows: Vec<Window>,
}

struct MediumPlan {
    kind: &'static str,
    duration: f64,
    rest: Option<RestConfig>,
    windows: Vec<Window>,
    carried: Option<(Vec<String>, f64)>,
    place: Option<(Vec<String>, f64)>,
    tool: Option<String>,
}

impl StageKind for MediumRunKind {
    fn kind(&self) -> &'static str {
        "run"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        if cx.loaded.section::<BallastSetup>().is_none() {
            return Ok(None);
        }
        let k: RunKeys = raw.deserialize()?;
        check_windows(raw, &k.windows)?;
        Ok(Some(Box::new(MediumPlan {
            kind: "run",
            duration: cx.common.required_duration(
                raw,
                "a run stage ends at its duration (s), or at rest before it",
            )?,
            rest: k.rest,
            windows: k.windows,
            carried: None,
            place: None,
            tool: None,
        })))
    }
}

impl StagePlan for MediumPlan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn begin(&self, sim: &mut Simulation) -> Result<(), StageError> {
        if let Some((bodies, clearance)) = &self.place {
            let b = medium(sim)?;
            for name in bodies {
                place_on_surface(sim, b, name, *clearance)?;
            }
        }
        Ok(())
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        let mut s = MediumStage::new(self.kind, sim, medium(sim)?, self.windows.clone());
        s.rest = self.rest.clone();
        if let Some((bodies, fraction)) = &self.carried {
            let ids = bodies
                .iter()
                .map(|n| {
                    sim.model()
                        .body_id(n)
                        .ok_or_else(|| StageError::Config(format!("no body \"{n}\"")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            s.carried = Some(CarriedWeight {
                bodies: ids,
                fraction: *fraction,
            });
        }
        if let Some(tool) = &self.tool {
            s.tool = Some(
                sim.model()
                    .body_id(tool)
                    .ok_or_else(|| StageError::Config(format!("no tool \"{tool}\"")))?,
            );
            s.extra.insert("tool".into(), serde_json::json!(tool));
        }
        Ok(Box::new(s))
    }
}

// ---- insert -----------------------------------------------------------------------------

/// `kind = "insert"`: the stage's `bodies` (sleepers, tools) join the model, placed as
/// given or lowered onto the surface, and the stage runs until the medium carries
/// `weight_fraction` of their weight and is at rest. Keys: `place` (`"on_surface"`, the
/// default, or `"as_given"`), `clearance` (m above the highest grain under the body,
/// default 1 mm), `weight_fraction` (default 1), `rest` (default `[ballast.rest]`),
/// `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct InsertKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InsertKeys {
    #[serde(default = "on_surface")]
    place: String,
    #[serde(default = "default_clearance")]
    clearance: f64,
    #[serde(default = "one")]
    weight_fraction: f64,
    #[serde(default)]
    rest: Option<RestConfig>,
    #[serde(default)]
    windows: Vec<Window>,
}

fn on_surface() -> String {
    "on_surface".into()
}
fn default_clearance() -> f64 {
    1e-3
}
fn one() -> f64 {
    1.0
}

impl StageKind for InsertKind {
    fn kind(&self) -> &'static str {
        "insert"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let Some(setup) = cx.loaded.section::<BallastSetup>() else {
            return Ok(None);
        };
        let k: InsertKeys = raw.deserialize()?;
        if raw.bodies.is_empty() {
            return Err(invalid(
                raw,
                "",
                "an insert stage adds bodies: give `bodies = [\"sleeper\"]`",
            ));
        }
        let on = match k.place.as_str() {
            "on_surface" => true,
            "as_given" => false,
            other => {
                return Err(invalid(
                    raw,
                    "place",
                    format!("`place` is \"on_surface\" or \"as_given\", not \"{other}\""),
                ));
            }
        };
        if !(k.clearance >= 0.0 && k.clearance.is_finite()) {
            return Err(invalid(
                raw,
                "clearance",
                format!("the clearance must be 0 or more, got {} m", k.clearance),
            ));
        }
        if !(k.weight_fraction > 0.0 && k.weight_fraction <= 1.0) {
            return Err(invalid(
                raw,
                "weight_fraction",
                format!(
                    "a fraction of the weight in (0, 1], got {}",
                    k.weight_fraction
                ),
            ));
        }
        for name in &raw.bodies {
            let id = body_named(raw, "bodies", cx.model, name)?;
            if cx.model.bodies[id.0].surface.is_none() {
                return Err(invalid(
                    raw,
                    "bodies",
                    format!("body \"{name}\" has no outline: the medium cannot carry it"),
                ));
            }
            if on && vertical_dof(cx.model, id).is_none() {
                return Err(invalid(
                    raw,
                    "place",
                    format!(
                        "body \"{name}\" has no free vertical coordinate (a `tc`/`tt` w with a dof) to lower it onto the surface; use place = \"as_given\""
                    ),
                ));
            }
        }
        check_windows(raw, &k.windows)?;
        let rest = k.rest.unwrap_or_else(|| setup.params.rest.clone());
        Ok(Some(Box::new(InsertPlan {
            support: (k.weight_fraction < 1.0).then_some(1.0 - k.weight_fraction),
            stage_name: raw.name.clone(),
            inner: MediumPlan {
                kind: "insert",
                duration: cx.common.required_duration(
                    raw,
                    "the longest the inserted bodies may take to settle (s)",
                )?,
                rest: Some(rest),
                windows: k.windows,
                carried: Some((raw.bodies.clone(), k.weight_fraction * 0.99)),
                place: on.then(|| (raw.bodies.clone(), k.clearance)),
                tool: None,
            },
        })))
    }
}

struct InsertPlan {
    inner: MediumPlan,
    // the fraction of the weight a crane holds, as an upward force on each body
    support: Option<f64>,
    stage_name: String,
}

impl StagePlan for InsertPlan {
    fn duration(&self) -> f64 {
        self.inner.duration
    }

    fn model_parts(&self, model: &Model) -> Option<ModelParts> {
        let share = self.support?;
        let bodies = &self.inner.carried.as_ref()?.0;
        let g = model.gravity;
        let forces = bodies
            .iter()
            .filter_map(|n| {
                let id = model.body_id(n)?;
                Some(ForceSlot {
                    name: format!("support.{}.{n}", self.stage_name),
                    ports: vec![Port::Body(id)],
                    element: Arc::new(BodyForce {
                        force: -g * model.bodies[id.0].mass * share,
                        moment: 0.0,
                        point: Vec2::zeros(),
                        frame: ForceFrame::World,
                        drive: None,
                    }),
                })
            })
            .collect();
        Some(ModelParts {
            forces,
            ..Default::default()
        })
    }

    fn begin(&self, sim: &mut Simulation) -> Result<(), StageError> {
        self.inner.begin(sim)
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        self.inner.stage(sim)
    }
}

// ---- load -------------------------------------------------------------------------------

/// `kind = "load"`: a stiffness experiment on `body`, by force or by displacement, rising
/// linearly over `ramp_time` (s) and then held, `direction = "vertical"` (pressing down) or
/// `"horizontal"` (pushing along +u). By force, the stage's element `load.<stage>` is a body
/// force rising to `force` (N); by displacement, it is a stiff spring-dashpot
/// ([`DisplacementControl`]) that moves the body by `displacement` (m) from where it is at the
/// stage's start, of stiffness `control_stiffness` (N/m; default: `m (omega_c / 4)^2` with `m`
/// the body's mass and `omega_c` the particle–external contact's partial frequency, so that
/// the control is stiff and the step unchanged) and damping ratio 0.5. The element stays in
/// the later stages. The stage writes `force-displacement.csv`; its summary gives the secant
/// and tangent stiffness and the peak resistance ([`super::stiffness`]). Keys: `body`,
/// `direction`, `force` or `displacement`, `ramp_time`, `control_stiffness`,
/// `max_displacement` (m, ends the stage), `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LoadKeys {
    body: String,
    direction: String,
    #[serde(default)]
    force: Option<f64>,
    #[serde(default)]
    displacement: Option<f64>,
    ramp_time: f64,
    #[serde(default)]
    control_stiffness: Option<f64>,
    #[serde(default)]
    max_displacement: Option<f64>,
    #[serde(default)]
    windows: Vec<Window>,
}

struct LoadPlan {
    duration: f64,
    body: String,
    direction: Vec2,
    control: LoadControl,
    ramp_time: f64,
    max_displacement: Option<f64>,
    windows: Vec<Window>,
    element: String,
}

fn positive(raw: &RawStage, key: &str, x: f64, unit: &str) -> Result<f64, ModelError> {
    if x > 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(invalid(
            raw,
            key,
            format!("must be positive, got {x} {unit}"),
        ))
    }
}

impl StageKind for LoadKind {
    fn kind(&self) -> &'static str {
        "load"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let Some(setup) = cx.loaded.section::<BallastSetup>() else {
            return Ok(None);
        };
        let k: LoadKeys = raw.deserialize()?;
        let id = body_named(raw, "body", cx.model, &k.body)?;
        if cx.model.is_prescribed(id) {
            return Err(invalid(
                raw,
                "body",
                format!(
                    "body \"{}\" has no degree of freedom: a load cannot move it",
                    k.body
                ),
            ));
        }
        let direction = match k.direction.as_str() {
            "vertical" => Vec2::new(0.0, -1.0),
            "horizontal" => Vec2::new(1.0, 0.0),
            other => {
                return Err(invalid(
                    raw,
                    "direction",
                    format!("`direction` is \"vertical\" or \"horizontal\", not \"{other}\""),
                ));
            }
        };
        let duration = cx
            .common
            .required_duration(raw, "how long the load acts (s)")?;
        if !(k.ramp_time > 0.0 && k.ramp_time <= duration) {
            return Err(invalid(
                raw,
                "ramp_time",
                format!(
                    "the ramp must last between 0 and the duration ({duration} s), got {} s",
                    k.ramp_time
                ),
            ));
        }
        let control = match (k.force, k.displacement) {
            (Some(f), None) => LoadControl::Force {
                magnitude: positive(raw, "force", f, "N")?,
            },
            (None, Some(d)) => {
                let d = positive(raw, "displacement", d, "m")?;
                let mass = cx.model.bodies[id.0].mass;
                let omega = setup
                    .params
                    .pair(Some(SurfaceRole::External))
                    .k_c()
                    .unwrap_or(0.0);
                let stiffness = match k.control_stiffness {
                    Some(c) => positive(raw, "control_stiffness", c, "N/m")?,
                    None if omega > 0.0 && mass > 0.0 => mass * (0.25 * omega).powi(2),
                    None => {
                        return Err(invalid(
                            raw,
                            "control_stiffness",
                            "give `control_stiffness` (N/m): the contacts have manual constants or the body no mass",
                        ));
                    }
                };
                LoadControl::Displacement(DisplacementControl {
                    direction,
                    displacement: Drive::Ramp {
                        start: 0.0,
                        end: k.ramp_time,
                        from: 0.0,
                        to: d,
                    },
                    stiffness,
                    damping: (stiffness * mass).sqrt(),
                })
            }
            _ => {
                return Err(invalid(
                    raw,
                    "",
                    "give either `force` (N) or `displacement` (m), not both",
                ));
            }
        };
        if let Some(d) = k.max_displacement {
            positive(raw, "max_displacement", d, "m")?;
        }
        check_windows(raw, &k.windows)?;
        Ok(Some(Box::new(LoadPlan {
            duration,
            body: k.body,
            direction,
            control,
            ramp_time: k.ramp_time,
            max_displacement: k.max_displacement,
            windows: k.windows,
            element: format!("load.{}", raw.name),
        })))
    }
}

impl StagePlan for LoadPlan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn model_parts(&self, model: &Model) -> Option<ModelParts> {
        let id = model.body_id(&self.body)?;
        let element: Arc<dyn mbs_core::ForceElement> = match &self.control {
            LoadControl::Force { magnitude } => Arc::new(BodyForce {
                force: self.direction * *magnitude,
                moment: 0.0,
                point: Vec2::zeros(),
                frame: ForceFrame::World,
                drive: Some(Drive::Ramp {
                    start: 0.0,
                    end: self.ramp_time,
                    from: 0.0,
                    to: 1.0,
                }),
            }),
            LoadControl::Displacement(c) => Arc::new(c.clone()),
        };
        Some(ModelParts {
            forces: vec![ForceSlot {
                name: self.element.clone(),
                ports: vec![Port::Body(id)],
                element,
            }],
            ..Default::default()
        })
    }

    // a displacement control starts from where the body is
    fn begin(&self, sim: &mut Simulation) -> Result<(), StageError> {
        if let LoadControl::Displacement(_) = self.control {
            let model = sim.model().clone();
            let (body, force) = self.ids(&model)?;
            let p = sim.main().kinematics()[body.0].com;
            sim.set_force_state(force, &[p.x, p.y])
                .map_err(|e| StageError::Config(e.to_string()))?;
        }
        Ok(())
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        let (body, force) = self.ids(sim.model())?;
        let s = MediumStage::new("load", sim, medium(sim)?, self.windows.clone()).with_load(
            sim,
            LoadProbe {
                body,
                direction: self.direction,
                force,
                ramp_time: self.ramp_time,
                control: self.control.clone(),
                max_displacement: self.max_displacement,
            },
        );
        Ok(Box::new(s))
    }
}

impl LoadPlan {
    fn ids(&self, model: &Model) -> Result<(BodyId, usize), StageError> {
        let body = model
            .body_id(&self.body)
            .ok_or_else(|| StageError::Config(format!("no body \"{}\"", self.body)))?;
        let force = model
            .force_index(&self.element)
            .ok_or_else(|| StageError::Config(format!("no force element \"{}\"", self.element)))?;
        Ok((body, force))
    }
}

// ---- tamping ----------------------------------------------------------------------------

/// `kind = "tamping"`: a phase of a tamping cycle (penetration, squeeze, vibration, lift):
/// the stage's drives move the `tool`, checked before anything runs to stay
/// `floor_clearance` (m, default 1 cm) above the box floor. The stage records the largest
/// contact force of the medium on the tool and reports it as `tool_peak_force_N` (with
/// `tool_peak_at_s`, when it occurred). Keys: `tool`, `floor_clearance`, `windows`;
/// `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct TampingKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TampingKeys {
    tool: String,
    #[serde(default = "default_floor_clearance")]
    floor_clearance: f64,
    #[serde(default)]
    windows: Vec<Window>,
}

fn default_floor_clearance() -> f64 {
    0.01
}

impl StageKind for TampingKind {
    fn kind(&self) -> &'static str {
        "tamping"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        if cx.loaded.section::<BallastSetup>().is_none() {
            return Ok(None);
        }
        let k: TampingKeys = raw.deserialize()?;
        let id = body_named(raw, "tool", cx.model, &k.tool)?;
        if cx.model.bodies[id.0].surface.is_none() {
            return Err(invalid(
                raw,
                "tool",
                format!("the tool \"{}\" has no outline", k.tool),
            ));
        }
        let duration = cx
            .common
            .required_duration(raw, "how long the phase lasts (s)")?;
        check_windows(raw, &k.windows)?;
        check_tool_path(raw, cx, id, duration, k.floor_clearance)?;
        Ok(Some(Box::new(MediumPlan {
            kind: "tamping",
            duration,
            rest: None,
            windows: k.windows,
            carried: None,
            place: None,
            tool: Some(k.tool),
        })))
    }
}
