//! The `run` kind on a medium, and the plan of the kinds that run a medium stage.

use super::*;

/// `kind = "run"` on a model with a medium: plain integration recording the medium, ending
/// at rest when `rest` is given. Keys: `rest`, `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct MediumRunKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunKeys {
    #[serde(default)]
    pub(super) rest: Option<RestConfig>,
    #[serde(default)]
    pub(super) windows: Vec<Window>,
}

pub(super) struct MediumPlan {
    pub(super) kind: &'static str,
    pub(super) duration: f64,
    pub(super) rest: Option<RestConfig>,
    pub(super) windows: Vec<Window>,
    pub(super) carried: Option<(Vec<String>, f64)>,
    pub(super) place: Option<(Vec<String>, f64)>,
    pub(super) tool: Option<String>,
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
