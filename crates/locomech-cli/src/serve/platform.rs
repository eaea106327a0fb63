//! The explorer's endpoints for the paper's robot on its movable platform: the mechanical
//! connection at a shape, `d(−A_ext)` over a grid, the platform inputs a gait requires, and the
//! motion of robot and platform together.

use super::api::{links_in_plane, wheels_of};
use super::{ApiError, AppStateRef, bytes_body, compute, grid_body, json_body, known_params, parse_body};
use crate::platform::{PARAM_NAMES, check_drive, connection_json2, system};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::response::Response;
use locomech::analysis::drive::{DriveOptions, PlatformInputs, drive_each};
use locomech::analysis::harmonic::harmonic_balance;
use locomech::connection::LocalConnection;
use locomech::connection::grid::evaluate;
use locomech::connection::rotated::Rotated;
use locomech::figures::curvature_field;
use locomech::gait::{EllipseGait, Gait, push_each, trajectory};
use locomech::ode::OdeOptions;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::WheeledChain;
use nalgebra::{SMatrix, SVector};
use serde::Deserialize;
use serde_json::json;
use std::collections::BTreeMap;

/// The integration tolerances of `platform inputs`.
const INPUT_TOLERANCES: (f64, f64) = (1e-11, 1e-13);

/// The paper's robot on its platform from a request's parameters (`{"Ml": 1, "Mp": 2, …}`),
/// checked as `--param` is.
fn platform_system(params: &BTreeMap<String, f64>) -> Result<OnPlatform<WheeledChain, 3>, ApiError> {
    known_params(params, &PARAM_NAMES)?;
    system(params).map_err(ApiError::bad)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionReq {
    shape: [f64; 2],
    heading: Option<f64>,
    #[serde(default)]
    params: BTreeMap<String, f64>,
}

/// `POST /api/platform/connection`: as `platform connection --format json`.
pub async fn connection(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: ConnectionReq = parse_body(body, &state.limits)?;
    let sys = platform_system(&req.params)?;
    if let Some(h) = req.heading.filter(|h| !h.is_finite()) {
        return Err(ApiError::Bad(format!("invalid heading {h:?}: must be finite")));
    }
    compute(&state, move || {
        let b = req.shape;
        let (a, da) = match req.heading {
            Some(theta) => {
                let r = Rotated { inner: &sys, theta };
                (r.connection_at(b), r.exterior_derivative_pair(b, 0, 1))
            }
            None => (sys.connection_at(b), sys.exterior_derivative_pair(b, 0, 1)),
        };
        let (a, da) = (a.map_err(ApiError::bad)?, da.map_err(ApiError::bad)?);
        let a = SMatrix::<f64, 2, 2>::from_fn(|r, c| a[(r, c)]);
        let (value, _, _) =
            connection_json2(&a, [da[0], da[1]], b, req.heading, sys.total_mass()).map_err(ApiError::bad)?;
        Ok(json_body(&value))
    })
    .await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurvatureReq {
    grid: Option<usize>,
    range: Option<[f64; 2]>,
    #[serde(default)]
    params: BTreeMap<String, f64>,
    /// The value arrays to send (default: all).
    components: Option<Vec<String>>,
}

/// `POST /api/platform/curvature`: `d(−A_ext)` on a grid (`values.neg_dA_ext_u`, `…_v`,
/// row-major with α2 along the rows, `null` where `A_int` is singular) and the normalised
/// `det A_ext` (`values.det_normalised`, signed), whose zero set is where the platform cannot
/// drive the shape.
pub async fn curvature(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: CurvatureReq = parse_body(body, &state.limits)?;
    let grid = state.limits.grid(req.grid, req.range)?;
    let (n, lo, hi) = (grid.n(), grid.lo(), grid.hi());
    let sys = platform_system(&req.params)?;
    let names = ["neg_dA_ext_u", "neg_dA_ext_v", "det_normalised"];
    let wanted = super::api::components(req.components.as_deref(), &names)?;
    let key = format!("platform {:?} {n} {lo:?} {hi:?} {wanted:?}", req.params);
    let st = state.0.clone();
    compute(&state, move || {
        let slot = st.maps.slot(key);
        let bytes = slot.get_or_init(|| {
            let field = curvature_field(&sys, &grid);
            let det = evaluate(&grid, |b| {
                let a = sys.connection_at(b)?;
                let d = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
                let norms = a.row(0).norm() * a.row(1).norm();
                Ok([if norms > 0.0 { d / norms } else { 0.0 }])
            });
            let component = |k: usize| -> Vec<Option<f64>> { field.values.iter().map(|v| v.map(|v| v[k])).collect() };
            let range = |k: usize| {
                let (lo, hi) = field
                    .values
                    .iter()
                    .flatten()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                        (a.min(v[k]), b.max(v[k]))
                    });
                (lo <= hi).then(|| json!({"min": lo, "max": hi}))
            };
            let header = json!({
                "grid": {"n": n, "lo": lo, "hi": hi},
                "masked": field.values.iter().filter(|v| v.is_none()).count(),
                "neg_dA_ext_u": range(0),
                "neg_dA_ext_v": range(1),
                "total_mass": sys.total_mass(),
            });
            let columns: Vec<(&str, Vec<Option<f64>>)> = wanted
                .iter()
                .map(|name| match *name {
                    "neg_dA_ext_u" => (*name, component(0)),
                    "neg_dA_ext_v" => (*name, component(1)),
                    _ => (*name, det.values.iter().map(|v| v.map(|v| v[0])).collect()),
                })
                .collect();
            grid_body(&header, &grid.axis(), &columns)
        });
        Ok(bytes_body(bytes.clone()))
    })
    .await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GaitReq {
    amplitude: [f64; 2],
    phase: f64,
    #[serde(default)]
    center: [f64; 2],
    #[serde(default)]
    params: BTreeMap<String, f64>,
    /// Inputs: samples over one period (default 100); motion: samples per period (default 120).
    samples: Option<usize>,
    /// Motion only: periods (default 2).
    cycles: Option<usize>,
}

impl GaitReq {
    fn gait(&self) -> Result<EllipseGait, ApiError> {
        EllipseGait::new(self.center, self.amplitude, self.phase, 1.0).map_err(ApiError::bad)
    }
}

/// `POST /api/platform/inputs`: as `platform inputs --format json` (the body-frame platform
/// velocities along one period and their exact mean).
pub async fn inputs(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: GaitReq = parse_body(body, &state.limits)?;
    if req.cycles.is_some() {
        return Err(ApiError::Bad(
            "invalid request: cycles belongs to /api/platform/motion".into(),
        ));
    }
    let samples = req.samples.unwrap_or(100);
    if samples < 2 {
        return Err(ApiError::Bad(format!(
            "invalid samples '{samples}': expected a whole number from 2"
        )));
    }
    if samples > state.limits.max_samples {
        return Err(ApiError::Limit(format!(
            "samples {samples} exceeds the limit of {}",
            state.limits.max_samples
        )));
    }
    let sys = platform_system(&req.params)?;
    let gait = req.gait()?;
    compute(&state, move || {
        let opts = OdeOptions::with_tolerances(INPUT_TOLERANCES.0, INPUT_TOLERANCES.1);
        let mut series = Vec::with_capacity(samples + 1);
        let mean = push_each(&sys, &gait, samples, &opts, &mut |t, b, v| {
            series.push(json!({"t": t, "shape": &b[..], "velocity": v}));
        })
        .map_err(ApiError::bad)?;
        if mean.iter().any(|v| !v.is_finite()) {
            return Err(ApiError::Bad(
                "the mean platform velocity overflows double precision".into(),
            ));
        }
        Ok(json_body(&json!({"series": series, "mean_velocity": mean})))
    })
    .await
}

/// `POST /api/platform/motion`: the robot and its platform moving together along a gait, from
/// rest: the robot's pose relative to the platform (`pose`, the kinematic reconstruction), the
/// platform's position in the plane (`platform`, `ẋ_p = −Rot(θ) A_ext ḃ` integrated by the
/// trapezoidal rule over the samples, for drawing), and each link's centre and heading in the
/// plane (`links`).
pub async fn motion(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: GaitReq = parse_body(body, &state.limits)?;
    let (cycles, per_cycle) = state.limits.path(req.cycles, req.samples)?;
    let sys = platform_system(&req.params)?;
    let gait = req.gait()?;
    compute(&state, move || {
        let opts = OdeOptions::with_tolerances(INPUT_TOLERANCES.0, INPUT_TOLERANCES.1);
        let path = trajectory(sys.robot(), &gait, cycles, per_cycle, &opts).map_err(ApiError::bad)?;
        // the body-frame platform velocity at each sample (periodic with the gait)
        let mut body = Vec::with_capacity(per_cycle + 1);
        push_each(&sys, &gait, per_cycle, &opts, &mut |_, _, v| body.push(v)).map_err(ApiError::bad)?;
        let inertial: Vec<[f64; 2]> = path
            .iter()
            .enumerate()
            .map(|(k, (_, _, g))| {
                let v = body[k % per_cycle];
                let (s, c) = g.theta.sin_cos();
                [c * v[0] - s * v[1], s * v[0] + c * v[1]]
            })
            .collect();
        let mut platform = vec![[0.0, 0.0]; path.len()];
        for k in 1..path.len() {
            let h = path[k].0 - path[k - 1].0;
            platform[k] = [
                platform[k - 1][0] + 0.5 * h * (inertial[k - 1][0] + inertial[k][0]),
                platform[k - 1][1] + 0.5 * h * (inertial[k - 1][1] + inertial[k][1]),
            ];
        }
        let chain = sys.robot();
        let links: Vec<Vec<[f64; 3]>> = path
            .iter()
            .zip(&platform)
            .map(|((_, b, g), p)| links_in_plane(&chain.bodies_in_frame(&SVector::from(*b)), g, *p))
            .collect();
        Ok(json_body(&json!({
            "t": path.iter().map(|s| s.0).collect::<Vec<_>>(),
            "shape": path.iter().map(|s| s.1).collect::<Vec<_>>(),
            "pose": path.iter().map(|s| [s.2.x, s.2.y, s.2.theta]).collect::<Vec<_>>(),
            "platform": platform,
            "velocity": (0..path.len()).map(|k| body[k % per_cycle]).collect::<Vec<_>>(),
            "links": links,
            "lengths": chain.lengths(),
            "wheels": wheels_of(chain),
            "period": gait.period(),
            "total_mass": sys.total_mass(),
        })))
    })
    .await
}

/// `POST /api/platform/harmonic-balance`: as `platform harmonic-balance --format json` (the
/// heading along a gait, θ ≈ Θ cos(ωt − ψ) + C ≈ a1 α1 + a2 α2 + C).
pub async fn harmonic(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: GaitReq = parse_body(body, &state.limits)?;
    if req.samples.is_some() || req.cycles.is_some() {
        return Err(ApiError::Bad(
            "invalid request: samples and cycles belong to /api/platform/inputs and /api/platform/motion".into(),
        ));
    }
    let sys = platform_system(&req.params)?;
    let gait = req.gait()?;
    compute(&state, move || {
        let opts = OdeOptions::with_tolerances(INPUT_TOLERANCES.0, INPUT_TOLERANCES.1);
        let hb = harmonic_balance(sys.robot(), &gait, &opts).map_err(ApiError::bad)?;
        Ok(json_body(&hb))
    })
    .await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveReq {
    shape0: [f64; 2],
    amplitude: f64,
    frequency: f64,
    phase: f64,
    #[serde(default)]
    phase_rate: f64,
    t_end: f64,
    dt: Option<f64>,
    #[serde(default)]
    params: BTreeMap<String, f64>,
}

/// `POST /api/platform/drive`: as `platform drive --format json` (a passive robot driven by
/// `u̇_p = E sin ωt`, `v̇_p = E sin(ωt − φ(t))`; `series`, `final`, and `stopped` where it
/// stopped at a singular shape before `t_end`).
pub async fn drive(state: AppStateRef, body: Result<Bytes, BytesRejection>) -> Result<Response, ApiError> {
    let req: DriveReq = parse_body(body, &state.limits)?;
    let sys = platform_system(&req.params)?;
    let inputs = PlatformInputs {
        amplitude: req.amplitude,
        omega: req.frequency,
        phase: req.phase,
        phase_rate: req.phase_rate,
    };
    let dt = req.dt.unwrap_or(0.05);
    check_drive(&inputs, req.t_end, dt, "").map_err(ApiError::bad)?;
    let samples = req.t_end / dt;
    if samples > state.limits.max_samples as f64 {
        return Err(ApiError::Limit(format!(
            "t_end / dt = {samples:.0} samples exceeds the limit of {}",
            state.limits.max_samples
        )));
    }
    state.limits.periods(req.frequency, req.t_end)?;
    compute(&state, move || {
        let mut series = Vec::new();
        let opts = DriveOptions {
            sample_dt: dt,
            ..DriveOptions::default()
        };
        let end = drive_each(&sys, inputs, req.shape0, req.t_end, &opts, &mut |s| {
            series.push(serde_json::to_value(s).unwrap_or_default());
        })
        .map_err(ApiError::bad)?;
        let stopped = end
            .stopped
            .as_ref()
            .map(|s| json!({"t": s.t, "shape": s.shape, "reason": s.reason.to_string(), "cause": s.reason}));
        Ok(json_body(&json!({
            "series": series,
            "final": {"t": end.last.t, "shape": end.last.shape, "pose": end.last.pose},
            "stopped": stopped,
        })))
    })
    .await
}
