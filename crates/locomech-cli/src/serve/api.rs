//! The explorer's JSON endpoints for the snake and the beanie (the sweep jobs are in
//! `jobs.rs`). Each answers with the document of the CLI command it mirrors.

use super::{ApiError, AppStateRef, Limits, bytes_body, compute, grid_body, json_body, known_params, parse_body};
use crate::beanie::{Platform, initial_state, platform_law, simulation_json};
use crate::snake::{check_rtol, connection_json, evaluate_gait};
use anyhow::anyhow;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::response::Response;
use clap::ValueEnum;
use locomech::connection::optimal::Region;
use locomech::figures::curvature_field;
use locomech::gait::{EllipseGait, Gait, trajectory};
use locomech::lie::Pose;
use locomech::model::AnyChain;
use locomech::ode::OdeOptions;
use locomech::system::Body;
use locomech::system::beanie::{Beanies, Request};
use locomech::system::kinematic::KinematicChain;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SVector;
use serde::Deserialize;
use serde_json::json;
use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;
use std::path::Path;
use std::sync::OnceLock;

/// The body frames of the paper's snake the page can choose.
pub const FRAMES: [&str; 3] = ["link1", "middle", "minimum-perturbation"];

/// The snake view's robots: a robot file's chain, or the paper's snake in each frame (the
/// minimum-perturbation frame fitted on first use).
pub struct Snakes {
    /// The robot file, for messages (`None`: the paper's snake).
    file: Option<String>,
    /// The file's chain in its frame, or the paper's snake in the link-1 frame.
    chain: KinematicChain<2>,
    /// The paper's snake in the middle frame.
    middle: Option<KinematicChain<2>>,
    /// The paper's snake in the minimum-perturbation frame over `[−π/2, π/2]²` (cubic), or why
    /// it could not be fitted.
    optimal: OnceLock<Result<KinematicChain<2>, String>>,
}

impl Snakes {
    /// The paper's snake, or the chain of `robot` (which must have two joints).
    pub fn new(robot: Option<&Path>) -> anyhow::Result<Self> {
        let Some(path) = robot else {
            return Ok(Self {
                file: None,
                chain: WheeledChain::three_link(1.0, BodyFrame::Link1)?.into(),
                middle: Some(WheeledChain::three_link(1.0, BodyFrame::Middle)?.into()),
                optimal: OnceLock::new(),
            });
        };
        match crate::robot::chain_from_file(path)? {
            AnyChain::J2(chain) => Ok(Self {
                file: Some(path.display().to_string()),
                chain,
                middle: None,
                optimal: OnceLock::new(),
            }),
            other => Err(anyhow!(
                "--robot {}: the explorer draws two-joint chains, and this one has {} joints",
                path.display(),
                other.joints()
            )),
        }
    }

    /// The chain in the frame a request names (`None`: the default frame).
    pub fn get(&self, frame: Option<&str>) -> Result<&KinematicChain<2>, ApiError> {
        if let Some(name) = &self.file {
            return match frame {
                None => Ok(&self.chain),
                Some(f) => Err(ApiError::Bad(format!(
                    "invalid frame '{f}': the robot file {name} names its own body frame"
                ))),
            };
        }
        match (frame.unwrap_or("link1"), &self.middle) {
            ("link1", _) => Ok(&self.chain),
            ("middle", Some(middle)) => Ok(middle),
            ("minimum-perturbation", _) => self
                .optimal
                .get_or_init(|| {
                    let region = Region {
                        lo: [-FRAC_PI_2; 2],
                        hi: [FRAC_PI_2; 2],
                        samples: 41,
                    };
                    let chain = self.chain.as_wheeled().ok_or("the paper's snake is wheeled")?;
                    chain
                        .minimum_perturbation(&region, 3)
                        .map(|(c, _)| c.into())
                        .map_err(|e| format!("the minimum-perturbation frame could not be fitted: {e}"))
                })
                .as_ref()
                .map_err(|e| ApiError::Bad(e.clone())),
            (f, _) => Err(ApiError::Bad(format!(
                "invalid frame '{f}': expected one of {}",
                FRAMES.join(", ")
            ))),
        }
    }

    fn describe(&self) -> serde_json::Value {
        match &self.file {
            None => json!({
                "robot": "the paper's three-link wheeled snake",
                "frames": FRAMES,
                "lengths": self.chain.lengths(),
            }),
            Some(name) => json!({
                "robot": name,
                "frames": [],
                "lengths": self.chain.lengths(),
            }),
        }
    }
}

/// `GET /api/info`: the robots, frames, caps and version.
pub async fn info(state: AppStateRef) -> Response {
    let mut v = json!({
        "version": env!("CARGO_PKG_VERSION"),
        "limits": state.limits,
        "snake": state.snakes.describe(),
    });
    v["beanie"] = json!({"params": crate::beanie::PARAM_NAMES, "platforms": platform_names()});
    v["platform"] = json!({"params": crate::platform::PARAM_NAMES});
    json_body(&v)
}

fn platform_names() -> Vec<String> {
    Platform::value_variants()
        .iter()
        .filter_map(|p| p.to_possible_value().map(|v| v.get_name().to_string()))
        .collect()
}

// --- the snake ----------------------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionReq {
    shape: [f64; 2],
    frame: Option<String>,
}

/// `POST /api/snake/connection`: as `snake connection --format json`.
pub async fn snake_connection(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: ConnectionReq = parse_body(body, &state.limits)?;
    let st = state.0.clone();
    compute(&state, move || {
        let chain = st.snakes.get(req.frame.as_deref())?;
        connection_json(chain, &req.shape)
            .map(|v| json_body(&v))
            .map_err(ApiError::bad)
    })
    .await
}

/// An ellipse gait `α1 = c1 + B1 cos ωt`, `α2 = c2 + B2 cos(ωt − φ)`, as `snake gait` takes it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GaitReq {
    amplitude: [f64; 2],
    phase: f64,
    #[serde(default)]
    center: [f64; 2],
    frequency: Option<f64>,
    rtol: Option<f64>,
    frame: Option<String>,
    /// Trajectory only: periods to follow (default 2).
    cycles: Option<usize>,
    /// Trajectory only: samples per period (default 120).
    samples: Option<usize>,
}

impl GaitReq {
    fn gait(&self) -> Result<EllipseGait, ApiError> {
        EllipseGait::new(self.center, self.amplitude, self.phase, self.frequency.unwrap_or(1.0)).map_err(ApiError::bad)
    }

    fn rtol(&self) -> Result<f64, ApiError> {
        let rtol = self.rtol.unwrap_or(1e-10);
        check_rtol(rtol).map_err(ApiError::bad)?;
        Ok(rtol)
    }
}

/// `POST /api/snake/gait`: as `snake gait --format json`.
pub async fn snake_gait(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: GaitReq = parse_body(body, &state.limits)?;
    if req.cycles.is_some() || req.samples.is_some() {
        return Err(ApiError::Bad(
            "invalid request: cycles and samples belong to /api/snake/trajectory".into(),
        ));
    }
    let st = state.0.clone();
    compute(&state, move || {
        let chain = st.snakes.get(req.frame.as_deref())?;
        let (gait, rtol) = (req.gait()?, req.rtol()?);
        let row = evaluate_gait(chain, &gait, rtol).map_err(ApiError::bad)?;
        Ok(json_body(&row))
    })
    .await
}

/// Each body's centre and heading in the plane, `[x, y, heading]`, for a body frame at pose `g`
/// relative to a frame at `origin` (the platform's position, or zero).
pub fn links_in_plane(bodies: &[Body<f64, 2>], g: &Pose<f64>, origin: [f64; 2]) -> Vec<[f64; 3]> {
    let (s, c) = g.theta.sin_cos();
    bodies
        .iter()
        .map(|body| {
            let p = body.position;
            [
                origin[0] + g.x + c * p[0] - s * p[1],
                origin[1] + g.y + s * p[0] + c * p[1],
                g.theta + body.heading,
            ]
        })
        .collect()
}

/// Each link's wheel, `[position, angle]`, or `None`.
pub fn wheels_of(chain: &WheeledChain<2>) -> Vec<Option<[f64; 2]>> {
    chain
        .links()
        .iter()
        .map(|l| l.wheel.map(|w| [w.position, w.angle]))
        .collect()
}

/// `POST /api/snake/trajectory`: the robot's motion along a gait, for the animation:
/// `t`, `shape`, `pose` (the body frame's `[x, y, θ]`) and, per sample, each link's centre and
/// heading in the plane (`links`: `[x, y, heading]`), with the link lengths and wheels.
pub async fn snake_trajectory(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: GaitReq = parse_body(body, &state.limits)?;
    let (cycles, per_cycle) = state.limits.path(req.cycles, req.samples)?;
    let st = state.0.clone();
    compute(&state, move || {
        let chain = st.snakes.get(req.frame.as_deref())?;
        let (gait, rtol) = (req.gait()?, req.rtol()?);
        let opts = OdeOptions::with_tolerances(rtol, rtol * 1e-3);
        let path = trajectory(chain, &gait, cycles, per_cycle, &opts).map_err(ApiError::bad)?;
        let links: Vec<Vec<[f64; 3]>> = path
            .iter()
            .map(|(_, b, g)| links_in_plane(&chain.bodies_in_frame(&SVector::from(*b)), g, [0.0, 0.0]))
            .collect();
        let wheels = match chain.as_wheeled() {
            Some(w) => wheels_of(w),
            None => vec![None; chain.lengths().len()],
        };
        Ok(json_body(&json!({
            "t": path.iter().map(|s| s.0).collect::<Vec<_>>(),
            "shape": path.iter().map(|s| s.1).collect::<Vec<_>>(),
            "pose": path.iter().map(|s| [s.2.x, s.2.y, s.2.theta]).collect::<Vec<_>>(),
            "links": links,
            "lengths": chain.lengths(),
            "wheels": wheels,
            "period": gait.period(),
        })))
    })
    .await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurvatureReq {
    grid: Option<usize>,
    range: Option<[f64; 2]>,
    frame: Option<String>,
    /// The value arrays to send (default: all).
    components: Option<Vec<String>>,
}

/// The names of `components` (each one of `known`, default all of them), checked.
pub fn components(asked: Option<&[String]>, known: &[&'static str]) -> Result<Vec<&'static str>, ApiError> {
    let Some(asked) = asked else {
        return Ok(known.to_vec());
    };
    asked
        .iter()
        .map(|c| {
            known
                .iter()
                .find(|k| **k == c.as_str())
                .copied()
                .ok_or_else(|| ApiError::Bad(format!("invalid component '{c}': expected one of {}", known.join(", "))))
        })
        .collect()
}

/// `POST /api/snake/curvature`: `d(−A)` on a grid, as the CLI's summary (`grid`, `masked`,
/// `neg_dA_x`/`neg_dA_theta` ranges) plus the axis and the values (`values.neg_dA_x`, …,
/// row-major with α2 along the rows, `null` where masked; `components` chooses which).
pub async fn snake_curvature(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: CurvatureReq = parse_body(body, &state.limits)?;
    let grid = state.limits.grid(req.grid, req.range)?;
    let (n, lo, hi) = (grid.n(), grid.lo(), grid.hi());
    let names = ["neg_dA_x", "neg_dA_y", "neg_dA_theta"];
    let wanted = components(req.components.as_deref(), &names)?;
    let st = state.0.clone();
    compute(&state, move || {
        let chain = st.snakes.get(req.frame.as_deref())?;
        let frame = req.frame.as_deref().unwrap_or("link1");
        let slot = st.maps.slot(format!("snake {frame} {n} {lo:?} {hi:?} {wanted:?}"));
        let bytes = slot.get_or_init(|| {
            let field = curvature_field(chain, &grid);
            let mut masked = 0;
            let mut values: [Vec<Option<f64>>; 3] = Default::default();
            let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
            for v in &field.values {
                match v {
                    Some(v) => {
                        for k in 0..3 {
                            values[k].push(Some(v[k]));
                            range[k] = [range[k][0].min(v[k]), range[k][1].max(v[k])];
                        }
                    }
                    None => {
                        masked += 1;
                        values.iter_mut().for_each(|c| c.push(None));
                    }
                }
            }
            let r = |k: usize| (range[k][0] <= range[k][1]).then(|| json!({"min": range[k][0], "max": range[k][1]}));
            let columns: Vec<(&str, Vec<Option<f64>>)> = names
                .iter()
                .zip(values)
                .filter(|(name, _)| wanted.contains(name))
                .map(|(name, v)| (*name, v))
                .collect();
            let header = json!({
                "grid": {"n": n, "lo": lo, "hi": hi},
                "masked": masked,
                "neg_dA_x": r(0),
                "neg_dA_y": r(1),
                "neg_dA_theta": r(2),
                "frame": frame,
            });
            grid_body(&header, &grid.axis(), &columns)
        });
        Ok(bytes_body(bytes.clone()))
    })
    .await
}

// --- the beanie ---------------------------------------------------------------------------------

/// The beanie and platform parameters of a request (`{"m": 1, "B": 2, …}`, each 1 unless
/// given), checked as `--param` is.
pub fn beanie_system(
    params: &BTreeMap<String, f64>,
) -> Result<(locomech::system::beanie::BeanieParams, f64), ApiError> {
    known_params(params, &crate::beanie::PARAM_NAMES)?;
    crate::beanie::system(params).map_err(ApiError::bad)
}

/// A final time within the CLI's range and the server's cap.
pub fn check_t_end(t_end: f64, cap: f64, what: &str) -> Result<f64, ApiError> {
    crate::beanie::check_t_end(t_end).map_err(|e| ApiError::Bad(format!("invalid {what} {t_end:?}: {e}")))?;
    if t_end > cap {
        return Err(ApiError::Limit(format!(
            "{what} {t_end:?} exceeds the limit of {cap:?}"
        )));
    }
    Ok(t_end)
}

/// A relative tolerance within the CLI's range.
pub fn check_beanie_rtol(rtol: f64) -> Result<f64, ApiError> {
    crate::beanie::check_rtol(rtol).map_err(|e| ApiError::Bad(format!("invalid rtol {rtol:?}: {e}")))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulateReq {
    #[serde(default)]
    params: BTreeMap<String, f64>,
    platform: Option<String>,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    #[serde(default)]
    initial: BTreeMap<String, f64>,
    t_end: Option<f64>,
    samples: Option<usize>,
    rtol: Option<f64>,
}

/// The platform law named in a request (`passive`, `rotated-sine`, …).
pub fn platform_of(name: Option<&str>) -> Result<Platform, ApiError> {
    match name {
        None => Ok(Platform::default()),
        Some(n) => Platform::from_str(n, false).map_err(|_| {
            ApiError::Bad(format!(
                "invalid platform '{n}': expected one of {}",
                platform_names().join(", ")
            ))
        }),
    }
}

/// `POST /api/beanie/simulate`: as `beanie simulate --format json` (`samples` evenly spaced
/// output times, default 501; `rtol` default 1e-10, as the CLI's).
pub async fn beanie_simulate(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: SimulateReq = parse_body(body, &state.limits)?;
    let Limits {
        max_t_end, max_samples, ..
    } = state.limits;
    let (beanie, mm) = beanie_system(&req.params)?;
    let platform = platform_of(req.platform.as_deref())?;
    let law = platform_law(platform, req.amplitude, req.frequency, "").map_err(ApiError::bad)?;
    let t_end = check_t_end(req.t_end.unwrap_or(100.0), max_t_end, "t_end")?;
    if let Some(w) = req.frequency.filter(|w| w.is_finite() && *w > 0.0) {
        state.limits.periods(w, t_end)?;
    }
    let samples = req.samples.unwrap_or(501);
    if samples < 2 {
        return Err(ApiError::Bad("invalid samples: at least 2".into()));
    }
    if samples > max_samples {
        return Err(ApiError::Limit(format!(
            "samples {samples} exceeds the limit of {max_samples}"
        )));
    }
    let rtol = check_beanie_rtol(req.rtol.unwrap_or(1e-10))?;
    let initial: Vec<String> = req.initial.iter().map(|(k, v)| format!("{k}={v:?}")).collect();
    let y0 = initial_state(&initial).map_err(ApiError::bad)?;
    compute(&state, move || {
        let sys = Beanies::new([beanie], mm).map_err(ApiError::bad)?;
        let request = Request {
            q0: SVector::from_fn(|i, _| y0[i]),
            q_dot0: SVector::from_fn(|i, _| y0[6 + i]),
            t_end,
            times: locomech::ode::linspace(0.0, t_end, samples),
            ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
        };
        let sim = locomech::system::beanie::simulate_one_with_progress(&sys, &law, &request, &mut |_| {})
            .map_err(ApiError::bad)?;
        Ok(json_body(&simulation_json(&sim, &beanie, mm, &law)))
    })
    .await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StabilityReq {
    #[serde(default)]
    params: BTreeMap<String, f64>,
    phi0: Option<f64>,
}

/// `POST /api/beanie/stability`: as `beanie stability --format json` (the passive result:
/// asymptotic `J_LT`, the linearisation and Routh–Hurwitz; `phi0` default π).
pub async fn beanie_stability(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: StabilityReq = parse_body(body, &state.limits)?;
    let (beanie, mm) = beanie_system(&req.params)?;
    let phi0 = req.phi0.unwrap_or(std::f64::consts::PI);
    compute(&state, move || {
        let st = locomech::analysis::stability::stability(&beanie, mm, phi0).map_err(ApiError::bad)?;
        Ok(json_body(&st))
    })
    .await
}
