//! The `vibrocompaction` kind.

use super::*;

/// `kind = "vibrocompaction"`: the box vibrates, `A sin(omega t)` from the stage's start
/// (see [`crate::stages::vibration`]). Keys: `direction`, `amplitude` (or `horizontal_amplitude`,
/// `vertical_amplitude`), `frequency`, `ramp_cycles`, `windows`; `duration` is required.
#[derive(Clone, Copy, Debug, Default)]
pub struct VibrocompactionKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VibroKeys {
    direction: crate::stages::vibration::Direction,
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
        motion
            .check_ramp(duration)
            .map_err(|(key, m)| invalid(raw, key, m))?;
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
