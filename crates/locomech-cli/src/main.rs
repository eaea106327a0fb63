//! The `locomech` command-line tool.
//!
//! Every command takes parameters as `--param NAME=VALUE` (paper symbols), prints a table by
//! default or one JSON document with `--format json`, and reports errors as one line on stderr
//! with a non-zero exit code.

mod beanie;
mod common;
mod platform;
mod plots;
mod reproduce;
mod snake;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Geometric mechanics of planar locomotion: the systems and figures of "The Geometric Structure
/// of Externally Actuated Planar Locomoting Systems in Ambient Media".
#[derive(Parser)]
#[command(name = "locomech", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The three-link kinematic wheeled snake: connection, curvature, gaits.
    Snake(snake::SnakeArgs),
    /// The three-link robot on a movable platform: mechanical connection, inputs, drives, harmonic balance.
    Platform(platform::PlatformArgs),
    /// The Chaplygin beanie on a platform: simulation, frequency sweeps, stability.
    Beanie(beanie::BeanieArgs),
    /// Reproduces the paper's figures (data, pictures, captions, index.html).
    Reproduce(reproduce::ReproduceArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Snake(a) => snake::run(a),
        Command::Platform(a) => platform::run(a),
        Command::Beanie(a) => beanie::run(a),
        Command::Reproduce(a) => reproduce::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
