//! `ballast bench`: the benchmark harness's scenes (each in a child process of its own) or the
//! machine's memory bandwidth, as a table and optionally JSON.

use super::{Failure, input};
use crate::cli::BenchArgs;
use anyhow::anyhow;

/// `ballast bench`: the table text; with `--child`, one scene's figures as JSON (run by the
/// parent harness in a process of its own).
pub fn bench(args: &BenchArgs, threads: Option<usize>) -> Result<String, Failure> {
    if args.child {
        let name = args
            .scenes
            .first()
            .ok_or_else(|| Failure::Input(anyhow!("--child needs one scene")))?;
        let threads = threads.unwrap_or_else(rayon::current_num_threads);
        let r = crate::bench::run_scene(name, args, threads).map_err(Failure::Simulation)?;
        return Ok(input(serde_json::to_string(&r))? + "\n");
    }
    let (json, table) = if args.bandwidth {
        let (results, table) = input(crate::bench::bandwidth(&args.thread_counts))?;
        (serde_json::to_value(results), table)
    } else {
        let report = input(crate::bench::bench(args))?;
        let json = if args.find_step {
            serde_json::to_value(report.searches)
        } else {
            serde_json::to_value(report.results)
        };
        (json, report.table)
    };
    if let Some(p) = &args.json {
        input(mbs_io::write_json(p, &input(json)?))?;
    }
    Ok(table)
}
