//! The web layer: `app(state)` is the whole route table; `serve` runs it until SIGINT/SIGTERM.

pub mod api;
pub mod configs;
pub mod error;
pub mod guard;
pub mod lessons;
pub mod live;
pub mod openapi;
pub mod pages;
pub mod work;

use axum::Router;
use axum::extract::{DefaultBodyLimit, OriginalUri};
use axum::http::{HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post, put};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;
use tower_http::CompressionLevel;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::compression::predicate::{NotForContentType, Predicate, SizeAbove};
use tower_http::services::ServeDir;
use tower_http::set_header::SetResponseHeaderLayer;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

use crate::store::Store;
use error::HttpError;

/// Largest request body accepted, bytes.
pub const BODY_LIMIT: usize = 64 * 1024;
/// A request taking longer than this is answered 408 (and its work stops), unless
/// `--request-timeout-secs` says otherwise.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(10);
/// Responses smaller than this are sent uncompressed: gzip on small JSON costs more than it saves.
pub const COMPRESS_ABOVE_BYTES: u64 = 1024;

/// No inline scripts or styles; everything from this origin; never framed. WebAssembly may be
/// compiled (the core's module), nothing else evaluated.
pub const CSP: &str = "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; font-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

#[derive(Clone)]
pub struct AppState {
    pub static_dir: PathBuf,
    pub store: Store,
    /// What the core keeps between calls (the locus memo of the redraw path).
    pub core: std::sync::Arc<stirling_lab::api::Context>,
    /// How much of the core's work runs at once.
    pub work: std::sync::Arc<work::Lanes>,
    /// A request taking longer is answered 408, and its work is asked to stop.
    pub request_timeout: Duration,
    /// Live sessions: a presenter's state fanned out to its followers.
    pub live: std::sync::Arc<crate::live::Live>,
}

impl AppState {
    pub fn new(static_dir: PathBuf, store: Store, live: crate::live::LiveOptions) -> Self {
        AppState {
            static_dir,
            live: crate::live::Live::new(store.clone(), live),
            store,
            core: Default::default(),
            work: Default::default(),
            request_timeout: REQUEST_TIMEOUT,
        }
    }
}

pub fn app(state: AppState) -> Router {
    let api = Router::new()
        .route("/health", get(api::health))
        .route("/ready", get(api::ready))
        .route("/meta", get(api::meta))
        .route("/presets", get(api::presets))
        .route("/analysis", get(api::get_analysis).post(api::post_analysis))
        .route("/locus", get(api::get_locus).post(api::post_locus))
        .route(
            "/design-map",
            get(api::get_design_map).post(api::post_design_map),
        )
        .route("/simulate", post(api::post_simulate))
        .route("/load-sweep", post(api::post_load_sweep))
        .route("/fit", post(api::post_fit))
        .route("/sensitivity", post(api::post_sensitivity))
        .route("/monte-carlo", post(api::post_monte_carlo))
        .route("/harmonic-balance", post(api::post_harmonic_balance))
        .route("/design", post(api::post_design))
        .route("/start-here", post(api::post_start_here))
        .route("/configs", post(configs::save))
        .route("/configs/check", post(configs::check))
        .route("/configs/{id}", get(configs::get))
        .route("/live", post(live::start))
        .route(
            "/live/{code}",
            put(live::publish).delete(live::end).get(live::status),
        )
        .route("/live/{code}/events", get(live::events))
        .route("/lessons", post(lessons::save))
        .route("/lessons/check", post(lessons::check))
        .route("/lessons/{id}", get(lessons::get))
        .route("/live/{code}/followers", post(lessons::follower))
        .route("/live/{code}/questions", post(lessons::ask))
        .route("/live/{code}/questions/{qid}", get(lessons::tally))
        .route(
            "/live/{code}/questions/{qid}/answers/{follower_id}",
            put(lessons::answer),
        )
        .route("/live/{code}/questions/{qid}/close", post(lessons::close))
        .route("/live/{code}/questions/{qid}/reveal", post(lessons::reveal))
        .route("/openapi.json", get(openapi::spec))
        .fallback(api_not_found);

    let headers = [
        (header::CONTENT_SECURITY_POLICY, CSP),
        (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        (header::REFERRER_POLICY, "no-referrer"),
        (header::X_FRAME_OPTIONS, "DENY"),
        (
            HeaderName::from_static("cross-origin-opener-policy"),
            "same-origin",
        ),
    ];
    let mut router = Router::new()
        .route("/", get(pages::index))
        .route("/c/{id}", get(pages::saved))
        .route("/l/{id}", get(pages::lesson))
        .route("/live/{code}", get(pages::live))
        .route("/core/{file}", get(pages::core_module))
        .nest("/api", api)
        .nest_service(
            "/static",
            ServeDir::new(&state.static_dir).fallback(get(pages::not_found)),
        )
        .fallback(pages::not_found)
        .layer(DefaultBodyLimit::max(BODY_LIMIT))
        .layer(
            CompressionLayer::new()
                .quality(CompressionLevel::Fastest)
                // An event stream goes out event by event: a compressor would hold them back.
                .compress_when(
                    SizeAbove::new(COMPRESS_ABOVE_BYTES)
                        .and(NotForContentType::IMAGES)
                        .and(NotForContentType::const_new("text/event-stream")),
                ),
        )
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            state.request_timeout,
        ))
        .layer(CatchPanicLayer::custom(|_| {
            tracing::error!("a handler panicked");
            error::error_response(StatusCode::INTERNAL_SERVER_ERROR, "internal error")
        }))
        .layer(axum::middleware::from_fn_with_state(
            state.request_timeout,
            error::json_errors,
        ))
        .layer(axum::middleware::from_fn(guard::check));
    for (name, value) in headers {
        router = router.layer(SetResponseHeaderLayer::if_not_present(
            name,
            HeaderValue::from_static(value),
        ));
    }
    router.layer(TraceLayer::new_for_http()).with_state(state)
}

async fn api_not_found(OriginalUri(uri): OriginalUri) -> Response {
    HttpError::NotFound(format!("no API route {}", uri.path())).into_response()
}

/// How the server treats connections.
#[derive(Clone, Copy, Debug)]
pub struct ServeOptions {
    /// A client must send its request headers within this time, or the connection is closed
    /// (no slow-loris client holds a connection open).
    pub header_read_timeout: Duration,
    /// After SIGTERM, in-flight requests get this long to finish.
    pub drain_timeout: Duration,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            header_read_timeout: Duration::from_secs(10),
            drain_timeout: Duration::from_secs(30),
        }
    }
}

/// Binds, prints the URL, serves until SIGINT or SIGTERM, then stops accepting and lets every
/// in-flight request finish (up to the drain timeout) before returning.
pub async fn serve(addr: SocketAddr, state: AppState, opts: ServeOptions) -> std::io::Result<()> {
    use hyper_util::rt::{TokioIo, TokioTimer};
    use hyper_util::server::graceful::GracefulShutdown;
    use hyper_util::service::TowerToHyperService;

    let listener = tokio::net::TcpListener::bind(addr).await?;
    let local = listener.local_addr()?;
    // Tests and scripts read this line to find the port when binding to :0.
    println!("stirling-lab listening on http://{local}");
    tracing::info!(%local, "listening");

    let live = state.live.clone();
    live.start();
    let router = app(state);
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(opts.header_read_timeout)
        .keep_alive(true);
    let graceful = GracefulShutdown::new();
    let signal = shutdown_signal();
    tokio::pin!(signal);
    loop {
        tokio::select! {
            accepted = listener.accept() => {
                let (stream, peer) = match accepted {
                    Ok(c) => c,
                    Err(e) => {
                        // Out of file descriptors and the like: wait a moment, keep serving.
                        tracing::warn!(error = %e, "accept failed");
                        tokio::time::sleep(Duration::from_millis(50)).await;
                        continue;
                    }
                };
                // Without TCP_NODELAY a response's last segment can wait on the peer's delayed ACK.
                if let Err(e) = stream.set_nodelay(true) {
                    tracing::warn!(error = %e, "cannot set TCP_NODELAY");
                }
                if let Err(e) = limit_unsent(&stream) {
                    tracing::warn!(error = %e, "cannot set TCP_NOTSENT_LOWAT");
                }
                let service = TowerToHyperService::new(router.clone());
                let io = TokioIo::new(error::JsonParseErrors::new(stream));
                let conn = http.serve_connection(io, service);
                let conn = graceful.watch(conn);
                tokio::spawn(async move {
                    if let Err(e) = conn.await {
                        tracing::debug!(%peer, error = %e, "connection ended with an error");
                    }
                });
            }
            () = &mut signal => break,
        }
    }
    drop(listener);
    // Followers' streams end now (their pages reconnect, to another instance or to this one
    // when it is back); other requests get the drain time.
    live.close();
    tokio::select! {
        () = graceful.shutdown() => tracing::info!("all connections finished"),
        () = tokio::time::sleep(opts.drain_timeout) => tracing::warn!("drain timeout: closing the remaining connections"),
    }
    Ok(())
}

/// Unsent bytes the kernel holds for one connection before the server stops writing to it.
/// Without a limit a follower that stops reading has megabytes of old states queued for it
/// (the send buffer grows to `tcp_wmem`'s maximum); with it, the server writes only when the
/// connection has taken what it had, and a slow follower's stream skips to the newest state.
#[cfg(target_os = "linux")]
const UNSENT_MAX_BYTES: libc::c_int = 128 * 1024;

#[cfg(target_os = "linux")]
fn limit_unsent(stream: &tokio::net::TcpStream) -> std::io::Result<()> {
    use std::os::fd::AsRawFd;
    let limit = UNSENT_MAX_BYTES;
    // SAFETY: setsockopt reads `size_of::<c_int>()` bytes from a live c_int, on a socket this
    // function borrows (so open for the whole call).
    let rc = unsafe {
        libc::setsockopt(
            stream.as_raw_fd(),
            libc::IPPROTO_TCP,
            libc::TCP_NOTSENT_LOWAT,
            (&raw const limit).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn limit_unsent(_stream: &tokio::net::TcpStream) -> std::io::Result<()> {
    Ok(())
}

async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
    tracing::info!("shutting down: finishing in-flight requests");
}
