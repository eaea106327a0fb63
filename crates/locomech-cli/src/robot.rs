//! `--robot FILE`: reading a robot file and turning it into the library's systems, with the
//! shape dimension fixed at compile time by dispatching on the number of joints.

use anyhow::{Context, Result, bail};
use locomech::model::{self, ChainSpec, Robot};
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::WheeledChain;
use std::path::Path;

/// The largest robot file read.
const MAX_FILE: u64 = 1 << 20;

/// Reads and parses a robot file; errors name the file, the key and the line.
pub fn load(path: &Path) -> Result<Robot> {
    let meta = std::fs::metadata(path).with_context(|| format!("cannot read robot file {}", path.display()))?;
    if meta.is_dir() {
        bail!("cannot read robot file {}: it is a folder", path.display());
    }
    if meta.len() > MAX_FILE {
        bail!(
            "robot file {} is {} bytes; robot files are at most {MAX_FILE} bytes",
            path.display(),
            meta.len()
        );
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read robot file {}", path.display()))?;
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
        match load(path)? {
            Robot::Chain(spec) => Self::from_spec(&spec, path),
            Robot::OnPlatform(spec) => Self::from_spec(&spec.kinematics(), path),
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
