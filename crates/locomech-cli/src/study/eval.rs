//! What a study computes at one point: one evaluator per study command, each calling the
//! library directly with the point's parameters and returning the command's summary outputs.
//!
//! An evaluator declares its parameters (names, kinds, defaults) and its outputs (names,
//! types); the study file is checked against them before anything runs. Adding a command to
//! studies is one type implementing [`Evaluator`] and one arm in [`evaluator`].

use crate::beanie::{self, Platform};
use crate::platform;
use crate::snake::{self, Frame};
use anyhow::{Context, Result, bail};
use clap::ValueEnum;
use locomech::analysis::drive::{DriveOptions, PlatformInputs, StopReason, drive_each};
use locomech::analysis::frequency::{Sweep, mean_forward_momentum};
use locomech::gait::{EllipseGait, FourierGait};
use locomech::model::{AnyChain, AnyPlatform, Robot};
use locomech::ode::OdeOptions;
use locomech::system::beanie::BeanieParams;
use locomech::system::beanie::{Beanies, Request, simulate_one};
use locomech::system::kinematic::KinematicChain;
use locomech::with_chain;
use nalgebra::SVector;
use std::collections::BTreeMap;

/// A parameter value: a number, a flag or a name.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A finite number.
    Num(f64),
    /// `true` or `false`.
    Bool(bool),
    /// A name (one of a parameter's choices).
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Num(v) => f.write_str(&crate::output::num(*v)),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Text(s) => f.write_str(s),
        }
    }
}

/// What values a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A finite number.
    Num,
    /// A whole number.
    Whole,
    /// `true` or `false`.
    Bool,
    /// One of these names.
    Choice(&'static [&'static str]),
}

impl Kind {
    /// Checks a value's kind; the message completes "parameter 'x' …".
    pub fn check(&self, v: &Value) -> std::result::Result<(), String> {
        match (self, v) {
            (Kind::Num, Value::Num(x)) if x.is_finite() => Ok(()),
            (Kind::Num | Kind::Whole, Value::Num(x)) if !x.is_finite() => Err("must be a finite number".into()),
            (Kind::Whole, Value::Num(x)) if x.fract() == 0.0 && x.abs() < 9.0e15 => Ok(()),
            (Kind::Whole, Value::Num(_)) => Err("must be a whole number".into()),
            (Kind::Bool, Value::Bool(_)) => Ok(()),
            (Kind::Choice(c), Value::Text(s)) if c.contains(&s.as_str()) => Ok(()),
            (Kind::Choice(c), Value::Text(s)) => Err(format!(
                "'{}' is not one of {}",
                crate::output::excerpt(s),
                c.join(", ")
            )),
            (Kind::Num | Kind::Whole, _) => Err("must be a number".into()),
            (Kind::Bool, _) => Err("must be true or false".into()),
            (Kind::Choice(c), _) => Err(format!("must be one of {} (a string)", c.join(", "))),
        }
    }

    /// The column type of a parameter of this kind.
    pub fn column(&self) -> Type {
        match self {
            Kind::Num | Kind::Whole => Type::F64,
            Kind::Bool => Type::Bool,
            Kind::Choice(_) => Type::Text,
        }
    }
}

/// A parameter's value when the study does not give one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Default {
    /// The study must give it (in `[params]` or as an axis).
    Required,
    /// It may be absent (the command has a rule for that, e.g. `R` versus `R1, R2, R3`).
    Absent,
    /// This number.
    Num(f64),
    /// This flag.
    Bool(bool),
    /// This name.
    Text(&'static str),
}

impl Default {
    /// The value it stands for, if any.
    pub fn value(&self) -> Option<Value> {
        match self {
            Default::Required | Default::Absent => None,
            Default::Num(v) => Some(Value::Num(*v)),
            Default::Bool(b) => Some(Value::Bool(*b)),
            Default::Text(s) => Some(Value::Text((*s).to_string())),
        }
    }
}

/// One parameter of a study command.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// Its name in the study file.
    pub name: &'static str,
    /// The values it takes.
    pub kind: Kind,
    /// Its value when not given.
    pub default: Default,
}

const fn num(name: &'static str, default: f64) -> Param {
    Param {
        name,
        kind: Kind::Num,
        default: Default::Num(default),
    }
}

const fn required(name: &'static str) -> Param {
    Param {
        name,
        kind: Kind::Num,
        default: Default::Required,
    }
}

const fn absent(name: &'static str) -> Param {
    Param {
        name,
        kind: Kind::Num,
        default: Default::Absent,
    }
}

/// The type of a results column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// 64-bit floating point.
    F64,
    /// 64-bit signed integer.
    I64,
    /// UTF-8 text.
    Text,
    /// `true` / `false`.
    Bool,
}

impl Type {
    /// Its name in the results manifest.
    pub fn name(&self) -> &'static str {
        match self {
            Type::F64 => "float64",
            Type::I64 => "int64",
            Type::Text => "string",
            Type::Bool => "bool",
        }
    }
}

/// One output of a study command.
#[derive(Debug, Clone, Copy)]
pub struct Output {
    /// Its column name.
    pub name: &'static str,
    /// Its type.
    pub ty: Type,
}

const fn f64_out(name: &'static str) -> Output {
    Output { name, ty: Type::F64 }
}

const fn int_out(name: &'static str) -> Output {
    Output { name, ty: Type::I64 }
}

/// One output value of one point.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number.
    Num(f64),
    /// A count.
    Int(i64),
    /// A text.
    Text(String),
    /// A flag.
    Bool(bool),
    /// No value (e.g. a Stokes estimate that does not exist).
    Null,
}

impl Cell {
    fn count(n: usize) -> Self {
        Cell::Int(i64::try_from(n).unwrap_or(i64::MAX))
    }
}

/// The robot file of a study (`robot = "…"`), read and parsed.
#[derive(Debug, Clone)]
pub struct StudyRobot {
    /// The file as the study names it (for messages).
    pub name: String,
    /// Its bytes (part of the study's hash, copied into results folders).
    pub bytes: Vec<u8>,
    /// Its description.
    pub robot: Robot,
}

impl StudyRobot {
    /// The error of a description the command cannot use, naming the file.
    fn error(&self, e: impl std::fmt::Display) -> anyhow::Error {
        anyhow::anyhow!("robot file {}: {e}", self.name)
    }
}

/// The parameter values of one point, in the order of its evaluator's [`Evaluator::params`],
/// and the study's robot file, if any.
pub struct Params<'a> {
    spec: &'static [Param],
    values: &'a [Option<Value>],
    robot: Option<&'a StudyRobot>,
}

impl<'a> Params<'a> {
    /// The values of a point (`values[k]` belongs to `spec[k]`).
    pub fn new(spec: &'static [Param], values: &'a [Option<Value>]) -> Self {
        Self {
            spec,
            values,
            robot: None,
        }
    }

    /// The same values for the robot of a robot file.
    pub fn with_robot(self, robot: Option<&'a StudyRobot>) -> Self {
        Self { robot, ..self }
    }

    fn get(&self, name: &str) -> Option<&Value> {
        let k = self.spec.iter().position(|p| p.name == name)?;
        self.values.get(k)?.as_ref()
    }

    /// A number (absent if the study gave none and it has no default).
    pub fn num(&self, name: &str) -> Option<f64> {
        match self.get(name) {
            Some(Value::Num(v)) => Some(*v),
            _ => None,
        }
    }

    /// A number the study must give (checked when the study file is read).
    fn need(&self, name: &str) -> Result<f64> {
        self.num(name)
            .with_context(|| format!("the parameter '{name}' is missing"))
    }

    fn flag(&self, name: &str) -> bool {
        matches!(self.get(name), Some(Value::Bool(true)))
    }

    fn text(&self, name: &str) -> Option<&str> {
        match self.get(name) {
            Some(Value::Text(s)) => Some(s),
            _ => None,
        }
    }

    /// The numbers of those of `names` that are present.
    fn nums(&self, names: &[&str]) -> BTreeMap<String, f64> {
        names
            .iter()
            .filter_map(|n| self.num(n).map(|v| (n.to_string(), v)))
            .collect()
    }
}

/// What a study computes at one point.
pub trait Evaluator: Sync {
    /// The command's name in study files (`beanie sweep`).
    fn command(&self) -> &'static str;
    /// Its parameters.
    fn params(&self) -> &'static [Param];
    /// Its outputs, in the order [`Evaluator::evaluate`] returns them.
    fn outputs(&self) -> &'static [Output];
    /// The kinds of robot file it runs (`robot = …` in the study file; none: it takes none).
    fn robot_kinds(&self) -> &'static [&'static str] {
        &[]
    }
    /// The parameters a robot file describes instead (giving them with one is an error).
    fn robot_params(&self) -> &'static [&'static str] {
        &[]
    }
    /// Checks a point's parameters without computing (cheap: run over every point first).
    ///
    /// # Errors
    /// The parameter that is out of range, and why.
    fn check(&self, p: &Params<'_>) -> Result<()>;
    /// Computes every output at a point.
    ///
    /// # Errors
    /// Why the point cannot be computed (it is recorded in the point's `error` column).
    fn evaluate(&self, p: &Params<'_>) -> Result<Vec<Cell>>;
}

/// The commands studies run.
pub const COMMANDS: [&str; 5] = [
    "beanie sweep",
    "beanie simulate",
    "snake gait",
    "platform drive",
    "gait optimize",
];

/// The evaluator of a study command (words separated by any white space).
///
/// # Errors
/// An unknown command, or a command studies do not run.
pub fn evaluator(command: &str) -> Result<&'static dyn Evaluator> {
    let words: Vec<&str> = command.split_whitespace().collect();
    match words.join(" ").as_str() {
        "beanie sweep" => Ok(&BeanieSweep),
        "beanie simulate" => Ok(&BeanieSimulate),
        "snake gait" => Ok(&SnakeGait),
        "platform drive" => Ok(&PlatformDrive),
        "gait optimize" => Ok(&GaitOptimize),
        _ => bail!(
            "unknown command '{}' (studies run: {})",
            crate::output::excerpt(command),
            COMMANDS.join(", ")
        ),
    }
}

/// An integration's counters as a cell.
fn evals(n: usize) -> Cell {
    Cell::count(n)
}

/// The beanie and platform mass of a point: the study's robot file (a `mechanical` file with
/// the paper's body plan) or the parameters `m, B, C, k, a, M`.
fn beanie_system(p: &Params<'_>) -> Result<(BeanieParams, f64)> {
    match p.robot {
        Some(r) => match &r.robot {
            Robot::Mechanical(spec) => spec
                .beanies::<1>()
                .and_then(|b| b.beanies().first().map(|x| (*x, b.platform_mass())))
                .ok_or_else(|| {
                    r.error(
                        "beanie studies run the paper's body plan (one beanie on a platform); this file describes another mechanical system, which `locomech beanie … --robot` runs one at a time",
                    )
                }),
            other => Err(r.error(format!("a `{}` is not a beanie", other.kind()))),
        },
        None => beanie::system(&p.nums(&beanie::PARAM_NAMES)),
    }
}

/// What the beanie commands take from a robot file.
const BEANIE_ROBOTS: [&str; 1] = ["mechanical"];

// ---------------------------------------------------------------------------------------------
// beanie sweep: the mean forward momentum at one (ω, A, parameters) point
// ---------------------------------------------------------------------------------------------

/// `beanie sweep` at one frequency: the mean `J_LT` over the final three periods before `T`.
struct BeanieSweep;

const BEANIE_SWEEP_PARAMS: [Param; 13] = [
    num("m", 1.0),
    num("B", 1.0),
    num("C", 1.0),
    num("k", 1.0),
    num("a", 1.0),
    num("M", 1.0),
    required("frequency"),
    num("amplitude", 1.0),
    required("t_end"),
    num("theta", 0.0),
    num("phi", 0.0),
    num("rtol", 1e-8),
    Param {
        name: "velocity_law",
        kind: Kind::Bool,
        default: Default::Bool(false),
    },
];

const BEANIE_SWEEP_OUTPUTS: [Output; 4] = [
    f64_out("mean_J_LT"),
    int_out("rhs_evals"),
    f64_out("omega_nat"),
    f64_out("omega_mod"),
];

impl BeanieSweep {
    fn request(p: &Params<'_>) -> Result<(Sweep, f64)> {
        let (beanie, mm) = beanie_system(p)?;
        let omega = p.need("frequency")?;
        let t_end = p.need("t_end")?;
        beanie::check_t_end(t_end).map_err(|e| anyhow::anyhow!("invalid t_end {t_end:?}: {e}"))?;
        let rtol = p.need("rtol")?;
        beanie::check_rtol(rtol).map_err(|e| anyhow::anyhow!("invalid rtol {rtol:?}: {e}"))?;
        if omega <= 0.0 {
            bail!("invalid frequency {omega:?}: must be positive");
        }
        if 3.0 * std::f64::consts::TAU / omega > t_end {
            bail!("invalid t_end {t_end:?}: shorter than three forcing periods at frequency {omega:?}");
        }
        let sweep = Sweep {
            beanie,
            platform_mass: mm,
            amplitude: p.need("amplitude")?,
            t_end,
            initial: (p.need("theta")?, p.need("phi")?),
            ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
            velocity_law: p.flag("velocity_law"),
        };
        Ok((sweep, omega))
    }
}

impl Evaluator for BeanieSweep {
    fn command(&self) -> &'static str {
        "beanie sweep"
    }
    fn robot_kinds(&self) -> &'static [&'static str] {
        &BEANIE_ROBOTS
    }
    fn robot_params(&self) -> &'static [&'static str] {
        &beanie::PARAM_NAMES
    }
    fn params(&self) -> &'static [Param] {
        &BEANIE_SWEEP_PARAMS
    }
    fn outputs(&self) -> &'static [Output] {
        &BEANIE_SWEEP_OUTPUTS
    }
    fn check(&self, p: &Params<'_>) -> Result<()> {
        Self::request(p).map(|_| ())
    }
    fn evaluate(&self, p: &Params<'_>) -> Result<Vec<Cell>> {
        let (s, omega) = Self::request(p)?;
        let r = mean_forward_momentum(&s, omega)?;
        Ok(vec![
            Cell::Num(r.mean_j_lt),
            evals(r.rhs_evals),
            Cell::Num(s.beanie.omega_nat()),
            Cell::Num(s.beanie.omega_mod()),
        ])
    }
}

// ---------------------------------------------------------------------------------------------
// beanie simulate: summary metrics of one simulation
// ---------------------------------------------------------------------------------------------

/// `beanie simulate` reduced to summary metrics.
struct BeanieSimulate;

const PLATFORMS: [&str; 4] = ["passive", "rotated-sine", "rotated-sine-velocity", "fixed-sine"];

const BEANIE_SIMULATE_PARAMS: [Param; 24] = [
    num("m", 1.0),
    num("B", 1.0),
    num("C", 1.0),
    num("k", 1.0),
    num("a", 1.0),
    num("M", 1.0),
    Param {
        name: "platform",
        kind: Kind::Choice(&PLATFORMS),
        default: Default::Text("passive"),
    },
    absent("amplitude"),
    absent("frequency"),
    num("x", 0.0),
    num("y", 0.0),
    num("theta", 0.0),
    num("phi", 0.0),
    num("xp", 0.0),
    num("yp", 0.0),
    num("xd", 0.0),
    num("yd", 0.0),
    num("thetad", 0.0),
    num("phid", 0.0),
    num("xpd", 0.0),
    num("ypd", 0.0),
    required("t_end"),
    num("rtol", 1e-10),
    Param {
        name: "samples",
        kind: Kind::Whole,
        default: Default::Num(1001.0),
    },
];

const BEANIE_SIMULATE_OUTPUTS: [Output; 12] = [
    f64_out("J_LT_final"),
    f64_out("J_RW_final"),
    f64_out("J_X_final"),
    f64_out("J_Y_final"),
    f64_out("max_abs_phi"),
    f64_out("energy_initial"),
    f64_out("energy_drift"),
    f64_out("x_final"),
    f64_out("y_final"),
    f64_out("theta_final"),
    f64_out("phi_final"),
    int_out("rhs_evals"),
];

/// The most samples a simulated point may ask for.
const MAX_SIMULATE_SAMPLES: f64 = 1e6;

impl BeanieSimulate {
    fn request(p: &Params<'_>) -> Result<(Beanies<1>, locomech::system::beanie::PlatformLaw<1>, Request<6>)> {
        let (beanie, mm) = beanie_system(p)?;
        let platform = p.text("platform").unwrap_or("passive");
        let platform = Platform::from_str(platform, false).map_err(|e| anyhow::anyhow!("invalid platform: {e}"))?;
        let law = beanie::platform_law(platform, p.num("amplitude"), p.num("frequency"), "")?;
        let t_end = p.need("t_end")?;
        beanie::check_t_end(t_end).map_err(|e| anyhow::anyhow!("invalid t_end {t_end:?}: {e}"))?;
        let rtol = p.need("rtol")?;
        beanie::check_rtol(rtol).map_err(|e| anyhow::anyhow!("invalid rtol {rtol:?}: {e}"))?;
        let samples = p.need("samples")?;
        if !(2.0..=MAX_SIMULATE_SAMPLES).contains(&samples) {
            bail!("invalid samples {samples:?}: must lie in 2..={MAX_SIMULATE_SAMPLES:e}");
        }
        let y: Vec<f64> = beanie::STATE_NAMES.iter().map(|n| p.need(n)).collect::<Result<_>>()?;
        let req = Request {
            q0: SVector::from_fn(|i, _| y[i]),
            q_dot0: SVector::from_fn(|i, _| y[6 + i]),
            t_end,
            times: locomech::ode::linspace(0.0, t_end, samples as usize),
            ode: OdeOptions::with_tolerances(rtol, rtol * 1e-2),
        };
        Ok((Beanies::new([beanie], mm)?, law, req))
    }
}

impl Evaluator for BeanieSimulate {
    fn command(&self) -> &'static str {
        "beanie simulate"
    }
    fn robot_kinds(&self) -> &'static [&'static str] {
        &BEANIE_ROBOTS
    }
    fn robot_params(&self) -> &'static [&'static str] {
        &beanie::PARAM_NAMES
    }
    fn params(&self) -> &'static [Param] {
        &BEANIE_SIMULATE_PARAMS
    }
    fn outputs(&self) -> &'static [Output] {
        &BEANIE_SIMULATE_OUTPUTS
    }
    fn check(&self, p: &Params<'_>) -> Result<()> {
        Self::request(p).map(|_| ())
    }
    fn evaluate(&self, p: &Params<'_>) -> Result<Vec<Cell>> {
        let (sys, law, req) = Self::request(p)?;
        let sim = simulate_one(&sys, &law, &req)?;
        let (Some(first), Some(last)) = (sim.samples.first(), sim.samples.last()) else {
            bail!("the simulation returned no samples");
        };
        let m = last.momenta.first().context("the simulation returned no momenta")?;
        let state = |s: &locomech::system::beanie::Sample, k: usize| s.state.get(k).copied().unwrap_or(f64::NAN);
        let max_abs_phi = sim.samples.iter().map(|s| state(s, 3).abs()).fold(0.0, f64::max);
        let drift = sim
            .samples
            .iter()
            .map(|s| (s.energy - first.energy).abs())
            .fold(0.0, f64::max);
        Ok(vec![
            Cell::Num(m.j_lt),
            Cell::Num(m.j_rw),
            Cell::Num(m.j_x),
            Cell::Num(m.j_y),
            Cell::Num(max_abs_phi),
            Cell::Num(first.energy),
            Cell::Num(drift),
            Cell::Num(state(last, 0)),
            Cell::Num(state(last, 1)),
            Cell::Num(state(last, 2)),
            Cell::Num(state(last, 3)),
            evals(sim.stats.rhs_evals),
        ])
    }
}

// ---------------------------------------------------------------------------------------------
// snake gait: displacement and Stokes estimates of one gait
// ---------------------------------------------------------------------------------------------

/// `snake gait`: one ellipse gait of the three-link wheeled snake, or the harmonic gait of a
/// robot file's chain (amplitudes `B1 … B_n`, lags `phase` (joint 2), `phase3` … behind joint
/// 1, centre `c1 … c_n`), as `snake gait --robot` runs it.
struct SnakeGait;

const FRAMES: [&str; 2] = ["link1", "middle"];

/// The most joints of a chain in a study (the library's chains).
const MAX_JOINTS: usize = 5;

const SNAKE_GAIT_PARAMS: [Param; 21] = [
    required("B1"),
    required("B2"),
    required("phase"),
    num("c1", 0.0),
    num("c2", 0.0),
    num("frequency", 1.0),
    num("rtol", 1e-10),
    absent("R"),
    absent("R1"),
    absent("R2"),
    absent("R3"),
    Param {
        name: "frame",
        kind: Kind::Choice(&FRAMES),
        default: Default::Text("link1"),
    },
    absent("B3"),
    absent("B4"),
    absent("B5"),
    absent("c3"),
    absent("c4"),
    absent("c5"),
    absent("phase3"),
    absent("phase4"),
    absent("phase5"),
];

/// The parameters of the paper's snake that a robot file describes instead.
const SNAKE_ROBOT_PARAMS: [&str; 5] = ["R", "R1", "R2", "R3", "frame"];

/// What the snake commands take from a robot file.
const CHAIN_ROBOTS: [&str; 3] = ["kinematic-chain", "on-platform", "viscous-chain"];

const SNAKE_GAIT_OUTPUTS: [Output; 15] = [
    f64_out("displacement_x"),
    f64_out("displacement_y"),
    f64_out("displacement_theta"),
    f64_out("loop_x"),
    f64_out("loop_y"),
    f64_out("loop_theta"),
    f64_out("stokes_x"),
    f64_out("stokes_y"),
    f64_out("stokes_theta"),
    f64_out("stokes_bracket_x"),
    f64_out("stokes_bracket_y"),
    f64_out("stokes_bracket_theta"),
    Output {
        name: "stokes_note",
        ty: Type::Text,
    },
    int_out("crossings"),
    int_out("rhs_evals"),
];

/// The chain of a point: the robot file's, or the paper's snake from `R…` and `frame`.
fn chain_of(p: &Params<'_>) -> Result<AnyChain> {
    match p.robot {
        Some(r) => match &r.robot {
            Robot::Chain(spec) => spec.any_chain().map_err(|e| r.error(e)),
            Robot::OnPlatform(spec) => spec.kinematics().any_chain().map_err(|e| r.error(e)),
            Robot::Viscous(spec) => spec.any_chain().map_err(|e| r.error(e)),
            Robot::Mechanical(_) => Err(r.error("a `mechanical` system has no kinematic connection")),
        },
        None => {
            let frame = Frame::from_str(p.text("frame").unwrap_or("link1"), false)
                .map_err(|e| anyhow::anyhow!("invalid frame: {e}"))?;
            Ok(AnyChain::J2(snake::chain(&p.nums(&snake::LENGTH_NAMES), frame)?.into()))
        }
    }
}

/// The values `prefix1 … prefixNB`; those past the robot's joints must be absent.
fn per_joint<const NB: usize>(p: &Params<'_>, prefix: &str, default: Option<f64>) -> Result<[f64; NB]> {
    for i in NB + 1..=MAX_JOINTS {
        if p.num(&format!("{prefix}{i}")).is_some() {
            bail!("the parameter '{prefix}{i}' is set, but the robot has {NB} joints");
        }
    }
    let mut v = [0.0; NB];
    for (i, x) in v.iter_mut().enumerate() {
        let name = format!("{prefix}{}", i + 1);
        *x = match (p.num(&name), default) {
            (Some(x), _) => x,
            (None, Some(d)) => d,
            (None, None) => bail!("the robot has {NB} joints, so the study needs the parameter '{name}'"),
        };
    }
    Ok(v)
}

/// The phases `(0, phase, phase3, …)` of joints 1 … NB.
fn phases<const NB: usize>(p: &Params<'_>) -> Result<[f64; NB]> {
    for i in NB + 1..=MAX_JOINTS {
        if p.num(&format!("phase{i}")).is_some() {
            bail!("the parameter 'phase{i}' is set, but the robot has {NB} joints");
        }
    }
    let mut v = [0.0; NB];
    for (i, x) in v.iter_mut().enumerate().skip(1) {
        let name = if i == 1 {
            "phase".to_string()
        } else {
            format!("phase{}", i + 1)
        };
        *x = p
            .num(&name)
            .with_context(|| format!("the robot has {NB} joints, so the study needs the parameter '{name}'"))?;
    }
    Ok(v)
}

/// The harmonic gait of a point on an `NB`-joint chain.
fn harmonic<const NB: usize>(_chain: &KinematicChain<NB>, p: &Params<'_>) -> Result<FourierGait<NB>> {
    Ok(FourierGait::harmonic(
        per_joint::<NB>(p, "c", Some(0.0))?,
        per_joint::<NB>(p, "B", None)?,
        phases::<NB>(p)?,
        p.need("frequency")?,
    )?)
}

impl SnakeGait {
    fn rtol(p: &Params<'_>) -> Result<f64> {
        let rtol = p.need("rtol")?;
        snake::check_rtol(rtol).map_err(|e| anyhow::anyhow!("{}", e.to_string().replace("--rtol", "rtol")))?;
        Ok(rtol)
    }

    /// The paper's ellipse gait `α1 = c1 + B1 cos ωt`, `α2 = c2 + B2 cos(ωt − φ)`.
    fn ellipse(p: &Params<'_>) -> Result<EllipseGait> {
        Ok(EllipseGait::new(
            [p.need("c1")?, p.need("c2")?],
            [p.need("B1")?, p.need("B2")?],
            p.need("phase")?,
            p.need("frequency")?,
        )?)
    }
}

/// A gait's row as cells.
fn gait_cells<G>(r: &snake::GaitRow<G>) -> Vec<Cell> {
    let mut cells: Vec<Cell> = r
        .displacement
        .iter()
        .chain(&r.loop_integral)
        .map(|v| Cell::Num(*v))
        .collect();
    for s in [r.stokes, r.stokes_bracket] {
        cells.extend((0..3).map(|k| s.map_or(Cell::Null, |v| Cell::Num(v[k]))));
    }
    cells.push(Cell::Text(r.stokes_note.clone()));
    cells.push(Cell::count(r.crossings.len()));
    cells.push(evals(r.rhs_evals));
    cells
}

impl Evaluator for SnakeGait {
    fn command(&self) -> &'static str {
        "snake gait"
    }
    fn params(&self) -> &'static [Param] {
        &SNAKE_GAIT_PARAMS
    }
    fn outputs(&self) -> &'static [Output] {
        &SNAKE_GAIT_OUTPUTS
    }
    fn robot_kinds(&self) -> &'static [&'static str] {
        &CHAIN_ROBOTS
    }
    fn robot_params(&self) -> &'static [&'static str] {
        &SNAKE_ROBOT_PARAMS
    }
    fn check(&self, p: &Params<'_>) -> Result<()> {
        Self::rtol(p)?;
        let chain = chain_of(p)?;
        if p.robot.is_none() {
            return Self::ellipse(p).map(|_| ());
        }
        with_chain!(&chain, c => harmonic(c, p).map(|_| ()))
    }
    fn evaluate(&self, p: &Params<'_>) -> Result<Vec<Cell>> {
        let rtol = Self::rtol(p)?;
        let chain = chain_of(p)?;
        if let (None, AnyChain::J2(c)) = (p.robot, &chain) {
            return Ok(gait_cells(&snake::evaluate_gait(c, &Self::ellipse(p)?, rtol)?));
        }
        with_chain!(&chain, c => Ok(gait_cells(&snake::evaluate_gait(c, &harmonic(c, p)?, rtol)?)))
    }
}

// ---------------------------------------------------------------------------------------------
// platform drive: where a drive ends and why
// ---------------------------------------------------------------------------------------------

/// `platform drive`: a passive robot driven by platform inputs, to its final time or a stop.
struct PlatformDrive;

const PLATFORM_DRIVE_PARAMS: [Param; 15] = [
    absent("R"),
    absent("R1"),
    absent("R2"),
    absent("R3"),
    num("Ml", 1.0),
    num("Mp", 1.0),
    num("J", 0.1),
    required("alpha1"),
    required("alpha2"),
    required("amplitude"),
    required("frequency"),
    required("phase"),
    num("phase_rate", 0.0),
    required("t_end"),
    num("dt", 0.05),
];

const PLATFORM_DRIVE_OUTPUTS: [Output; 9] = [
    f64_out("t_final"),
    f64_out("alpha1_final"),
    f64_out("alpha2_final"),
    f64_out("x_final"),
    f64_out("y_final"),
    f64_out("theta_final"),
    Output {
        name: "stopped",
        ty: Type::Bool,
    },
    Output {
        name: "stop_reason",
        ty: Type::Text,
    },
    int_out("rhs_evals"),
];

/// What `platform drive` takes from a robot file.
const PLATFORM_ROBOTS: [&str; 1] = ["on-platform"];

/// A checked drive: the robot on its platform, the inputs, the initial shape, `T` and `dt`.
struct DriveRequest {
    sys: locomech::system::platform::OnPlatform<locomech::system::wheeled_chain::WheeledChain, 3>,
    inputs: PlatformInputs,
    b0: [f64; 2],
    t_end: f64,
    dt: f64,
}

impl PlatformDrive {
    fn request(p: &Params<'_>) -> Result<DriveRequest> {
        let sys = match p.robot {
            None => platform::system(&p.nums(&platform::PARAM_NAMES))?,
            Some(r) => match &r.robot {
                Robot::OnPlatform(spec) => match spec.any_system().map_err(|e| r.error(e))? {
                    AnyPlatform::J2(sys) => sys,
                    _ => {
                        return Err(r.error(format!(
                            "platform drive needs a two-joint robot (its two platform velocities must determine both joint velocities); this one has {} joints",
                            spec.joints()
                        )));
                    }
                },
                other => return Err(r.error(format!("a `{}` has no platform", other.kind()))),
            },
        };
        let inputs = PlatformInputs {
            amplitude: p.need("amplitude")?,
            omega: p.need("frequency")?,
            phase: p.need("phase")?,
            phase_rate: p.need("phase_rate")?,
        };
        let (t_end, dt) = (p.need("t_end")?, p.need("dt")?);
        platform::check_drive(&inputs, t_end, dt, "")?;
        Ok(DriveRequest {
            sys,
            inputs,
            b0: [p.need("alpha1")?, p.need("alpha2")?],
            t_end,
            dt,
        })
    }
}

impl Evaluator for PlatformDrive {
    fn command(&self) -> &'static str {
        "platform drive"
    }
    fn robot_kinds(&self) -> &'static [&'static str] {
        &PLATFORM_ROBOTS
    }
    fn robot_params(&self) -> &'static [&'static str] {
        &platform::PARAM_NAMES
    }
    fn params(&self) -> &'static [Param] {
        &PLATFORM_DRIVE_PARAMS
    }
    fn outputs(&self) -> &'static [Output] {
        &PLATFORM_DRIVE_OUTPUTS
    }
    fn check(&self, p: &Params<'_>) -> Result<()> {
        Self::request(p).map(|_| ())
    }
    fn evaluate(&self, p: &Params<'_>) -> Result<Vec<Cell>> {
        let r = Self::request(p)?;
        let opts = DriveOptions {
            sample_dt: r.dt,
            ..DriveOptions::default()
        };
        let end = drive_each(&r.sys, r.inputs, r.b0, r.t_end, &opts, &mut |_| {})?;
        let l = &end.last;
        let reason = end.stopped.as_ref().map(|s| match s.reason {
            StopReason::InternalSingularity { .. } => "internal-singularity",
            StopReason::ExternalSingularity { .. } => "external-singularity",
            StopReason::SingularWithinStep { .. } => "singular-within-step",
        });
        Ok(vec![
            Cell::Num(l.t),
            Cell::Num(l.shape[0]),
            Cell::Num(l.shape[1]),
            Cell::Num(l.pose[0]),
            Cell::Num(l.pose[1]),
            Cell::Num(l.pose[2]),
            Cell::Bool(end.stopped.is_some()),
            reason.map_or(Cell::Null, |r| Cell::Text(r.to_string())),
            evals(end.stats.rhs_evals),
        ])
    }
}

// ---------------------------------------------------------------------------------------------
// gait optimize: the optimal Fourier gait of one problem
// ---------------------------------------------------------------------------------------------

/// `gait optimize`: the optimal Fourier gait of the paper's snake or a robot file's chain (its
/// cost in the file's `[metric]`), with the gait itself as JSON text.
struct GaitOptimize;

const GAIT_OPTIMIZE_PARAMS: [Param; 15] = [
    Param {
        name: "objective",
        kind: Kind::Choice(&crate::gait::OBJECTIVES),
        default: Default::Required,
    },
    Param {
        name: "order",
        kind: Kind::Whole,
        default: Default::Required,
    },
    required("bound"),
    num("clearance", 0.1),
    Param {
        name: "max_iter",
        kind: Kind::Whole,
        default: Default::Num(3000.0),
    },
    num("rtol", 1e-10),
    absent("target_x"),
    absent("target_y"),
    absent("target_theta"),
    num("target_tol", 1e-7),
    absent("R"),
    absent("R1"),
    absent("R2"),
    absent("R3"),
    Param {
        name: "frame",
        kind: Kind::Choice(&FRAMES),
        default: Default::Text("link1"),
    },
];

const GAIT_OPTIMIZE_OUTPUTS: [Output; 10] = [
    f64_out("displacement_x"),
    f64_out("displacement_y"),
    f64_out("displacement_theta"),
    f64_out("cost"),
    f64_out("efficiency"),
    int_out("iterations"),
    Output {
        name: "converged",
        ty: Type::Bool,
    },
    Output {
        name: "stop",
        ty: Type::Text,
    },
    f64_out("residual"),
    Output {
        name: "gait",
        ty: Type::Text,
    },
];

impl GaitOptimize {
    fn settings(p: &Params<'_>) -> Result<crate::gait::Settings> {
        let name = p.text("objective").context("the parameter 'objective' is missing")?;
        let objective =
            crate::gait::ObjectiveArg::from_str(name, false).map_err(|e| anyhow::anyhow!("invalid objective: {e}"))?;
        let target = ["target_x", "target_y", "target_theta"].map(|n| p.num(n));
        let target = match (objective, target) {
            (crate::gait::ObjectiveArg::Target, [Some(x), Some(y), Some(t)]) => Some([x, y, t]),
            (crate::gait::ObjectiveArg::Target, _) => {
                bail!("objective \"target\" needs the parameters target_x, target_y and target_theta")
            }
            (_, [None, None, None]) => None,
            (o, _) => bail!(
                "target_x, target_y and target_theta are the goal of objective \"target\", not of \"{}\"",
                o.name()
            ),
        };
        // whole numbers (checked when the file is read) within their ranges
        let whole = |n: &str, most: f64| -> Result<usize> {
            let v = p.need(n)?;
            if !(1.0..=most).contains(&v) {
                bail!("invalid {n} {v:?}: must be a whole number from 1 to {most}");
            }
            Ok(v as usize)
        };
        Ok(crate::gait::Settings {
            objective,
            target,
            target_tol: p.need("target_tol")?,
            order: whole("order", locomech::gait::optimize::MAX_ORDER as f64)?,
            bound: p.need("bound")?,
            clearance: p.need("clearance")?,
            max_iter: whole("max_iter", 1e9)? as u64,
            rtol: p.need("rtol")?,
            metric: crate::gait::MetricArg::File,
            format: crate::common::Format::Json,
        })
    }

    /// The problem on a chain (its cost in the robot file's `[metric]`, if any).
    fn problem<const NB: usize>(
        chain: &KinematicChain<NB>,
        p: &Params<'_>,
    ) -> Result<locomech::gait::optimize::GaitProblem<NB>> {
        let file = match p.robot {
            Some(r) => match &r.robot {
                Robot::Chain(spec) => crate::gait::FileMetric::Chain(spec.clone(), r.name.clone().into()),
                Robot::Viscous(spec) => crate::gait::FileMetric::Viscous(spec.clone(), r.name.clone().into()),
                _ => crate::gait::FileMetric::None,
            },
            None => crate::gait::FileMetric::None,
        };
        Ok(crate::gait::problem::<NB>(chain, &file, &Self::settings(p)?)?.0)
    }

    fn cells<const NB: usize>(chain: &KinematicChain<NB>, p: &Params<'_>) -> Result<Vec<Cell>> {
        let set = Self::settings(p)?;
        let o = locomech::gait::optimize::optimize(chain, &Self::problem(chain, p)?, None)?;
        let residual = set.target.map_or(Cell::Null, |t| {
            Cell::Num(
                o.displacement
                    .iter()
                    .zip(t)
                    .map(|(d, t)| (d - t).abs())
                    .fold(0.0, f64::max),
            )
        });
        Ok(vec![
            Cell::Num(o.displacement[0]),
            Cell::Num(o.displacement[1]),
            Cell::Num(o.displacement[2]),
            Cell::Num(o.cost),
            Cell::Num(o.efficiency),
            Cell::Int(i64::try_from(o.iterations).unwrap_or(i64::MAX)),
            Cell::Bool(o.converged),
            Cell::Text(o.stop.clone()),
            residual,
            Cell::Text(serde_json::to_string(&o.gait)?),
        ])
    }
}

impl Evaluator for GaitOptimize {
    fn command(&self) -> &'static str {
        "gait optimize"
    }
    fn params(&self) -> &'static [Param] {
        &GAIT_OPTIMIZE_PARAMS
    }
    fn outputs(&self) -> &'static [Output] {
        &GAIT_OPTIMIZE_OUTPUTS
    }
    fn robot_kinds(&self) -> &'static [&'static str] {
        &CHAIN_ROBOTS
    }
    fn robot_params(&self) -> &'static [&'static str] {
        &SNAKE_ROBOT_PARAMS
    }
    fn check(&self, p: &Params<'_>) -> Result<()> {
        let chain = chain_of(p)?;
        with_chain!(&chain, c => Self::problem(c, p).map(|_| ()))
    }
    fn evaluate(&self, p: &Params<'_>) -> Result<Vec<Cell>> {
        let chain = chain_of(p)?;
        with_chain!(&chain, c => Self::cells(c, p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_evaluator_declares_distinct_names_and_matching_outputs() {
        for name in COMMANDS {
            let e = evaluator(name).unwrap();
            assert_eq!(e.command(), name);
            let mut names: Vec<&str> = e.params().iter().map(|p| p.name).collect();
            names.extend(e.outputs().iter().map(|o| o.name));
            let mut sorted = names.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), names.len(), "{name}: a name is used twice");
            assert!(!names.contains(&"index") && !names.contains(&"error"));
        }
        assert!(evaluator("snake  gait").is_ok());
        assert!(
            evaluator("beanie")
                .err()
                .unwrap()
                .to_string()
                .contains("unknown command")
        );
    }

    fn defaults(e: &dyn Evaluator, given: &[(&str, Value)]) -> Vec<Option<Value>> {
        e.params()
            .iter()
            .map(|p| {
                given
                    .iter()
                    .find(|(n, _)| *n == p.name)
                    .map(|(_, v)| v.clone())
                    .or_else(|| p.default.value())
            })
            .collect()
    }

    /// A study point gives exactly what the command computes for the same input.
    #[test]
    fn a_sweep_point_is_the_library_sweep_point() {
        let e = evaluator("beanie sweep").unwrap();
        let values = defaults(e, &[("frequency", Value::Num(1.1)), ("t_end", Value::Num(60.0))]);
        let cells = e.evaluate(&Params::new(e.params(), &values)).unwrap();
        assert_eq!(cells.len(), e.outputs().len());
        let s = Sweep {
            beanie: locomech::system::beanie::BeanieParams::new(1.0, 1.0, 1.0, 1.0, 1.0).unwrap(),
            platform_mass: 1.0,
            amplitude: 1.0,
            t_end: 60.0,
            initial: (0.0, 0.0),
            ode: OdeOptions::with_tolerances(1e-8, 1e-10),
            velocity_law: false,
        };
        let r = mean_forward_momentum(&s, 1.1).unwrap();
        assert_eq!(cells[0], Cell::Num(r.mean_j_lt));
        assert_eq!(cells[1], Cell::count(r.rhs_evals));
    }

    #[test]
    fn parameter_checks_name_the_parameter() {
        let e = evaluator("beanie sweep").unwrap();
        let values = defaults(e, &[("frequency", Value::Num(0.01)), ("t_end", Value::Num(60.0))]);
        let msg = e.check(&Params::new(e.params(), &values)).unwrap_err().to_string();
        assert!(msg.contains("three forcing periods"), "{msg}");
        let values = defaults(
            e,
            &[
                ("frequency", Value::Num(1.0)),
                ("t_end", Value::Num(60.0)),
                ("m", Value::Num(-1.0)),
            ],
        );
        let msg = format!("{:#}", e.check(&Params::new(e.params(), &values)).unwrap_err());
        assert!(msg.contains('m'), "{msg}");
        assert!(Kind::Whole.check(&Value::Num(1.5)).is_err());
        assert!(Kind::Num.check(&Value::Num(f64::NAN)).is_err());
        assert!(Kind::Choice(&FRAMES).check(&Value::Text("link2".into())).is_err());
    }
}
