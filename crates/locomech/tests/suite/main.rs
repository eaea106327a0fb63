//! The library's integration tests, in one binary (one link instead of ten): reference values
//! from the SymPy and mpmath oracles in `../oracle/`, invariants, properties, convergence
//! orders, and probes of inputs that must not panic.

#![allow(clippy::unwrap_used)] // a test: an unwrap that fails is a failing test

mod band;
mod beanie;
mod beanie_reduction;
mod chain_oracle;
mod design;
mod dynamics;
mod floquet;
mod gait;
mod lie_laws;
mod mechanical;
mod numerics;
mod ode;
mod optimal_frames;
mod optimize;
mod oracle_json;
mod platform;
mod probes;
mod properties;
mod reduced_dynamics;
mod robot_files;
mod snake_connection;
mod swim_average;
mod swim_inverse;
mod swimmer;
