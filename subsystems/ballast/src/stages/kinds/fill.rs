//! The `fill` kind.

use super::*;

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
