//! The `locomech` command-line tool.
//!
//! Every command takes parameters as `--param NAME=VALUE` (paper symbols), prints a table by
//! default or one JSON document with `--format json`, and reports errors as one line on stderr
//! with a non-zero exit code.

#![forbid(unsafe_code)]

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

mod animations;
mod beanie;
mod common;
mod gait;
mod journal;
mod output;
mod platform;
mod plots;
mod reproduce;
mod robot;
#[cfg(feature = "serve")]
mod serve;
#[cfg(not(feature = "serve"))]
mod serve {
    //! `locomech serve` in a build without the `serve` feature: says how to get it.

    /// Arguments of `locomech serve` (this build has no server, so any are taken).
    #[derive(clap::Args, Debug)]
    pub struct ServeArgs {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
        rest: Vec<String>,
    }

    /// Fails, naming the feature.
    pub fn run(_: ServeArgs, _: &crate::common::Ui) -> anyhow::Result<std::process::ExitCode> {
        anyhow::bail!(
            "this locomech was built without the explorer: build it with the `serve` feature (cargo run --release --features locomech-cli/serve -- serve, or cargo install --path crates/locomech-cli --features serve)"
        )
    }
}
mod snake;
mod study;
mod swim;

use clap::{Parser, Subcommand};
use std::io::Write as _;
use std::process::ExitCode;

/// The most worker threads started, whatever `RAYON_NUM_THREADS` asks for (thousands of
/// threads only cost start-up time on a machine with a few cores).
fn thread_cap() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (4 * cores).max(64)
}

/// Builds the global thread pool from `RAYON_NUM_THREADS` (capped) or the core count.
fn start_threads(ui: &common::Ui) {
    let cap = thread_cap();
    let requested = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|n| *n > 0);
    let threads = match requested {
        Some(n) if n > cap => {
            ui.info(format!(
                "RAYON_NUM_THREADS={n} is more than this machine can use; using {cap} threads"
            ));
            cap
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    // only fails if a pool exists already, which it cannot at this point
    let _ = rayon::ThreadPoolBuilder::new().num_threads(threads).build_global();
}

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
    /// Gaits of any kinematic chain: optimal Fourier gaits.
    Gait(gait::GaitArgs),
    /// The three-link robot on a movable platform: mechanical connection, inputs, drives, harmonic balance.
    Platform(platform::PlatformArgs),
    /// The Chaplygin beanie on a platform: simulation, frequency sweeps, stability.
    Beanie(beanie::BeanieArgs),
    /// Reproduces the paper's figures (data, pictures, captions, index.html).
    Reproduce(reproduce::ReproduceArgs),
    /// Swimmers in a viscous fluid that may move (uniform, shear and linear flows).
    Swim(swim::SwimArgs),
    /// Parameter studies from a TOML file: plan, run (resumably, in shards), merge, Slurm job arrays.
    Study(study::StudyArgs),
    /// The explorer in the browser: a local web server with the snake's curvature maps and
    /// gaits, and the beanie's simulations and sweeps (http://127.0.0.1:8080/).
    Serve(serve::ServeArgs),
}

/// Reports a command-line error as one line naming the offending input (help and version are
/// printed as usual).
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        // the usage goes to stderr, and a command line without a command is an error
        let _ = writeln!(std::io::stderr(), "{}", e.render());
        errln!("error: a command is required (see the list above, or locomech --help)");
        return ExitCode::from(2);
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
    start_threads(&ui);
    let result = match cli.command {
        Command::Snake(a) => snake::run(a, &ui),
        Command::Gait(a) => gait::run(a, &ui),
        Command::Platform(a) => platform::run(a, &ui),
        Command::Beanie(a) => beanie::run(a, &ui),
        Command::Reproduce(a) => reproduce::run(a, &ui),
        Command::Study(a) => study::run(a, &ui),
        Command::Swim(a) => swim::run(a, &ui),
        Command::Serve(a) => serve::run(a, &ui),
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
