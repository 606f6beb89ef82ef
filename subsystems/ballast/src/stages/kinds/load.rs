//! The `load` kind: stiffness experiments by force or by displacement.

use super::*;

/// `kind = "load"`: a stiffness experiment on `body`, by force or by displacement, rising
/// linearly over `ramp_time` (s) and then held, `direction = "vertical"` (pressing down) or
/// `"horizontal"` (pushing along +u). By force, the stage's element `load.<stage>` is a body
/// force rising to `force` (N); by displacement, it is a stiff spring-dashpot
/// ([`DisplacementControl`]) that moves the body by `displacement` (m) from where it is at the
/// stage's start, of stiffness `control_stiffness` (N/m; default: `m (omega_c / 4)^2` with `m`
/// the body's mass and `omega_c` the particle–external contact's partial frequency, so that
/// the control is stiff and the step unchanged) and damping ratio 0.5. The element stays in
/// the later stages. The stage writes `force-displacement.csv`; its summary gives the secant
/// and tangent stiffness and the peak resistance ([`crate::stages::stiffness`]). Keys: `body`,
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
