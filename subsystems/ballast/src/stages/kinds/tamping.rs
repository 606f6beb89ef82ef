//! The `tamping` kind.

use super::*;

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
