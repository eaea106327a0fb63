//! `locomech.Platform`: a kinematic chain on a movable platform (the paper's three-link robot
//! by default): the mechanical connection, platform inputs of a gait, drives and harmonic
//! balance.

use crate::convert::{self, array1, array2, exactly, finite, list, optional_list};
use crate::error::{Error, Result};
use crate::snake::{ellipse_gait, harmonic_gait, load, paper_chain};
use locomech::analysis::drive::{DriveOptions, MAX_SAMPLES, MAX_T_END, PlatformInputs, drive_each};
use locomech::analysis::harmonic::harmonic_balance;
use locomech::connection::rotated::Rotated;
use locomech::connection::{LocalConnection, joint_pairs};
use locomech::gait::{Gait, push_each};
use locomech::model::{AnyPlatform, Robot};
use locomech::ode::OdeOptions;
use locomech::system::platform::{INVERTIBILITY_TOLERANCE, OnPlatform};
use locomech::system::wheeled_chain::WheeledChain;
use locomech::with_platform;
use nalgebra::SMatrix;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The integrator settings of `platform inputs` and `platform harmonic-balance`.
fn tight() -> OdeOptions {
    OdeOptions::with_tolerances(1e-11, 1e-13)
}

/// `det` of a 2×2 matrix without overflow in the products when the determinant itself is
/// representable (as `locomech platform connection` reports it).
fn det2(m: &SMatrix<f64, 2, 2>) -> f64 {
    let s = m.amax();
    if s == 0.0 || !s.is_finite() {
        return m.determinant();
    }
    let u = m / s;
    (u.determinant() * s) * s
}

/// A kinematic chain on a translating platform.
///
/// ``Platform(R=1.0, Ml=1.0, Mp=1.0, J=0.1)`` is the paper's three-link robot (equal links of
/// length ``R``, or ``R1``, ``R2``, ``R3``; link mass ``Ml``, link inertia ``J`` about its
/// centre, platform mass ``Mp``; consistent mass and length units) on its platform, in the
/// link-1 frame. ``Platform.from_file(path)`` reads a robot file of kind "on-platform".
/// Velocities ``(u̇_p, v̇_p)`` are the platform's in the robot's body frame.
#[pyclass(module = "locomech", frozen)]
pub struct Platform {
    sys: AnyPlatform,
}

impl Platform {
    /// The two-joint robot, for the operations that need one.
    fn two_joints(&self, what: &str, why: &str) -> Result<&OnPlatform<WheeledChain<2>, 3>> {
        match &self.sys {
            AnyPlatform::J2(s) => Ok(s),
            other => Err(Error::invalid(format!(
                "{what} needs a two-joint robot ({why}); the robot has {} joints",
                with_platform!(other, p => p.robot().links().len() - 1)
            ))),
        }
    }
}

#[pymethods]
impl Platform {
    #[new]
    #[pyo3(signature = (R = None, Ml = 1.0, Mp = 1.0, J = 0.1, *, R1 = None, R2 = None, R3 = None))]
    #[expect(non_snake_case, reason = "keyword arguments are named by the paper's symbols")]
    fn new(
        R: Option<f64>,
        Ml: f64,
        Mp: f64,
        J: f64,
        R1: Option<f64>,
        R2: Option<f64>,
        R3: Option<f64>,
    ) -> PyResult<Self> {
        let chain = paper_chain(R, [R1, R2, R3], "link1")?;
        let sys = OnPlatform::wheeled_chain(chain, Ml, J, Mp).map_err(Error::from)?;
        Ok(Self {
            sys: AnyPlatform::J2(sys),
        })
    }

    /// The robot on its platform of a robot file (TOML, kind "on-platform"). Raises
    /// RobotFileError for unreadable or unsuitable files.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let name = path.display().to_string();
        let spec = match load(&path)? {
            Robot::OnPlatform(spec) => spec,
            other => {
                return Err(Error::file(format!(
                    "{name}: kind: a `{}` has no platform; Platform needs kind = \"on-platform\" (link masses and a [platform])",
                    other.kind()
                ))
                .into());
            }
        };
        let sys = spec.any_system().map_err(|e| Error::from(e).context(&name))?;
        Ok(Self { sys })
    }

    /// The number of joints (shape dimension).
    #[getter]
    fn joints(&self) -> usize {
        with_platform!(&self.sys, p => p.robot().links().len() - 1)
    }

    /// The total mass of robot and platform (mass units).
    #[getter]
    fn total_mass(&self) -> f64 {
        with_platform!(&self.sys, p => p.total_mass())
    }

    fn __repr__(&self) -> String {
        with_platform!(&self.sys, p => format!(
            "Platform(joints={}, lengths={:?}, total_mass={:?})",
            p.robot().links().len() - 1,
            p.robot().lengths(),
            p.total_mass()
        ))
    }

    /// The mechanical connection ``A_ext`` at ``shape`` (radians), with
    /// ``(u̇_p, v̇_p) = −A_ext ḃ`` (or, with a fixed robot heading ``heading`` θ in radians,
    /// ``Rot(θ) A_ext`` in world axes).
    ///
    /// Returns a dict: ``A_ext`` (2, joints) (length units per radian), ``dA_ext`` its exterior
    /// derivative ((2,) for two joints, (pairs, 2) for more), ``total_mass``, and for two joints
    /// ``det`` and ``det_normalised`` (|det| over the product of the row norms; A_ext is not
    /// invertible below 1e-9).
    #[pyo3(signature = (shape, heading = None))]
    fn connection<'py>(
        &self,
        py: Python<'py>,
        shape: &Bound<'py, PyAny>,
        heading: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let b = list(shape, "shape")?;
        if let Some(h) = heading {
            finite("heading", h)?;
        }
        let d = convert::dict(py);
        with_platform!(&self.sys, p => connection_into(py, &d, p, p.total_mass(), &b, heading)?);
        Ok(d)
    }

    /// The platform velocities a gait requires: the gait ``α1 = c1 + B1 cos t``,
    /// ``α_k = c_k + B_k cos(t − φ_k)`` (amplitudes ``amplitude``, lags ``phase``, centre
    /// ``center``; radians, unit frequency) sampled ``samples`` times over one period.
    ///
    /// Returns a dict: ``t`` (n,), ``shape`` (n, joints), ``velocity`` (n, 2) = (u̇_p, v̇_p) in
    /// the body frame, and ``mean_velocity`` (2,) over one period.
    #[pyo3(signature = (amplitude, phase, center = None, samples = 100))]
    fn inputs<'py>(
        &self,
        py: Python<'py>,
        amplitude: &Bound<'py, PyAny>,
        phase: &Bound<'py, PyAny>,
        center: Option<&Bound<'py, PyAny>>,
        samples: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(2..=1_000_000).contains(&samples) {
            return Err(Error::invalid(format!(
                "invalid samples {samples}: expected a whole number from 2 to 1000000"
            ))
            .into());
        }
        let amplitude = list(amplitude, "amplitude")?;
        let phase = list(phase, "phase")?;
        let center = optional_list(center, "center")?;
        let c = center.as_deref();
        let out = match &self.sys {
            AnyPlatform::J2(p) => {
                let g = ellipse_gait(Some(c.unwrap_or(&[0.0, 0.0])), &amplitude, &phase, 1.0)?;
                py.detach(|| push_series(p, &g, samples))?
            }
            AnyPlatform::J3(p) => {
                let g = harmonic_gait::<3>(c, &amplitude, &phase, 1.0)?;
                py.detach(|| push_series(p, &g, samples))?
            }
            AnyPlatform::J4(p) => {
                let g = harmonic_gait::<4>(c, &amplitude, &phase, 1.0)?;
                py.detach(|| push_series(p, &g, samples))?
            }
            AnyPlatform::J5(p) => {
                let g = harmonic_gait::<5>(c, &amplitude, &phase, 1.0)?;
                py.detach(|| push_series(p, &g, samples))?
            }
        };
        let (t, shapes, joints, velocity, mean) = out;
        let n = t.len();
        let d = convert::dict(py);
        d.set_item("t", array1(py, t))?;
        d.set_item("shape", array2(py, n, joints, shapes)?)?;
        d.set_item("velocity", array2(py, n, 2, velocity)?)?;
        d.set_item("mean_velocity", array1(py, mean.to_vec()))?;
        Ok(d)
    }

    /// Drives the passive two-joint robot from rest at ``shape0`` (α1, α2; radians) by the
    /// platform velocities ``u̇_p = E sin ωt``, ``v̇_p = E sin(ωt − φ(t))``,
    /// ``φ(t) = phase + phase_rate t`` (``amplitude`` E in length per time units, ``frequency``
    /// ω in radians per time unit) until ``t_end``, sampled every ``dt``.
    ///
    /// Returns a dict: ``t`` (n,), ``shape`` (n, 2), ``pose`` (n, 3) = (x, y, θ), ``input``
    /// (n, 2), ``final`` (the last sample: t, shape, pose), and ``stopped`` (None, or a dict
    /// t, shape, reason when the drive stopped before a singular shape).
    #[pyo3(signature = (shape0, amplitude, frequency, phase, t_end, *, phase_rate = 0.0, dt = 0.05))]
    #[expect(clippy::too_many_arguments, reason = "the drive's parameters, as the CLI's flags")]
    fn drive<'py>(
        &self,
        py: Python<'py>,
        shape0: &Bound<'py, PyAny>,
        amplitude: f64,
        frequency: f64,
        phase: f64,
        t_end: f64,
        phase_rate: f64,
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sys = self.two_joints(
            "drive",
            "its two platform velocities must determine both joint velocities",
        )?;
        let b0 = exactly::<2>(&list(shape0, "shape0")?, "shape0", "the robot has 2 joints")?;
        for (name, v) in [
            ("amplitude", amplitude),
            ("frequency", frequency),
            ("phase", phase),
            ("phase_rate", phase_rate),
            ("t_end", t_end),
            ("dt", dt),
        ] {
            finite(name, v)?;
        }
        if frequency <= 0.0 {
            return Err(Error::invalid(format!("invalid frequency {frequency:?}: must be positive")).into());
        }
        if !(t_end > 0.0 && t_end <= MAX_T_END) {
            return Err(Error::invalid(format!("invalid t_end {t_end:?}: must lie in (0, {MAX_T_END:e}]")).into());
        }
        if dt <= 0.0 || t_end / dt > MAX_SAMPLES {
            return Err(Error::invalid(format!(
                "invalid dt {dt:?}: must be positive and give at most {MAX_SAMPLES:e} samples"
            ))
            .into());
        }
        let inputs = PlatformInputs {
            amplitude,
            omega: frequency,
            phase,
            phase_rate,
        };
        let opts = DriveOptions {
            sample_dt: dt,
            ..DriveOptions::default()
        };
        let (series, end) = py.detach(|| -> Result<_> {
            let mut series = Vec::new();
            let end = drive_each(sys, inputs, b0, t_end, &opts, &mut |s| series.push(*s))?;
            Ok((series, end))
        })?;
        let n = series.len();
        let d = convert::dict(py);
        d.set_item("t", array1(py, series.iter().map(|s| s.t).collect()))?;
        d.set_item(
            "shape",
            array2(py, n, 2, series.iter().flat_map(|s| s.shape).collect())?,
        )?;
        d.set_item("pose", array2(py, n, 3, series.iter().flat_map(|s| s.pose).collect())?)?;
        d.set_item(
            "input",
            array2(py, n, 2, series.iter().flat_map(|s| s.input).collect())?,
        )?;
        let last = convert::dict(py);
        last.set_item("t", end.last.t)?;
        last.set_item("shape", array1(py, end.last.shape.to_vec()))?;
        last.set_item("pose", array1(py, end.last.pose.to_vec()))?;
        d.set_item("final", last)?;
        match &end.stopped {
            Some(s) => {
                let stop = convert::dict(py);
                stop.set_item("t", s.t)?;
                stop.set_item("shape", array1(py, s.shape.to_vec()))?;
                stop.set_item("reason", s.reason.to_string())?;
                d.set_item("stopped", stop)?;
            }
            None => d.set_item("stopped", py.None())?,
        }
        Ok(d)
    }

    /// Harmonic balance of the heading along the gait ``α1 = c1 + B1 cos t``,
    /// ``α2 = c2 + B2 cos(t − φ)`` (``amplitude`` (B1, B2), ``phase`` φ, ``center`` (c1, c2);
    /// radians): ``θ ≈ Θ cos(t − ψ) + C ≈ a1 α1 + a2 α2 + C``.
    ///
    /// Returns a dict with the command line's keys: ``Theta``, ``psi``, ``C`` (radians),
    /// ``a1``, ``a2``, ``residual_rms``, ``net_rotation``.
    #[pyo3(signature = (amplitude, phase, center = None))]
    fn harmonic_balance<'py>(
        &self,
        py: Python<'py>,
        amplitude: &Bound<'py, PyAny>,
        phase: f64,
        center: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sys = self.two_joints(
            "harmonic_balance",
            "the fit is θ ≈ a1 α1 + a2 α2 + C over the paper's ellipse gaits",
        )?;
        let amplitude = list(amplitude, "amplitude")?;
        finite("phase", phase)?;
        let center = optional_list(center, "center")?;
        let gait = ellipse_gait(
            Some(center.as_deref().unwrap_or(&[0.0, 0.0])),
            &amplitude,
            &[phase],
            1.0,
        )?;
        let hb = py.detach(|| harmonic_balance(sys.robot(), &gait, &tight()).map_err(Error::from))?;
        let d = convert::dict(py);
        d.set_item("Theta", hb.theta_amplitude)?;
        d.set_item("psi", hb.psi)?;
        d.set_item("C", hb.c)?;
        d.set_item("a1", hb.a1)?;
        d.set_item("a2", hb.a2)?;
        d.set_item("residual_rms", hb.residual_rms)?;
        d.set_item("net_rotation", hb.net_rotation)?;
        Ok(d)
    }
}

/// `(t, shapes (row-major), joints, velocities (row-major), mean)` of a gait pushed through
/// the mechanical connection.
type Series = (Vec<f64>, Vec<f64>, usize, Vec<f64>, [f64; 2]);

/// The platform velocities along one period of a gait.
fn push_series<C: LocalConnection<2, NB>, G: Gait<NB>, const NB: usize>(
    sys: &C,
    gait: &G,
    samples: usize,
) -> Result<Series> {
    let (mut t, mut shapes, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    let mean = push_each(sys, gait, samples, &tight(), &mut |s, b, v| {
        t.push(s);
        shapes.extend(b);
        velocity.extend(v);
    })?;
    if mean.iter().any(|v| !v.is_finite()) {
        return Err(Error::new(
            crate::error::Kind::Other,
            "the mean platform velocity overflows double precision",
        ));
    }
    Ok((t, shapes, NB, velocity, mean))
}

/// Fills `d` with `platform connection`'s results at one shape.
fn connection_into<C: LocalConnection<2, NB>, const NB: usize>(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    sys: &C,
    total_mass: f64,
    shape: &[f64],
    heading: Option<f64>,
) -> PyResult<()> {
    let b = exactly::<NB>(shape, "shape", &format!("the robot has {NB} joints"))?;
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let (a, da): (_, Vec<[f64; 2]>) = match heading {
        Some(theta) => {
            let r = Rotated { inner: sys, theta };
            let a = r.connection_at(b).map_err(Error::from)?;
            let da = pairs
                .iter()
                .map(|&(i, j)| r.exterior_derivative_pair(b, i, j).map(Into::into))
                .collect::<std::result::Result<_, _>>()
                .map_err(Error::from)?;
            (a, da)
        }
        None => {
            let a = sys.connection_at(b).map_err(Error::from)?;
            let da = pairs
                .iter()
                .map(|&(i, j)| sys.exterior_derivative_pair(b, i, j).map(Into::into))
                .collect::<std::result::Result<_, _>>()
                .map_err(Error::from)?;
            (a, da)
        }
    };
    let entries: Vec<f64> = (0..2)
        .flat_map(|r| (0..NB).map(move |c| (r, c)))
        .map(|rc| a[rc])
        .collect();
    d.set_item("A_ext", array2(py, 2, NB, entries)?)?;
    d.set_item("total_mass", total_mass)?;
    if NB != 2 {
        d.set_item("dA_ext", convert::rows(py, &da)?)?;
        return Ok(());
    }
    let a2 = SMatrix::<f64, 2, 2>::from_fn(|r, c| a[(r, c)]);
    let det = det2(&a2);
    if !det.is_finite() {
        return Err(Error::new(
            crate::error::Kind::Other,
            format!("det A_ext = {det} overflows double precision at these parameters"),
        )
        .into());
    }
    let norms = a2.row(0).norm() * a2.row(1).norm();
    let normalised = if norms > 0.0 { det.abs() / norms } else { 0.0 };
    d.set_item("dA_ext", array1(py, da.first().copied().unwrap_or_default().to_vec()))?;
    d.set_item("det", det)?;
    d.set_item("det_normalised", normalised)?;
    d.set_item("invertible", normalised >= INVERTIBILITY_TOLERANCE)?;
    Ok(())
}
