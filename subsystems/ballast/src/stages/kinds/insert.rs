//! The `insert` kind.

use super::*;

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
