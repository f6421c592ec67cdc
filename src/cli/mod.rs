//! The `cinepilot` subcommands: argument types, dispatch and the error kinds that become exit
//! statuses in `main`.
//!
//! Owns the output formats of DESIGN section 7. Each subcommand loads its inputs through
//! `files`, calls the pure `core`, and writes to the given writer, so tests can run it in-process
//! as well as through the real binary.

mod console;
mod fly;
mod report;
mod shot;
mod sim;
mod table;
mod track;
mod transition;

use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::files::{FileError, default_shots_path, load_shot_library};

pub use console::ConsoleArgs;
pub use fly::FlyArgs;
pub use report::{ReportArgs, ReportKind};
pub use shot::ShotArgs;
pub use sim::SimArgs;
pub use track::TrackArgs;
pub use transition::TransitionArgs;

/// Director console for autonomous drone cinematography.
///
/// With no subcommand, opens the director console on the built-in simulator (simulated Solo and
/// Piksi trackers on 127.0.0.1).
#[derive(Debug, Parser)]
#[command(name = "cinepilot", version, about)]
pub struct Args {
    /// Shot library to use instead of assets/shots.toml.
    #[arg(long, global = true, value_name = "FILE")]
    pub shots: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open the director console on the built-in simulator (the default).
    Console(ConsoleArgs),
    /// Compose every canonical shot of the bundled dance-duet scene and print a table of poses,
    /// crops and clearances.
    Table,
    /// Compose a canonical shot (or every shot, with --all) of a scene.
    Shot(ShotArgs),
    /// Solve one blend problem (--problem), or plan a timed shot-to-shot transition (--scene
    /// --from --to), and print it as JSON.
    Transition(TransitionArgs),
    /// Track Piksi receivers (--source URL or --config FILE) and print each filtered state as
    /// JSON, then a summary of the streams.
    Track(TrackArgs),
    /// Fly shot to shot: connect (or start the simulated Solo), plan from the vehicle's pose,
    /// stream each transition, report tracking; Ctrl-C is abort-and-hold.
    Fly(FlyArgs),
    /// Run simulated field hardware on loopback (a Piksi tracker sending SBP over UDP).
    Sim(SimArgs),
    /// Reproduce the paper's evaluations in simulation (`report tracking`: Table 1 and the
    /// screen-space error figure; `report live`: live shots on scripted motion) into --out,
    /// printing the tables.
    Report(ReportArgs),
}

/// Why a command failed, by exit status.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file or argument is malformed (exit 2).
    #[error("{0}")]
    BadInput(String),
    /// The input is fine but no safe result exists (exit 3).
    #[error("{0}")]
    NoSafeResult(String),
    /// Writing the output failed (exit 1).
    #[error("cannot write the output: {0}")]
    Output(#[from] std::io::Error),
}

impl CliError {
    pub fn exit_status(&self) -> u8 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::NoSafeResult(_) => 3,
            CliError::Output(_) => 1,
        }
    }
}

impl From<FileError> for CliError {
    fn from(e: FileError) -> Self {
        CliError::BadInput(e.to_string())
    }
}

/// The bundled scene: what `cinepilot table` composes and the console's simulator stands up.
pub fn bundled_scene_path() -> PathBuf {
    default_shots_path()
        .with_file_name("scenes")
        .join("dance-duet.toml")
}

/// The session's log file of `args`, where it keeps a record (`fly --session-dir`).
pub fn log_file(args: &Args) -> Option<PathBuf> {
    match &args.command {
        Some(Command::Fly(f)) => f.session_dir.as_deref(),
        Some(Command::Console(c)) => c.session_dir.as_deref(),
        _ => None,
    }
    .map(|dir| crate::record::SessionFolder::unmade(dir).log_path())
}

/// Run `args`, writing results to `out`.
pub fn run(args: Args, out: &mut impl Write) -> Result<(), CliError> {
    let shots_path = args.shots.clone().unwrap_or_else(default_shots_path);
    let library = load_shot_library(&shots_path)?;
    match args.command {
        Some(Command::Shot(shot_args)) => shot::run(&shot_args, &library, out),
        Some(Command::Transition(t)) => transition::run(&t, &library, out),
        Some(Command::Track(t)) => track::run(&t, out),
        Some(Command::Sim(s)) => sim::run(&s, out),
        Some(Command::Fly(f)) => fly::run(&f, &library, out),
        Some(Command::Report(r)) => report::run(&r, &library, out),
        Some(Command::Table) => table::run_bundled(&bundled_scene_path(), &library, out),
        Some(Command::Console(c)) => console::run(&c, &library),
        None => console::run(&ConsoleArgs::default(), &library),
    }
}
