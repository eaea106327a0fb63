//! # locomech
//!
//! Geometric mechanics of planar locomotion: SE(2), local connections derived from Pfaffian
//! constraints, exterior derivatives by automatic differentiation, gait reconstruction and
//! Stokes estimates, mechanical connections of robots on movable platforms, and nonholonomic
//! dynamics.
//!
//! The crate is pure mathematics: it performs no I/O and never panics on user input. Every
//! fallible operation returns a typed error that carries the data needed to act on it.
//!
//! Layers, bottom up (nothing imports from a layer above it):
//!
//! * [`lie`], [`ode`]: SE(2) and the integrator layer;
//! * [`connection`], [`dynamics`]: the generic kinematic and dynamic engines;
//! * [`system`]: the robots, as parameterised data;
//! * [`gait`], [`analysis`]: gaits, reconstruction, Stokes estimates, harmonic balance, sweeps;
//! * [`figures`]: every figure of the paper as a pure function from parameters to data.
//!
//! ```
//! use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
//! use locomech::connection::LocalConnection;
//!
//! let snake = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
//! let a = snake.connection_at([0.5, -0.5]).unwrap();
//! // The body-y row of the connection vanishes: the proximal wheel forbids lateral motion.
//! assert!(a[(1, 0)].abs() < 1e-15 && a[(1, 1)].abs() < 1e-15);
//! ```

#![forbid(unsafe_code)]
#![warn(clippy::indexing_slicing)]

pub mod analysis;
pub mod connection;
pub mod dynamics;
pub mod figures;
pub mod gait;
pub mod lie;
#[cfg(feature = "model")]
pub mod model;
pub mod ode;
pub mod param;
pub mod scalar;
pub mod system;

pub use scalar::Scalar;
