//! The `ballast` command as a library: every subcommand is a function that the end-to-end
//! tests call too; `main.rs` only parses arguments, prints and sets the exit code.

pub mod bench;
pub mod cli;
pub mod commands;
pub mod output;
pub mod progress;
pub mod render;

use clap::Parser;

/// Runs the command line `args` (including the program name); returns the exit code:
/// 0 success, 1 bad input, 2 bad usage, 3 the simulation failed (its last good state saved).
pub fn main_with(args: Vec<String>) -> u8 {
    let cli = match cli::Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: --threads must be at least 1");
            return 2;
        }
        // the global pool; results do not depend on its size
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    let result = rayon::scope(|_| dispatch(&cli));
    match result {
        Ok(text) => {
            print!("{text}");
            0
        }
        Err(f) => {
            eprintln!("error: {:#}", f);
            f.exit_code()
        }
    }
}

fn dispatch(cli: &cli::Cli) -> Result<String, commands::Failure> {
    use cli::Command::*;
    use commands::Failure;
    match &cli.command {
        Check { model, plugin_dirs } => commands::check(model, plugin_dirs),
        Run(a) => commands::run(a, cli.quiet).map(|s| s.to_string()),
        Fill(a) => commands::fill(a, cli.quiet).map(|s| s.to_string()),
        Geometry(a) => commands::geometry(a),
        Export(a) => commands::export(a),
        Bench(a) => {
            if a.child {
                let name = a
                    .scenes
                    .first()
                    .ok_or_else(|| Failure::Input(anyhow::anyhow!("--child needs one scene")))?;
                let threads = cli.threads.unwrap_or_else(rayon::current_num_threads);
                let r = bench::run_scene(name, a, threads).map_err(Failure::Simulation)?;
                return serde_json::to_string(&r)
                    .map(|s| s + "\n")
                    .map_err(|e| Failure::Input(e.into()));
            }
            let (json, table) = if a.bandwidth {
                let (results, table) =
                    bench::bandwidth(&a.thread_counts).map_err(Failure::Input)?;
                (serde_json::to_string_pretty(&results), table)
            } else {
                let (results, table) = bench::bench(a).map_err(Failure::Input)?;
                (serde_json::to_string_pretty(&results), table)
            };
            if let Some(p) = &a.json {
                let s = json.map_err(|e| Failure::Input(e.into()))?;
                output::write_atomic(p, s.as_bytes())
                    .map_err(|e| Failure::Input(anyhow::anyhow!("writing {}: {e}", p.display())))?;
            }
            Ok(table)
        }
    }
}
