//! Kinematic chains of either kind — wheeled ([`WheeledChain`]) or swimming in a viscous fluid
//! ([`ViscousChain`]) — as one type whose connection is the engine's: both are reduced
//! Pfaffian systems, so [`KinematicChain`] delegates its constraints and every command that
//! works on a connection works on either.

use super::chain::{BodyFrame, ChainGeometry};
use super::viscous_chain::ViscousChain;
use super::wheeled_chain::WheeledChain;
use crate::Scalar;
use crate::connection::metric::ShapeMetric;
use crate::connection::pfaffian::{PfaffianDerivatives, PfaffianSystem};
use nalgebra::{SMatrix, SVector};
use std::sync::Arc;

/// A kinematic chain with `NB` joints: wheels on the ground or links in a viscous fluid.
#[derive(Debug, Clone, PartialEq)]
pub enum KinematicChain<const NB: usize = 2> {
    /// Knife-edge wheels on the ground.
    Wheeled(WheeledChain<NB>),
    /// Slender links in a viscous fluid (resistive force theory).
    Viscous(ViscousChain<NB>),
}

impl<const NB: usize> KinematicChain<NB> {
    /// The lengths and body frame.
    pub fn geometry(&self) -> &ChainGeometry<NB> {
        match self {
            Self::Wheeled(c) => c.geometry(),
            Self::Viscous(c) => c.geometry(),
        }
    }

    /// Link lengths.
    pub fn lengths(&self) -> Vec<f64> {
        self.geometry().lengths().to_vec()
    }

    /// The body frame.
    pub fn frame(&self) -> &BodyFrame {
        self.geometry().frame()
    }

    /// The links' centres and headings in the body frame at shape `b` (length units), in
    /// link order.
    pub fn bodies_in_frame(&self, b: &SVector<f64, NB>) -> Vec<super::Body<f64, NB>> {
        let mut out = Vec::with_capacity(NB + 1);
        self.geometry().each_body(b, |_, body| out.push(body));
        out
    }

    /// The number of joints, `NB`.
    pub fn joints(&self) -> usize {
        NB
    }

    /// `"kinematic-chain"` or `"viscous-chain"` (the robot file's kind).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Wheeled(_) => "kinematic-chain",
            Self::Viscous(_) => "viscous-chain",
        }
    }

    /// The swimmer, if this is one.
    pub fn as_viscous(&self) -> Option<&ViscousChain<NB>> {
        match self {
            Self::Viscous(c) => Some(c),
            Self::Wheeled(_) => None,
        }
    }

    /// The wheeled chain, if this is one.
    pub fn as_wheeled(&self) -> Option<&WheeledChain<NB>> {
        match self {
            Self::Wheeled(c) => Some(c),
            Self::Viscous(_) => None,
        }
    }

    /// The power metric of a swimmer (none for a wheeled chain, which dissipates nothing).
    pub fn power_metric(&self) -> Option<ShapeMetric<NB>> {
        self.as_viscous().map(|c| ShapeMetric::Field(Arc::new(c.clone())))
    }
}

impl<const NB: usize> From<WheeledChain<NB>> for KinematicChain<NB> {
    fn from(c: WheeledChain<NB>) -> Self {
        Self::Wheeled(c)
    }
}

impl<const NB: usize> From<ViscousChain<NB>> for KinematicChain<NB> {
    fn from(c: ViscousChain<NB>) -> Self {
        Self::Viscous(c)
    }
}

impl<const NB: usize> PfaffianSystem<NB> for KinematicChain<NB> {
    #[inline]
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, NB>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>) {
        match self {
            Self::Wheeled(c) => c.pfaffian(b),
            Self::Viscous(c) => c.pfaffian(b),
        }
    }

    fn length_scale(&self) -> f64 {
        match self {
            Self::Wheeled(c) => c.length_scale(),
            Self::Viscous(c) => c.length_scale(),
        }
    }

    #[inline]
    fn pfaffian_derivatives(&self, b: &SVector<f64, NB>) -> PfaffianDerivatives<NB> {
        match self {
            Self::Wheeled(c) => c.pfaffian_derivatives(b),
            Self::Viscous(c) => c.pfaffian_derivatives(b),
        }
    }

    fn singularity_reason(&self) -> &'static str {
        match self {
            Self::Wheeled(c) => c.singularity_reason(),
            Self::Viscous(c) => c.singularity_reason(),
        }
    }
}
