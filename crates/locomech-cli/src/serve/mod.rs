//! `locomech serve`: the explorer in the browser. A local HTTP server (axum on tokio) serves one
//! page (plain JavaScript and canvas, embedded in the binary: it works offline) and a JSON API
//! over the library, one endpoint per CLI command, answering with the CLI's `--format json`
//! documents (`docs/api.md`).
//!
//! * Requests are validated: bad input is a 400 with the CLI's one-line message, an oversized
//!   body a 413, a grid, horizon or sweep beyond the server's caps a 422 naming the cap.
//! * Computations run on the blocking pool behind a semaphore (a bounded number at once, the
//!   rest queue); frequency sweeps are jobs on their own thread pool, so a sweep never holds up
//!   a gait or a map. A job streams its progress as server-sent events and can be cancelled.
//! * It listens on 127.0.0.1 unless told otherwise, logs requests with `--verbose`, and stops
//!   cleanly on Ctrl-C (or SIGTERM), cancelling running jobs.

mod api;
mod jobs;
mod platform;

use crate::common::Ui;
use anyhow::{Context, Result};
use axum::Router;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use clap::Args;
use locomech::connection::grid::ShapeGrid;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

/// Arguments of `locomech serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// TCP port (0: any free port; the address is printed on stderr).
    #[arg(long, default_value = "8080")]
    port: u16,
    /// Address to listen on (the default serves this machine only).
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// A robot file (TOML, a two-joint kinematic chain) for the snake view instead of the
    /// paper's three-link snake.
    #[arg(long, value_name = "FILE.toml")]
    robot: Option<PathBuf>,
    /// The most computations at once (the rest wait their turn) [default: 2 × cores].
    #[arg(long, value_name = "N", value_parser = crate::common::count)]
    workers: Option<usize>,
}

/// The largest request body accepted, in bytes.
pub const MAX_BODY: usize = 64 * 1024;

/// The server's caps on the work one request may ask for.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Limits {
    /// Points per axis of a curvature map.
    pub max_grid: usize,
    /// Final time of a beanie simulation.
    pub max_t_end: f64,
    /// Output samples of a simulation or trajectory.
    pub max_samples: usize,
    /// Frequencies of one sweep.
    pub max_frequencies: usize,
    /// Final time of each point of a sweep.
    pub max_sweep_t_end: f64,
    /// Forcing periods of one simulation, `ω T / 2π`.
    pub max_periods: f64,
    /// Forcing periods of one sweep in all, `Σ ω T / 2π`.
    pub max_sweep_periods: f64,
    /// Sweeps running at once.
    pub max_jobs: usize,
    /// Request body, bytes.
    pub max_body: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_grid: 401,
            max_t_end: 2000.0,
            max_samples: 20_000,
            max_frequencies: 1000,
            max_sweep_t_end: 2000.0,
            max_periods: 1e5,
            max_sweep_periods: 1e6,
            max_jobs: 2,
            max_body: MAX_BODY,
        }
    }
}

/// The most periods of one trajectory or motion.
pub const MAX_CYCLES: usize = 20;

impl Limits {
    /// The periods and samples per period of a trajectory (defaults 2 and 120), checked.
    pub fn path(&self, cycles: Option<usize>, samples: Option<usize>) -> Result<(usize, usize), ApiError> {
        let (cycles, per_cycle) = (cycles.unwrap_or(2), samples.unwrap_or(120));
        if cycles == 0 || per_cycle < 2 {
            return Err(ApiError::Bad(
                "invalid request: cycles must be at least 1 and samples at least 2".into(),
            ));
        }
        if cycles > MAX_CYCLES {
            return Err(ApiError::Limit(format!(
                "cycles {cycles} exceeds the limit of {MAX_CYCLES}"
            )));
        }
        let total = cycles.saturating_mul(per_cycle);
        if total > self.max_samples {
            return Err(ApiError::Limit(format!(
                "cycles × samples = {total} exceeds the limit of {} samples",
                self.max_samples
            )));
        }
        Ok((cycles, per_cycle))
    }

    /// The shape grid of a map request (default 101 points over `[−π/2, π/2]`), checked.
    pub fn grid(&self, n: Option<usize>, range: Option<[f64; 2]>) -> Result<ShapeGrid, ApiError> {
        let n = n.unwrap_or(101);
        if n > self.max_grid {
            return Err(ApiError::Limit(format!(
                "grid {n} exceeds the limit of {} points per axis",
                self.max_grid
            )));
        }
        let [lo, hi] = range.unwrap_or([-FRAC_PI_2, FRAC_PI_2]);
        ShapeGrid::new(lo, hi, n).map_err(ApiError::bad)
    }

    /// Checks the forcing periods `ω T / 2π` of one run.
    pub fn periods(&self, omega: f64, t_end: f64) -> Result<(), ApiError> {
        let periods = omega * t_end / std::f64::consts::TAU;
        if periods > self.max_periods {
            return Err(ApiError::Limit(format!(
                "ω T / 2π = {periods:.3e} forcing periods, over the limit of {:e}",
                self.max_periods
            )));
        }
        Ok(())
    }
}

/// Checks that every parameter of a request is one of `known` (the CLI's `--param` names).
pub fn known_params(params: &BTreeMap<String, f64>, known: &[&str]) -> Result<(), ApiError> {
    match params.keys().find(|k| !known.contains(&k.as_str())) {
        Some(k) => Err(ApiError::Bad(format!(
            "unknown parameter '{k}' (known: {})",
            known.join(", ")
        ))),
        None => Ok(()),
    }
}

/// An answer other than success: its status and one-line message (`{"error": "…"}`).
#[derive(Debug)]
pub enum ApiError {
    /// 400: the request is malformed or its values are invalid.
    Bad(String),
    /// 404: no such job or route.
    NotFound(String),
    /// 405: the route exists, not with this method.
    MethodNotAllowed(String),
    /// 413: the body is too large.
    TooLarge(String),
    /// 422: the request asks for more work than the server's caps.
    Limit(String),
    /// 429: too many jobs running.
    Busy(String),
    /// 500: the server failed (a bug).
    Internal(String),
}

impl ApiError {
    /// A 400 from any error, its causes joined on one line as the CLI prints them.
    pub fn bad(e: impl Into<anyhow::Error>) -> Self {
        Self::Bad(format!("{:#}", e.into()))
    }

    fn status(&self) -> StatusCode {
        match self {
            Self::Bad(_) => StatusCode::BAD_REQUEST,
            Self::NotFound(_) => StatusCode::NOT_FOUND,
            Self::MethodNotAllowed(_) => StatusCode::METHOD_NOT_ALLOWED,
            Self::TooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            Self::Limit(_) => StatusCode::UNPROCESSABLE_ENTITY,
            Self::Busy(_) => StatusCode::TOO_MANY_REQUESTS,
            Self::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    fn message(&self) -> &str {
        match self {
            Self::Bad(m)
            | Self::NotFound(m)
            | Self::MethodNotAllowed(m)
            | Self::TooLarge(m)
            | Self::Limit(m)
            | Self::Busy(m)
            | Self::Internal(m) => m,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let one_line = self.message().replace('\n', " ");
        (self.status(), json_body(&serde_json::json!({ "error": one_line }))).into_response()
    }
}

/// A JSON response body.
pub fn json_body<T: serde::Serialize + ?Sized>(value: &T) -> Response {
    match serde_json::to_vec(value) {
        Ok(bytes) => ([(header::CONTENT_TYPE, "application/json")], bytes).into_response(),
        Err(e) => ApiError::Internal(format!("could not encode the answer: {e}")).into_response(),
    }
}

/// The answer for a grid: the small `header` object with `axis` and `values` (named columns,
/// `null` where masked) appended, the numbers written straight into the body (shortest
/// round-trip form) rather than through a value tree: a 201² map is 1.7 MB of numbers.
pub fn grid_body(header: &serde_json::Value, axis: &[f64], columns: &[(&str, Vec<Option<f64>>)]) -> Bytes {
    // a map of numbers, strings and nulls always encodes
    let head = serde_json::to_vec(header).unwrap_or_else(|_| b"{}".to_vec());
    let cells: usize = columns.iter().map(|c| c.1.len()).sum();
    let mut out = Vec::with_capacity(head.len() + 24 * (cells + axis.len()) + 64);
    // the header without its closing brace
    out.extend_from_slice(head.strip_suffix(b"}").unwrap_or(&head));
    if head.len() > 2 {
        out.push(b',');
    }
    let list = |out: &mut Vec<u8>, values: &mut dyn Iterator<Item = Option<f64>>| {
        out.push(b'[');
        for (k, v) in values.enumerate() {
            if k > 0 {
                out.push(b',');
            }
            match v {
                Some(v) if v.is_finite() => crate::output::push_num(out, v),
                _ => out.extend_from_slice(b"null"),
            }
        }
        out.push(b']');
    };
    out.extend_from_slice(b"\"axis\":");
    list(&mut out, &mut axis.iter().map(|v| Some(*v)));
    out.extend_from_slice(b",\"values\":{");
    for (k, (name, values)) in columns.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        out.push(b'"');
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(b"\":");
        list(&mut out, &mut values.iter().copied());
    }
    out.extend_from_slice(b"}}");
    out.into()
}

/// A JSON answer already encoded.
pub fn bytes_body(bytes: Bytes) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], bytes).into_response()
}

/// The most map answers kept.
const MAP_CACHE: usize = 16;

/// Recent map answers by request. A map is a function of its request alone, and the page (and
/// its users) ask for the same few maps again and again; a map asked for while it is being
/// computed waits for that computation instead of repeating it.
#[derive(Default)]
pub struct MapCache {
    entries: std::sync::Mutex<std::collections::VecDeque<(String, Arc<std::sync::OnceLock<Bytes>>)>>,
}

impl MapCache {
    /// The slot of `key` (new and empty, or the one already there), the most recent last.
    pub fn slot(&self, key: String) -> Arc<std::sync::OnceLock<Bytes>> {
        let Ok(mut entries) = self.entries.lock() else {
            return Arc::default();
        };
        if let Some(i) = entries.iter().position(|(k, _)| *k == key) {
            let entry = entries.remove(i).unwrap_or_else(|| (key, Arc::default()));
            let slot = entry.1.clone();
            entries.push_back(entry);
            return slot;
        }
        let slot: Arc<std::sync::OnceLock<Bytes>> = Arc::default();
        entries.push_back((key, slot.clone()));
        while entries.len() > MAP_CACHE {
            entries.pop_front();
        }
        slot
    }
}

/// The request body parsed as `T` (unknown keys rejected), or the error to answer with.
pub fn parse_body<T: DeserializeOwned>(body: Result<Bytes, BytesRejection>, limits: &Limits) -> Result<T, ApiError> {
    let bytes = body.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::TooLarge(format!(
                "request body larger than the limit of {} bytes",
                limits.max_body
            ))
        } else {
            ApiError::Bad(format!("could not read the request body: {e}"))
        }
    })?;
    let text = if bytes.iter().all(u8::is_ascii_whitespace) {
        &b"{}"[..]
    } else {
        &bytes[..]
    };
    serde_json::from_slice(text).map_err(|e| ApiError::Bad(format!("invalid request: {e}")))
}

/// What every handler shares.
pub struct AppState {
    /// The caps on one request.
    pub limits: Limits,
    /// The snake view's robots.
    pub snakes: api::Snakes,
    /// Permits for computations at once.
    pub compute: tokio::sync::Semaphore,
    /// Running and recent sweeps.
    pub jobs: jobs::Jobs,
    /// Recent maps.
    pub maps: MapCache,
}

/// Runs `f` on the blocking pool once a compute permit is free.
pub async fn compute<T: Send + 'static>(
    state: &Arc<AppState>,
    f: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    let _permit = state
        .compute
        .acquire()
        .await
        .map_err(|_| ApiError::Internal("the server is shutting down".into()))?;
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|e| ApiError::Internal(format!("the computation failed: {e}")))?
}

/// The page and its assets (embedded).
const INDEX_HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");
const STYLE_CSS: &str = include_str!("page/style.css");

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [(header::CONTENT_TYPE, kind), (header::CACHE_CONTROL, "no-cache")],
        body,
    )
        .into_response()
}

/// The router: the page, its assets and the API.
pub fn router(state: Arc<AppState>, verbose: bool) -> Router {
    let mut app = Router::new()
        .route("/", get(|| async { asset("text/html; charset=utf-8", INDEX_HTML) }))
        .route(
            "/app.js",
            get(|| async { asset("text/javascript; charset=utf-8", APP_JS) }),
        )
        .route(
            "/style.css",
            get(|| async { asset("text/css; charset=utf-8", STYLE_CSS) }),
        )
        .route("/api/info", get(api::info))
        .route("/api/snake/connection", post(api::snake_connection))
        .route("/api/snake/gait", post(api::snake_gait))
        .route("/api/snake/curvature", post(api::snake_curvature))
        .route("/api/snake/trajectory", post(api::snake_trajectory))
        .route("/api/platform/connection", post(platform::connection))
        .route("/api/platform/curvature", post(platform::curvature))
        .route("/api/platform/inputs", post(platform::inputs))
        .route("/api/platform/motion", post(platform::motion))
        .route("/api/platform/drive", post(platform::drive))
        .route("/api/platform/harmonic-balance", post(platform::harmonic))
        .route("/api/beanie/simulate", post(api::beanie_simulate))
        .route("/api/beanie/stability", post(api::beanie_stability))
        .route("/api/beanie/sweep", post(jobs::start_sweep))
        .route("/api/jobs/{id}", get(jobs::status).delete(jobs::cancel))
        .route("/api/jobs/{id}/events", get(jobs::events))
        .fallback(|| async { ApiError::NotFound("no such page or endpoint (see docs/api.md)".into()) })
        .method_not_allowed_fallback(|| async {
            ApiError::MethodNotAllowed("this endpoint does not take that method (see docs/api.md)".into())
        })
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .with_state(state);
    if verbose {
        app = app.layer(middleware::from_fn(log_request));
    }
    app
}

/// `--verbose`: one line per request on stderr (method, path, status, time).
async fn log_request(req: Request, next: Next) -> Response {
    let (method, path) = (req.method().clone(), req.uri().path().to_string());
    let started = Instant::now();
    let res = next.run(req).await;
    errln!(
        "{method} {path} {} {:.1} ms",
        res.status().as_u16(),
        started.elapsed().as_secs_f64() * 1e3
    );
    res
}

/// Runs `locomech serve`.
pub fn run(args: ServeArgs, ui: &Ui) -> Result<ExitCode> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let workers = args.workers.unwrap_or(2 * cores);
    let snakes = api::Snakes::new(args.robot.as_deref())?;
    let state = Arc::new(AppState {
        limits: Limits::default(),
        snakes,
        compute: tokio::sync::Semaphore::new(workers),
        jobs: jobs::Jobs::new(cores)?,
        maps: MapCache::default(),
    });
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(cores.clamp(1, 4))
        .max_blocking_threads(workers + 4)
        .enable_all()
        .build()
        .context("could not start the server's runtime")?;
    let verbose = ui.verbose();
    runtime.block_on(async move {
        let addr = SocketAddr::new(args.bind, args.port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .with_context(|| format!("could not listen on {addr}"))?;
        let local = listener.local_addr()?;
        // the one line a script waits for (always printed, even with --quiet)
        errln!("locomech explorer listening on http://{local}/ (Ctrl-C stops it)");
        let app = router(state.clone(), verbose);
        axum::serve(listener, app)
            .with_graceful_shutdown(shutdown_signal(state))
            .await
            .context("the server failed")?;
        errln!("locomech explorer stopped");
        Ok(ExitCode::SUCCESS)
    })
}

/// Resolves on Ctrl-C or SIGTERM, after cancelling the running jobs (their event streams end,
/// so the graceful shutdown does not wait on them).
async fn shutdown_signal(state: Arc<AppState>) {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = terminate => {},
    }
    state.jobs.cancel_all();
}

/// The shared state of a handler.
pub type AppStateRef = State<Arc<AppState>>;
