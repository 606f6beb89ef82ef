//! The `ballast` command: see `ballast --help`.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(ballast_cli::main_with(std::env::args().collect()))
}
