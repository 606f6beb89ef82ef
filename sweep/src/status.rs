//! Where each job of a sweep stands, read from its folder and from what the engines left: GNU
//! parallel's job log, and each job's messages in the sweep's `logs/` (`parallel-I.err` of
//! GNU parallel, `slurm-I-J.err` of Slurm's task `I` of array `J`).

use crate::jobs::Job;
use crate::outputs::SUMMARY_FILE;
use crate::plan::LOGS_DIR;
use crate::run_one::{FAILURE_FILE, JobFailure, JobSummary};
use crate::scripts::{PARALLEL_JOBLOG, SLURM_EXIT_LINE};
use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How far a job got.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Its folder holds its complete summary (of the job: a summary of another job, copied
    /// there, does not count).
    Done,
    /// It failed and said why (`failure.json`).
    Failed,
    /// It started and did not finish: killed, still running, or died without a word.
    Incomplete,
    /// It never started.
    Missing,
}

/// A job that is not done, with what is known of its end.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct JobStatus {
    /// Its index.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// How far it got.
    pub state: State,
    /// Its exit code, when one is known.
    pub exit_code: Option<i32>,
    /// The signal that ended it, when GNU parallel's job log says.
    pub signal: Option<i32>,
    /// Its last message, when there is one.
    pub message: Option<String>,
    /// The file the message comes from.
    pub source: Option<PathBuf>,
}

/// What the engines left in a sweep's folder, read once.
pub struct EngineRecords {
    // the last job log entry of each job: (exit value, signal)
    joblog: HashMap<usize, (i32, i32)>,
    // the log files of each job
    logs: HashMap<usize, Vec<PathBuf>>,
}

impl EngineRecords {
    /// Reads the job log and lists the logs of the sweep in `dir`.
    pub fn read(dir: &Path) -> Self {
        let joblog = std::fs::read_to_string(dir.join(PARALLEL_JOBLOG))
            .map(|t| parse_joblog(&t))
            .unwrap_or_default();
        let mut logs: HashMap<usize, Vec<PathBuf>> = HashMap::new();
        if let Ok(entries) = std::fs::read_dir(dir.join(LOGS_DIR)) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if let Some(index) = log_index(&name) {
                    logs.entry(index).or_default().push(e.path());
                }
            }
        }
        EngineRecords { joblog, logs }
    }

    /// Where `job` stands, in the sweep's folder `dir`.
    pub fn status(&self, dir: &Path, job: &Job) -> JobStatus {
        let folder = dir.join(&job.folder);
        let mut s = JobStatus {
            index: job.index,
            name: job.name.clone(),
            state: State::Missing,
            exit_code: None,
            signal: None,
            message: None,
            source: None,
        };
        if std::fs::read_to_string(folder.join(SUMMARY_FILE))
            .ok()
            .and_then(|t| serde_json::from_str::<JobSummary>(&t).ok())
            .is_some_and(|d| d.complete && d.name == job.name)
        {
            s.state = State::Done;
            return s;
        }
        if let Some((code, signal)) = self.joblog.get(&job.index) {
            s.exit_code = Some(*code);
            s.signal = (*signal != 0).then_some(*signal);
        }
        if let Some((path, message, code)) = self.last_message(job.index) {
            s.exit_code = code.or(s.exit_code);
            s.message = message;
            s.source = Some(path);
        }
        let failure = folder.join(FAILURE_FILE);
        if let Some(f) = std::fs::read_to_string(&failure)
            .ok()
            .and_then(|t| serde_json::from_str::<JobFailure>(&t).ok())
        {
            s.state = State::Failed;
            s.exit_code = Some(f.exit_code);
            s.message = Some(f.message);
            s.source = Some(failure);
        } else if folder.exists() {
            s.state = State::Incomplete;
        }
        s
    }

    // the newest log of job `index`: its last line other than the Slurm script's exit line,
    // and the exit code that line gives
    fn last_message(&self, index: usize) -> Option<(PathBuf, Option<String>, Option<i32>)> {
        let newest = self.logs.get(&index)?.iter().max_by_key(|p| {
            std::fs::metadata(p)
                .and_then(|m| m.modified())
                .unwrap_or(std::time::SystemTime::UNIX_EPOCH)
        })?;
        let text = std::fs::read_to_string(newest).ok()?;
        let lines: Vec<&str> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        let code = lines
            .iter()
            .rev()
            .find_map(|l| l.strip_prefix(SLURM_EXIT_LINE))
            .and_then(|c| c.parse().ok());
        let message = lines
            .iter()
            .rev()
            .find(|l| !l.starts_with(SLURM_EXIT_LINE))
            .map(|l| l.to_string());
        Some((newest.clone(), message, code))
    }
}

// `parallel-3.err` and `slurm-3-17.err` are job 3's
fn log_index(name: &str) -> Option<usize> {
    let stem = name.strip_suffix(".err")?;
    let rest = stem
        .strip_prefix("parallel-")
        .or_else(|| stem.strip_prefix("slurm-"))?;
    rest.split('-').next()?.parse().ok()
}

// the last entry of each job in GNU parallel's job log: the job's index is the word before
// the redirection of its messages, the entry's exit value and signal in their columns
fn parse_joblog(text: &str) -> HashMap<usize, (i32, i32)> {
    let mut out = HashMap::new();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split('\t').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (Some(exit), Some(signal), Some(command)) = (col("Exitval"), col("Signal"), col("Command"))
    else {
        return out;
    };
    for line in lines {
        let cols: Vec<&str> = line.splitn(header.len(), '\t').collect();
        let index = cols
            .get(command)
            .and_then(|c| c.split(" 2>> ").next())
            .and_then(|c| c.split_whitespace().last())
            .and_then(|i| i.parse::<usize>().ok());
        let num = |k: usize| cols.get(k).and_then(|v| v.trim().parse::<i32>().ok());
        if let (Some(i), Some(e), Some(s)) = (index, num(exit), num(signal)) {
            out.insert(i, (e, s));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_job_log_entry_of_a_job_gives_its_exit_value_and_signal() {
        let log = "Seq\tHost\tStarttime\tJobRuntime\tSend\tReceive\tExitval\tSignal\tCommand\n\
                   1\t:\t1.0\t0.5\t0\t0\t3\t0\t/b/ballast -q -j 1 sweep run-one /d 0 2>> /d/logs/parallel-0.err\n\
                   2\t:\t1.0\t0.5\t0\t0\t0\t9\t/b/ballast -q -j 1 sweep run-one /d 1 2>> /d/logs/parallel-1.err\n\
                   1\t:\t2.0\t0.5\t0\t0\t0\t0\t/b/ballast -q -j 1 sweep run-one /d 0 2>> /d/logs/parallel-0.err\n";
        let j = parse_joblog(log);
        assert_eq!(j[&0], (0, 0));
        assert_eq!(j[&1], (0, 9));
        assert_eq!(log_index("slurm-12-345.err"), Some(12));
        assert_eq!(log_index("parallel-3.err"), Some(3));
        assert_eq!(log_index("slurm-12-345.out"), None);
    }
}
