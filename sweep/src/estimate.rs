//! A job's wall time and memory, estimated from a short probe run, for Slurm's `--time` and
//! `--mem`.
//!
//! The probe runs the first job's first stage for `slurm.probe_time` of model time (in a
//! process of its own, so that its peak memory is a job's), and times its setup (loading the
//! model, generating the medium, up to the first step), its steps and its end (the stage's
//! picture, plots and summary) apart. A job is estimated to take the probe's setup, plus its
//! wall time per model second of steps times the longest model time of the job's stages (the
//! sum of their durations, a bound: a stage that ends at rest ends earlier), plus the probe's
//! end once per stage. Slurm's limit is that times
//! `slurm.time_factor`, rounded up to whole minutes; the memory is the probe's peak times
//! `slurm.memory_factor`, rounded up to whole MiB, at least 100 MiB. Stages whose cost does
//! not grow with model time (a linear analysis of a large medium) are not in the estimate:
//! give `slurm.time` for them.

use crate::plan::SweepPlan;
use serde::{Deserialize, Serialize};

/// The least memory a task asks for (MiB).
const LEAST_MEMORY_MIB: u64 = 100;

/// What the probe measured.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ProbeFigures {
    /// Model time between its first and its last step (s).
    pub model_seconds: f64,
    /// Wall time up to its first step: loading and compiling the job's model, generating the
    /// medium (s).
    pub setup_seconds: f64,
    /// Wall time between its first and its last step (s).
    pub stepping_seconds: f64,
    /// Wall time after its last step: the stage's picture, plots and summary (s).
    pub finish_seconds: f64,
    /// The probe process's peak resident memory (bytes; 0 where it cannot be read).
    pub peak_memory_bytes: u64,
}

/// A job's limits for Slurm, and where they came from.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Estimate {
    /// The estimated wall time of one job on the probe's machine (s).
    pub job_seconds: f64,
    /// The estimated wall time of the whole sweep with GNU parallel's `-j` on that machine (s).
    pub sweep_seconds: f64,
    /// `--time`.
    pub time: String,
    /// `--mem`.
    pub memory: String,
    /// Whether `--time` is the estimate (not the sweep file's `slurm.time`).
    pub time_estimated: bool,
    /// Whether `--mem` is the estimate (not the sweep file's `slurm.memory`).
    pub memory_estimated: bool,
    /// The probe's figures.
    pub probe: ProbeFigures,
}

/// The limits of the jobs of `plan` from the probe's figures.
pub fn estimate(plan: &SweepPlan, probe: &ProbeFigures) -> Estimate {
    let per_model_second = probe.stepping_seconds / probe.model_seconds.max(f64::MIN_POSITIVE);
    let job_seconds = probe.setup_seconds
        + per_model_second * plan.chain_model_seconds
        + probe.finish_seconds * plan.stages.len() as f64;
    let at_once = plan.parallel.jobs.unwrap_or(1).max(1);
    let rounds = plan.jobs.len().div_ceil(at_once);
    let limit = (job_seconds * plan.slurm.time_factor).ceil() as u64;
    let mib = (probe.peak_memory_bytes as f64 * plan.slurm.memory_factor / 1048576.0).ceil() as u64;
    Estimate {
        job_seconds,
        sweep_seconds: job_seconds * rounds as f64,
        time: plan.slurm.time.clone().unwrap_or_else(|| slurm_time(limit)),
        memory: plan
            .slurm
            .memory
            .clone()
            .unwrap_or_else(|| format!("{}M", mib.max(LEAST_MEMORY_MIB))),
        time_estimated: plan.slurm.time.is_none(),
        memory_estimated: plan.slurm.memory.is_none(),
        probe: probe.clone(),
    }
}

/// A time limit of `seconds` as Slurm writes it, rounded up to whole minutes (at least one):
/// `HH:MM:SS`, or `D-HH:MM:SS` from a day on.
pub fn slurm_time(seconds: u64) -> String {
    let minutes = seconds.div_ceil(60).max(1);
    let (d, h, m) = (minutes / 1440, minutes / 60 % 24, minutes % 60);
    match d {
        0 => format!("{h:02}:{m:02}:00"),
        _ => format!("{d}-{h:02}:{m:02}:00"),
    }
}

/// The seconds of a Slurm time limit: `MM`, `MM:SS`, `HH:MM:SS`, `D-HH`, `D-HH:MM` or
/// `D-HH:MM:SS`; `None` for anything else.
pub fn parse_slurm_time(s: &str) -> Option<u64> {
    let num = |p: &str| -> Option<u64> {
        (!p.is_empty() && p.chars().all(|c| c.is_ascii_digit()))
            .then(|| p.parse().ok())
            .flatten()
    };
    let (days, rest) = match s.split_once('-') {
        Some((d, r)) => (Some(num(d)?), r),
        None => (None, s),
    };
    let parts: Vec<u64> = rest.split(':').map(num).collect::<Option<_>>()?;
    let secs = match (days, parts.as_slice()) {
        (None, [m]) => m * 60,
        (None, [m, s]) => m * 60 + s,
        (None, [h, m, s]) => h * 3600 + m * 60 + s,
        (Some(d), [h]) => d * 86400 + h * 3600,
        (Some(d), [h, m]) => d * 86400 + h * 3600 + m * 60,
        (Some(d), [h, m, s]) => d * 86400 + h * 3600 + m * 60 + s,
        _ => return None,
    };
    Some(secs)
}

/// Whether `s` is a memory size Slurm's `--mem` takes: a whole number with a unit `K`, `M`,
/// `G` or `T`.
pub fn is_slurm_memory(s: &str) -> bool {
    match s.char_indices().last() {
        Some((i, u)) if "KMGT".contains(u) => {
            i > 0 && s[..i].chars().all(|c| c.is_ascii_digit()) && s[..i] != *"0"
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_times_round_up_to_minutes_and_read_back() {
        assert_eq!(slurm_time(0), "00:01:00");
        assert_eq!(slurm_time(61), "00:02:00");
        assert_eq!(slurm_time(3600 * 25), "1-01:00:00");
        for (s, secs) in [
            ("30", 1800),
            ("01:30", 90),
            ("02:00:00", 7200),
            ("1-01:00:00", 90000),
            ("2-3", 183600),
        ] {
            assert_eq!(parse_slurm_time(s), Some(secs), "{s}");
        }
        for bad in ["", "1:2:3:4", "a", "-1", "1-", "1h"] {
            assert_eq!(parse_slurm_time(bad), None, "{bad}");
        }
        assert!(is_slurm_memory("4G") && is_slurm_memory("512M"));
        assert!(!is_slurm_memory("G") && !is_slurm_memory("4") && !is_slurm_memory("0M"));
    }
}
