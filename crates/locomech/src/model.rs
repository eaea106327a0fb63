//! Robot descriptions: the robot files users write (TOML), parsed and validated in one place
//! into the same library types a Rust user would build.
//!
//! A file names its `kind` and describes the robot as data (documented key by key in
//! `docs/robot-files.md`):
//!
//! * `"kinematic-chain"` ([`ChainSpec`]) — links, knife-edge wheels, a body frame; becomes a
//!   [`WheeledChain`];
//! * `"on-platform"` ([`OnPlatformSpec`]) — such a chain with link masses and inertias on a
//!   translating platform; becomes an [`OnPlatform`].
//!
//! Every error names the key (a path such as `links[2].mass`), the line, and the reason. No
//! file I/O happens here: callers pass the text.

use crate::param::InvalidParameter;
use crate::system::platform::OnPlatform;
use crate::system::wheeled_chain::{BodyFrame, ChainError, Link, MAX_LINKS, Wheel, WheeledChain};
use serde::Deserialize;

/// Why a robot description is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {reason}{}", line.map_or(String::new(), |l| format!(" (line {l})")))]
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
    /// A kinematic chain on a translating platform.
    OnPlatform(OnPlatformSpec),
}

impl Robot {
    /// The file's `kind`.
    pub fn kind(&self) -> &'static str {
        match self {
            Robot::Chain(_) => "kinematic-chain",
            Robot::OnPlatform(_) => "on-platform",
        }
    }
}

/// The kinds of robot a file may describe.
pub const KINDS: [&str; 2] = ["kinematic-chain", "on-platform"];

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
    /// `"link"` (default) or `"centre-of-mass"`.
    #[serde(default = "link_kind")]
    pub kind: String,
    /// For `"link"`: the link, 1-based (default 1).
    #[serde(default)]
    pub link: Option<usize>,
    /// For `"link"`: distance from the link's centre along it (length units; default 0).
    #[serde(default)]
    pub offset: Option<f64>,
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
        Some("on-platform") => Ok(Robot::OnPlatform(deserialize(text)?)),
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

/// The links and frame of a chain description, validated.
fn links_and_frame(links: &[LinkSpec], frame: &Option<FrameSpec>) -> Result<(Vec<Link>, BodyFrame), ModelError> {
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
    let frame = match frame {
        None => BodyFrame::Link1,
        Some(f) => match f.kind.as_str() {
            "link" => {
                let link = f.link.unwrap_or(1);
                if link == 0 || link > links.len() {
                    return Err(ModelError::new(
                        "frame.link",
                        format!("{link} is not a link (1 to {})", links.len()),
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
            "centre-of-mass" => {
                if f.link.is_some() || f.offset.is_some() {
                    return Err(ModelError::new(
                        "frame",
                        "a centre-of-mass frame takes no link or offset",
                    ));
                }
                let masses = links
                    .iter()
                    .enumerate()
                    .map(|(i, l)| {
                        l.mass.ok_or_else(|| {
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
                    format!("unknown frame `{other}` (known: link, centre-of-mass)"),
                ));
            }
        },
    };
    Ok((out, frame))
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
        WheeledChain::<NB>::from_links(links, frame).map_err(chain_error)
    }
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
        }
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
        let chain = WheeledChain::<NB>::from_links(links, frame).map_err(chain_error)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    const SNAKE: &str = "kind = \"kinematic-chain\"\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n";

    #[test]
    fn errors_name_the_key_and_line() {
        let cases: Vec<(String, &str)> = vec![
            ("kind = \"snake\"\n".into(), "kind"),
            ("[[links]]\nlength = 1\n".into(), "kind"),
            (
                SNAKE.replace(
                    "length = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]",
                    "lenght = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]",
                ),
                "links[0].lenght",
            ),
            (SNAKE.replacen("length = 1.0", "length = -1.0", 2), "links[0].length"),
            (SNAKE.replacen("length = 1.0", "length = nan", 1), "links[0].length"),
            (
                SNAKE.replacen("wheel = {}", "wheel = { position = 0.7 }", 1),
                "links[0].wheel.position",
            ),
            (format!("{SNAKE}[frame]\nlink = 4\n"), "frame.link"),
            (format!("{SNAKE}[frame]\nkind = \"centre-of-mass\"\n"), "links[0].mass"),
            (SNAKE.replacen("wheel = {}\n", "", 1), "links"),
            ("kind = \"kinematic-chain\"\nlinks = [\n".into(), ""),
        ];
        for (text, key) in cases {
            let e = match parse(&text) {
                Ok(Robot::Chain(c)) => c.chain::<2>().unwrap_err(),
                Ok(other) => panic!("{other:?}"),
                Err(e) => e,
            };
            assert_eq!(e.key, key, "{text}: {e}");
            assert!(!e.to_string().contains('\n'), "{e}");
        }
    }

    #[test]
    fn the_paper_snake_file_is_the_built_in_snake() {
        let Ok(Robot::Chain(c)) = parse(SNAKE) else { panic!() };
        assert_eq!(
            c.chain::<2>().unwrap(),
            WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap()
        );
    }
}
