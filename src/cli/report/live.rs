//! `cinepilot report live`: each scene script flown live for each shot type, the way
//! `fly --takeoff 3 --reposition --to SHOT --live --script SCRIPT` flies it (the simulated Solo
//! over MAVLink and the simulated trackers over SBP, on 127.0.0.1: `fly`'s own code, through
//! [`fly::run_watched`]), every live tick recorded with the subjects' truth, then measured by
//! [`crate::report::live`]. Checks the arguments, flies the runs one after another (in real
//! time: each lasts its take-off, its move and its script), writes report.md, a CSV per run and
//! the plots into `--out` (the flights' tlogs in `--out`/tlogs), and prints the table.

use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, PoisonError};

use clap::Args;

use super::{check_out, print_report};
use crate::cli::fly::{self, FlyArgs, LiveWatch, script_camera_m};
use crate::cli::shot::parse_shot_type;
use crate::cli::{CliError, bundled_scene_path};
use crate::core::model::Scene;
use crate::core::shots::{ShotLibrary, ShotType};
use crate::director::field::DEFAULT_SEED;
use crate::files::load_scene;
use crate::report::live::{self, LiveReport, Run, TickRecord, measure_run};
use crate::sim::SceneScript;

/// The take-off height of every run, metres (as the README's `fly --live` example).
const TAKEOFF_M: f64 = 3.0;
/// How long a shot stays live after its script has ended, by default, seconds.
const TAIL_S: f64 = 3.0;

#[derive(Debug, Args)]
pub struct LiveArgs {
    /// The scene scripts to fly, comma-separated (default: all six).
    #[arg(long, value_delimiter = ',', value_name = "NAME,...")]
    pub scripts: Vec<SceneScript>,
    /// The shot types to keep live, comma-separated (`--shots` is the global shot library).
    #[arg(long, value_delimiter = ',', value_name = "SHOT,...", value_parser = parse_shot_type,
          default_values = ["apex", "close-apex"])]
    pub shot_types: Vec<ShotType>,
    /// The scene the scripts move the subjects of (default: the bundled selfie pair).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// How long each shot stays live, seconds (default: its script's length and 3 s more).
    #[arg(long, value_name = "S")]
    pub hold: Option<f64>,
    /// The seed of the simulated Solo's and trackers' noise.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "target/report/live", value_name = "DIR")]
    pub out: PathBuf,
}

/// The scripts to fly: those named, or all.
fn scripts_of(args: &LiveArgs) -> Vec<SceneScript> {
    if args.scripts.is_empty() {
        SceneScript::ALL.to_vec()
    } else {
        args.scripts.clone()
    }
}

/// Check the arguments that clap cannot.
fn check(args: &LiveArgs) -> Result<(), CliError> {
    if let Some(h) = args.hold
        && !(h.is_finite() && h > 0.0)
    {
        return Err(CliError::BadInput(format!(
            "--hold: {h} is not a number of seconds above 0"
        )));
    }
    if args.shot_types.is_empty() {
        return Err(CliError::BadInput(
            "--shot-types: at least one shot type".into(),
        ));
    }
    check_out(&args.out)
}

/// `fly`'s arguments for one run.
fn fly_args(
    args: &LiveArgs,
    scene: PathBuf,
    script: SceneScript,
    shot: ShotType,
    hold_s: f64,
) -> FlyArgs {
    FlyArgs {
        vehicle: None,
        scene,
        to: vec![(shot, None)],
        primary: None,
        takeoff: Some(TAKEOFF_M),
        ready_timeout: 120.0,
        vehicle_profile: None,
        base: None,
        config: None,
        tlog_dir: Some(args.out.join("tlogs")),
        session_dir: None,
        reposition: true,
        signing_key: None,
        require_signed: false,
        live: true,
        hold: Some(hold_s),
        script: Some(script),
        seed: args.seed,
    }
}

/// Why the live segment stopped, from `fly`'s live line (`None`: it ran its hold).
fn stopped_of(lines: &[u8]) -> Option<String> {
    String::from_utf8_lossy(lines)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|v| v.get("live").is_some())
        .map_or(Some("never went live".into()), |v| {
            v["stopped"].as_str().map(str::to_owned)
        })
}

/// Fly `script` with `shot` live and measure it.
fn fly_run(
    args: &LiveArgs,
    scene_path: &std::path::Path,
    scene: &Scene,
    library: &ShotLibrary,
    script: SceneScript,
    shot: ShotType,
) -> Result<Run, CliError> {
    let hold_s = match args.hold {
        Some(h) => h,
        None => script.duration_s(scene, script_camera_m(scene, library, shot)?) + TAIL_S,
    };
    eprintln!(
        "report live: {} with {} live for {hold_s:.1} s",
        script.as_str(),
        shot.as_str()
    );
    let records = Arc::new(Mutex::new(Vec::new()));
    let sink = records.clone();
    let watch: LiveWatch = Box::new(move |observation, truth| {
        if let Some(truth) = truth {
            let record = TickRecord::of(observation, truth);
            sink.lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push(record);
        }
    });
    let mut lines = Vec::new();
    let flown = fly::run_watched(
        &fly_args(args, scene_path.to_path_buf(), script, shot, hold_s),
        library,
        &mut lines,
        watch,
    );
    let stopped = match flown {
        Ok(()) => stopped_of(&lines),
        Err(e) => Some(format!("fly failed: {e}")),
    };
    let ticks = std::mem::take(&mut *records.lock().unwrap_or_else(PoisonError::into_inner));
    Ok(measure_run(script, shot, ticks, stopped, scene, library))
}

pub(super) fn run(
    args: &LiveArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    check(args)?;
    let scene_path = args
        .scene
        .clone()
        .unwrap_or_else(|| bundled_scene_path().with_file_name("selfie-pair.toml"));
    let scene = load_scene(&scene_path)?;
    let mut runs = Vec::new();
    for script in scripts_of(args) {
        for &shot in &args.shot_types {
            runs.push(fly_run(args, &scene_path, &scene, library, script, shot)?);
        }
    }
    let report = LiveReport {
        scene: scene_path.display().to_string(),
        seed: args.seed,
        runs,
    };
    let written = live::write_outputs(&report, &args.out)?;
    print_report(out, &live::tables::markdown(&report), &written)
}
