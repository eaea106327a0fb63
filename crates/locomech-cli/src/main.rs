//! The `locomech` command-line tool.
//!
//! Every command takes parameters as `--param NAME=VALUE` (paper symbols), prints a table by
//! default or one JSON document with `--format json`, and reports errors as one line on stderr
//! with a non-zero exit code.

/// `println!` that returns write errors (a closed pipe) to the caller instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}

/// `eprintln!` that never panics: a message that cannot be written is dropped.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod beanie;
mod common;
mod journal;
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
    /// No progress bars or informational messages.
    #[arg(long, short, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Informational messages: timings, integrator counters.
    #[arg(long, short, global = true)]
    verbose: bool,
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

/// Reports a command-line error as one line naming the offending input (help and version are
/// printed as usual).
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    let text = e.to_string();
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("For more information") && !l.starts_with("Usage:"));
    let first = lines
        .next()
        .unwrap_or("invalid command line")
        .trim_start_matches("error: ");
    let rest: Vec<&str> = lines
        .filter(|l| l.starts_with('[') || l.starts_with('-') || l.starts_with('<') || l.starts_with("tip:"))
        .collect();
    if rest.is_empty() {
        errln!("error: {first}");
    } else {
        errln!("error: {first} {}", rest.join(" "));
    }
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let ui = common::Ui::new(cli.quiet, cli.verbose);
    let result = match cli.command {
        Command::Snake(a) => snake::run(a, &ui),
        Command::Platform(a) => platform::run(a),
        Command::Beanie(a) => beanie::run(a, &ui),
        Command::Reproduce(a) => reproduce::run(a, &ui),
    };
    match result {
        Ok(code) => code,
        // the reader went away (`locomech … | head`): stop quietly, as a shell tool would
        Err(e) if broken_pipe(&e) => ExitCode::from(141),
        Err(e) => {
            errln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Whether an error comes from writing to a closed pipe, through whichever writer.
fn broken_pipe(e: &anyhow::Error) -> bool {
    use std::io::ErrorKind::BrokenPipe;
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == BrokenPipe)
            || c.downcast_ref::<serde_json::Error>()
                .is_some_and(|j| j.io_error_kind() == Some(BrokenPipe))
            || c.downcast_ref::<csv::Error>()
                .is_some_and(|c| matches!(c.kind(), csv::ErrorKind::Io(io) if io.kind() == BrokenPipe))
    })
}
