//! The step a scene really allows, measured: the largest fixed step at which a fill of the
//! scene still comes to rest with the pile its automatic step gives.
//!
//! A step can be too large without the run blowing up: the grains keep rattling and never come
//! to rest, or the contacts sink deeper, or the pile settles looser. So a step passes when its
//! fill comes to rest within `--time` and its pile matches the reference (the automatic
//! step's) within the scatter that a change of step gives anyway: packing fraction within
//! 0.01, coordination within 0.2, top level within half a mean grain diameter, and no contact
//! deeper than 2 % of a grain. The search tries the automatic step times 1.5, 2, 2.5, ...
//! until one fails (at most 8), then halves the interval between the last pass and the first
//! failure three times. Chaos makes the verdict near the limit noisy: the figure is the
//! largest step that passed below the first failure, not a proof that every smaller one does.
//!
//! A model file (`*.toml` with a `[ballast]` section) is searched the same way through `ballast
//! fill` runs of its own (`--step H --allow-unstable-step`, one thread, into a folder per step
//! under `--search-dir`); its depth is not checked (the fill's summary does not give it) and
//! its wall time is the whole command's.

use super::{BenchResult, PileEnd, child_run};
use crate::cli::BenchArgs;
use anyhow::{Context, Result, bail};
use mbs_ballast::stages::{FillReport, FillStop};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One fill of the search: its step, its cost and its pile.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FillRun {
    /// The step (s).
    pub step: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Model time at the end (s).
    pub model_seconds: f64,
    /// Wall time (s).
    pub wall_seconds: f64,
    /// The pile at the end.
    pub end: PileEnd,
}

impl From<BenchResult> for FillRun {
    fn from(r: BenchResult) -> Self {
        FillRun {
            step: r.step,
            steps: r.steps,
            model_seconds: r.model_seconds,
            wall_seconds: r.wall_seconds,
            end: r.end,
        }
    }
}

/// One tried step and its verdict.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Trial {
    /// The run's figures.
    pub run: FillRun,
    /// `None` when it passed, else why it failed.
    pub failed: Option<String>,
}

/// The result of a search on one scene or model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StepSearch {
    /// Scene name or model file.
    pub scene: String,
    /// The automatic step (s) and its fill: the reference.
    pub reference: FillRun,
    /// Every fixed step tried, in the order tried.
    pub trials: Vec<Trial>,
    /// The largest step that passed (s): at least the automatic one.
    pub largest_passing: f64,
}

/// Why `run` does not give the reference's pile, or `None` when it does.
pub fn verdict(reference: &FillRun, run: &FillRun) -> Option<String> {
    let (a, b) = (&reference.end, &run.end);
    if b.at_rest.is_none() {
        return Some(format!(
            "not at rest by {} s (largest speed {:.3e} m/s)",
            run.model_seconds, b.max_speed
        ));
    }
    if (b.packing_fraction - a.packing_fraction).abs() > 0.01 {
        return Some(format!(
            "packing {:.4} against {:.4}",
            b.packing_fraction, a.packing_fraction
        ));
    }
    if (b.coordination - a.coordination).abs() > 0.2 {
        return Some(format!(
            "coordination {:.2} against {:.2}",
            b.coordination, a.coordination
        ));
    }
    if (b.top_level - a.top_level).abs() > 0.5 * a.mean_diameter {
        return Some(format!(
            "top level {:.4} m against {:.4} m",
            b.top_level, a.top_level
        ));
    }
    if b.max_depth_ratio > 0.02 {
        return Some(format!(
            "a contact {:.1} % of a grain deep",
            100.0 * b.max_depth_ratio
        ));
    }
    None
}

/// Searches the largest passing step of scene `name` (one thread, each run a fill in a child
/// process of `exe`), printing each trial as it ends.
pub fn find_step(exe: &Path, name: &str, args: &BenchArgs) -> Result<StepSearch> {
    let fill = |step: Option<f64>| -> Result<FillRun> {
        let mut a = args.clone();
        a.until_rest = true;
        a.step = step;
        Ok(child_run(exe, name, &a, 1)?.into())
    };
    search(name, args.time, &fill)
}

/// Searches the largest passing step of the fill of the model file `model`, each run a
/// `ballast fill` of `exe` into a folder of its own under `dir`.
pub fn find_step_of_model(
    exe: &Path,
    model: &Path,
    args: &BenchArgs,
    dir: &Path,
) -> Result<StepSearch> {
    let fill = |step: Option<f64>| -> Result<FillRun> {
        let out = dir.join(match step {
            Some(h) => format!("step-{h:.4e}"),
            None => "automatic".into(),
        });
        let mut cmd = std::process::Command::new(exe);
        cmd.args(["--threads", "1", "-q", "fill"])
            .arg(model)
            .arg("--until")
            .arg(args.time.to_string())
            .arg("--out")
            .arg(&out);
        if let Some(h) = step {
            cmd.arg("--step")
                .arg(h.to_string())
                .arg("--allow-unstable-step");
        }
        let o = cmd.output().context("running a fill of the search")?;
        if !o.status.success() {
            // a diverging step fails the run: that is a verdict, not an error of the search
            let why = String::from_utf8_lossy(&o.stderr).trim().to_string();
            return Ok(failed_fill(step.unwrap_or(f64::NAN), why));
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("summary.json"))
                .with_context(|| format!("reading {}", out.join("summary.json").display()))?,
        )?;
        let report: FillReport = serde_json::from_value(summary["report"].clone())
            .context("the fill's report in its summary")?;
        let wall = summary["wall_seconds"].as_f64().unwrap_or(0.0);
        Ok(fill_run(&report, wall))
    };
    search(&model.display().to_string(), args.time, &fill)
}

// a fill that failed outright (diverged): never at rest; its message goes to the log
fn failed_fill(step: f64, why: String) -> FillRun {
    eprintln!("    the fill failed: {why}");
    FillRun {
        step,
        steps: 0,
        model_seconds: f64::NAN,
        wall_seconds: 0.0,
        end: PileEnd {
            max_speed: f64::INFINITY,
            ..Default::default()
        },
    }
}

// a model's fill as the search sees it
fn fill_run(r: &FillReport, wall_seconds: f64) -> FillRun {
    let n = r.particles.max(1) as f64;
    FillRun {
        step: r.run.max_step,
        steps: r.run.steps,
        model_seconds: r.time,
        wall_seconds,
        end: PileEnd {
            contacts_per_particle: r.contacts as f64 / n,
            coordination: r.coordination,
            top_level: r.structure.top_level,
            packing_fraction: 1.0 - r.structure.porosity,
            at_rest: match r.stop {
                FillStop::AtRest(t) => Some(t),
                FillStop::EndTime => None,
            },
            max_speed: r.kinematics.max_speed,
            // the equivalent circle of the mean grain area
            mean_diameter: 2.0 * (r.area / n / std::f64::consts::PI).sqrt(),
            max_depth_ratio: 0.0,
        },
    }
}

// the search itself, over fills made by `fill` (None: the automatic step)
fn search(
    name: &str,
    time: f64,
    fill: &dyn Fn(Option<f64>) -> Result<FillRun>,
) -> Result<StepSearch> {
    let reference = fill(None)?;
    if reference.end.at_rest.is_none() {
        bail!(
            "{name} did not come to rest at its automatic step within {time} s: give a longer --time"
        );
    }
    let auto = reference.step;
    eprintln!(
        "{name}: automatic step {auto:.3e} s, at rest at {:.4} s after {:.2} s of wall time",
        reference.end.at_rest.unwrap_or(f64::NAN),
        reference.wall_seconds
    );
    let mut trials = Vec::new();
    let try_step = |h: f64, trials: &mut Vec<Trial>| -> Result<bool> {
        let mut run = fill(Some(h))?;
        run.step = h;
        let failed = verdict(&reference, &run);
        eprintln!(
            "  step {h:.3e} s ({:.2}x): {}, {:.2} s of wall time",
            h / auto,
            failed.as_deref().unwrap_or("passes"),
            run.wall_seconds
        );
        let passed = failed.is_none();
        trials.push(Trial { run, failed });
        Ok(passed)
    };
    let (mut pass, mut fail) = (auto, None);
    for k in 3..=16 {
        let h = 0.5 * k as f64 * auto;
        if try_step(h, &mut trials)? {
            pass = h;
        } else {
            fail = Some(h);
            break;
        }
    }
    if let Some(mut hi) = fail {
        for _ in 0..3 {
            let mid = 0.5 * (pass + hi);
            if try_step(mid, &mut trials)? {
                pass = mid;
            } else {
                hi = mid;
            }
        }
    }
    Ok(StepSearch {
        scene: name.to_string(),
        reference,
        trials,
        largest_passing: pass,
    })
}

/// The search's summary line.
pub fn summary(s: &StepSearch) -> String {
    let auto = s.reference.step;
    let first_fail = s
        .trials
        .iter()
        .filter(|t| t.failed.is_some())
        .map(|t| t.run.step)
        .fold(f64::INFINITY, f64::min);
    let fail = if first_fail.is_finite() {
        format!(
            "the smallest failing {first_fail:.3e} s ({:.2}x)",
            first_fail / auto
        )
    } else {
        "none failed up to 8x".to_string()
    };
    format!(
        "{}: automatic step {auto:.3e} s; largest passing {:.3e} s ({:.2}x the automatic step); {fail}",
        s.scene,
        s.largest_passing,
        s.largest_passing / auto
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(end: PileEnd) -> FillRun {
        FillRun {
            step: 1e-5,
            steps: 1,
            model_seconds: 1.0,
            wall_seconds: 1.0,
            end,
        }
    }

    #[test]
    fn a_step_fails_when_its_pile_rattles_packs_otherwise_or_sinks_in() {
        let pile = PileEnd {
            coordination: 3.2,
            packing_fraction: 0.80,
            top_level: 0.37,
            mean_diameter: 0.015,
            max_depth_ratio: 0.004,
            at_rest: Some(0.7),
            ..Default::default()
        };
        let reference = run(pile.clone());
        assert_eq!(verdict(&reference, &run(pile.clone())), None);
        let near = PileEnd {
            coordination: 3.35,
            packing_fraction: 0.808,
            top_level: 0.375,
            ..pile.clone()
        };
        assert_eq!(verdict(&reference, &run(near)), None);
        for (bad, why) in [
            (
                PileEnd {
                    at_rest: None,
                    ..pile.clone()
                },
                "not at rest",
            ),
            (
                PileEnd {
                    packing_fraction: 0.82,
                    ..pile.clone()
                },
                "packing",
            ),
            (
                PileEnd {
                    coordination: 2.9,
                    ..pile.clone()
                },
                "coordination",
            ),
            (
                PileEnd {
                    top_level: 0.38,
                    ..pile.clone()
                },
                "top level",
            ),
            (
                PileEnd {
                    max_depth_ratio: 0.03,
                    ..pile.clone()
                },
                "deep",
            ),
        ] {
            let v = verdict(&reference, &run(bad)).expect("fails");
            assert!(v.contains(why), "{v}");
        }
    }
}
