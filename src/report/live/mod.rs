//! The live-shot report (issue 15, "Measure it"): each scene script flown live for each shot
//! type with the simulated Solo, measured against the simulator's ground truth.
//!
//! The flights are `fly`'s own (`cli::report` flies them through `cli::fly::run_watched`, real
//! MAVLink and SBP on 127.0.0.1); this module gets every live tick as it was measured
//! ([`TickRecord`]: the controller's step time, the setpoint it commanded, the camera the
//! vehicle reported, the subjects' true poses) and turns them into figures. Files, one concern
//! each:
//! - `measure`: per tick, the framing error of DESIGN section 10 (the reported camera against
//!   the true framed point), the shot size in heads against the shot's, the clearance to the
//!   true spheres; per run, their summaries, the peak jerk, the yaw-rate reversals and the
//!   planning time's percentiles;
//! - `tables`: report.md's table (also printed) and each run's time-series CSV;
//! - `plots`: framing error and clearance against time (PNG, plotters).
//!
//! This file holds the records, the runs and [`write_outputs`].

pub mod measure;
pub mod plots;
pub mod tables;

use std::io;
use std::path::{Path, PathBuf};

use crate::core::framing::{FramingTarget, ReportedCamera};
use crate::core::live::LiveStatus;
use crate::core::shots::ShotType;
use crate::core::timing::TrajectorySample;
use crate::director::field::TrueSubject;
use crate::director::live::LiveObservation;
use crate::sim::SceneScript;

pub use measure::{RunSummary, TickMeasure, YAW_REVERSAL_RAD_S, measure_run};

/// One live tick as it was measured while flying.
#[derive(Clone, Debug)]
pub struct TickRecord {
    /// Seconds since the shot went live (and the script started).
    pub t_s: f64,
    /// The wall time of the controller's step, seconds.
    pub step_s: f64,
    pub status: LiveStatus,
    /// The setpoint the controller commanded.
    pub commanded: TrajectorySample,
    /// The shot's target on the frame, its field of view and aspect.
    pub framing: FramingTarget,
    /// The camera as the vehicle reported it, where it had.
    pub camera: Option<ReportedCamera>,
    /// The framed subject (`None`: the pair's midpoint).
    pub framed: Option<usize>,
    /// Where the subjects truly were, in scene order.
    pub truth: Vec<TrueSubject>,
}

impl TickRecord {
    /// The record of `observation`, with the subjects' truth at that moment.
    pub fn of(observation: &LiveObservation, truth: &[TrueSubject]) -> Self {
        Self {
            t_s: observation.t_s,
            step_s: observation.step_s,
            status: observation.tick.status.clone(),
            commanded: observation.tick.sample,
            framing: observation.tick.framing,
            camera: observation.camera,
            framed: observation.framed,
            truth: truth.to_vec(),
        }
    }
}

/// One flight: a script, a shot type, its live ticks and how it ended.
#[derive(Clone, Debug)]
pub struct Run {
    pub script: SceneScript,
    pub shot: ShotType,
    /// The live segment's ticks, oldest first.
    pub ticks: Vec<TickRecord>,
    /// Why the live segment stopped early (a hold, a guard), as `fly`'s live line says.
    pub stopped: Option<String>,
    pub measures: Vec<TickMeasure>,
    pub summary: RunSummary,
}

impl Run {
    /// The name of the run's files: `SCRIPT-SHOT`.
    pub fn name(&self) -> String {
        format!("{}-{}", self.script.as_str(), self.shot.as_str())
    }
}

/// The measured report.
#[derive(Clone, Debug)]
pub struct LiveReport {
    /// The scene file the runs were flown in, as named.
    pub scene: String,
    pub seed: u64,
    pub runs: Vec<Run>,
}

/// The figures, written after the runs' CSVs.
pub const FIGURES: [&str; 2] = ["framing-error.png", "clearance.png"];

/// Write report.md, a CSV per run and the plots into `dir` (created if need be); their paths.
pub fn write_outputs(report: &LiveReport, dir: &Path) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = vec![dir.join("report.md")];
    std::fs::write(&written[0], tables::markdown(report))?;
    for run in &report.runs {
        let path = dir.join(format!("{}.csv", run.name()));
        std::fs::write(&path, tables::run_csv(run))?;
        written.push(path);
    }
    let [framing, clearance] = FIGURES.map(|n| dir.join(n));
    plots::framing_error(report, &framing)?;
    plots::clearance(report, &clearance)?;
    written.extend([framing, clearance]);
    Ok(written)
}
