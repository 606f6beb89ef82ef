//! The `linear-analysis` kind: the eigenfrequencies and modes of the state the chain reached
//! (after a fill, usually), with the manual's resonance check against the model's planned
//! vibrocompaction. Keys: `count` (modes, default 20), `solver` (`auto`, `dense`, `sparse`),
//! `damped` (also the damped modes, small systems), `pictures` (mode pictures, default 4),
//! `vibration_frequency` (Hz; default: the model's compaction and vibrocompaction stages).
//! `duration` (default 0) integrates that long first. It writes `frequencies.csv`,
//! `mode-NN.png` and `modes.txt`; its summary holds the report.

use super::*;
use crate::modal::{ModalReport, files, planned_vibrations, report};
use mbs_core::analysis::modes::{ModalOptions, ModalSolver};
use mbs_stages::PlainRun;
use std::path::{Path, PathBuf};

/// The compiler of `kind = "linear-analysis"` stages.
#[derive(Clone, Copy, Debug, Default)]
pub struct LinearAnalysisKind;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    #[serde(default)]
    count: Option<usize>,
    #[serde(default)]
    solver: Option<String>,
    #[serde(default)]
    damped: bool,
    #[serde(default)]
    pictures: Option<usize>,
    #[serde(default)]
    vibration_frequency: Option<f64>,
}

struct Plan {
    duration: f64,
    options: ModalOptions,
    vibrations: Vec<f64>,
    pictures: usize,
}

impl StageKind for LinearAnalysisKind {
    fn kind(&self) -> &'static str {
        "linear-analysis"
    }

    fn compile(
        &self,
        raw: &RawStage,
        cx: &ChainContext<'_>,
    ) -> Result<Option<Box<dyn StagePlan>>, ModelError> {
        let k: Keys = raw.deserialize()?;
        let mut options = ModalOptions {
            damped: k.damped,
            ..Default::default()
        };
        if let Some(n) = k.count {
            if n == 0 {
                return Err(invalid(raw, "count", "ask for at least one mode"));
            }
            options.count = n;
        }
        if let Some(s) = &k.solver {
            options.solver = solver_named(s).ok_or_else(|| {
                invalid(
                    raw,
                    "solver",
                    format!("unknown solver \"{s}\"; expected auto, dense or sparse"),
                )
            })?;
        }
        let vibrations = match k.vibration_frequency {
            Some(f) if f > 0.0 && f.is_finite() => vec![f],
            Some(f) => {
                return Err(invalid(
                    raw,
                    "vibration_frequency",
                    format!("the frequency must be positive, got {f} Hz"),
                ));
            }
            None => planned_vibrations(cx.loaded),
        };
        let duration = cx.common.duration.unwrap_or(0.0);
        if !(duration >= 0.0) || !duration.is_finite() {
            return Err(invalid(
                raw,
                "duration",
                "the duration must be zero or positive (s)",
            ));
        }
        Ok(Some(Box::new(Plan {
            duration,
            options,
            vibrations,
            pictures: k.pictures.unwrap_or(4),
        })))
    }
}

/// The solver a name gives: `auto`, `dense` or `sparse`.
pub fn solver_named(s: &str) -> Option<ModalSolver> {
    [ModalSolver::Auto, ModalSolver::Dense, ModalSolver::Sparse]
        .into_iter()
        .find(|x| x.name() == s)
}

impl StagePlan for Plan {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn stage(&self, _sim: &Simulation) -> Result<Box<dyn Stage>, StageError> {
        Ok(Box::new(LinearAnalysisStage {
            run: PlainRun {
                dofs: Vec::new(),
                energy: true,
            },
            options: self.options.clone(),
            vibrations: self.vibrations.clone(),
            pictures: self.pictures,
            report: None,
        }))
    }
}

struct LinearAnalysisStage {
    run: PlainRun,
    options: ModalOptions,
    vibrations: Vec<f64>,
    pictures: usize,
    report: Option<ModalReport>,
}

impl Stage for LinearAnalysisStage {
    fn kind(&self) -> &'static str {
        "linear-analysis"
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        self.run.columns(sim)
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        self.run.row(sim, out)
    }

    fn finish(&mut self, sim: &mut Simulation) -> Result<(), StageError> {
        let r = report(sim, &self.options, &self.vibrations)
            .map_err(|e| StageError::Config(format!("linear analysis: {e}")))?;
        self.report = Some(r);
        Ok(())
    }

    fn results(&self, _sim: &Simulation) -> serde_json::Value {
        self.report
            .as_ref()
            .and_then(|r| serde_json::to_value(r).ok())
            .unwrap_or(serde_json::Value::Null)
    }

    fn write_files(&self, sim: &Simulation, dir: &Path) -> Result<Vec<PathBuf>, StageError> {
        let Some(r) = &self.report else {
            return Ok(Vec::new());
        };
        let mut out = files::write(r, sim, dir, self.pictures, 1200)?;
        let txt = dir.join("modes.txt");
        mbs_io::write_atomic(&txt, files::summary_text(r).as_bytes())
            .map_err(|e| mbs_io::IoError::file("writing", &txt, e))?;
        out.push(txt);
        Ok(out)
    }
}
