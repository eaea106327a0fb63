//! Analyses built on the engines and robots: harmonic balance of the heading along a gait,
//! driving a passive robot with platform inputs, designing least-effort platform inputs, (for
//! the beanie) stability, frequency responses and the small-amplitude theory of its band, periodic orbits by
//! shooting with their Floquet multipliers, and swimmers in a moving fluid.

pub mod band;
pub mod design;
pub mod drive;
pub mod floquet;
pub mod frequency;
pub mod harmonic;
pub mod stability;
pub mod swim;
