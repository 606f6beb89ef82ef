//! The `ballast` command as a library: every subcommand is a function that the end-to-end
//! tests call too; `main.rs` only parses arguments, prints and sets the exit code.

pub mod bench;
pub mod cli;
pub mod commands;
pub mod progress;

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
        // the global pool; results do not depend on its size
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n.into())
            .build_global()
        {
            eprintln!("error: --threads {n}: the thread pool could not start: {e}");
            return 1;
        }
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
    match &cli.command {
        Check { model, plugin_dirs } => commands::check(model, plugin_dirs),
        Run(a) => commands::run(a, cli.quiet).map(|s| s.to_string()),
        Fill(a) => commands::fill(a, cli.quiet).map(|s| s.to_string()),
        Stages(a) => commands::stages(a, cli.quiet).map(|s| s.to_string()),
        Modes(a) => commands::modes(a).map(|s| s.to_string()),
        Play(a) => commands::play(a).map(|s| s.to_string()),
        View(a) => commands::view(a).map(|s| s.to_string()),
        Geometry(a) => commands::geometry(a),
        Export(a) => commands::export(a),
        ExportFrames(a) => commands::export_frames(a).map(|s| s.to_string()),
        Bench(a) => commands::bench(a, cli.threads.map(usize::from)),
        Sweep(c) => commands::sweep(c, cli.quiet),
    }
}
