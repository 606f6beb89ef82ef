//! Gathering a sweep: every finished job's outputs into `results.csv`, their mean, standard
//! deviation and count over the seeds of each point into `stats.csv`, plots of each output
//! against each axis, and the jobs that are not done with what is known of their end.
//!
//! The tables hold the jobs' values and outputs only, in the order of the job list, so that
//! they do not depend on the engine that ran the jobs nor on the order in which they ran.
//! (A Parquet copy of the table is not written: the crates that write Parquet bring a large
//! tree of dependencies for a table of a few thousand rows that every tool reads as CSV.)

use crate::axes::{value_number as number, value_text as shown};
use crate::error::SweepError;
use crate::outputs::extract;
use crate::plan::{SweepPlan, read_plan};
use crate::plots::write_plots;
use crate::scripts::{PARALLEL_SCRIPT, SLURM_SCRIPT};
use crate::stats::{Summary, summarize};
use crate::status::{EngineRecords, JobStatus, State};
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// The table of every finished job.
pub const RESULTS_FILE: &str = "results.csv";
/// The table of the statistics per point.
pub const STATS_FILE: &str = "stats.csv";
/// What `gather` found, as JSON.
pub const GATHER_FILE: &str = "gather.json";

/// One point of the sweep with its statistics.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PointRow {
    /// The point's index.
    pub point: usize,
    /// The value of each axis at the point, in axis order (the seed axis's is its first
    /// job's).
    pub values: Vec<toml::Value>,
    /// The statistics of each output over the point's finished jobs, in output order.
    pub stats: Vec<Summary>,
}

/// What `gather` found and wrote.
#[derive(Clone, Debug, Serialize)]
pub struct Gathered {
    /// The sweep's name.
    pub sweep: String,
    /// The axes, in order, and whether each is the seed axis.
    pub axes: Vec<(String, bool)>,
    /// The outputs, in order.
    pub outputs: Vec<String>,
    /// The number of jobs.
    pub jobs: usize,
    /// The number of finished jobs.
    pub done: usize,
    /// The jobs that are not done.
    pub not_done: Vec<JobStatus>,
    /// The points with their statistics.
    pub points: Vec<PointRow>,
    /// The command that resubmits the jobs that are not done to Slurm.
    pub resubmit: Option<String>,
    /// The command that runs them again with GNU parallel.
    pub rerun: Option<String>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Gathers the sweep in the folder `dir`.
pub fn gather(dir: &Path) -> Result<Gathered, SweepError> {
    let plan = read_plan(dir)?;
    let records = EngineRecords::read(dir);
    let mut rows: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut not_done = Vec::new();
    for job in &plan.jobs {
        let s = records.status(dir, job);
        match s.state {
            State::Done => {
                rows.push((job.index, extract(&plan, &dir.join(&job.folder))?));
            }
            _ => not_done.push(s),
        }
    }
    let points = point_rows(&plan, &rows);
    let mut files = vec![dir.join(RESULTS_FILE), dir.join(STATS_FILE)];
    write_text(&files[0], &results_csv(&plan, &rows))?;
    write_text(&files[1], &stats_csv(&plan, &points))?;
    let seeds: Vec<(f64, Vec<f64>)> = match plan.axes.iter().position(|a| a.seed) {
        Some(a) => rows
            .iter()
            .map(|(i, v)| {
                (
                    number(&plan.jobs[*i].values[a].1).unwrap_or(f64::NAN),
                    v.clone(),
                )
            })
            .collect(),
        None => Vec::new(),
    };
    files.extend(write_plots(&plan, &points, &seeds, dir)?);
    let again: Vec<String> = not_done.iter().map(|s| s.index.to_string()).collect();
    files.push(dir.join(GATHER_FILE));
    let gathered = Gathered {
        sweep: plan.name.clone(),
        axes: plan.axes.iter().map(|a| (a.name.clone(), a.seed)).collect(),
        outputs: plan.outputs.iter().map(|o| o.output.name.clone()).collect(),
        jobs: plan.jobs.len(),
        done: rows.len(),
        resubmit: (!again.is_empty()).then(|| {
            format!(
                "sbatch --array={} {}",
                again.join(","),
                dir.join(SLURM_SCRIPT).display()
            )
        }),
        rerun: (!again.is_empty()).then(|| format!("bash {}", dir.join(PARALLEL_SCRIPT).display())),
        not_done,
        points,
        files,
    };
    mbs_io::write_json(&dir.join(GATHER_FILE), &gathered)?;
    Ok(gathered)
}

// the statistics of each point over its finished jobs, in index order
fn point_rows(plan: &SweepPlan, rows: &[(usize, Vec<f64>)]) -> Vec<PointRow> {
    let mut out: Vec<PointRow> = Vec::with_capacity(plan.points);
    for p in 0..plan.points {
        let Some(first) = plan.jobs.iter().find(|j| j.point == p) else {
            continue;
        };
        let done: Vec<&Vec<f64>> = rows
            .iter()
            .filter(|(i, _)| plan.jobs[*i].point == p)
            .map(|(_, v)| v)
            .collect();
        let stats = (0..plan.outputs.len())
            .map(|o| summarize(&done.iter().map(|v| v[o]).collect::<Vec<_>>()))
            .collect();
        out.push(PointRow {
            point: p,
            values: first.values.iter().map(|(_, v)| v.clone()).collect(),
            stats,
        });
    }
    out
}

// `results.csv`: a row per finished job
fn results_csv(plan: &SweepPlan, rows: &[(usize, Vec<f64>)]) -> String {
    let mut head = vec!["index".to_string(), "job".to_string()];
    head.extend(plan.axes.iter().map(|a| a.name.clone()));
    head.extend(plan.outputs.iter().map(|o| o.output.name.clone()));
    let mut text = head.join(",") + "\n";
    for (i, values) in rows {
        let job = &plan.jobs[*i];
        let mut cells = vec![i.to_string(), csv_cell(&job.name)];
        cells.extend(job.values.iter().map(|(_, v)| csv_cell(&shown(v))));
        cells.extend(values.iter().map(|x| number_cell(Some(*x))));
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

// `stats.csv`: a row per point, the axes but the seed axis, then the count, then each
// output's mean and standard deviation
fn stats_csv(plan: &SweepPlan, points: &[PointRow]) -> String {
    let listed: Vec<usize> = (0..plan.axes.len())
        .filter(|&a| !plan.axes[a].seed)
        .collect();
    let mut head: Vec<String> = listed.iter().map(|&a| plan.axes[a].name.clone()).collect();
    head.push("count".into());
    for o in &plan.outputs {
        head.push(format!("{}_mean", o.output.name));
        head.push(format!("{}_std", o.output.name));
    }
    let mut text = head.join(",") + "\n";
    for p in points {
        let mut cells: Vec<String> = listed
            .iter()
            .map(|&a| csv_cell(&shown(&p.values[a])))
            .collect();
        cells.push(p.stats.first().map_or(0, |s| s.count).to_string());
        for s in &p.stats {
            cells.push(number_cell(s.mean));
            cells.push(number_cell(s.std));
        }
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

// a number in its shortest form that reads back to the same bits; empty when there is none
fn number_cell(x: Option<f64>) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => String::new(),
    }
}

// a CSV cell, quoted when it must be
fn csv_cell(s: &str) -> String {
    match s.contains([',', '"', '\n']) {
        true => format!("\"{}\"", s.replace('"', "\"\"")),
        false => s.to_string(),
    }
}

fn write_text(path: &Path, text: &str) -> Result<(), SweepError> {
    mbs_io::write_atomic(path, text.as_bytes())
        .map_err(|e| mbs_io::IoError::file("writing", path, e).into())
}

// a figure with four significant digits
fn figure(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(x) if x == 0.0 || (1e-3..1e4).contains(&x.abs()) => {
            let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
            format!("{x:.digits$}")
        }
        Some(x) => format!("{x:.3e}"),
    }
}

impl fmt::Display for Gathered {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "sweep       {}: {} of {} jobs done",
            self.sweep, self.done, self.jobs
        )?;
        let listed: Vec<usize> = (0..self.axes.len()).filter(|&a| !self.axes[a].1).collect();
        let mut head: Vec<String> = listed.iter().map(|&a| self.axes[a].0.clone()).collect();
        head.push("count".into());
        head.extend(self.outputs.iter().map(|o| format!("{o} (mean ± std)")));
        let mut table = vec![head];
        for p in &self.points {
            let mut row: Vec<String> = listed.iter().map(|&a| shown(&p.values[a])).collect();
            row.push(p.stats.first().map_or(0, |s| s.count).to_string());
            for s in &p.stats {
                row.push(match s.std {
                    Some(_) => format!("{} ± {}", figure(s.mean), figure(s.std)),
                    None => figure(s.mean),
                });
            }
            table.push(row);
        }
        let widths: Vec<usize> = (0..table[0].len())
            .map(|c| {
                table
                    .iter()
                    .map(|r| r[c].chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        writeln!(f)?;
        for row in &table {
            let cells: Vec<String> = row
                .iter()
                .zip(&widths)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect();
            writeln!(f, "{}", cells.join("  ").trim_end())?;
        }
        if !self.not_done.is_empty() {
            writeln!(f)?;
        }
        for s in &self.not_done {
            let state = match s.state {
                State::Failed => "failed",
                State::Incomplete => "incomplete (started, not finished)",
                State::Missing => "missing (never started)",
                State::Done => "done",
            };
            let mut line = format!("job {:<4} {}: {state}", s.index, s.name);
            if let Some(c) = s.exit_code {
                line.push_str(&format!(", exit code {c}"));
            }
            if let Some(sig) = s.signal {
                line.push_str(&format!(", signal {sig}"));
            }
            if let Some(m) = &s.message {
                line.push_str(&format!(": {m}"));
            }
            if let Some(p) = &s.source {
                line.push_str(&format!(" ({})", p.display()));
            }
            writeln!(f, "{line}")?;
        }
        if let (Some(r), Some(p)) = (&self.resubmit, &self.rerun) {
            writeln!(f, "run them again: {p}, or {r}")?;
        }
        writeln!(f)?;
        for p in &self.files {
            writeln!(f, "wrote       {}", p.display())?;
        }
        Ok(())
    }
}
