//! `--robot FILE`: reading a robot file and turning it into the library's systems, with the
//! shape dimension fixed at compile time by dispatching on the number of joints.

use anyhow::{Result, bail};
use locomech::model::{self, AnyChain, AnyPlatform, MechanicalSpec, Robot};
use locomech::system::beanie::BeanieParams;
use locomech::system::mechanical::Mechanical;
use std::path::Path;

/// The largest robot file read.
const MAX_FILE: u64 = 1 << 20;

/// Reads and parses a robot file; errors name the file, the key and the line.
pub fn load(path: &Path) -> Result<Robot> {
    let text = crate::common::read_text(path, "robot file", MAX_FILE)?;
    model::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// The kinematic chain of a robot file (a wheeled or viscous chain, or the chain of a robot on a
/// platform), its
/// number of joints dispatched by [`AnyChain`].
pub fn chain_from_file(path: &Path) -> Result<AnyChain> {
    chain_of(&load(path)?, path)
}

/// The kinematic chain of a parsed robot file (read from `path`).
pub fn chain_of(robot: &Robot, path: &Path) -> Result<AnyChain> {
    let chain = match robot {
        Robot::Chain(spec) => spec.any_chain(),
        Robot::Viscous(spec) => spec.any_chain(),
        Robot::OnPlatform(spec) => spec.kinematics().any_chain(),
        Robot::Mechanical(_) => bail!(
            "{}: kind: a `mechanical` system has no kinematic connection; snake commands need a kinematic-chain, viscous-chain or on-platform file",
            path.display()
        ),
    };
    chain.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// The robot-on-platform of a robot file, its number of joints dispatched by [`AnyPlatform`].
pub fn platform_from_file(path: &Path) -> Result<AnyPlatform> {
    let spec = match load(path)? {
        Robot::OnPlatform(spec) => spec,
        other => bail!(
            "{}: kind: a `{}` has no platform; platform commands need kind = \"on-platform\" (link masses and a [platform])",
            path.display(),
            other.kind()
        ),
    };
    spec.any_system()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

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
