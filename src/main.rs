//! The `stirling-lab` binary: `serve` (the default) runs the dashboard; `analyze` prints the
//! operating summary.

mod cli;
mod web;

use clap::{Args, Parser, Subcommand};
use std::net::SocketAddr;
use std::path::PathBuf;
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
    /// Serve the dashboard and the JSON API (the default).
    Serve(ServeArgs),
    /// Print the operating summary of a parameter set.
    Analyze(cli::AnalyzeArgs),
}

#[derive(Args)]
struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "STIRLING_ADDR", default_value = "127.0.0.1:3000")]
    addr: SocketAddr,
    /// Folder of the page's static files [default: static/ of the source tree if present, else ./static]
    #[arg(long, env = "STIRLING_STATIC_DIR")]
    static_dir: Option<PathBuf>,
}

/// `static/` of the source tree when it is there (cargo run, tests), else `./static`.
fn default_static_dir() -> PathBuf {
    let built = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/static"));
    if built.is_dir() {
        built
    } else {
        PathBuf::from("static")
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Analyze(args)) => cli::analyze(args),
        Some(Command::Serve(args)) => serve(args),
        None => serve(ServeArgs::from_env()),
    }
}

impl ServeArgs {
    /// `serve` with no flags: what a bare `stirling-lab` runs (environment variables still apply).
    fn from_env() -> Self {
        #[derive(Parser)]
        struct Only {
            #[command(flatten)]
            serve: ServeArgs,
        }
        Only::parse_from(["stirling-lab"]).serve
    }
}

fn serve(args: ServeArgs) -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info,tower_http=warn".into()),
        )
        .init();
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot start the runtime: {e}");
            return ExitCode::from(1);
        }
    };
    let state = web::AppState {
        static_dir: args.static_dir.unwrap_or_else(default_static_dir),
    };
    match runtime.block_on(web::serve(args.addr, state)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot serve on {}: {e}", args.addr);
            ExitCode::from(1)
        }
    }
}
