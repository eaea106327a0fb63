//! Robot descriptions: the robot files users write (TOML), parsed and validated in one place
//! into the same library types a Rust user would build.
//!
//! A file names its `kind` and describes the robot as data (documented key by key in
//! `docs/robot-files.md`):
//!
//! * `"kinematic-chain"` ([`ChainSpec`]) — links, knife-edge wheels, a body frame; becomes a
//!   [`WheeledChain`];
//! * `"on-platform"` ([`OnPlatformSpec`]) — such a chain with link masses and inertias on a
//!   translating platform; becomes an [`OnPlatform`];
//! * `"viscous-chain"` ([`ViscousChainSpec`]) — slender links in a viscous fluid with their
//!   drag coefficients (resistive force theory), a body frame and an optional metric; becomes a
//!   [`ViscousChain`];
//! * `"mechanical"` ([`MechanicalSpec`]) — rigid bodies, revolute joints with springs and
//!   dampers, knife edges and an optional platform; becomes a [`Mechanical`] system (and, where
//!   it has the paper's body plan, also the paper's [`Beanies`]).
//!
//! Every error names the key (a path such as `links[2].mass`), the line, and the reason. No
//! file I/O happens here: callers pass the text.

use crate::param::InvalidParameter;
use crate::system::beanie::{BeanieParams, Beanies};
use crate::system::kinematic::KinematicChain;
use crate::system::mechanical::{KnifeEdge, Mechanical, MechanicalError, RevoluteJoint, RigidBody};
use crate::system::platform::OnPlatform;
use crate::system::viscous_chain::{Drag, ViscousChain, ViscousChainError, ViscousLink};
use crate::system::wheeled_chain::{BodyFrame, ChainError, Link, MAX_LINKS, Wheel, WheeledChain};
use nalgebra::SMatrix;
use serde::Deserialize;

/// Why a robot description is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{reason}{}", if key.is_empty() { String::new() } else { format!("{key}: ") }, line.map_or(String::new(), |l| format!(" (line {l})")))]
pub struct ModelError {
    /// The key (a path like `links[2].mass`; empty for the whole file).
    pub key: String,
    /// The line of the key in the text, where known.
    pub line: Option<usize>,
    /// What is wrong.
    pub reason: String,
}

impl ModelError {
    fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            line: None,
            reason: reason.into(),
        }
    }
}

/// A parsed robot description.
#[derive(Debug, Clone, PartialEq)]
pub enum Robot {
    /// A kinematic wheeled chain.
    Chain(ChainSpec),
    /// A chain of slender links in a viscous fluid.
    Viscous(ViscousChainSpec),
    /// A kinematic chain on a translating platform.
    OnPlatform(OnPlatformSpec),
    /// A nonholonomic mechanical system.
    Mechanical(MechanicalSpec),
}

impl Robot {
    /// The file's `kind`.
    pub fn kind(&self) -> &'static str {
        match self {
            Robot::Chain(_) => "kinematic-chain",
            Robot::Viscous(_) => "viscous-chain",
            Robot::OnPlatform(_) => "on-platform",
            Robot::Mechanical(_) => "mechanical",
        }
    }
}

/// The kinds of robot a file may describe.
pub const KINDS: [&str; 4] = ["kinematic-chain", "viscous-chain", "on-platform", "mechanical"];

/// A wheel on a link (`wheel = {}` is the paper's wheel).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    /// Distance of the contact point from the link's centre, along the link (length units;
    /// default 0).
    #[serde(default)]
    pub position: f64,
    /// Angle of the rolling direction to the link (radians; default 0, rolling along it).
    #[serde(default)]
    pub angle: f64,
}

/// One link.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Length (length units, positive).
    pub length: f64,
    /// Mass, at the link's centre (mass units, positive; needed on a platform and for the
    /// centre-of-mass frame).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Moment of inertia about the link's centre (mass × length², non-negative; default 0).
    #[serde(default)]
    pub inertia: Option<f64>,
    /// The link's wheel, if it has one.
    #[serde(default)]
    pub wheel: Option<WheelSpec>,
}

/// Where the body frame sits.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// `"link"` (default), `"centre-of-mass"` or `"minimum-perturbation"`.
    #[serde(default = "link_kind")]
    pub kind: String,
    /// For `"link"`: the link, 1-based (default 1).
    #[serde(default)]
    pub link: Option<usize>,
    /// For `"link"`: distance from the link's centre along it (length units; default 0).
    #[serde(default)]
    pub offset: Option<f64>,
    /// For `"minimum-perturbation"`: the lower corner of the region of shape space (one joint
    /// angle per joint, radians).
    #[serde(default)]
    pub lo: Option<Vec<f64>>,
    /// For `"minimum-perturbation"`: the upper corner of the region.
    #[serde(default)]
    pub hi: Option<Vec<f64>>,
    /// For `"minimum-perturbation"`: the polynomial degree of the frame (1 to 6; default 3).
    #[serde(default)]
    pub degree: Option<usize>,
    /// For `"minimum-perturbation"`: samples per joint (default 41, 15, 9, 7 for 2, 3, 4, 5
    /// joints).
    #[serde(default)]
    pub samples: Option<usize>,
}

/// The default samples per joint of a minimum-perturbation fit.
fn default_samples(joints: usize) -> usize {
    match joints {
        0..=2 => 41,
        3 => 15,
        4 => 9,
        _ => 7,
    }
}

fn link_kind() -> String {
    "link".into()
}

/// A kinematic wheeled chain (`kind = "kinematic-chain"`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    /// `"kinematic-chain"`.
    pub kind: String,
    /// A name (free text).
    #[serde(default)]
    pub name: Option<String>,
    /// The links, from link 1.
    pub links: Vec<LinkSpec>,
    /// The body frame (default: the centre of link 1, x-axis along it).
    #[serde(default)]
    pub frame: Option<FrameSpec>,
    /// A constant shape metric for gait costs (default: the identity).
    #[serde(default)]
    pub metric: Option<MetricSpec>,
}

/// A metric on shape space (`[metric]`): the path length `∮ √(b'ᵀ G b') ds` of a gait is its
/// cost in `gait optimize` (efficiency, target).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSpec {
    /// `"constant"` (default: the matrix `G`) or `"power"` (viscous chains: the power
    /// dissipated in the fluid, `P = ḃᵀ M(b) ḃ`).
    #[serde(default)]
    pub kind: Option<String>,
    /// `G`, one row per joint: symmetric positive definite (for `"constant"`).
    #[serde(default)]
    pub matrix: Option<Vec<Vec<f64>>>,
}

/// The metric a file asks for, resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum MetricChoice<const NB: usize> {
    /// A constant matrix.
    Constant(SMatrix<f64, NB, NB>),
    /// The dissipated power of a swimmer.
    Power,
}

/// Drag per unit length (resistive force theory): `drag = { … }` for every link at the top level
/// of a viscous chain, or for one link (its keys override the top level's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragSpec {
    /// `c_t`, along the link (non-negative; default 1).
    #[serde(default)]
    pub tangential: Option<f64>,
    /// `c_n`, across the link (positive), or give `ratio`.
    #[serde(default)]
    pub normal: Option<f64>,
    /// `c_n / c_t` (positive; slender bodies have about 2).
    #[serde(default)]
    pub ratio: Option<f64>,
}

/// One link of a swimmer.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViscousLinkSpec {
    /// Length (positive).
    pub length: f64,
    /// Mass (positive; only for the centre-of-mass frame).
    #[serde(default)]
    pub mass: Option<f64>,
    /// This link's drag (default: the top-level `[drag]`).
    #[serde(default)]
    pub drag: Option<DragSpec>,
}

/// A chain of slender links in a viscous fluid (`kind = "viscous-chain"`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViscousChainSpec {
    /// `"viscous-chain"`.
    pub kind: String,
    /// A name (free text).
    #[serde(default)]
    pub name: Option<String>,
    /// The links, from link 1.
    pub links: Vec<ViscousLinkSpec>,
    /// Every link's drag, unless the link gives its own.
    #[serde(default)]
    pub drag: Option<DragSpec>,
    /// The body frame (default: the centre of link 1, x-axis along it).
    #[serde(default)]
    pub frame: Option<FrameSpec>,
    /// The shape metric of gait costs (default the identity; `kind = "power"` for the power).
    #[serde(default)]
    pub metric: Option<MetricSpec>,
}

/// The platform under a robot.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// Mass (positive).
    pub mass: f64,
}

/// A kinematic chain on a translating platform (`kind = "on-platform"`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnPlatformSpec {
    /// `"on-platform"`.
    pub kind: String,
    /// A name (free text).
    #[serde(default)]
    pub name: Option<String>,
    /// The links, from link 1; each needs a mass.
    pub links: Vec<LinkSpec>,
    /// The body frame.
    #[serde(default)]
    pub frame: Option<FrameSpec>,
    /// The platform.
    pub platform: PlatformSpec,
}

/// A rigid body of a mechanical system.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Its name (unique; joints and knife edges refer to it).
    pub name: String,
    /// Mass (positive).
    pub mass: f64,
    /// Moment of inertia about the centre of mass (non-negative; default 0).
    #[serde(default)]
    pub inertia: f64,
    /// The centre of mass in the body's frame (length units; default the frame's origin).
    #[serde(default)]
    pub centre_of_mass: [f64; 2],
}

/// A revolute joint between two bodies.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// The parent body's name.
    pub parent: String,
    /// The child body's name (listed after the parent).
    pub child: String,
    /// The joint in the parent's frame (default its origin).
    #[serde(default)]
    pub at_parent: [f64; 2],
    /// The joint in the child's frame (default its origin).
    #[serde(default)]
    pub at_child: [f64; 2],
    /// Torsional spring stiffness (torque per radian, non-negative; default 0).
    #[serde(default)]
    pub stiffness: f64,
    /// The spring's rest angle (radians; default 0).
    #[serde(default)]
    pub rest_angle: f64,
    /// Viscous damping (torque per radian per second, non-negative; default 0).
    #[serde(default)]
    pub damping: f64,
}

/// A knife edge on a body.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnifeEdgeSpec {
    /// The body's name.
    pub body: String,
    /// The contact point in the body's frame.
    pub point: [f64; 2],
    /// The rolling direction's angle to the body's x-axis (radians; default 0).
    #[serde(default)]
    pub angle: f64,
}

/// The platform under a mechanical system.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanicalPlatformSpec {
    /// Mass (positive).
    pub mass: f64,
    /// The body whose heading a driven platform follows (a body that is no joint's child;
    /// default the first such body).
    #[serde(default)]
    pub leader: Option<String>,
}

/// A nonholonomic mechanical system (`kind = "mechanical"`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanicalSpec {
    /// `"mechanical"`.
    pub kind: String,
    /// A name (free text).
    #[serde(default)]
    pub name: Option<String>,
    /// The bodies.
    pub bodies: Vec<BodySpec>,
    /// The joints (default none).
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    /// The knife edges.
    pub knife_edges: Vec<KnifeEdgeSpec>,
    /// The platform (default none: the system is on fixed ground).
    #[serde(default)]
    pub platform: Option<MechanicalPlatformSpec>,
}

/// The 1-based line of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    1 + text.as_bytes().iter().take(offset).filter(|b| **b == b'\n').count()
}

/// Deserializes `text` as a `T`, naming the key path and line of any error.
fn deserialize<T: for<'de> Deserialize<'de>>(text: &str) -> Result<T, ModelError> {
    let de = toml::Deserializer::parse(text).map_err(|e| ModelError {
        key: String::new(),
        line: e.span().map(|s| line_of(text, s.start)),
        reason: format!("not valid TOML: {}", e.message()),
    })?;
    serde_path_to_error::deserialize::<_, T>(de).map_err(|e| {
        let path = e.path().to_string();
        ModelError {
            key: if path == "." { String::new() } else { path },
            line: e.inner().span().map(|s| line_of(text, s.start)),
            reason: e.inner().message().to_string(),
        }
    })
}

/// Parses a robot description.
///
/// ```
/// use locomech::model::{Robot, parse};
/// let text = "kind = \"kinematic-chain\"\n[[links]]\nlength = 1.0\nwheel = {}\n";
/// assert!(matches!(parse(text), Ok(Robot::Chain(_))));
/// let bad = "kind = \"kinematic-chain\"\n[[links]]\nlenght = 1.0\n";
/// let e = parse(bad).unwrap_err();
/// assert_eq!((e.key.as_str(), e.line), ("links[0].lenght", Some(3)));
/// ```
///
/// # Errors
/// [`ModelError`] for text that is not TOML, an unknown or missing `kind`, unknown or missing
/// keys, or values of the wrong type.
pub fn parse(text: &str) -> Result<Robot, ModelError> {
    #[derive(Deserialize)]
    struct Kind {
        kind: Option<String>,
    }
    // the kind first (other keys are checked by the kind's own description)
    let table: toml::Table = toml::from_str(text).map_err(|e| ModelError {
        key: String::new(),
        line: e.span().map(|s| line_of(text, s.start)),
        reason: format!("not valid TOML: {}", e.message()),
    })?;
    let kind: Kind = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| ModelError::new("kind", e.message().to_string()))?;
    match kind.kind.as_deref() {
        Some("kinematic-chain") => Ok(Robot::Chain(deserialize(text)?)),
        Some("viscous-chain") => Ok(Robot::Viscous(deserialize(text)?)),
        Some("on-platform") => Ok(Robot::OnPlatform(deserialize(text)?)),
        Some("mechanical") => {
            let spec: MechanicalSpec = deserialize(text)?;
            spec.validate()?;
            Ok(Robot::Mechanical(spec))
        }
        Some(other) => Err(ModelError::new(
            "kind",
            format!("unknown kind `{other}` (known: {})", KINDS.join(", ")),
        )),
        None => Err(ModelError::new(
            "kind",
            format!("missing: the file must name its kind ({})", KINDS.join(", ")),
        )),
    }
}

/// Checks one number (finite, and positive or non-negative), naming its key.
fn check(key: &str, value: f64, positive: bool) -> Result<f64, ModelError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(value)
    } else {
        Err(ModelError::new(
            key,
            format!(
                "{value} must be a finite {} number",
                if positive { "positive" } else { "non-negative" }
            ),
        ))
    }
}

fn chain_error(e: ChainError) -> ModelError {
    match e {
        ChainError::Parameter(InvalidParameter { name, value, reason }) => {
            ModelError::new(name, format!("{value} {reason}"))
        }
        ChainError::FrameLink { .. } => ModelError::new("frame.link", e.to_string()),
        other => ModelError::new("links", other.to_string()),
    }
}

/// A body frame as a file describes it: given, or to be fitted once the chain exists.
enum FrameChoice {
    /// A frame of the chain's own kinds.
    Frame(BodyFrame),
    /// The minimum-perturbation frame over the box `lo`–`hi`.
    Fit {
        lo: Vec<f64>,
        hi: Vec<f64>,
        degree: usize,
        samples: usize,
    },
}

/// The chain of validated links in the frame a file asks for.
fn build_chain<const NB: usize>(links: Vec<Link>, frame: FrameChoice) -> Result<WheeledChain<NB>, ModelError> {
    match frame {
        FrameChoice::Frame(f) => WheeledChain::<NB>::from_links(links, f).map_err(chain_error),
        FrameChoice::Fit {
            lo,
            hi,
            degree,
            samples,
        } => {
            let chain = WheeledChain::<NB>::from_links(links, BodyFrame::Link1).map_err(chain_error)?;
            let corner = |v: &[f64]| -> [f64; NB] { std::array::from_fn(|k| v.get(k).copied().unwrap_or(0.0)) };
            let region = crate::connection::optimal::Region {
                lo: corner(&lo),
                hi: corner(&hi),
                samples,
            };
            chain
                .minimum_perturbation(&region, degree)
                .map(|(c, _)| c)
                .map_err(|e| ModelError::new("frame", e.to_string()))
        }
    }
}

/// The links and frame of a chain description, validated.
fn links_and_frame(links: &[LinkSpec], frame: &Option<FrameSpec>) -> Result<(Vec<Link>, FrameChoice), ModelError> {
    if links.len() < 3 || links.len() > MAX_LINKS {
        return Err(ModelError::new(
            "links",
            format!(
                "{} links given: a kinematic chain has 3 to {MAX_LINKS} links (two links carry at most two wheels, and three are needed)",
                links.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(links.len());
    for (i, l) in links.iter().enumerate() {
        let key = |k: &str| format!("links[{i}].{k}");
        check(&key("length"), l.length, true)?;
        if let Some(m) = l.mass {
            check(&key("mass"), m, true)?;
        }
        if let Some(j) = l.inertia {
            check(&key("inertia"), j, false)?;
        }
        let wheel = match l.wheel {
            Some(w) => {
                if !w.position.is_finite() {
                    return Err(ModelError::new(
                        key("wheel.position"),
                        format!("{} must be finite", w.position),
                    ));
                }
                if !w.angle.is_finite() {
                    return Err(ModelError::new(
                        key("wheel.angle"),
                        format!("{} must be finite", w.angle),
                    ));
                }
                if w.position.abs() > 0.5 * l.length {
                    return Err(ModelError::new(
                        key("wheel.position"),
                        format!(
                            "{} puts the wheel off the link (|position| ≤ length/2 = {})",
                            w.position,
                            0.5 * l.length
                        ),
                    ));
                }
                Some(Wheel {
                    position: w.position,
                    angle: w.angle,
                })
            }
            None => None,
        };
        out.push(Link {
            length: l.length,
            wheel,
        });
    }
    let frame = frame_choice(frame, links.len(), &|i| links.get(i).and_then(|l| l.mass))?;
    Ok((out, frame))
}

/// The body frame of a chain of `n` links as a file describes it (`mass_of(i)`: link `i`'s mass,
/// for the centre-of-mass frame).
fn frame_choice(
    frame: &Option<FrameSpec>,
    n: usize,
    mass_of: &dyn Fn(usize) -> Option<f64>,
) -> Result<FrameChoice, ModelError> {
    let frame = match frame {
        None => BodyFrame::Link1,
        Some(f) => match f.kind.as_str() {
            "link" => {
                let link = f.link.unwrap_or(1);
                if link == 0 || link > n {
                    return Err(ModelError::new(
                        "frame.link",
                        format!("{link} is not a link (1 to {n})"),
                    ));
                }
                let offset = f.offset.unwrap_or(0.0);
                if !offset.is_finite() {
                    return Err(ModelError::new("frame.offset", format!("{offset} must be finite")));
                }
                if link == 1 && offset == 0.0 {
                    BodyFrame::Link1
                } else {
                    BodyFrame::Link {
                        index: link - 1,
                        offset,
                    }
                }
            }
            "minimum-perturbation" => {
                if f.link.is_some() || f.offset.is_some() {
                    return Err(ModelError::new(
                        "frame",
                        "a minimum-perturbation frame takes no link or offset (it is fitted relative to link 1)",
                    ));
                }
                let joints = n.saturating_sub(1);
                let corner = |key: &str, v: &Option<Vec<f64>>| -> Result<Vec<f64>, ModelError> {
                    let v = v.as_ref().ok_or_else(|| {
                        ModelError::new(format!("frame.{key}"), format!("missing: a minimum-perturbation frame needs the region's corners lo and hi ({joints} angles each)"))
                    })?;
                    if v.len() != joints {
                        return Err(ModelError::new(
                            format!("frame.{key}"),
                            format!("{} angles given; the chain has {joints} joints", v.len()),
                        ));
                    }
                    for x in v {
                        finite_at(&format!("frame.{key}"), *x)?;
                    }
                    Ok(v.clone())
                };
                let (lo, hi) = (corner("lo", &f.lo)?, corner("hi", &f.hi)?);
                if lo.iter().zip(&hi).any(|(a, b)| a >= b) {
                    return Err(ModelError::new(
                        "frame.hi",
                        "every upper corner angle must exceed the lower one",
                    ));
                }
                let degree = f.degree.unwrap_or(3);
                if !(1..=6).contains(&degree) {
                    return Err(ModelError::new(
                        "frame.degree",
                        format!("{degree} is not a degree from 1 to 6"),
                    ));
                }
                let samples = f.samples.unwrap_or(default_samples(joints));
                if !(2..=201).contains(&samples) || (samples as f64).powi(joints as i32) > 1e6 {
                    return Err(ModelError::new(
                        "frame.samples",
                        format!("{samples} samples per joint: expected 2 to 201, at most 10⁶ in all"),
                    ));
                }
                return Ok(FrameChoice::Fit {
                    lo,
                    hi,
                    degree,
                    samples,
                });
            }
            "centre-of-mass" => {
                if f.link.is_some() || f.offset.is_some() {
                    return Err(ModelError::new(
                        "frame",
                        "a centre-of-mass frame takes no link or offset",
                    ));
                }
                let masses = (0..n)
                    .map(|i| {
                        mass_of(i).ok_or_else(|| {
                            ModelError::new(
                                format!("links[{i}].mass"),
                                "missing: the centre-of-mass frame needs every link's mass",
                            )
                        })
                    })
                    .collect::<Result<Vec<f64>, _>>()?;
                BodyFrame::CentreOfMass { masses }
            }
            other => {
                return Err(ModelError::new(
                    "frame.kind",
                    format!("unknown frame `{other}` (known: link, centre-of-mass, minimum-perturbation)"),
                ));
            }
        },
    };
    Ok(FrameChoice::Frame(frame))
}

impl ChainSpec {
    /// The number of joints (`links − 1`): the shape dimension.
    pub fn joints(&self) -> usize {
        self.links.len().saturating_sub(1)
    }

    /// The chain, for a shape dimension `NB` equal to [`Self::joints`].
    ///
    /// # Errors
    /// [`ModelError`] naming the key of any invalid value, or a wrong number of wheels.
    pub fn chain<const NB: usize>(&self) -> Result<WheeledChain<NB>, ModelError> {
        let (links, frame) = links_and_frame(&self.links, &self.frame)?;
        self.metric::<NB>()?;
        build_chain(links, frame)
    }

    /// The shape metric of `[metric]` for `NB` joints (none: the file gives none).
    ///
    /// # Errors
    /// [`ModelError`] at `metric.matrix` for a matrix that is not `NB × NB`, has a non-finite
    /// entry, is not symmetric or not positive definite.
    pub fn metric<const NB: usize>(&self) -> Result<Option<SMatrix<f64, NB, NB>>, ModelError> {
        match metric_choice::<NB>(&self.metric)? {
            None => Ok(None),
            Some(MetricChoice::Constant(g)) => Ok(Some(g)),
            Some(MetricChoice::Power) => Err(ModelError::new(
                "metric.kind",
                "a wheeled chain dissipates no power: kind = \"power\" is the metric of viscous chains (give a matrix)",
            )),
        }
    }
}

/// The metric of `[metric]` for `NB` joints.
fn metric_choice<const NB: usize>(spec: &Option<MetricSpec>) -> Result<Option<MetricChoice<NB>>, ModelError> {
    let Some(spec) = spec else {
        return Ok(None);
    };
    match spec.kind.as_deref() {
        None | Some("constant") => {}
        Some("power") => {
            if spec.matrix.is_some() {
                return Err(ModelError::new(
                    "metric.matrix",
                    "the power metric is computed from the drag: give kind = \"power\" or a matrix, not both",
                ));
            }
            return Ok(Some(MetricChoice::Power));
        }
        Some(other) => {
            return Err(ModelError::new(
                "metric.kind",
                format!("unknown metric `{other}` (known: constant, power)"),
            ));
        }
    }
    let Some(rows) = &spec.matrix else {
        return Err(ModelError::new(
            "metric.matrix",
            "missing: a constant metric needs its matrix (one row per joint)",
        ));
    };
    let key = "metric.matrix";
    if rows.len() != NB || rows.iter().any(|r| r.len() != NB) {
        let sizes: Vec<String> = rows.iter().map(|r| r.len().to_string()).collect();
        return Err(ModelError::new(
            key,
            format!(
                "must be {NB}×{NB} (one row of {NB} entries per joint), got {} row(s) of [{}] entries",
                rows.len(),
                sizes.join(", ")
            ),
        ));
    }
    for (i, row) in rows.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            finite_at(&format!("{key}[{i}][{j}]"), v)?;
        }
    }
    let g = SMatrix::<f64, NB, NB>::from_fn(|i, j| rows.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0));
    let scale = g.amax();
    let lower = g.transpose();
    for ((i, j), (&a, &b)) in (0..NB)
        .flat_map(|j| (0..NB).map(move |i| (i, j)))
        .zip(g.iter().zip(lower.iter()))
        .filter(|((i, j), _)| i < j)
    {
        if (a - b).abs() > 1e-12 * scale {
            return Err(ModelError::new(
                key,
                format!("must be symmetric: [{i}][{j}] = {a} but [{j}][{i}] = {b}"),
            ));
        }
    }
    if g.cholesky().is_none() {
        return Err(ModelError::new(
            key,
            "must be positive definite (every gait needs a positive length): it has an eigenvalue ≤ 0",
        ));
    }
    Ok(Some(MetricChoice::Constant(g)))
}

/// The numbers of joints a kinematic chain of a robot file may have (three to six links), each
/// a shape dimension fixed at compile time in [`AnyChain`] and [`AnyPlatform`].
pub const CHAIN_JOINTS: std::ops::RangeInclusive<usize> = 2..=5;

fn unsupported_links(joints: usize, what: &str) -> ModelError {
    ModelError::new(
        "links",
        format!(
            "{} links given; {what} have {} to {} links",
            joints + 1,
            CHAIN_JOINTS.start() + 1,
            CHAIN_JOINTS.end() + 1
        ),
    )
}

/// A kinematic chain (wheeled or swimming) of any number of joints in [`CHAIN_JOINTS`];
/// [`with_chain!`](crate::with_chain) runs code on it with the shape dimension as a const.
#[derive(Debug, Clone)]
pub enum AnyChain {
    /// Three links.
    J2(KinematicChain<2>),
    /// Four links.
    J3(KinematicChain<3>),
    /// Five links.
    J4(KinematicChain<4>),
    /// Six links.
    J5(KinematicChain<5>),
}

/// Runs `$body` with `$c` bound to the chain of an [`AnyChain`](crate::model::AnyChain)
/// (by value or by reference, as the matched expression is), whatever its number of joints.
#[macro_export]
macro_rules! with_chain {
    ($chain:expr, $c:ident => $body:expr) => {
        match $chain {
            $crate::model::AnyChain::J2($c) => $body,
            $crate::model::AnyChain::J3($c) => $body,
            $crate::model::AnyChain::J4($c) => $body,
            $crate::model::AnyChain::J5($c) => $body,
        }
    };
}

impl AnyChain {
    /// The number of joints.
    pub fn joints(&self) -> usize {
        crate::with_chain!(self, c => c.joints())
    }
}

/// A kinematic chain on a translating platform, of any number of joints in [`CHAIN_JOINTS`];
/// [`with_platform!`](crate::with_platform) runs code on it with the sizes as consts.
#[derive(Debug, Clone)]
pub enum AnyPlatform {
    /// Three links.
    J2(OnPlatform<WheeledChain<2>, 3>),
    /// Four links.
    J3(OnPlatform<WheeledChain<3>, 4>),
    /// Five links.
    J4(OnPlatform<WheeledChain<4>, 5>),
    /// Six links.
    J5(OnPlatform<WheeledChain<5>, 6>),
}

/// Runs `$body` with `$p` bound to the robot on its platform of an
/// [`AnyPlatform`](crate::model::AnyPlatform), whatever its number of joints.
#[macro_export]
macro_rules! with_platform {
    ($platform:expr, $p:ident => $body:expr) => {
        match $platform {
            $crate::model::AnyPlatform::J2($p) => $body,
            $crate::model::AnyPlatform::J3($p) => $body,
            $crate::model::AnyPlatform::J4($p) => $body,
            $crate::model::AnyPlatform::J5($p) => $body,
        }
    };
}

impl AnyPlatform {
    /// The number of joints.
    pub fn joints(&self) -> usize {
        crate::with_platform!(self, p => p.robot().links().len() - 1)
    }
}

impl ChainSpec {
    /// The chain, with its number of joints dispatched to a const.
    ///
    /// # Errors
    /// [`ModelError`] as [`Self::chain`] gives, or a number of links outside [`CHAIN_JOINTS`].
    pub fn any_chain(&self) -> Result<AnyChain, ModelError> {
        Ok(match self.joints() {
            2 => AnyChain::J2(self.chain()?.into()),
            3 => AnyChain::J3(self.chain()?.into()),
            4 => AnyChain::J4(self.chain()?.into()),
            5 => AnyChain::J5(self.chain()?.into()),
            n => return Err(unsupported_links(n, "kinematic chains")),
        })
    }
}

impl ViscousChainSpec {
    /// The number of joints (`links − 1`): the shape dimension.
    pub fn joints(&self) -> usize {
        self.links.len().saturating_sub(1)
    }

    /// The links with their drag resolved and checked, naming the key of any bad value.
    fn viscous_links(&self) -> Result<Vec<ViscousLink>, ModelError> {
        let n = self.links.len();
        if !(2..=MAX_LINKS).contains(&n) {
            return Err(ModelError::new(
                "links",
                format!("{n} links given: a viscous chain has 2 to {MAX_LINKS} links"),
            ));
        }
        let top = self.drag.unwrap_or_default();
        if let Some(d) = &self.drag {
            check_drag("drag", d)?;
        }
        let mut out = Vec::with_capacity(n);
        for (i, l) in self.links.iter().enumerate() {
            let key = |k: &str| format!("links[{i}].{k}");
            check(&key("length"), l.length, true)?;
            if let Some(m) = l.mass {
                check(&key("mass"), m, true)?;
            }
            let own = l.drag.unwrap_or_default();
            if let Some(d) = &l.drag {
                check_drag(&key("drag"), d)?;
            }
            // the link's keys override the top level's; the normal drag and the ratio together
            let tangential = own.tangential.or(top.tangential).unwrap_or(1.0);
            let (normal, ratio, at) = if own.normal.is_some() || own.ratio.is_some() {
                (own.normal, own.ratio, key("drag"))
            } else {
                (top.normal, top.ratio, "drag".to_string())
            };
            let normal = match (normal, ratio) {
                (Some(c), None) => c,
                (None, Some(r)) => {
                    if tangential == 0.0 {
                        return Err(ModelError::new(
                            format!("{at}.ratio"),
                            "a ratio c_n/c_t needs a positive tangential drag; give normal instead",
                        ));
                    }
                    r * tangential
                }
                (None, None) => {
                    return Err(ModelError::new(
                        key("drag"),
                        "missing: every link needs its normal drag (drag.normal, or drag.ratio = c_n/c_t), here or in the top-level [drag]",
                    ));
                }
                (Some(_), Some(_)) => both_given(&at)?,
            };
            let drag = Drag::new(tangential, normal)
                .map_err(|e| ModelError::new(key("drag"), format!("{} {}", e.value, e.reason)))?;
            out.push(ViscousLink { length: l.length, drag });
        }
        Ok(out)
    }

    /// The swimmer, for a shape dimension `NB` equal to [`Self::joints`].
    ///
    /// # Errors
    /// [`ModelError`] naming the key of any invalid value.
    pub fn chain<const NB: usize>(&self) -> Result<ViscousChain<NB>, ModelError> {
        let links = self.viscous_links()?;
        let frame = frame_choice(&self.frame, links.len(), &|i| self.links.get(i).and_then(|l| l.mass))?;
        self.metric::<NB>()?;
        let err = |e: ViscousChainError| match e {
            ViscousChainError::Chain(c) => chain_error(c),
            other => ModelError::new("links", other.to_string()),
        };
        match frame {
            FrameChoice::Frame(f) => ViscousChain::<NB>::from_links(links, f).map_err(err),
            FrameChoice::Fit {
                lo,
                hi,
                degree,
                samples,
            } => {
                let chain = ViscousChain::<NB>::from_links(links, BodyFrame::Link1).map_err(err)?;
                let corner = |v: &[f64]| -> [f64; NB] { std::array::from_fn(|k| v.get(k).copied().unwrap_or(0.0)) };
                let region = crate::connection::optimal::Region {
                    lo: corner(&lo),
                    hi: corner(&hi),
                    samples,
                };
                chain
                    .minimum_perturbation(&region, degree)
                    .map(|(c, _)| c)
                    .map_err(|e| ModelError::new("frame", e.to_string()))
            }
        }
    }

    /// The metric of `[metric]` for `NB` joints (none: the file gives none).
    ///
    /// # Errors
    /// [`ModelError`] at `metric.kind` or `metric.matrix` for an unknown kind or a matrix
    /// that is not `NB × NB`, finite, symmetric and positive definite.
    pub fn metric<const NB: usize>(&self) -> Result<Option<MetricChoice<NB>>, ModelError> {
        metric_choice::<NB>(&self.metric)
    }

    /// The swimmer, with its number of joints dispatched to a const.
    ///
    /// # Errors
    /// [`ModelError`] as [`Self::chain`] gives, or a number of links outside [`CHAIN_JOINTS`]
    /// (a two-link swimmer, whose shape space is a line, cannot swim: the scallop theorem).
    pub fn any_chain(&self) -> Result<AnyChain, ModelError> {
        Ok(match self.joints() {
            2 => AnyChain::J2(self.chain()?.into()),
            3 => AnyChain::J3(self.chain()?.into()),
            4 => AnyChain::J4(self.chain()?.into()),
            5 => AnyChain::J5(self.chain()?.into()),
            1 => {
                self.viscous_links()?;
                return Err(ModelError::new(
                    "links",
                    "2 links given: a two-link swimmer has one joint, and a reciprocal stroke does not swim (the scallop theorem); the command line runs swimmers of 3 to 6 links (the library has ViscousChain<1>)",
                ));
            }
            n => return Err(unsupported_links(n, "viscous chains")),
        })
    }
}

/// Checks the numbers of one `drag` table, naming its keys.
fn check_drag(key: &str, d: &DragSpec) -> Result<(), ModelError> {
    if let Some(t) = d.tangential {
        check(&format!("{key}.tangential"), t, false)?;
    }
    if let Some(c) = d.normal {
        check(&format!("{key}.normal"), c, true)?;
    }
    if let Some(r) = d.ratio {
        check(&format!("{key}.ratio"), r, true)?;
    }
    if d.normal.is_some() && d.ratio.is_some() {
        both_given(key)?;
    }
    Ok(())
}

/// The error for a drag table with both `normal` and `ratio`.
fn both_given(key: &str) -> Result<f64, ModelError> {
    Err(ModelError::new(
        key,
        "give either normal (c_n) or ratio (c_n/c_t), not both",
    ))
}

impl OnPlatformSpec {
    /// The number of joints (`links − 1`).
    pub fn joints(&self) -> usize {
        self.links.len().saturating_sub(1)
    }

    /// The robot's kinematics alone (its chain, without masses or platform).
    pub fn kinematics(&self) -> ChainSpec {
        ChainSpec {
            kind: "kinematic-chain".into(),
            name: self.name.clone(),
            links: self.links.clone(),
            frame: self.frame.clone(),
            metric: None,
        }
    }

    /// The robot on its platform, with its number of joints dispatched to a const.
    ///
    /// # Errors
    /// [`ModelError`] as [`Self::system`] gives, or a number of links outside [`CHAIN_JOINTS`].
    pub fn any_system(&self) -> Result<AnyPlatform, ModelError> {
        Ok(match self.joints() {
            2 => AnyPlatform::J2(self.system()?),
            3 => AnyPlatform::J3(self.system()?),
            4 => AnyPlatform::J4(self.system()?),
            5 => AnyPlatform::J5(self.system()?),
            n => return Err(unsupported_links(n, "robots on a platform")),
        })
    }

    /// The robot on its platform, for `NB` joints and `NK = NB + 1` links.
    ///
    /// # Errors
    /// [`ModelError`] naming the key of any invalid value, a link without a mass, or a wrong
    /// number of wheels.
    pub fn system<const NB: usize, const NK: usize>(&self) -> Result<OnPlatform<WheeledChain<NB>, NK>, ModelError>
    where
        WheeledChain<NB>: crate::system::RigidBodies<NK, NB>,
    {
        let (links, frame) = links_and_frame(&self.links, &self.frame)?;
        let chain = build_chain::<NB>(links, frame)?;
        let mut masses = [0.0; NK];
        let mut inertias = [0.0; NK];
        if self.links.len() != NK {
            return Err(ModelError::new(
                "links",
                format!("{} links, expected {NK}", self.links.len()),
            ));
        }
        for (i, (l, (m, j))) in self
            .links
            .iter()
            .zip(masses.iter_mut().zip(inertias.iter_mut()))
            .enumerate()
        {
            *m = l.mass.ok_or_else(|| {
                ModelError::new(
                    format!("links[{i}].mass"),
                    "missing: a robot on a platform needs every link's mass",
                )
            })?;
            *j = l.inertia.unwrap_or(0.0);
        }
        check("platform.mass", self.platform.mass, true)?;
        OnPlatform::new(chain, masses, inertias, self.platform.mass)
            .map_err(|e| ModelError::new(e.name.clone(), format!("{} {}", e.value, e.reason)))
    }
}

impl MechanicalSpec {
    /// The index of the body named `name`, or an error at `key` listing the bodies.
    fn body(&self, key: &str, name: &str) -> Result<usize, ModelError> {
        self.bodies.iter().position(|b| b.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.bodies.iter().map(|b| b.name.as_str()).collect();
            ModelError::new(key, format!("no body named `{name}` (bodies: {})", names.join(", ")))
        })
    }

    /// Checks every value and reference, naming the key of the first problem.
    fn validate(&self) -> Result<(), ModelError> {
        if self.bodies.is_empty() {
            return Err(ModelError::new(
                "bodies",
                "missing: a mechanical system needs at least one body",
            ));
        }
        for (i, b) in self.bodies.iter().enumerate() {
            let key = |k: &str| format!("bodies[{i}].{k}");
            if b.name.trim().is_empty() {
                return Err(ModelError::new(key("name"), "must not be empty"));
            }
            if self.bodies.iter().take(i).any(|o| o.name == b.name) {
                return Err(ModelError::new(key("name"), format!("`{}` names two bodies", b.name)));
            }
            check(&key("mass"), b.mass, true)?;
            check(&key("inertia"), b.inertia, false)?;
            for v in b.centre_of_mass {
                finite_at(&key("centre_of_mass"), v)?;
            }
        }
        for (j, joint) in self.joints.iter().enumerate() {
            let key = |k: &str| format!("joints[{j}].{k}");
            let parent = self.body(&key("parent"), &joint.parent)?;
            let child = self.body(&key("child"), &joint.child)?;
            if child == parent {
                return Err(ModelError::new(key("child"), "a joint joins two different bodies"));
            }
            if child < parent {
                return Err(ModelError::new(
                    key("child"),
                    format!(
                        "`{}` must be listed after its parent `{}` in [[bodies]]",
                        joint.child, joint.parent
                    ),
                ));
            }
            if self.joints.iter().take(j).any(|o| o.child == joint.child) {
                return Err(ModelError::new(
                    key("child"),
                    format!("`{}` is already the child of another joint", joint.child),
                ));
            }
            for v in joint.at_parent {
                finite_at(&key("at_parent"), v)?;
            }
            for v in joint.at_child {
                finite_at(&key("at_child"), v)?;
            }
            check(&key("stiffness"), joint.stiffness, false)?;
            finite_at(&key("rest_angle"), joint.rest_angle)?;
            check(&key("damping"), joint.damping, false)?;
        }
        if self.knife_edges.is_empty() {
            return Err(ModelError::new(
                "knife_edges",
                "missing: a nonholonomic system needs at least one knife edge",
            ));
        }
        for (k, e) in self.knife_edges.iter().enumerate() {
            let key = |s: &str| format!("knife_edges[{k}].{s}");
            self.body(&key("body"), &e.body)?;
            for v in e.point {
                finite_at(&key("point"), v)?;
            }
            finite_at(&key("angle"), e.angle)?;
        }
        if let Some(p) = &self.platform {
            check("platform.mass", p.mass, true)?;
            if let Some(l) = &p.leader {
                self.body("platform.leader", l)?;
                if self.joints.iter().any(|j| &j.child == l) {
                    return Err(ModelError::new(
                        "platform.leader",
                        format!("`{l}` is a joint's child; the platform follows a body whose heading is a coordinate"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The number of coordinates (3 per body that is no joint's child, 1 per joint, 2 for a
    /// platform) and of knife edges.
    pub fn size(&self) -> (usize, usize) {
        let roots = self.bodies.len() - self.joints.len().min(self.bodies.len());
        let n = 3 * roots + self.joints.len() + if self.platform.is_some() { 2 } else { 0 };
        (n, self.knife_edges.len())
    }

    /// The body a driven platform follows (index).
    pub fn leader(&self) -> usize {
        let named = self
            .platform
            .as_ref()
            .and_then(|p| p.leader.as_ref())
            .and_then(|l| self.bodies.iter().position(|b| &b.name == l));
        named.unwrap_or_else(|| {
            self.bodies
                .iter()
                .position(|b| !self.joints.iter().any(|j| j.child == b.name))
                .unwrap_or(0)
        })
    }

    /// The system, on an engine of `N` coordinates (at least [`Self::size`]'s; the rest are
    /// inert) and exactly `K` knife edges.
    ///
    /// # Errors
    /// [`ModelError`] naming the key of an invalid value, or the sizes when they do not fit.
    pub fn system<const N: usize, const K: usize>(&self) -> Result<Mechanical<N, K>, ModelError> {
        self.validate()?;
        let index = |name: &str| self.bodies.iter().position(|b| b.name == name).unwrap_or(usize::MAX);
        let bodies = self
            .bodies
            .iter()
            .map(|b| RigidBody {
                name: b.name.clone(),
                mass: b.mass,
                inertia: b.inertia,
                center_of_mass: b.centre_of_mass,
            })
            .collect();
        let joints = self
            .joints
            .iter()
            .map(|j| RevoluteJoint {
                parent: index(&j.parent),
                child: index(&j.child),
                at_parent: j.at_parent,
                at_child: j.at_child,
                stiffness: j.stiffness,
                rest_angle: j.rest_angle,
                damping: j.damping,
            })
            .collect();
        let edges = self
            .knife_edges
            .iter()
            .map(|e| KnifeEdge {
                body: index(&e.body),
                point: e.point,
                angle: e.angle,
            })
            .collect();
        Mechanical::new(bodies, joints, edges, self.platform.as_ref().map(|p| p.mass)).map_err(|e| match e {
            MechanicalError::Size { .. } => ModelError::new("", e.to_string()),
            other => ModelError::new("bodies", other.to_string()),
        })
    }

    /// The paper's beanies, when the system has their body plan: on a platform, bodies in
    /// pairs (a cart, then a rotor jointed to it at both centres of mass by a spring of positive
    /// stiffness at rest angle 0, without a damper), each cart with one knife edge a distance
    /// `a > 0` straight behind its centre of mass, rolling along its x-axis. Then `m` is the
    /// pair's mass, `C` the cart's and `B` the rotor's inertia (both positive). `None` for any
    /// other system (or a count of pairs other than `K`).
    pub fn beanies<const K: usize>(&self) -> Option<Beanies<K>> {
        let platform = self.platform.as_ref()?;
        if platform
            .leader
            .as_ref()
            .is_some_and(|l| Some(l) != self.bodies.first().map(|b| &b.name))
        {
            return None;
        }
        if self.bodies.len() != 2 * K || self.joints.len() != K || self.knife_edges.len() != K {
            return None;
        }
        let mut params = [BeanieParams::default(); K];
        let pairs = self
            .bodies
            .chunks_exact(2)
            .zip(self.joints.iter().zip(&self.knife_edges));
        for (p, (pair, (joint, edge))) in params.iter_mut().zip(pairs) {
            let [cart, rotor] = pair else { return None };
            let plan = joint.parent == cart.name
                && joint.child == rotor.name
                && joint.at_parent == [0.0, 0.0]
                && joint.at_child == [0.0, 0.0]
                && cart.centre_of_mass == [0.0, 0.0]
                && rotor.centre_of_mass == [0.0, 0.0]
                && joint.rest_angle == 0.0
                && joint.damping == 0.0
                && edge.body == cart.name
                && edge.point[1] == 0.0
                && edge.angle == 0.0;
            if !plan {
                return None;
            }
            *p = BeanieParams::new(
                cart.mass + rotor.mass,
                rotor.inertia,
                cart.inertia,
                joint.stiffness,
                -edge.point[0],
            )
            .ok()?;
        }
        Beanies::new(params, platform.mass).ok()
    }
}

/// Checks a finite number, naming its key.
fn finite_at(key: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::new(key, format!("{value} must be finite")))
    }
}
