//! The command-line tool's integration tests, in one binary: the real `locomech` executable run
//! in temporary folders — commands, hostile and huge input, concurrent runs, kill/resume trials,
//! progress output, and every command of the README.

#![allow(clippy::unwrap_used)] // a test: an unwrap that fails is a failing test

mod attack;
mod beanie_cli;
mod common;
mod design_cli;
mod hostile;
mod optimize_cli;
mod pgf;
mod platform_cli;
mod progress;
mod readme;
mod resume;
mod robot_oracle;
mod robots;
#[cfg(feature = "serve")]
mod serve;
mod serve_feature;
mod slurm;
mod snake_cli;
mod study;
mod swim_cli;
