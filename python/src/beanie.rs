//! `locomech.Beanie`: the paper's Chaplygin beanie on a platform — simulations, frequency
//! sweeps of the mean forward momentum, and the passive stability result.

use crate::convert::{self, array1, array2, finite, list};
use crate::error::{Error, Kind, Result};
use crate::snake::load;
use locomech::analysis::frequency::{Sweep, SweepPoint, mean_forward_momentum, sweep_with};
use locomech::analysis::stability::stability;
use locomech::model::Robot;
use locomech::ode::OdeOptions;
use locomech::system::beanie::{
    BeanieParams, Beanies, DriveLaw, MAX_T_END, PlatformDrive, PlatformLaw, Request, simulate_one_with_progress,
};
use nalgebra::SVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::path::PathBuf;

/// The names of the state entries `[q, q̇]` of one beanie on its platform.
const STATE_NAMES: [&str; 12] = [
    "x", "y", "theta", "phi", "xp", "yp", "xd", "yd", "thetad", "phid", "xpd", "ypd",
];

/// Checks a relative tolerance: `[1e-14, 1e-3]` (as `locomech beanie`).
fn check_rtol(r: f64) -> Result<f64> {
    if !(1e-14..=1e-3).contains(&r) {
        return Err(Error::invalid(format!("invalid rtol {r:?}: must lie in [1e-14, 1e-3]")));
    }
    Ok(r)
}

/// Checks a final time: `(0, MAX_T_END]`.
fn check_t_end(t: f64) -> Result<f64> {
    if !(t > 0.0 && t <= MAX_T_END) {
        return Err(Error::invalid(format!(
            "invalid t_end {t:?}: must lie in (0, {MAX_T_END:e}]"
        )));
    }
    Ok(t)
}

/// Named values of `names`, each finite (`what` names the argument in errors).
fn named(values: Option<HashMap<String, f64>>, names: &[&str], what: &str) -> Result<HashMap<String, f64>> {
    let values = values.unwrap_or_default();
    for (k, v) in &values {
        if !names.contains(&k.as_str()) {
            return Err(Error::invalid(format!(
                "invalid {what} entry '{k}': expected one of {}",
                names.join(", ")
            )));
        }
        finite(&format!("{what}[{k:?}]"), *v)?;
    }
    Ok(values)
}

/// The Chaplygin beanie on a platform (the paper's Section on the beanie).
///
/// ``Beanie(m=1, B=1, C=1, k=1, a=1, M=1)``: cart mass ``m``, cart inertia ``B`` and rotor
/// inertia ``C`` about the centre of mass, rotor spring constant ``k``, knife-edge offset ``a``
/// (length units) and platform mass ``M`` (consistent mass, length and time units).
/// ``Beanie.from_file(path)`` reads a robot file of kind "mechanical" with the beanie's body
/// plan. States are ``(x, y, theta, phi, xp, yp)`` and their rates ``(xd, …, ypd)``.
#[pyclass(module = "locomech", frozen)]
pub struct Beanie {
    params: BeanieParams,
    platform_mass: f64,
}

#[pymethods]
impl Beanie {
    #[new]
    #[pyo3(signature = (m = 1.0, B = 1.0, C = 1.0, k = 1.0, a = 1.0, M = 1.0))]
    #[expect(non_snake_case, reason = "keyword arguments are named by the paper's symbols")]
    fn new(m: f64, B: f64, C: f64, k: f64, a: f64, M: f64) -> PyResult<Self> {
        let params = BeanieParams::new(m, B, C, k, a).map_err(Error::from)?;
        let platform_mass = locomech::param::positive("M", M).map_err(Error::from)?;
        Ok(Self { params, platform_mass })
    }

    /// The beanie of a robot file (TOML, kind "mechanical", with the beanie's body plan: a
    /// cart with one knife edge and a spring-loaded rotor on a free platform). Raises
    /// RobotFileError for unreadable or unsuitable files.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let name = path.display().to_string();
        let spec = match load(&path)? {
            Robot::Mechanical(spec) => spec,
            other => {
                return Err(Error::file(format!(
                    "{name}: kind: Beanie needs kind = \"mechanical\" (bodies, joints, knife edges); this file describes a `{}`",
                    other.kind()
                ))
                .into());
            }
        };
        let Some(b) = spec.beanies::<1>() else {
            return Err(Error::file(format!(
                "{name}: the file describes a mechanical system other than the paper's beanie; the Python package runs the beanie's body plan (the command line's `locomech beanie simulate --robot` runs any mechanical system)"
            ))
            .into());
        };
        let params = b
            .beanies()
            .first()
            .copied()
            .ok_or_else(|| Error::file(format!("{name}: no beanie")))?;
        Ok(Self {
            params,
            platform_mass: b.platform_mass(),
        })
    }

    /// The natural frequency ω_nat of the rotor spring (radians per time unit).
    #[getter]
    fn omega_nat(&self) -> f64 {
        self.params.omega_nat()
    }

    /// The modified natural frequency ω_mod (radians per time unit).
    #[getter]
    fn omega_mod(&self) -> f64 {
        self.params.omega_mod()
    }

    /// The parameters as a dict: m, B, C, k, a and the platform mass M.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in [
            ("m", self.params.m),
            ("B", self.params.b),
            ("C", self.params.c),
            ("k", self.params.k),
            ("a", self.params.a),
            ("M", self.platform_mass),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let p = &self.params;
        format!(
            "Beanie(m={:?}, B={:?}, C={:?}, k={:?}, a={:?}, M={:?})",
            p.m, p.b, p.c, p.k, p.a, self.platform_mass
        )
    }

    /// Simulates the beanie on a free (``platform="passive"``) or driven platform:
    /// ``"rotated-sine"`` (x_p, y_p) = Rot(θ)(0, A sin ωt), ``"rotated-sine-velocity"`` (its
    /// velocity reading), ``"fixed-sine"`` (x_p, y_p) = (0, A sin ωt), with ``amplitude`` A
    /// (length units, default 1) and ``frequency`` ω (radians per time unit). ``initial`` sets
    /// entries of the initial state by name (others zero); ``times`` are the output times in
    /// [0, t_end] (default 101 evenly spaced).
    ///
    /// Returns a dict of arrays: ``t`` (n,), ``state`` (n, 12) in the order of
    /// ``state_names``, the momenta ``J_LT``, ``J_RW``, ``J_X``, ``J_Y`` and ``energy`` (n,),
    /// with ``state_names``, ``omega_nat``, ``omega_mod`` and ``rhs_evals``.
    #[pyo3(signature = (t_end, *, times = None, platform = "passive", amplitude = None, frequency = None, initial = None, rtol = 1e-10))]
    #[expect(clippy::too_many_arguments, reason = "the simulation's settings, as the CLI's flags")]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t_end: f64,
        times: Option<&Bound<'py, PyAny>>,
        platform: &str,
        amplitude: Option<f64>,
        frequency: Option<f64>,
        initial: Option<HashMap<String, f64>>,
        rtol: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        finite("t_end", t_end)?;
        check_t_end(t_end)?;
        check_rtol(rtol)?;
        let law = platform_law(platform, amplitude, frequency)?;
        let times = match times {
            Some(t) if !t.is_none() => {
                let v = list(t, "times")?;
                if v.iter().any(|x| *x < 0.0 || *x > t_end) || v.windows(2).any(|w| w[1] < w[0]) {
                    return Err(Error::invalid(format!(
                        "invalid times: times must be increasing and lie in [0, {t_end:?}]"
                    ))
                    .into());
                }
                v
            }
            _ => locomech::ode::linspace(0.0, t_end, 101),
        };
        let init = named(initial, &STATE_NAMES, "initial")?;
        let y0: [f64; 12] =
            std::array::from_fn(|i| STATE_NAMES.get(i).and_then(|n| init.get(*n)).copied().unwrap_or(0.0));
        let sys = Beanies::new([self.params], self.platform_mass).map_err(Error::from)?;
        let req = Request {
            q0: SVector::from_fn(|i, _| y0[i]),
            q_dot0: SVector::from_fn(|i, _| y0[6 + i]),
            t_end,
            times,
            ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
        };
        let sim = py.detach(|| simulate_one_with_progress(&sys, &law, &req, &mut |_| {}).map_err(Error::from))?;
        let n = sim.samples.len();
        let d = PyDict::new(py);
        d.set_item("t", array1(py, sim.samples.iter().map(|s| s.t).collect()))?;
        d.set_item(
            "state",
            array2(
                py,
                n,
                12,
                sim.samples.iter().flat_map(|s| s.state.iter().copied()).collect(),
            )?,
        )?;
        let momentum = |f: fn(&locomech::system::beanie::Momenta) -> f64| {
            sim.samples
                .iter()
                .map(|s| s.momenta.first().map_or(f64::NAN, f))
                .collect::<Vec<f64>>()
        };
        d.set_item("J_LT", array1(py, momentum(|m| m.j_lt)))?;
        d.set_item("J_RW", array1(py, momentum(|m| m.j_rw)))?;
        d.set_item("J_X", array1(py, momentum(|m| m.j_x)))?;
        d.set_item("J_Y", array1(py, momentum(|m| m.j_y)))?;
        d.set_item("energy", array1(py, sim.samples.iter().map(|s| s.energy).collect()))?;
        d.set_item("state_names", STATE_NAMES.to_vec())?;
        d.set_item("omega_nat", self.params.omega_nat())?;
        d.set_item("omega_mod", self.params.omega_mod())?;
        d.set_item("rhs_evals", sim.stats.rhs_evals)?;
        Ok(d)
    }

    /// Sweeps the platform frequency: for each ω of ``frequencies`` (radians per time unit,
    /// positive), the beanie starts at rest relative to the platform (heading and rotor angle
    /// from ``initial`` {"theta", "phi"}, default 0) on the platform driven by the rotated-sine
    /// law of amplitude ``amplitude`` (``velocity_law``: its velocity reading) until ``t_end``,
    /// and the mean forward momentum J_LT over the final three periods is recorded. The
    /// frequencies run in parallel with the GIL released.
    ///
    /// Returns a dict: ``omega`` (n,), ``mean_J_LT`` (n,), ``rhs_evals`` (n,) int64, with
    /// ``omega_nat``, ``omega_mod``, ``t_end`` and ``amplitude``.
    #[pyo3(signature = (frequencies, t_end, *, amplitude = 1.0, initial = None, velocity_law = false, rtol = 1e-8))]
    #[expect(clippy::too_many_arguments, reason = "the sweep's settings, as the CLI's flags")]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        frequencies: &Bound<'py, PyAny>,
        t_end: f64,
        amplitude: f64,
        initial: Option<HashMap<String, f64>>,
        velocity_law: bool,
        rtol: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let omegas = list(frequencies, "frequencies")?;
        if omegas.is_empty() || omegas.len() > 1_000_000 {
            return Err(Error::invalid(format!(
                "invalid frequencies: the number of frequencies must lie in 1..=1000000, got {}",
                omegas.len()
            ))
            .into());
        }
        if let Some(w) = omegas.iter().find(|w| **w <= 0.0) {
            return Err(Error::invalid(format!(
                "invalid frequencies: every frequency must be positive, got {w:?}"
            ))
            .into());
        }
        finite("t_end", t_end)?;
        check_t_end(t_end)?;
        finite("amplitude", amplitude)?;
        check_rtol(rtol)?;
        if let Some(w) = omegas.iter().find(|w| 3.0 * std::f64::consts::TAU / **w > t_end) {
            return Err(Error::invalid(format!(
                "invalid t_end {t_end:?}: shorter than three forcing periods at ω = {w:?}"
            ))
            .into());
        }
        let init = named(initial, &["theta", "phi"], "initial")?;
        let s = Sweep {
            beanie: self.params,
            platform_mass: self.platform_mass,
            amplitude,
            t_end,
            initial: (
                init.get("theta").copied().unwrap_or(0.0),
                init.get("phi").copied().unwrap_or(0.0),
            ),
            ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
            velocity_law,
        };
        let points: Vec<SweepPoint> = py.detach(|| {
            sweep_with(&|w| mean_forward_momentum(&s, w), &omegas, &|_| {})
                .into_iter()
                .zip(&omegas)
                .map(|(r, w)| r.map_err(|e| Error::from(e).context(format!("frequency ω = {w}"))))
                .collect::<Result<Vec<_>>>()
        })?;
        let d = PyDict::new(py);
        d.set_item("omega", array1(py, points.iter().map(|p| p.omega).collect()))?;
        d.set_item("mean_J_LT", array1(py, points.iter().map(|p| p.mean_j_lt).collect()))?;
        let evals: Vec<i64> = points
            .iter()
            .map(|p| i64::try_from(p.rhs_evals).unwrap_or(i64::MAX))
            .collect();
        d.set_item("rhs_evals", numpy::PyArray1::from_vec(py, evals))?;
        d.set_item("omega_nat", self.params.omega_nat())?;
        d.set_item("omega_mod", self.params.omega_mod())?;
        d.set_item("t_end", t_end)?;
        d.set_item("amplitude", amplitude)?;
        Ok(d)
    }

    /// The passive stability result for the beanie released at rest with rotor angle ``phi0``
    /// (radians) on a free platform: the asymptotic forward momentum, the linearisation of the
    /// reduced dynamics and the Routh–Hurwitz test.
    ///
    /// Returns a dict with the command line's keys: ``J_LT_inf``, ``r_c``, ``jacobian``
    /// (3, 3), ``char_poly`` (4,), ``eigenvalues`` (n, 2) as (real, imaginary) rows,
    /// ``routh_hurwitz`` (bool), ``hurwitz_determinant`` and ``constants`` (a dict).
    #[pyo3(signature = (phi0 = std::f64::consts::PI))]
    fn stability<'py>(&self, py: Python<'py>, phi0: f64) -> PyResult<Bound<'py, PyAny>> {
        finite("phi0", phi0)?;
        let st = stability(&self.params, self.platform_mass, phi0).map_err(Error::from)?;
        let value = serde_json::to_value(&st).map_err(|e| Error::new(Kind::Other, e.to_string()))?;
        let d = convert::json_to_py(py, &value)?;
        let np = py.import("numpy")?;
        for key in ["jacobian", "char_poly", "eigenvalues"] {
            let v = d.get_item(key)?;
            d.set_item(key, np.call_method1("asarray", (v, "float64"))?)?;
        }
        Ok(d)
    }
}

/// The platform law of `platform`, `amplitude`, `frequency` (as `beanie simulate`'s flags).
fn platform_law(platform: &str, amplitude: Option<f64>, frequency: Option<f64>) -> Result<PlatformLaw<1>> {
    let law = match platform {
        "passive" => {
            if amplitude.is_some() || frequency.is_some() {
                return Err(Error::invalid(
                    "amplitude and frequency apply to driven platforms; platform=\"passive\" has neither",
                ));
            }
            return Ok(PlatformLaw::Passive);
        }
        "rotated-sine" => DriveLaw::RotatedSine,
        "rotated-sine-velocity" => DriveLaw::RotatedSineVelocity,
        "fixed-sine" => DriveLaw::FixedSine,
        other => {
            return Err(Error::invalid(format!(
                "invalid platform '{other}': expected \"passive\", \"rotated-sine\", \"rotated-sine-velocity\" or \"fixed-sine\""
            )));
        }
    };
    let amplitude = finite("amplitude", amplitude.unwrap_or(1.0))?;
    let omega = frequency.ok_or_else(|| Error::invalid("a driven platform needs frequency"))?;
    finite("frequency", omega)?;
    if omega <= 0.0 {
        return Err(Error::invalid(format!("invalid frequency {omega:?}: must be positive")));
    }
    Ok(PlatformLaw::Driven(PlatformDrive::new(law, amplitude, omega, 0)?))
}
