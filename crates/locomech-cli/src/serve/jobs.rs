//! Frequency sweeps as jobs: `POST /api/beanie/sweep` starts one on the jobs' own thread pool
//! and answers at once with its id; `GET /api/jobs/{id}/events` streams its progress as
//! server-sent events (`progress`, then one of `done`, `cancelled`, `failed`);
//! `GET /api/jobs/{id}` is its state; `DELETE /api/jobs/{id}` cancels it (the frequencies not
//! yet started are skipped, so it stops within one point's time).

use super::api::{beanie_system, check_beanie_rtol, check_t_end};
use super::{ApiError, AppStateRef, json_body, parse_body};
use crate::beanie::SweepSummary;
use axum::body::Bytes;
use axum::extract::Path;
use axum::extract::rejection::BytesRejection;
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use locomech::analysis::frequency::{Sweep, SweepPoint, frequencies, mean_forward_momentum};
use locomech::ode::OdeOptions;
use locomech::system::beanie::{DriveLaw, PlatformDrive};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::convert::Infallible;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use tokio::sync::watch;

/// The finished jobs kept for `GET /api/jobs/{id}`.
const KEEP_FINISHED: usize = 32;

/// Where a job is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// Computing.
    Running,
    /// Every frequency computed (`result` holds the sweep).
    Done,
    /// Cancelled before it finished.
    Cancelled,
    /// A frequency failed (`error` says which and why).
    Failed,
}

/// A job's state as its events and `GET /api/jobs/{id}` report it.
#[derive(Debug, Clone, Serialize)]
pub struct Snapshot {
    /// The job's id.
    pub id: u64,
    /// Where it is.
    pub state: JobState,
    /// Frequencies finished.
    pub done: usize,
    /// Frequencies in the sweep.
    pub total: usize,
    /// The sweep, as `beanie sweep --format json` prints it (once done).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub result: Option<serde_json::Value>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

struct Job {
    cancel: AtomicBool,
    state: watch::Sender<Snapshot>,
}

/// The running and recent jobs, and the pool they run on.
pub struct Jobs {
    pool: Arc<rayon::ThreadPool>,
    next: AtomicU64,
    running: Arc<AtomicUsize>,
    jobs: Mutex<BTreeMap<u64, Arc<Job>>>,
}

impl Jobs {
    /// A registry whose jobs share a pool of `threads` threads (apart from the pool that
    /// serves maps and gaits).
    pub fn new(threads: usize) -> anyhow::Result<Self> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .thread_name(|i| format!("locomech-job-{i}"))
            .build()?;
        Ok(Self {
            pool: Arc::new(pool),
            next: AtomicU64::new(1),
            running: Arc::new(AtomicUsize::new(0)),
            jobs: Mutex::new(BTreeMap::new()),
        })
    }

    fn get(&self, id: u64) -> Result<Arc<Job>, ApiError> {
        self.jobs
            .lock()
            .map_err(|_| ApiError::Internal("the job table is poisoned".into()))?
            .get(&id)
            .cloned()
            .ok_or_else(|| ApiError::NotFound(format!("no job {id} (finished jobs are kept for a while only)")))
    }

    /// Cancels every running job (at shutdown).
    pub fn cancel_all(&self) {
        if let Ok(jobs) = self.jobs.lock() {
            for job in jobs.values() {
                job.cancel.store(true, Ordering::Relaxed);
            }
        }
    }

    fn insert(&self, job: Arc<Job>, id: u64) -> Result<(), ApiError> {
        let mut jobs = self
            .jobs
            .lock()
            .map_err(|_| ApiError::Internal("the job table is poisoned".into()))?;
        let finished: Vec<u64> = jobs
            .iter()
            .filter(|(_, j)| j.state.borrow().state != JobState::Running)
            .map(|(k, _)| *k)
            .collect();
        for k in finished.iter().take(finished.len().saturating_sub(KEEP_FINISHED)) {
            jobs.remove(k);
        }
        jobs.insert(id, job);
        Ok(())
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepReq {
    #[serde(default)]
    params: BTreeMap<String, f64>,
    /// `LO:HI:N`, as `--frequencies`.
    frequencies: String,
    amplitude: Option<f64>,
    t_end: Option<f64>,
    #[serde(default)]
    initial: BTreeMap<String, f64>,
    #[serde(default)]
    velocity_law: bool,
    rtol: Option<f64>,
}

/// `POST /api/beanie/sweep`: starts a sweep (202 with `{"id", "events", "status"}`).
pub async fn start_sweep(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: SweepReq = parse_body(body, &state.limits)?;
    let limits = state.limits;
    let (beanie, mm) = beanie_system(&req.params)?;
    let (lo, hi, n) = crate::common::frequency_spec(&req.frequencies).map_err(ApiError::bad)?;
    if n > limits.max_frequencies {
        return Err(ApiError::Limit(format!(
            "{n} frequencies exceed the limit of {}",
            limits.max_frequencies
        )));
    }
    let omegas =
        frequencies(lo, hi, n).map_err(|e| ApiError::Bad(format!("invalid frequencies '{}': {e}", req.frequencies)))?;
    let t_end = check_t_end(req.t_end.unwrap_or(300.0), limits.max_sweep_t_end, "t_end")?;
    if let Some(w) = omegas.iter().find(|w| 3.0 * std::f64::consts::TAU / **w > t_end) {
        return Err(ApiError::Bad(format!(
            "invalid t_end {t_end:?}: shorter than three forcing periods at ω = {w:?}"
        )));
    }
    let periods: f64 = omegas.iter().map(|w| w * t_end / std::f64::consts::TAU).sum();
    if periods > limits.max_sweep_periods {
        return Err(ApiError::Limit(format!(
            "the sweep asks for {periods:.3e} forcing periods in all (Σ ω T / 2π), over the limit of {:e}",
            limits.max_sweep_periods
        )));
    }
    let amplitude = req.amplitude.unwrap_or(1.0);
    PlatformDrive::<1>::new(DriveLaw::RotatedSine, amplitude, omegas[0], 0)
        .map_err(|e| ApiError::Bad(format!("invalid amplitude {amplitude:?}: {e}")))?;
    if let Some(k) = req.initial.keys().find(|k| !["theta", "phi"].contains(&k.as_str())) {
        return Err(ApiError::Bad(format!(
            "unknown initial entry '{k}' (known: theta, phi)"
        )));
    }
    let initial = (
        req.initial.get("theta").copied().unwrap_or(0.0),
        req.initial.get("phi").copied().unwrap_or(0.0),
    );
    if !(initial.0.is_finite() && initial.1.is_finite()) {
        return Err(ApiError::Bad("invalid initial: theta and phi must be finite".into()));
    }
    let rtol = check_beanie_rtol(req.rtol.unwrap_or(1e-8))?;
    let sweep = Sweep {
        beanie,
        platform_mass: mm,
        amplitude,
        t_end,
        initial,
        ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
        velocity_law: req.velocity_law,
    };

    let jobs = &state.jobs;
    // claim a slot, or say the server is busy
    if jobs
        .running
        .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |r| {
            (r < limits.max_jobs).then_some(r + 1)
        })
        .is_err()
    {
        return Err(ApiError::Busy(format!(
            "{} sweeps are running, the limit; wait for one or cancel it",
            limits.max_jobs
        )));
    }
    let id = jobs.next.fetch_add(1, Ordering::Relaxed);
    let (tx, _) = watch::channel(Snapshot {
        id,
        state: JobState::Running,
        done: 0,
        total: n,
        result: None,
        error: None,
    });
    let job = Arc::new(Job {
        cancel: AtomicBool::new(false),
        state: tx,
    });
    if let Err(e) = jobs.insert(job.clone(), id) {
        jobs.running.fetch_sub(1, Ordering::SeqCst);
        return Err(e);
    }
    let (pool, running) = (jobs.pool.clone(), jobs.running.clone());
    let natural = (beanie.omega_nat(), beanie.omega_mod());
    std::thread::spawn(move || {
        let results: Vec<Option<Result<SweepPoint, _>>> = pool.install(|| {
            omegas
                .par_iter()
                .map(|&w| {
                    if job.cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let r = mean_forward_momentum(&sweep, w);
                    job.state.send_modify(|s| s.done += 1);
                    Some(r)
                })
                .collect()
        });
        let cancelled = job.cancel.load(Ordering::Relaxed) || results.iter().any(Option::is_none);
        let mut points = Vec::with_capacity(results.len());
        let mut error = None;
        for (r, w) in results.into_iter().zip(&omegas) {
            match r {
                Some(Ok(p)) => points.push(p),
                Some(Err(e)) => {
                    error.get_or_insert(format!("frequency ω = {w:?}: {e}"));
                }
                None => {}
            }
        }
        let summary = SweepSummary {
            omega_nat: Some(natural.0),
            omega_mod: Some(natural.1),
            t_end,
            amplitude,
            points: &points,
            rhs_evals: points.iter().map(|p| p.rhs_evals).sum(),
        };
        let result = serde_json::to_value(&summary).ok();
        running.fetch_sub(1, Ordering::SeqCst);
        job.state.send_modify(|s| {
            if cancelled {
                s.state = JobState::Cancelled;
            } else if let Some(e) = error {
                s.state = JobState::Failed;
                s.error = Some(e);
            } else {
                s.state = JobState::Done;
                s.result = result;
            }
        });
    });
    let mut res = json_body(&serde_json::json!({
        "id": id,
        "total": n,
        "status": format!("/api/jobs/{id}"),
        "events": format!("/api/jobs/{id}/events"),
    }));
    *res.status_mut() = StatusCode::ACCEPTED;
    Ok(res)
}

fn job_id(raw: &str) -> Result<u64, ApiError> {
    raw.parse()
        .map_err(|_| ApiError::NotFound(format!("no job '{raw}' (job ids are whole numbers)")))
}

/// `GET /api/jobs/{id}`: the job's state.
pub async fn status(state: AppStateRef, Path(id): Path<String>) -> Result<Response, ApiError> {
    let job = state.jobs.get(job_id(&id)?)?;
    let snap = job.state.borrow().clone();
    Ok(json_body(&snap))
}

/// `DELETE /api/jobs/{id}`: cancels the job (a finished job stays as it was).
pub async fn cancel(state: AppStateRef, Path(id): Path<String>) -> Result<Response, ApiError> {
    let job = state.jobs.get(job_id(&id)?)?;
    let running = job.state.borrow().state == JobState::Running;
    if running {
        job.cancel.store(true, Ordering::Relaxed);
    }
    Ok(json_body(
        &serde_json::json!({"id": job.state.borrow().id, "cancelled": running}),
    ))
}

/// `GET /api/jobs/{id}/events`: `progress` events (`{"id", "state", "done", "total"}`) as
/// points finish, then one `done` (with `result`), `cancelled` or `failed` (with `error`).
pub async fn events(state: AppStateRef, Path(id): Path<String>) -> Result<Response, ApiError> {
    let job = state.jobs.get(job_id(&id)?)?;
    let rx = job.state.subscribe();
    let stream = futures_util::stream::unfold((rx, true, false), |(mut rx, first, finished)| async move {
        if finished {
            return None;
        }
        if !first && rx.changed().await.is_err() {
            return None;
        }
        let snap = rx.borrow_and_update().clone();
        let (name, terminal) = match snap.state {
            JobState::Running => ("progress", false),
            JobState::Done => ("done", true),
            JobState::Cancelled => ("cancelled", true),
            JobState::Failed => ("failed", true),
        };
        let data = serde_json::to_string(&snap).unwrap_or_else(|_| "{}".into());
        Some((
            Ok::<_, Infallible>(Event::default().event(name).data(data)),
            (rx, false, terminal),
        ))
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()).into_response())
}
