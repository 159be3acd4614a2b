//! `sphgas`: run scenes headless (`run`), watch them live in the terminal
//! (`watch`), run the hard-case suite (`suite`), time a scene against its
//! error across resolutions and schemes (`bench`), measure a snapshot's
//! error (`measure`), or split a scene across ranks with its cost model
//! (`decompose`).

mod app;
mod cli;
mod engine;
mod failure;
mod formats;
mod metrics;
mod scene;
mod terminal;
mod ui;

use clap::{Parser, Subcommand};
use cli::{bench, decompose, measure, run, suite, watch};
use std::io::Write;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sphgas",
    version,
    about = "Compressible-gas SPH: run scenes and watch them"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene headless: progress on stderr, CSV snapshots, a summary.
    Run(run::RunArgs),
    /// Step a scene live in the terminal: profiles, timestep and CFL stats,
    /// messages (without a terminal, or with --headless, the same as `run`).
    Watch(watch::WatchArgs),
    /// The hard cases against their references: one table, pass or fail
    /// per measure (exit 1 if a case fails); --report writes markdown and
    /// figures.
    Suite(suite::SuiteArgs),
    /// Speed against error: a scene at several resolutions and schemes, K
    /// runs each; one table, bench.csv and bench.svg (error against wall
    /// seconds), a peer's results measured by the same code.
    Bench(bench::BenchArgs),
    /// The scene's error measures of a snapshot file (ours or another
    /// code's), as `bench` measures its runs.
    Measure(measure::MeasureArgs),
    /// How a scene splits across MPI ranks (orthogonal recursive bisection,
    /// halos) and a model of a step's compute against its communication.
    Decompose(decompose::DecomposeArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Watch(args) => watch::watch(&args),
        Command::Suite(args) => suite::suite(&args),
        Command::Bench(args) => bench::bench(&args),
        Command::Measure(args) => measure::measure(&args).map(|()| 0),
        Command::Decompose(args) => decompose::decompose(&args),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            // Not eprintln!: it panics when stderr is gone (a hung-up terminal).
            let _ = writeln!(std::io::stderr(), "sphgas: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
