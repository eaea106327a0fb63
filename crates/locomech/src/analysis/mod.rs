//! Analyses built on the engines and robots: harmonic balance of the heading along a gait,
//! driving a passive robot with platform inputs, designing least-effort platform inputs, and (for the beanie) stability and frequency
//! responses.

pub mod design;
pub mod drive;
pub mod frequency;
pub mod harmonic;
pub mod stability;
