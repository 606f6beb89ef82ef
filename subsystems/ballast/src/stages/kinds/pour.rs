//! The `pour` kind: its keys checked against the box and compiled into a [`PourStage`]'s
//! plan (the stage itself and the keys' meaning are in [`crate::stages::pour`]).

use super::*;
use crate::bst::GeometryStats;
use crate::stages::pour::{Pour, PourSource, PourStage, largest_grain_radius};

/// `kind = "pour"`: grains fed from a source at a rate; see the module's text for its keys.
#[derive(Clone, Copy, Debug, Default)]
pub struct PourKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PourKeys {
    source: PourSource,
    rate: f64,
    count: usize,
    #[serde(default)]
    speed: f64,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    rest: Option<RestConfig>,
    #[serde(default = "default_bins")]
    bins: usize,
    #[serde(default)]
    windows: Vec<Window>,
}

fn default_bins() -> usize {
    10
}

struct PourPlan {
    duration: f64,
    pour: Pour,
    windows: Vec<Window>,
    stats: GeometryStats,
}

impl StageKind for PourKind {
    fn kind(&self) -> &'static str {
        "pour"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let Some(setup) = cx.loaded.section::<BallastSetup>() else {
            return Ok(None);
        };
        let k: PourKeys = raw.deserialize()?;
        let duration = cx
            .common
            .required_duration(raw, "how long the pour may take (s)")?;
        check_source(raw, setup, &k)?;
        if !(k.rate > 0.0 && k.rate.is_finite()) {
            return Err(invalid(
                raw,
                "rate",
                format!("the rate must be positive, got {} grains/s", k.rate),
            ));
        }
        if k.count == 0 {
            return Err(invalid(
                raw,
                "count",
                "a pour of no grains: give at least 1",
            ));
        }
        let last = (k.count - 1) as f64 / k.rate;
        if last >= duration {
            return Err(invalid(
                raw,
                "count",
                format!(
                    "the last of {} grains at {} grains/s is due {last} s after the start, not within the duration ({duration} s)",
                    k.count, k.rate
                ),
            ));
        }
        if !(k.speed >= 0.0 && k.speed.is_finite()) {
            return Err(invalid(
                raw,
                "speed",
                format!("the speed must be 0 or more, got {} m/s", k.speed),
            ));
        }
        if let Some(f) = &setup.params.feeding
            && k.source.w > f.drop_height
            && k.speed == 0.0
        {
            return Err(invalid(
                raw,
                "speed",
                format!(
                    "the source (w = {} m) is above the feeding's drop height ({} m), where grains feel no gravity: give a positive speed",
                    k.source.w, f.drop_height
                ),
            ));
        }
        if k.bins == 0 {
            return Err(invalid(
                raw,
                "bins",
                "a profile of no bins: give at least 1",
            ));
        }
        check_windows(raw, &k.windows)?;
        Ok(Some(Box::new(PourPlan {
            duration,
            pour: Pour {
                source: k.source,
                rate: k.rate,
                count: k.count,
                speed: k.speed,
                seed: k.seed.unwrap_or(setup.params.seed.wrapping_add(1)),
                rest: k.rest,
                bins: k.bins,
            },
            windows: k.windows,
            stats: setup.stats.clone(),
        })))
    }
}

// the source, with the largest grain, inside the box's interior
fn check_source(raw: &RawStage, setup: &BallastSetup, k: &PourKeys) -> Result<(), ModelError> {
    let s = k.source;
    for (key, x) in [
        ("source.u", s.u),
        ("source.w", s.w),
        ("source.width", s.width),
    ] {
        if !x.is_finite() {
            return Err(invalid(
                raw,
                key,
                format!("{x} is not a finite number of metres"),
            ));
        }
    }
    if s.width < 0.0 {
        return Err(invalid(
            raw,
            "source.width",
            format!(
                "the source's width must be 0 (a point) or more, got {} m",
                s.width
            ),
        ));
    }
    let r = largest_grain_radius(&setup.stats);
    let interior = setup.params.interior();
    let half = 0.5 * (interior.u_hi - interior.u_lo);
    let height = interior.top - interior.bottom;
    let (u0, u1) = (s.u - 0.5 * s.width - r, s.u + 0.5 * s.width + r);
    let (key, inside) = if u0 < -half || u1 > half {
        ("source.u", false)
    } else if s.w - r < 0.0 || s.w + r > height {
        ("source.w", false)
    } else {
        ("", true)
    };
    if inside {
        return Ok(());
    }
    Err(invalid(
        raw,
        key,
        format!(
            "the source (u from {} to {} m, w = {} m) with grains of up to {r} m bounding radius reaches outside the box (u from {} to {half} m, w from 0 to {} m)",
            s.u - 0.5 * s.width,
            s.u + 0.5 * s.width,
            s.w,
            -half,
            height
        ),
    ))
}

impl StagePlan for PourPlan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn stage(&self, sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        let stage = PourStage::new(
            sim,
            medium(sim)?,
            &self.stats,
            self.pour.clone(),
            self.windows.clone(),
        )?;
        Ok(Box::new(stage))
    }
}
