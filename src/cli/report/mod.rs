//! `cinepilot report`: the evaluations in simulation. `report tracking` is the paper's
//! tracking evaluation (Table 1 and the world- and screen-space error figure): it checks the
//! arguments, loads the bundled dance-duet scene (the subjects' templates) and the shot
//! library, runs [`crate::report::tracking`], writes report.md, the CSVs and the PNGs into
//! `--out`, and prints the tables; deterministic for a given `--seed`. `report live` (the
//! [`live`] module) flies the live shots on scripted motion and measures them.

mod live;

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};

use crate::cli::{CliError, bundled_scene_path};
use crate::core::shots::ShotLibrary;
use crate::files::load_scene;
use crate::report::tracking::{self, ReportConfig};

#[derive(Debug, Args)]
pub struct ReportArgs {
    #[command(subcommand)]
    pub report: ReportKind,
}

#[derive(Debug, Subcommand)]
pub enum ReportKind {
    /// Table 1 (stationary noise, loop closure) and the screen-space experiment, both
    /// receiver profiles, in simulation.
    Tracking(TrackingArgs),
    /// Live shots on scripted motion with the simulated Solo: framing error, shot size,
    /// clearance to the true spheres, jerk, yaw-rate reversals and planning time per script
    /// and shot type.
    Live(live::LiveArgs),
}

#[derive(Debug, Args)]
pub struct TrackingArgs {
    /// Trials per profile for each Table 1 experiment.
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub trials: usize,
    /// Length of each stationary trial, minutes.
    #[arg(long, default_value_t = 5.0, value_name = "MIN")]
    pub trial_minutes: f64,
    /// How long each loop-closure pattern walks before heading home, seconds.
    #[arg(long, default_value_t = 60.0, value_name = "S")]
    pub loop_seconds: f64,
    /// Length of the screen-space session, minutes.
    #[arg(long, default_value_t = 8.0, value_name = "MIN")]
    pub minutes: f64,
    /// Seed of every simulated receiver and motion.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "target/report/tracking", value_name = "DIR")]
    pub out: PathBuf,
}

/// `v`, when it is a finite number of at least `min` (itself positive).
fn at_least(name: &str, v: f64, min: f64, unit: &str) -> Result<f64, CliError> {
    if v.is_finite() && v >= min {
        Ok(v)
    } else {
        let least = format!("{min:.3}");
        let least = least.trim_end_matches('0').trim_end_matches('.');
        Err(CliError::BadInput(format!(
            "--{name}: {v} is not a number of {unit} of at least {least}"
        )))
    }
}

/// The report's configuration from the arguments, or why they are unusable.
pub fn config_of(args: &TrackingArgs) -> Result<ReportConfig, CliError> {
    let mut config = ReportConfig::paper(args.seed);
    if args.trials == 0 {
        return Err(CliError::BadInput(
            "--trials: at least one trial is needed".into(),
        ));
    }
    config.table1.trials = args.trials;
    // At least a second (ten epochs) per trial, after whatever is left out at its start.
    let min_trial_minutes = (config.table1.skip_s + 1.0) / 60.0;
    config.table1.trial_s = 60.0
        * at_least(
            "trial-minutes",
            args.trial_minutes,
            min_trial_minutes,
            "minutes",
        )?;
    config.table1.loop_walk_s = at_least("loop-seconds", args.loop_seconds, 1.0, "seconds")?;
    // At least one planned shot.
    let min_minutes = config.screen.shot_interval_s / 60.0;
    config.screen.duration_s = 60.0 * at_least("minutes", args.minutes, min_minutes, "minutes")?;
    Ok(config)
}

pub(super) fn run(
    args: &ReportArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    match &args.report {
        ReportKind::Tracking(t) => run_tracking(t, library, out),
        ReportKind::Live(l) => live::run(l, library, out),
    }
}

fn run_tracking(
    args: &TrackingArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    let config = config_of(args)?;
    check_out(&args.out)?;
    let scene = load_scene(&bundled_scene_path())?;
    let report = tracking::run(&config, &scene, library);
    let written = tracking::write_outputs(&report, &args.out)?;
    print_report(out, &tracking::tables::markdown(&report), &written)
}

/// `--out` is a folder, or nothing yet.
fn check_out(dir: &Path) -> Result<(), CliError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::BadInput(format!(
            "--out: {} exists and is not a folder",
            dir.display()
        )));
    }
    Ok(())
}

/// Print a report's tables and the files it wrote.
fn print_report(out: &mut impl Write, markdown: &str, written: &[PathBuf]) -> Result<(), CliError> {
    out.write_all(markdown.as_bytes())?;
    writeln!(out)?;
    for path in written {
        writeln!(out, "wrote {}", path.display())?;
    }
    Ok(())
}
