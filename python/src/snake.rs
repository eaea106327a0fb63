//! `locomech.Snake`: kinematic wheeled chains (the paper's three-link snake, or a chain of a
//! robot file), their connections, curvature maps and gaits, one at a time or in batches.

use crate::convert::{self, array1, array2, array3, exactly, finite, list, optional_array, optional_list};
use crate::error::{Error, Result};
use locomech::connection::grid::{ShapeGrid, evaluate_rows};
use locomech::connection::{LocalConnection, Slice, joint_pairs};
use locomech::gait::optimize::{GaitProblem, Objective, Optimum, optimize};
use locomech::gait::{EllipseGait, FourierGait, Gait, reconstruct, stokes, trajectory};
use locomech::model::{self, AnyChain, Robot};
use locomech::ode::OdeOptions;
use locomech::system::kinematic::KinematicChain;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use locomech::with_chain;
use nalgebra::SMatrix;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Reads and parses a robot file; errors name the file.
pub fn load(path: &Path) -> Result<Robot> {
    let text = convert::read_text(path)?;
    model::parse(&text).map_err(|e| Error::from(e).context(path.display()))
}

/// The name of a body frame, as the command line prints it.
fn frame_name(f: &BodyFrame) -> String {
    match f {
        BodyFrame::Link1 => "link1".into(),
        BodyFrame::Middle => "middle".into(),
        BodyFrame::Link { index, offset } if *offset == 0.0 => format!("link{}", index + 1),
        BodyFrame::Link { index, offset } => format!("link{} offset {offset:?}", index + 1),
        BodyFrame::CentreOfMass { .. } => "centre-of-mass".into(),
        BodyFrame::Polynomial(_) => "minimum-perturbation".into(),
    }
}

/// The paper's three-link snake: equal links `R`, or `R1`, `R2`, `R3` (each 1 unless given), in
/// the body frame `frame` (`"link1"` or `"middle"`).
pub fn paper_chain(r: Option<f64>, individual: [Option<f64>; 3], frame: &str) -> Result<WheeledChain<2>> {
    let frame = match frame {
        "link1" => BodyFrame::Link1,
        "middle" => BodyFrame::Middle,
        other => {
            return Err(Error::invalid(format!(
                "invalid frame '{other}': expected \"link1\" (centre of link 1, the paper's frame) or \"middle\""
            )));
        }
    };
    if r.is_some() && individual.iter().any(Option::is_some) {
        return Err(Error::invalid("give either R (equal links) or R1,R2,R3, not both"));
    }
    if let Some(r) = r {
        return Ok(WheeledChain::three_link(r, frame)?);
    }
    let [r1, r2, r3] = individual.map(|v| v.unwrap_or(1.0));
    Ok(WheeledChain::new([r1, r2, r3], frame)?)
}

/// Checks a gait's relative tolerance: `[1e-14, 1e-2]` (as the command line).
fn check_rtol(rtol: f64) -> Result<f64> {
    if !(1e-14..=1e-2).contains(&rtol) {
        return Err(Error::invalid(format!(
            "invalid rtol {rtol:?}: must lie in [1e-14, 1e-2]"
        )));
    }
    Ok(rtol)
}

/// The integrator settings of a gait of tolerance `rtol` (those of `locomech snake gait`).
fn gait_options(rtol: f64) -> OdeOptions {
    OdeOptions::with_tolerances(rtol, rtol * 1e-3)
}

/// Everything `gait` computes, before conversion.
struct GaitOut<const NB: usize> {
    displacement: [f64; 3],
    loop_integral: [f64; 3],
    stokes: Option<[f64; 3]>,
    stokes_bracket: Option<[f64; 3]>,
    stokes_status: serde_json::Value,
    stokes_note: String,
    crossings: Vec<locomech::gait::Crossing>,
    rhs_evals: usize,
    trajectory: Vec<(f64, [f64; NB], [f64; 3])>,
}

/// One gait: reconstruction, Stokes estimates (as `locomech snake gait`) and `samples + 1`
/// points of the trajectory over one period (none for `samples == 0`).
fn evaluate<const NB: usize, G: Gait<NB>>(
    chain: &KinematicChain<NB>,
    gait: &G,
    rtol: f64,
    samples: usize,
) -> Result<GaitOut<NB>> {
    let opts = gait_options(rtol);
    let out = reconstruct(chain, gait, &opts)?;
    let st = stokes(chain, gait, &out.crossings, rtol.max(1e-12));
    let trajectory = if samples == 0 {
        Vec::new()
    } else {
        trajectory(chain, gait, 1, samples, &opts)?
            .into_iter()
            .map(|(t, b, g)| (t, b, g.into()))
            .collect()
    };
    Ok(GaitOut {
        displacement: out.displacement.into(),
        loop_integral: out.loop_integral,
        stokes: st.plain,
        stokes_bracket: st.bracket_corrected,
        stokes_status: serde_json::to_value(&st.status).unwrap_or(serde_json::Value::Null),
        stokes_note: st.note(),
        crossings: out.crossings,
        rhs_evals: out.stats.rhs_evals,
        trajectory,
    })
}

/// Checks the number of trajectory samples of a gait: 0 (none) or 2 to 10⁶.
fn check_samples(samples: usize) -> Result<usize> {
    if samples == 1 || samples > 1_000_000 {
        return Err(Error::invalid(format!(
            "invalid samples {samples}: expected 0 or 2 to 1000000"
        )));
    }
    Ok(samples)
}

/// A Fourier gait of `NB` joints from its coefficients (rows of `cos` and `sin`: harmonics).
fn fourier<const NB: usize>(mean: &[f64], cos: &[Vec<f64>], sin: &[Vec<f64>], omega: f64) -> Result<FourierGait<NB>> {
    let what = format!("the robot has {NB} joints");
    let rows = |m: &[Vec<f64>], name: &str| -> Result<Vec<[f64; NB]>> {
        m.iter()
            .map(|r| exactly::<NB>(r, &format!("{name} rows"), &what))
            .collect()
    };
    let mean = exactly::<NB>(mean, "mean", &what)?;
    Ok(FourierGait::new(mean, rows(cos, "cos")?, rows(sin, "sin")?, omega)?)
}

/// The phases `(0, φ2, …, φ_NB)` of the lags of joints 2 … NB behind joint 1.
fn lags<const NB: usize>(phase: &[f64]) -> Result<[f64; NB]> {
    if phase.len() + 1 != NB {
        return Err(Error::invalid(format!(
            "invalid phase: the robot has {NB} joints, so phase takes the {} lag{} of joints 2 to {NB} behind joint 1, got {} number{}",
            NB - 1,
            if NB == 2 { "" } else { "s" },
            phase.len(),
            if phase.len() == 1 { "" } else { "s" }
        )));
    }
    Ok(std::array::from_fn(|k| {
        if k == 0 {
            0.0
        } else {
            phase.get(k - 1).copied().unwrap_or(0.0)
        }
    }))
}

/// The gait `α1 = c1 + B1 cos ωt`, `α_k = c_k + B_k cos(ωt − φ_k)` of a chain of `NB > 2`
/// joints (a harmonic Fourier gait, as the command line builds it).
pub fn harmonic_gait<const NB: usize>(
    center: Option<&[f64]>,
    amplitude: &[f64],
    phase: &[f64],
    omega: f64,
) -> Result<FourierGait<NB>> {
    let what = format!("the robot has {NB} joints");
    let amplitude = exactly::<NB>(amplitude, "amplitude", &what)?;
    let center = match center {
        Some(c) => exactly::<NB>(c, "center", &what)?,
        None => [0.0; NB],
    };
    Ok(FourierGait::harmonic(center, amplitude, lags::<NB>(phase)?, omega)?)
}

/// The paper's ellipse `α1 = c1 + B1 cos ωt`, `α2 = c2 + B2 cos(ωt − φ)` of a two-joint chain.
pub fn ellipse_gait(center: Option<&[f64]>, amplitude: &[f64], phase: &[f64], omega: f64) -> Result<EllipseGait> {
    let what = "the robot has 2 joints";
    let amplitude = exactly::<2>(amplitude, "amplitude", what)?;
    let [phase] = exactly::<1>(phase, "phase", "the robot has 2 joints (one lag φ)")?;
    let center = match center {
        Some(c) => exactly::<2>(c, "center", what)?,
        None => [0.0; 2],
    };
    Ok(EllipseGait::new(center, amplitude, phase, omega)?)
}

/// One batch column: an array, or a number for every row.
enum Column {
    Each(Vec<f64>),
    All(f64),
}

impl Column {
    fn of(obj: &Bound<'_, PyAny>, name: &str) -> Result<Self> {
        if let Ok(x) = obj.extract::<f64>() {
            // non-finite numbers are reported per row, as in arrays
            return Ok(Column::All(x));
        }
        let a = obj
            .extract::<numpy::PyArrayLike1<'_, f64, numpy::AllowTypeChange>>()
            .map_err(|_| Error::invalid(format!("invalid {name}: expected a number or a 1-D array of numbers")))?;
        Ok(Column::Each(a.as_array().to_vec()))
    }
    fn len(&self) -> Option<usize> {
        match self {
            Column::Each(v) => Some(v.len()),
            Column::All(_) => None,
        }
    }
    fn at(&self, i: usize) -> f64 {
        match self {
            Column::Each(v) => v.get(i).copied().unwrap_or(f64::NAN),
            Column::All(x) => *x,
        }
    }
}

/// The result of a batch: the displacements and the per-row errors.
type Batch<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<Py<PyAny>>>);

/// A kinematic wheeled chain: the paper's three-link snake by default.
///
/// ``Snake(R=1.0, frame="link1")`` is the paper's snake with equal links of length ``R``
/// (length units; ``R1``, ``R2``, ``R3`` give the links one by one, each 1 unless given) in the
/// body frame ``"link1"`` (centre of link 1, x-axis towards link 2: the paper's frame) or
/// ``"middle"``. ``Snake.from_file(path)`` reads any chain of a robot file. Angles are in
/// radians, times in the gait's time units (the period is ``2π/ω``).
#[pyclass(module = "locomech", frozen)]
pub struct Snake {
    chain: AnyChain,
    /// The robot file's description (for its `[metric]`), if the chain came from one.
    spec: Option<model::ChainSpec>,
}

#[pymethods]
impl Snake {
    #[new]
    #[pyo3(signature = (R = None, frame = "link1", *, R1 = None, R2 = None, R3 = None))]
    #[expect(non_snake_case, reason = "keyword arguments are named by the paper's symbols")]
    fn new(R: Option<f64>, frame: &str, R1: Option<f64>, R2: Option<f64>, R3: Option<f64>) -> PyResult<Self> {
        Ok(Self {
            chain: AnyChain::J2(paper_chain(R, [R1, R2, R3], frame)?.into()),
            spec: None,
        })
    }

    /// The kinematic chain of a robot file (TOML: kind "chain", or the chain of kind
    /// "on-platform"). Raises RobotFileError for unreadable or unsuitable files.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let name = path.display().to_string();
        let (chain, own) = match load(&path)? {
            Robot::Chain(spec) => (spec.any_chain(), Some(spec)),
            Robot::Viscous(spec) => (spec.any_chain(), None),
            Robot::OnPlatform(spec) => (spec.kinematics().any_chain(), None),
            Robot::Mechanical(_) => {
                return Err(Error::file(format!(
                    "{name}: kind: a `mechanical` system has no kinematic connection; Snake needs a kinematic-chain, viscous-chain or on-platform file (use Beanie.from_file)"
                ))
                .into());
            }
        };
        Ok(Self {
            chain: chain.map_err(|e| Error::from(e).context(&name))?,
            spec: own,
        })
    }

    /// The number of joints (shape dimension).
    #[getter]
    fn joints(&self) -> usize {
        self.chain.joints()
    }

    /// The link lengths (length units), an array of ``joints + 1`` numbers.
    #[getter]
    fn lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, with_chain!(&self.chain, c => c.lengths()))
    }

    /// The body frame's name (``"link1"``, ``"middle"``, ...).
    #[getter]
    fn frame(&self) -> String {
        with_chain!(&self.chain, c => frame_name(c.frame()))
    }

    /// The joint pairs ``(i, j)`` (1-based) of the rows of ``dA`` and ``bracket`` for chains of
    /// more than two joints.
    #[getter]
    fn pairs(&self) -> Vec<(usize, usize)> {
        with_chain!(&self.chain, c => pairs_of(c))
    }

    fn __repr__(&self) -> String {
        with_chain!(&self.chain, c => format!("Snake(joints={}, lengths={:?}, frame={:?})", c.joints(), c.lengths(), frame_name(c.frame())))
    }

    /// The local connection ``A`` at ``shape`` (radians), with ``ξ = −A ḃ``: a (3, joints)
    /// array, rows (x, y, θ) of the body velocity (length units and radians per radian of shape).
    fn connection<'py>(&self, py: Python<'py>, shape: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let b = list(shape, "shape")?;
        let (cols, data) = with_chain!(&self.chain, c => connection_rows(c, &b)?);
        Ok(array2(py, 3, cols, data)?)
    }

    /// The exterior derivative ``dA`` at ``shape`` (radians): a (3,) array (x, y, θ) for two
    /// joints, a (pairs, 3) array (rows in the order of ``pairs``) for more.
    #[pyo3(name = "dA")]
    fn d_a<'py>(&self, py: Python<'py>, shape: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let b = list(shape, "shape")?;
        let rows = with_chain!(&self.chain, c => jacobian_pairs(c, &b, false)?);
        pair_array(py, rows)
    }

    /// The Lie bracket ``[A_i, A_j]`` at ``shape`` (radians), laid out as ``dA``.
    fn bracket<'py>(&self, py: Python<'py>, shape: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let b = list(shape, "shape")?;
        let rows = with_chain!(&self.chain, c => jacobian_pairs(c, &b, true)?);
        pair_array(py, rows)
    }

    /// The curvature ``d(−A)`` over a ``grid × grid`` grid of shapes in ``range`` (radians,
    /// default ±π/2) on the slice spanned by joints ``slice`` (1-based, default (1, 2)) with the
    /// other joints at ``fix`` ({joint: angle}, default 0). Returns a dict: ``axis`` (grid,),
    /// ``neg_dA`` (grid, grid, 3) indexed ``[i_j, i_i, component]`` (rows along the second
    /// joint, as ``numpy.meshgrid``), NaN where the shape is singular, and ``slice``.
    #[pyo3(signature = (grid = 201, range = None, slice = None, fix = None))]
    fn curvature<'py>(
        &self,
        py: Python<'py>,
        grid: usize,
        range: Option<(f64, f64)>,
        slice: Option<(usize, usize)>,
        fix: Option<HashMap<usize, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (lo, hi) = range.unwrap_or((-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2));
        finite("range", lo)?;
        finite("range", hi)?;
        let fix = fix.unwrap_or_default();
        let (axes, axis, values) =
            py.detach(|| -> Result<_> { with_chain!(&self.chain, c => curvature_map(c, grid, lo, hi, slice, &fix)) })?;
        let d = convert::dict(py);
        d.set_item("axis", array1(py, axis))?;
        d.set_item("neg_dA", array3(py, [grid, grid, 3], values)?)?;
        d.set_item("slice", (axes[0] + 1, axes[1] + 1))?;
        Ok(d)
    }

    /// One gait: ``α1 = c1 + B1 cos ωt``, ``α_k = c_k + B_k cos(ωt − φ_k)`` with amplitudes
    /// ``amplitude`` (B1, B2, ...; radians), phase lags ``phase`` (φ2, ...; radians) of joints
    /// 2, ... behind joint 1, centre ``center`` (radians, default 0) and angular frequency
    /// ``frequency`` (ω, radians per time unit; only rescales time), integrated to relative
    /// tolerance ``rtol``.
    ///
    /// Returns a dict: ``displacement`` g(T) = (x, y, θ) after one period, ``loop_integral``
    /// −∮A, ``stokes`` ∬(−dA) and ``stokes_bracket`` ∬(−dA + [A, A]) (None where the estimate
    /// does not exist), ``stokes_note``, ``stokes_status``, ``crossings`` (removable crossings
    /// of the singular set), ``rhs_evals`` and the trajectory over one period at ``samples + 1``
    /// times: ``t`` (n,), ``shape`` (n, joints), ``pose`` (n, 3).
    #[pyo3(signature = (amplitude, phase, center = None, *, frequency = 1.0, rtol = 1e-10, samples = 100))]
    #[expect(clippy::too_many_arguments, reason = "the gait's settings, as the CLI's flags")]
    fn gait<'py>(
        &self,
        py: Python<'py>,
        amplitude: &Bound<'py, PyAny>,
        phase: &Bound<'py, PyAny>,
        center: Option<&Bound<'py, PyAny>>,
        frequency: f64,
        rtol: f64,
        samples: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let amplitude = list(amplitude, "amplitude")?;
        let phase = list(phase, "phase")?;
        let center = optional_list(center, "center")?;
        finite("frequency", frequency)?;
        check_rtol(rtol)?;
        check_samples(samples)?;
        match &self.chain {
            AnyChain::J2(c) => {
                let gait = ellipse_gait(center.as_deref(), &amplitude, &phase, frequency)?;
                let out = py.detach(|| evaluate(c, &gait, rtol, samples))?;
                gait_dict(py, out)
            }
            AnyChain::J3(c) => {
                let gait = harmonic_gait::<3>(center.as_deref(), &amplitude, &phase, frequency)?;
                gait_dict(py, py.detach(|| evaluate(c, &gait, rtol, samples))?)
            }
            AnyChain::J4(c) => {
                let gait = harmonic_gait::<4>(center.as_deref(), &amplitude, &phase, frequency)?;
                gait_dict(py, py.detach(|| evaluate(c, &gait, rtol, samples))?)
            }
            AnyChain::J5(c) => {
                let gait = harmonic_gait::<5>(center.as_deref(), &amplitude, &phase, frequency)?;
                gait_dict(py, py.detach(|| evaluate(c, &gait, rtol, samples))?)
            }
        }
    }

    /// A Fourier gait ``b_i(ωt) = mean_i + Σ_k (cos[k][i] cos((k+1)ωt) + sin[k][i] sin((k+1)ωt))``
    /// (radians): ``mean`` (joints,), ``cos`` and ``sin`` (harmonics, joints), angular frequency
    /// ``frequency`` — the command line's ``--gait FILE.json`` (``{"mean", "cos", "sin",
    /// "omega"}``). Returns the dict of :meth:`gait`.
    #[pyo3(signature = (mean, cos, sin, *, frequency = 1.0, rtol = 1e-10, samples = 100))]
    #[expect(clippy::too_many_arguments, reason = "the gait's coefficients and settings")]
    fn fourier_gait<'py>(
        &self,
        py: Python<'py>,
        mean: &Bound<'py, PyAny>,
        cos: Vec<Vec<f64>>,
        sin: Vec<Vec<f64>>,
        frequency: f64,
        rtol: f64,
        samples: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mean = list(mean, "mean")?;
        finite("frequency", frequency)?;
        check_rtol(rtol)?;
        check_samples(samples)?;
        with_chain!(&self.chain, c => {
            let gait = fourier(&mean, &cos, &sin, frequency)?;
            gait_dict(py, py.detach(|| evaluate(c, &gait, rtol, samples))?)
        })
    }

    /// The optimal Fourier gait of order ``order`` (1 to 5) in every joint, within the joint
    /// bound ``|b_i| ≤ bound`` (radians) and keeping the singularity measure above
    /// ``clearance`` (the command line's ``gait optimize``). ``objective``: ``"x"``, ``"y"``,
    /// ``"theta"`` (the net displacement g(T) per period, maximised), ``"efficiency"`` (x(T)
    /// per unit path length in the shape metric: ``metric``, a (joints, joints) symmetric
    /// positive definite array, else the robot file's ``[metric]``, else the identity) or
    /// ``"target"`` (the least path length reaching ``target`` = (x, y, θ) within
    /// ``target_tol``). Runs with the GIL released.
    ///
    /// Returns the dict of ``gait optimize --format json``: ``gait`` (``{"mean", "cos",
    /// "sin", "omega"}``, what :meth:`fourier_gait` takes), ``displacement`` (3,), ``cost``
    /// (path length), ``efficiency``, ``iterations``, ``converged``, ``stop``, ``residual``
    /// (None without a target) and ``slacks``. Raises InvalidParameterError for settings out of
    /// range, an empty feasible set or an unreachable target.
    #[pyo3(signature = (objective, order, bound, *, clearance = 0.1, target = None, target_tol = 1e-7, max_iter = 3000, rtol = 1e-10, metric = None))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the problem's settings, as the command line's flags"
    )]
    fn optimize<'py>(
        &self,
        py: Python<'py>,
        objective: &str,
        order: usize,
        bound: f64,
        clearance: f64,
        target: Option<&Bound<'py, PyAny>>,
        target_tol: f64,
        max_iter: u64,
        rtol: f64,
        metric: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let target = match target {
            Some(t) => Some(exactly::<3>(
                &list(t, "target")?,
                "target",
                "it is the displacement (x, y, θ)",
            )?),
            None => None,
        };
        let metric = match metric {
            Some(m) => Some(matrix(m)?),
            None => None,
        };
        let settings = Settings {
            objective: objective_of(objective, target.is_some())?,
            target,
            target_tol,
            order,
            bound,
            clearance,
            max_iter,
            rtol,
        };
        with_chain!(&self.chain, c => {
            let problem = optimization_problem(c, self.spec.as_ref(), &settings, metric.as_deref())?;
            let o = py.detach(|| optimize(c, &problem, None)).map_err(Error::from)?;
            optimum_dict(py, &o, target)
        })
    }

    /// Many two-joint gaits ``α1 = c1 + B1 cos ωt``, ``α2 = c2 + B2 cos(ωt − φ)`` at once, in
    /// parallel with the GIL released. Each argument is a 1-D array (one value per gait) or a
    /// number (the same for every gait); angles in radians.
    ///
    /// Returns ``(displacement, errors)``: an (n, 3) float64 array of g(T) = (x, y, θ), NaN in
    /// rows that failed, and an (n,) object array holding None for rows that succeeded and the
    /// error message for rows that failed (bad rows are reported, not raised).
    #[pyo3(signature = (B1, B2, phase, c1 = None, c2 = None, *, frequency = 1.0, rtol = 1e-10))]
    #[expect(non_snake_case, reason = "keyword arguments are named by the paper's symbols")]
    #[expect(
        clippy::too_many_arguments,
        reason = "one argument per column of a batch, as in the CLI's batch files"
    )]
    fn gaits<'py>(
        &self,
        py: Python<'py>,
        B1: &Bound<'py, PyAny>,
        B2: &Bound<'py, PyAny>,
        phase: &Bound<'py, PyAny>,
        c1: Option<&Bound<'py, PyAny>>,
        c2: Option<&Bound<'py, PyAny>>,
        frequency: f64,
        rtol: f64,
    ) -> PyResult<Batch<'py>> {
        let AnyChain::J2(chain) = &self.chain else {
            return Err(Error::invalid(format!(
                "gaits: batches are two-joint gaits (B1, B2, phase, c1, c2), but the robot has {} joints; run one gait at a time with gait()",
                self.chain.joints()
            ))
            .into());
        };
        finite("frequency", frequency)?;
        check_rtol(rtol)?;
        let c1 = match c1 {
            Some(c) if !c.is_none() => Column::of(c, "c1")?,
            _ => Column::All(0.0),
        };
        let c2 = match c2 {
            Some(c) if !c.is_none() => Column::of(c, "c2")?,
            _ => Column::All(0.0),
        };
        let cols = [
            ("B1", Column::of(B1, "B1")?),
            ("B2", Column::of(B2, "B2")?),
            ("phase", Column::of(phase, "phase")?),
            ("c1", c1),
            ("c2", c2),
        ];
        let mut n = None;
        for (name, c) in &cols {
            if let Some(len) = c.len() {
                match n {
                    None => n = Some((len, *name)),
                    Some((m, first)) if m != len => {
                        return Err(Error::invalid(format!(
                            "gaits: {first} has {m} values but {name} has {len}; arrays must have the same length"
                        ))
                        .into());
                    }
                    _ => {}
                }
            }
        }
        let n = n.map_or(1, |(m, _)| m);
        let rows: Vec<[f64; 5]> = (0..n)
            .map(|i| std::array::from_fn(|k| cols.get(k).map_or(0.0, |(_, c)| c.at(i))))
            .collect();
        let results: Vec<Result<[f64; 3]>> = py.detach(|| {
            let opts = gait_options(rtol);
            rows.par_iter()
                .map(|r| {
                    let gait = EllipseGait::new([r[3], r[4]], [r[0], r[1]], r[2], frequency)?;
                    Ok(reconstruct(chain, &gait, &opts)?.displacement.into())
                })
                .collect()
        });
        let mut disp = Vec::with_capacity(3 * n);
        let mut errors: Vec<Py<PyAny>> = Vec::with_capacity(n);
        for r in results {
            match r {
                Ok(d) => {
                    disp.extend(d);
                    errors.push(py.None());
                }
                Err(e) => {
                    disp.extend([f64::NAN; 3]);
                    errors.push(pyo3::types::PyString::new(py, &e.message).into_any().unbind());
                }
            }
        }
        Ok((array2(py, n, 3, disp)?, PyArray1::from_vec(py, errors)))
    }
}

/// The joint pairs (1-based) in the library's order.
fn pairs_of<const NB: usize>(_: &KinematicChain<NB>) -> Vec<(usize, usize)> {
    joint_pairs::<NB>().map(|(i, j)| (i + 1, j + 1)).collect()
}

/// `A` at a shape of a chain: the number of columns and the row-major entries.
fn connection_rows<const NB: usize>(c: &KinematicChain<NB>, b: &[f64]) -> Result<(usize, Vec<f64>)> {
    let b = exactly::<NB>(b, "shape", &format!("the robot has {NB} joints"))?;
    // the value of the exact Jacobian, as `locomech snake connection` reports it
    let a = c.jacobian(b)?.value;
    Ok((
        NB,
        (0..3)
            .flat_map(|i| (0..NB).map(move |k| (i, k)))
            .map(|(i, k)| a[(i, k)])
            .collect(),
    ))
}

/// `dA` (or the brackets) of every joint pair at a shape.
fn jacobian_pairs<const NB: usize>(c: &KinematicChain<NB>, b: &[f64], bracket: bool) -> Result<(bool, Vec<[f64; 3]>)> {
    let b = exactly::<NB>(b, "shape", &format!("the robot has {NB} joints"))?;
    let jac = c.jacobian(b)?;
    let rows = joint_pairs::<NB>()
        .map(|(i, j)| {
            if bracket {
                jac.bracket(i, j).into()
            } else {
                jac.pair(i, j).into()
            }
        })
        .collect();
    Ok((NB == 2, rows))
}

/// A (3,) array for two joints, else a (pairs, 3) array.
fn pair_array<'py>(py: Python<'py>, (single, rows): (bool, Vec<[f64; 3]>)) -> PyResult<Bound<'py, PyAny>> {
    match (single, rows.first()) {
        (true, Some(r)) => Ok(array1(py, r.to_vec()).into_any()),
        _ => Ok(convert::rows(py, &rows)?.into_any()),
    }
}

/// The curvature map of a chain: the slice's axes (0-based), the grid's axis, and `−dA` at
/// every point (row-major over `[i_j][i_i][component]`, NaN where masked).
fn curvature_map<const NB: usize>(
    chain: &KinematicChain<NB>,
    n: usize,
    lo: f64,
    hi: f64,
    slice: Option<(usize, usize)>,
    fix: &HashMap<usize, f64>,
) -> Result<([usize; 2], Vec<f64>, Vec<f64>)> {
    let axes = match slice {
        None => [0, 1],
        Some((i, j)) if i >= 1 && j >= 1 && i != j && i <= NB && j <= NB => [i - 1, j - 1],
        Some((i, j)) => {
            return Err(Error::invalid(format!(
                "invalid slice ({i}, {j}): expected two different joints between 1 and {NB}"
            )));
        }
    };
    let mut point = [0.0; NB];
    for (&k, &v) in fix {
        if !(1..=NB).contains(&k) {
            return Err(Error::invalid(format!(
                "invalid fix {{{k}: {v:?}}}: the joint must be a number from 1 to {NB}"
            )));
        }
        if axes.contains(&(k - 1)) {
            return Err(Error::invalid(format!(
                "invalid fix {{{k}: {v:?}}}: joint {k} spans the slice; fix only the other joints"
            )));
        }
        if let Some(p) = point.get_mut(k - 1) {
            *p = finite(&format!("fix[{k}]"), v)?;
        }
    }
    let slice = Slice::new(chain, axes, point)?;
    let grid = ShapeGrid::new(lo, hi, n)?;
    let values = evaluate_rows(&grid, 0..n, |b| {
        slice.exterior_derivative(b).map(|d| [-d[0], -d[1], -d[2]])
    });
    let flat = values.iter().flat_map(|v| v.unwrap_or([f64::NAN; 3])).collect();
    Ok((axes, grid.axis(), flat))
}

/// The dictionary of one gait's results.
fn gait_dict<const NB: usize>(py: Python<'_>, out: GaitOut<NB>) -> PyResult<Bound<'_, PyDict>> {
    let d = convert::dict(py);
    d.set_item("displacement", array1(py, out.displacement.to_vec()))?;
    d.set_item("loop_integral", array1(py, out.loop_integral.to_vec()))?;
    d.set_item("stokes", optional_array(py, out.stokes))?;
    d.set_item("stokes_bracket", optional_array(py, out.stokes_bracket))?;
    d.set_item("stokes_note", out.stokes_note)?;
    d.set_item("stokes_status", convert::json_to_py(py, &out.stokes_status)?)?;
    let crossings = PyList::empty(py);
    for c in &out.crossings {
        let x = convert::dict(py);
        x.set_item("t", c.t)?;
        x.set_item("phase", c.phase)?;
        x.set_item("shape", array1(py, c.shape.clone()))?;
        crossings.append(x)?;
    }
    d.set_item("crossings", crossings)?;
    d.set_item("rhs_evals", out.rhs_evals)?;
    let n = out.trajectory.len();
    d.set_item("t", array1(py, out.trajectory.iter().map(|s| s.0).collect()))?;
    d.set_item(
        "shape",
        array2(py, n, NB, out.trajectory.iter().flat_map(|s| s.1).collect())?,
    )?;
    d.set_item(
        "pose",
        array2(py, n, 3, out.trajectory.iter().flat_map(|s| s.2).collect())?,
    )?;
    Ok(d)
}

/// The settings of :meth:`Snake.optimize`.
struct Settings {
    objective: Objective,
    target: Option<[f64; 3]>,
    target_tol: f64,
    order: usize,
    bound: f64,
    clearance: f64,
    max_iter: u64,
    rtol: f64,
}

/// The objective named `name` (`target` needs a target, and only it takes one).
fn objective_of(name: &str, has_target: bool) -> Result<Objective> {
    let o = match name {
        "x" => Objective::X,
        "y" => Objective::Y,
        "theta" => Objective::Theta,
        "efficiency" => Objective::Efficiency,
        "target" => Objective::Target,
        other => {
            return Err(Error::invalid(format!(
                "invalid objective {other:?}: must be one of \"x\", \"y\", \"theta\", \"efficiency\", \"target\""
            )));
        }
    };
    match (o, has_target) {
        (Objective::Target, false) => Err(Error::invalid("objective \"target\" needs target=(x, y, θ)")),
        (Objective::Target, true) | (_, false) => Ok(o),
        (_, true) => Err(Error::invalid(format!(
            "target= is the goal of objective \"target\", not of {name:?}"
        ))),
    }
}

/// A square array-like as rows.
fn matrix(m: &Bound<'_, PyAny>) -> Result<Vec<Vec<f64>>> {
    let rows: Vec<Vec<f64>> = m
        .extract()
        .map_err(|_| Error::invalid("metric must be a square 2-D array of numbers"))?;
    for (i, r) in rows.iter().enumerate() {
        for (j, v) in r.iter().enumerate() {
            finite(&format!("metric[{i}][{j}]"), *v)?;
        }
    }
    Ok(rows)
}

/// The problem of `settings` on a chain: its cost in `metric`, else in the robot file's
/// `[metric]`, else in the identity.
fn optimization_problem<const NB: usize>(
    _chain: &KinematicChain<NB>,
    spec: Option<&model::ChainSpec>,
    s: &Settings,
    metric: Option<&[Vec<f64>]>,
) -> Result<GaitProblem<NB>> {
    let problem = match s.target {
        Some(t) => GaitProblem::<NB>::reach(t, s.order, s.bound, s.clearance)?.with_target_tolerance(s.target_tol)?,
        None => GaitProblem::<NB>::new(s.objective, s.order, s.bound, s.clearance)?,
    };
    let mut problem = problem.with_max_iter(s.max_iter)?.with_rtol(s.rtol)?;
    let metric = match metric {
        Some(rows) => {
            if rows.len() != NB || rows.iter().any(|r| r.len() != NB) {
                return Err(Error::invalid(format!(
                    "metric must be a {NB}×{NB} array (one row per joint), got {} row(s)",
                    rows.len()
                )));
            }
            Some(SMatrix::<f64, NB, NB>::from_fn(|i, j| rows[i][j]))
        }
        None => match spec {
            Some(spec) => spec.metric::<NB>()?,
            None => None,
        },
    };
    if let Some(m) = metric {
        problem = problem.with_metric(m)?;
    }
    Ok(problem)
}

/// The dictionary of an optimum, with the keys of `gait optimize --format json`.
fn optimum_dict<'py, const NB: usize>(
    py: Python<'py>,
    o: &Optimum<NB>,
    target: Option<[f64; 3]>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = convert::dict(py);
    let gait = serde_json::to_value(&o.gait).map_err(|e| Error::new(crate::error::Kind::Other, e.to_string()))?;
    d.set_item("gait", convert::json_to_py(py, &gait)?)?;
    d.set_item("displacement", array1(py, o.displacement.to_vec()))?;
    d.set_item("cost", o.cost)?;
    d.set_item("efficiency", o.efficiency)?;
    d.set_item("iterations", o.iterations)?;
    d.set_item("converged", o.converged)?;
    d.set_item("stop", o.stop.clone())?;
    let residual = target.map(|t| {
        o.displacement
            .iter()
            .zip(t)
            .map(|(v, t)| (v - t).abs())
            .fold(0.0, f64::max)
    });
    d.set_item("residual", residual)?;
    let slacks = PyList::empty(py);
    for s in &o.slacks {
        let x = convert::dict(py);
        x.set_item("constraint", s.constraint.clone())?;
        x.set_item("slack", s.slack)?;
        x.set_item("phase", s.phase)?;
        slacks.append(x)?;
    }
    d.set_item("slacks", slacks)?;
    Ok(d)
}
