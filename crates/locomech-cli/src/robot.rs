//! `--robot FILE`: reading a robot file and turning it into the library's systems, with the
//! shape dimension fixed at compile time by dispatching on the number of joints.

use anyhow::{Result, bail};
use locomech::model::{self, ChainSpec, MechanicalSpec, Robot};
use locomech::system::beanie::BeanieParams;
use locomech::system::mechanical::Mechanical;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::WheeledChain;
use std::path::Path;

/// The largest robot file read.
const MAX_FILE: u64 = 1 << 20;

/// Reads and parses a robot file; errors name the file, the key and the line.
pub fn load(path: &Path) -> Result<Robot> {
    let text = crate::common::read_text(path, "robot file", MAX_FILE)?;
    model::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// A kinematic chain of any supported number of joints.
#[derive(Debug, Clone)]
pub enum Chain {
    /// Three links.
    J2(WheeledChain<2>),
    /// Four links.
    J3(WheeledChain<3>),
    /// Five links.
    J4(WheeledChain<4>),
    /// Six links.
    J5(WheeledChain<5>),
}

/// Runs `$body` with `$c` bound to the chain, whatever its number of joints `$nb` (a const).
macro_rules! with_chain {
    ($chain:expr, $c:ident => $body:expr) => {
        match $chain {
            $crate::robot::Chain::J2($c) => $body,
            $crate::robot::Chain::J3($c) => $body,
            $crate::robot::Chain::J4($c) => $body,
            $crate::robot::Chain::J5($c) => $body,
        }
    };
}
pub(crate) use with_chain;

/// The joints a kinematic chain may have on the command line (links − 1).
const JOINTS: std::ops::RangeInclusive<usize> = 2..=5;

impl Chain {
    /// The chain a description gives.
    pub fn from_spec(spec: &ChainSpec, path: &Path) -> Result<Self> {
        let e = |err: model::ModelError| anyhow::anyhow!("{}: {err}", path.display());
        Ok(match spec.joints() {
            2 => Chain::J2(spec.chain().map_err(e)?),
            3 => Chain::J3(spec.chain().map_err(e)?),
            4 => Chain::J4(spec.chain().map_err(e)?),
            5 => Chain::J5(spec.chain().map_err(e)?),
            n => bail!(
                "{}: links: {} links given; kinematic chains have {} to {} links",
                path.display(),
                n + 1,
                JOINTS.start() + 1,
                JOINTS.end() + 1
            ),
        })
    }

    /// The number of joints.
    pub fn joints(&self) -> usize {
        with_chain!(self, c => c.links().len() - 1)
    }

    /// The kinematic chain of a robot file (a chain, or the chain of a robot on a platform).
    pub fn from_file(path: &Path) -> Result<Self> {
        Self::from_robot(&load(path)?, path)
    }

    /// The kinematic chain of a parsed robot file (read from `path`).
    pub fn from_robot(robot: &Robot, path: &Path) -> Result<Self> {
        match robot {
            Robot::Chain(spec) => Self::from_spec(spec, path),
            Robot::OnPlatform(spec) => Self::from_spec(&spec.kinematics(), path),
            Robot::Mechanical(_) => bail!(
                "{}: kind: a `mechanical` system has no kinematic connection; snake commands need a kinematic-chain or on-platform file",
                path.display()
            ),
        }
    }
}

/// A robot on a platform, of any supported number of joints.
#[derive(Debug, Clone)]
pub enum Platform {
    /// Three links.
    J2(OnPlatform<WheeledChain<2>, 3>),
    /// Four links.
    J3(OnPlatform<WheeledChain<3>, 4>),
    /// Five links.
    J4(OnPlatform<WheeledChain<4>, 5>),
    /// Six links.
    J5(OnPlatform<WheeledChain<5>, 6>),
}

impl Platform {
    /// The number of joints.
    pub fn joints(&self) -> usize {
        with_platform!(self, p => p.robot().links().len() - 1)
    }

    /// The robot-on-platform of a robot file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let spec = match load(path)? {
            Robot::OnPlatform(spec) => spec,
            other => bail!(
                "{}: kind: a `{}` has no platform; platform commands need kind = \"on-platform\" (link masses and a [platform])",
                path.display(),
                other.kind()
            ),
        };
        let e = |err: model::ModelError| anyhow::anyhow!("{}: {err}", path.display());
        Ok(match spec.joints() {
            2 => Platform::J2(spec.system().map_err(e)?),
            3 => Platform::J3(spec.system().map_err(e)?),
            4 => Platform::J4(spec.system().map_err(e)?),
            5 => Platform::J5(spec.system().map_err(e)?),
            n => bail!(
                "{}: links: {} links given; robots on a platform have {} to {} links",
                path.display(),
                n + 1,
                JOINTS.start() + 1,
                JOINTS.end() + 1
            ),
        })
    }
}

/// Runs `$body` with `$p` bound to the robot on its platform, whatever its number of joints.
macro_rules! with_platform {
    ($platform:expr, $p:ident => $body:expr) => {
        match $platform {
            $crate::robot::Platform::J2($p) => $body,
            $crate::robot::Platform::J3($p) => $body,
            $crate::robot::Platform::J4($p) => $body,
            $crate::robot::Platform::J5($p) => $body,
        }
    };
}
pub(crate) use with_platform;

/// Coordinates of the engine that runs robot files of kind `mechanical` (a description that
/// needs fewer leaves the rest inert).
pub const MACHINE_COORDINATES: usize = 16;

/// The most knife edges of a `mechanical` robot file.
pub const MACHINE_EDGES: usize = 4;

/// A mechanical system of a robot file, on the engine of [`MACHINE_COORDINATES`] coordinates,
/// by its number of knife edges.
#[derive(Debug, Clone)]
pub enum Machine {
    /// One knife edge.
    K1(Mechanical<MACHINE_COORDINATES, 1>),
    /// Two knife edges.
    K2(Mechanical<MACHINE_COORDINATES, 2>),
    /// Three knife edges.
    K3(Mechanical<MACHINE_COORDINATES, 3>),
    /// Four knife edges.
    K4(Mechanical<MACHINE_COORDINATES, 4>),
}

/// Runs `$body` with `$m` bound to the machine and `$k`, `$df`, `$dd` to its number of knife
/// edges and its free and driven KKT sizes (consts).
macro_rules! with_machine {
    ($machine:expr, $m:ident, $k:ident, $df:ident, $dd:ident => $body:expr) => {
        match $machine {
            $crate::robot::Machine::K1($m) => {
                const $k: usize = 1;
                const $df: usize = $crate::robot::MACHINE_COORDINATES + 1;
                const $dd: usize = $crate::robot::MACHINE_COORDINATES - 2 + 1;
                $body
            }
            $crate::robot::Machine::K2($m) => {
                const $k: usize = 2;
                const $df: usize = $crate::robot::MACHINE_COORDINATES + 2;
                const $dd: usize = $crate::robot::MACHINE_COORDINATES - 2 + 2;
                $body
            }
            $crate::robot::Machine::K3($m) => {
                const $k: usize = 3;
                const $df: usize = $crate::robot::MACHINE_COORDINATES + 3;
                const $dd: usize = $crate::robot::MACHINE_COORDINATES - 2 + 3;
                $body
            }
            $crate::robot::Machine::K4($m) => {
                const $k: usize = 4;
                const $df: usize = $crate::robot::MACHINE_COORDINATES + 4;
                const $dd: usize = $crate::robot::MACHINE_COORDINATES - 2 + 4;
                $body
            }
        }
    };
}
pub(crate) use with_machine;

/// The system of a `mechanical` robot file: the paper's beanie where the file has its body
/// plan (so that every beanie command, the stability analysis included, applies), else the
/// general engine.
#[derive(Debug, Clone)]
pub enum BeanieSystem {
    /// The paper's beanie (parameters and platform mass).
    Paper(BeanieParams, f64),
    /// Any other mechanical system.
    General(Box<General>),
}

/// A general mechanical system with its description.
#[derive(Debug, Clone)]
pub struct General {
    /// The system.
    pub machine: Machine,
    /// Its description.
    pub spec: MechanicalSpec,
    /// The file.
    pub path: std::path::PathBuf,
}

impl General {
    /// A name for messages: the file.
    pub fn file(&self) -> String {
        self.path.display().to_string()
    }
}

impl BeanieSystem {
    /// The system of a robot file of kind `mechanical`.
    pub fn from_file(path: &Path) -> Result<Self> {
        let spec = match load(path)? {
            Robot::Mechanical(spec) => spec,
            other => bail!(
                "{}: kind: beanie commands need kind = \"mechanical\" (bodies, joints, knife edges); this file describes a `{}`",
                path.display(),
                other.kind()
            ),
        };
        if let Some(b) = spec.beanies::<1>() {
            return Ok(BeanieSystem::Paper(b.beanies()[0], b.platform_mass()));
        }
        let e = |err: model::ModelError| anyhow::anyhow!("{}: {err}", path.display());
        let (n, k) = spec.size();
        if n > MACHINE_COORDINATES || k > MACHINE_EDGES {
            bail!(
                "{}: the system has {n} coordinates and {k} knife edges; the command line runs systems of up to {MACHINE_COORDINATES} coordinates and {MACHINE_EDGES} knife edges",
                path.display()
            );
        }
        let machine = match k {
            1 => Machine::K1(spec.system().map_err(e)?),
            2 => Machine::K2(spec.system().map_err(e)?),
            3 => Machine::K3(spec.system().map_err(e)?),
            _ => Machine::K4(spec.system().map_err(e)?),
        };
        Ok(BeanieSystem::General(Box::new(General {
            machine,
            spec,
            path: path.to_path_buf(),
        })))
    }
}
