//! Analyses built on the engines and robots: harmonic balance of the heading along a gait,
//! driving a passive robot with platform inputs, and (for the beanie) stability and frequency
//! responses; swimmers in a moving fluid.

pub mod drive;
pub mod frequency;
pub mod harmonic;
pub mod stability;
pub mod swim;
