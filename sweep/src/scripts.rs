//! The scripts that hand a sweep's jobs to an engine: a GNU parallel command line for a
//! workstation and a Slurm batch script with a job array for a cluster. Both run `ballast
//! sweep run-one DIR INDEX` for each job; they name the sweep's folder and the program by
//! their absolute paths (`BALLAST` in the environment names another program).

use crate::error::{SweepError, folder};
use crate::estimate::Estimate;
use crate::plan::{LOGS_DIR, SweepPlan};
use std::path::{Path, PathBuf};

/// The GNU parallel script of a sweep's folder.
pub const PARALLEL_SCRIPT: &str = "parallel.sh";
/// The Slurm batch script of a sweep's folder.
pub const SLURM_SCRIPT: &str = "slurm.sbatch";
/// GNU parallel's job log in a sweep's folder.
pub const PARALLEL_JOBLOG: &str = "parallel.joblog";
/// The line the Slurm script writes to a task's error log when `run-one` ends.
pub const SLURM_EXIT_LINE: &str = "sweep: run-one exited with code ";

/// The scripts written, and the lines that start them.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Scripts {
    /// The GNU parallel script.
    pub parallel: PathBuf,
    /// The Slurm batch script.
    pub slurm: PathBuf,
    /// The command that runs the jobs with GNU parallel.
    pub parallel_line: String,
    /// The command that submits the job array.
    pub sbatch_line: String,
}

/// `s` quoted for a POSIX shell.
pub(crate) fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Writes the scripts of `plan` into the sweep's folder `dir` (absolute), with the program
/// `exe` (absolute) running the jobs and Slurm's limits from `estimate`.
pub fn write_scripts(
    plan: &SweepPlan,
    estimate: &Estimate,
    dir: &Path,
    exe: &Path,
) -> Result<Scripts, SweepError> {
    let shown = dir.to_string_lossy();
    if shown
        .chars()
        .any(|c| c.is_whitespace() || c == '%' || c == '\'' || c == '"')
    {
        return Err(folder(
            dir,
            "a Slurm script cannot name a folder with spaces, quotes or `%` in its #SBATCH lines: choose another --out",
        ));
    }
    let parallel = dir.join(PARALLEL_SCRIPT);
    let slurm = dir.join(SLURM_SCRIPT);
    let exe = shell_quote(&exe.to_string_lossy());
    let text = parallel_script(plan, &shown, &exe);
    write_executable(&parallel, &text)?;
    let sbatch_line = format!("sbatch {}", slurm.display());
    write_executable(
        &slurm,
        &slurm_script(plan, estimate, &shown, &exe, &sbatch_line),
    )?;
    Ok(Scripts {
        parallel_line: format!("bash {}", parallel.display()),
        parallel,
        slurm,
        sbatch_line,
    })
}

fn parallel_script(plan: &SweepPlan, dir: &str, exe: &str) -> String {
    let jobs = plan.parallel.jobs.unwrap_or(1);
    let n = plan.jobs.len();
    format!(
        r#"#!/usr/bin/env bash
# The {n} jobs of the sweep "{name}" with GNU parallel, at most {jobs} at once, each on
# {threads} thread(s). Run it again after an interruption: it runs the jobs that failed or did
# not run (--resume-failed), and `ballast sweep run-one` skips a job that finished and
# continues one that was killed from its last checkpoint. Each job's messages go to
# {logs}/parallel-INDEX.err, the exit codes to {joblog}; then
#   ballast sweep gather {dir}
# BALLAST in the environment names the program that runs the jobs.
set -euo pipefail
DEFAULT_BALLAST={exe}
BALLAST="${{BALLAST:-$DEFAULT_BALLAST}}"
DIR={qdir}
mkdir -p "$DIR/{logs}"
job="$(printf '%q' "$BALLAST") -q -j {threads} sweep run-one $(printf '%q' "$DIR") {{}} 2>> $(printf '%q' "$DIR/{logs}")/parallel-{{}}.err"
seq 0 {last} | parallel --joblog "$DIR/{joblog}" --resume-failed --jobs {jobs} "$job"
"#,
        name = plan.name,
        threads = plan.parallel.threads,
        logs = LOGS_DIR,
        joblog = PARALLEL_JOBLOG,
        qdir = shell_quote(dir),
        last = n.saturating_sub(1),
    )
}

fn slurm_script(
    plan: &SweepPlan,
    estimate: &Estimate,
    dir: &str,
    exe: &str,
    sbatch_line: &str,
) -> String {
    let s = &plan.slurm;
    let n = plan.jobs.len();
    let job_name: String = plan
        .name
        .chars()
        .map(|c| match c.is_ascii_alphanumeric() || "._-".contains(c) {
            true => c,
            false => '_',
        })
        .collect();
    let mut header = vec![
        format!("--job-name={job_name}"),
        format!("--array=0-{}%{}", n.saturating_sub(1), s.throttle),
        format!("--time={}", estimate.time),
        format!("--mem={}", estimate.memory),
        format!("--cpus-per-task={}", s.cpus_per_task),
        format!("--output={dir}/{LOGS_DIR}/slurm-%a-%A.out"),
        format!("--error={dir}/{LOGS_DIR}/slurm-%a-%A.err"),
    ];
    header.extend(s.partition.iter().map(|p| format!("--partition={p}")));
    header.extend(s.account.iter().map(|a| format!("--account={a}")));
    let header: String = header.iter().map(|h| format!("#SBATCH {h}\n")).collect();
    let p = &estimate.probe;
    let time_note = match estimate.time_estimated {
        true => format!(
            "--time: {:.1} s a job (the probe's setup {:.2} s, {:.2} s of wall time per model second\n# over at most {:.3} s of model time, and an end of {:.2} s for each of {} stages), times {}",
            estimate.job_seconds,
            p.setup_seconds,
            p.stepping_seconds / p.model_seconds.max(f64::MIN_POSITIVE),
            plan.chain_model_seconds,
            p.finish_seconds,
            plan.stages.len(),
            s.time_factor
        ),
        false => "--time: the sweep file's slurm.time".to_string(),
    };
    let memory_note = match estimate.memory_estimated {
        true => format!(
            "--mem: the probe's peak of {:.1} MiB times {}, at least 100 MiB",
            p.peak_memory_bytes as f64 / 1048576.0,
            s.memory_factor
        ),
        false => "--mem: the sweep file's slurm.memory".to_string(),
    };
    format!(
        r#"#!/usr/bin/env bash
{header}# The {n} jobs of the sweep "{name}" as a Slurm job array, at most {throttle} at once: task I
# runs job I of jobs.tsv. `ballast sweep run-one` skips a job that finished and continues one
# that was killed from its last checkpoint. Submit with
#   {sbatch_line}
# resubmit the tasks that failed or were cancelled with `sbatch --array=3,5 {script}`, then
#   ballast sweep gather {dir}
# From a probe run of {probe:.3} s of model time of the first job's first stage:
# {time_note};
# {memory_note}.
# BALLAST in the environment names the program that runs the jobs.
DEFAULT_BALLAST={exe}
BALLAST="${{BALLAST:-$DEFAULT_BALLAST}}"
"$BALLAST" -q -j "${{SLURM_CPUS_PER_TASK:-1}}" sweep run-one {qdir} "$SLURM_ARRAY_TASK_ID"
code=$?
echo "{exit_line}$code" >&2
exit "$code"
"#,
        name = plan.name,
        throttle = s.throttle,
        script = format_args!("{dir}/{SLURM_SCRIPT}"),
        probe = p.model_seconds,
        qdir = shell_quote(dir),
        exit_line = SLURM_EXIT_LINE,
    )
}

// writes a script that its owner may run
fn write_executable(path: &Path, text: &str) -> Result<(), SweepError> {
    mbs_io::write_atomic(path, text.as_bytes())
        .map_err(|e| mbs_io::IoError::file("writing", path, e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| mbs_io::IoError::file("making executable", path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quoted_word_keeps_its_quotes_for_the_shell() {
        assert_eq!(shell_quote("/a b/c"), "'/a b/c'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
    }
}
