//! The `stirling-lab` binary: `serve` (the default) runs the dashboard; `analyze` prints the
//! operating summary.

mod cli;
mod live;
mod store;
mod web;

// The elementary functions from the `libm` crate, as in the WebAssembly module: one
// implementation on both hosts, the same bytes for the same request.
stirling_lab::one_libm!();

use clap::{Args, Parser, Subcommand};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use tracing_subscriber::layer::SubscriberExt as _;
use tracing_subscriber::util::SubscriberInitExt as _;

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
    /// Exit 0 when a running server is ready (/api/ready: its store takes a write), for container
    /// health checks and load balancers; with --live, when it answers at all (/api/health).
    Healthcheck {
        #[arg(long, default_value = "127.0.0.1:3000")]
        addr: SocketAddr,
        /// Ask only whether the process answers, not whether its store does.
        #[arg(long)]
        live: bool,
    },
}

#[derive(Args)]
struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "STIRLING_ADDR", default_value = "127.0.0.1:3000")]
    addr: SocketAddr,
    /// Folder of the page's static files [default: static/ of the source tree if present, else ./static]
    #[arg(long, env = "STIRLING_STATIC_DIR")]
    static_dir: Option<PathBuf>,
    /// Saved configurations: a SQLite file path (or sqlite://PATH), or postgres://USER@HOST:PORT/DB
    /// [default: $STIRLING_DATA_DIR/stirling-lab.db, STIRLING_DATA_DIR defaulting to ./data]
    #[arg(long = "db", env = "DATABASE_URL")]
    db: Option<String>,
    /// Seconds a client has to send its request headers before the connection is closed.
    #[arg(long, env = "STIRLING_HEADER_TIMEOUT_SECS", default_value_t = 10.0)]
    header_timeout_secs: f64,
    /// Seconds a request may take before it is answered 408 and its work stopped.
    #[arg(long, env = "STIRLING_REQUEST_TIMEOUT_SECS", default_value_t = 10.0)]
    request_timeout_secs: f64,
    /// Seconds a live session may go without a publish before it ends.
    #[arg(long, env = "STIRLING_LIVE_IDLE_SECS", default_value_t = live::IDLE.as_secs_f64())]
    live_idle_secs: f64,
    /// Seconds between heartbeats on an idle follower's event stream.
    #[arg(long, env = "STIRLING_LIVE_HEARTBEAT_SECS", default_value_t = live::HEARTBEAT.as_secs_f64())]
    live_heartbeat_secs: f64,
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
        Some(Command::Healthcheck { addr, live }) => healthcheck(addr, live),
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
    // Colour only on a terminal, and never where NO_COLOR is set (no-color.org): a log written
    // to a file or a journal stays plain text.
    let colour = std::io::IsTerminal::is_terminal(&std::io::stderr())
        && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    // RUST_LOG as `level,target=level,…` (the targets filter: no regular expressions to build).
    let filter: tracing_subscriber::filter::Targets = std::env::var("RUST_LOG")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| "info,tower_http=warn".parse().expect("a valid filter"));
    tracing_subscriber::fmt()
        .with_ansi(colour)
        .with_writer(std::io::stderr)
        .finish()
        .with(filter)
        .init();
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot start the runtime: {e}");
            return ExitCode::from(1);
        }
    };
    let db = args.db.unwrap_or_else(|| {
        let dir = std::env::var("STIRLING_DATA_DIR").unwrap_or_else(|_| "data".into());
        format!("{dir}/stirling-lab.db")
    });
    let store = match runtime.block_on(store::Store::open(&db)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    tracing::info!(backend = store.kind(), "store open");
    for (flag, secs, most) in [
        ("--header-timeout-secs", args.header_timeout_secs, 3600.0),
        ("--request-timeout-secs", args.request_timeout_secs, 3600.0),
        ("--live-idle-secs", args.live_idle_secs, 7.0 * 86_400.0),
        ("--live-heartbeat-secs", args.live_heartbeat_secs, 3600.0),
    ] {
        if !(secs.is_finite() && (0.1..=most).contains(&secs)) {
            eprintln!("error: {flag} must be between 0.1 and {most}, not {secs}");
            return ExitCode::from(2);
        }
    }
    let live = live::LiveOptions {
        idle: std::time::Duration::from_secs_f64(args.live_idle_secs),
        heartbeat: std::time::Duration::from_secs_f64(args.live_heartbeat_secs),
    };
    let mut state = web::AppState::new(
        args.static_dir.unwrap_or_else(default_static_dir),
        store.clone(),
        live,
    );
    state.request_timeout = std::time::Duration::from_secs_f64(args.request_timeout_secs);
    let opts = web::ServeOptions {
        header_read_timeout: std::time::Duration::from_secs_f64(args.header_timeout_secs),
        ..Default::default()
    };
    let served = runtime.block_on(web::serve(args.addr, state, opts));
    // Every connection closed: SQLite checkpoints and removes its -wal and -shm files.
    runtime.block_on(store.close());
    match served {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot serve on {}: {e}", args.addr);
            ExitCode::from(1)
        }
    }
}

/// A bare HTTP/1.1 GET of /api/ready (or /api/health): no client library, no curl in the
/// container.
fn healthcheck(addr: SocketAddr, live: bool) -> ExitCode {
    let (path, want) = if live {
        ("/api/health", "\"status\":\"ok\"")
    } else {
        ("/api/ready", "\"status\":\"ready\"")
    };
    use std::io::{Read, Write};
    let timeout = std::time::Duration::from_secs(3);
    let answer = (|| -> std::io::Result<String> {
        let mut s = std::net::TcpStream::connect_timeout(&addr, timeout)?;
        s.set_read_timeout(Some(timeout))?;
        write!(
            s,
            "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
        )?;
        let mut out = String::new();
        s.read_to_string(&mut out)?;
        Ok(out)
    })();
    match answer {
        Ok(a) if a.starts_with("HTTP/1.1 200") && a.contains(want) => ExitCode::SUCCESS,
        Ok(a) => {
            eprintln!("unhealthy: {}", a.lines().next().unwrap_or(""));
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("unhealthy: {e}");
            ExitCode::from(1)
        }
    }
}
