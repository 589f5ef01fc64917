//! The `stirling-lab` binary: `analyze` prints the operating summary; `serve` (the default) runs
//! the dashboard.

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "stirling-lab",
    version,
    about = "Tune a free-piston Stirling engine and see whether it runs"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print the operating summary of a parameter set.
    Analyze(cli::AnalyzeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Analyze(args)) => cli::analyze(args),
        None => {
            eprintln!("stirling-lab: give a command (see --help)");
            ExitCode::from(2)
        }
    }
}
