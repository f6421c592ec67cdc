//! `cinepilot` with no subcommand (or `cinepilot console`): the director console on the
//! built-in simulated field, or on a configured one (`--config`, `--vehicle`).

use std::path::PathBuf;

use clap::Args;

use crate::cli::{CliError, bundled_scene_path};
use crate::console::RunOptions;
use crate::console::settings::Endpoints;
use crate::core::shots::ShotLibrary;
use crate::director::DirectorConfig;
use crate::files::{default_vehicle_path, load_scene, load_vehicle};

#[derive(Debug, Default, Args)]
pub struct ConsoleArgs {
    /// The scene whose subjects the simulated trackers stand in for (default: the bundled
    /// dance duet).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Vehicle profile (default assets/vehicles/solo.toml).
    #[arg(long = "vehicle-profile", value_name = "FILE")]
    pub vehicle_profile: Option<PathBuf>,
    /// Where the session's .tlog goes (default: tlogs in the platform's data directory,
    /// ~/.local/share/cinepilot/tlogs on Linux).
    #[arg(long, value_name = "DIR")]
    pub tlog_dir: Option<PathBuf>,
    /// Keep the session's record in this folder (made if need be): the .tlog as vehicle.tlog
    /// (instead of in --tlog-dir), each tracker's bytes as received (trackers/NAME.sbp) and the
    /// event log (events.jsonl: every line of the director's log, every warning, timed).
    #[arg(long, value_name = "DIR")]
    pub session_dir: Option<PathBuf>,
    /// A field configuration: real trackers (and the base station as the ENU origin). Without
    /// --vehicle the simulated Solo flies among them.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// The vehicle: `udpin:0.0.0.0:14550` (a Solo), `tcpout:127.0.0.1:5760` (ArduCopter
    /// SITL), `udpout:HOST:PORT` or `serial:DEV:BAUD`. Without --config the subjects stand
    /// where the scene puts them.
    #[arg(long, value_name = "URL")]
    pub vehicle: Option<String>,
    /// Measure the console's frame rate for this many seconds after a warm-up, print it, and
    /// close.
    #[arg(long, value_name = "SECONDS")]
    pub measure_frames: Option<f64>,
    /// Save a PNG screenshot of the window once it has warmed up (and the --preview plays),
    /// then close.
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// Preview shot N (its number on the shot panel, 1-9) as soon as it can be composed, and
    /// play the preview.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=9))]
    pub preview: Option<u8>,
}

pub fn run(args: &ConsoleArgs, library: &ShotLibrary) -> Result<(), CliError> {
    let scene_path = args.scene.clone().unwrap_or_else(bundled_scene_path);
    let config = DirectorConfig {
        scene: load_scene(&scene_path)?,
        library: library.clone(),
        profile: load_vehicle(
            &args
                .vehicle_profile
                .clone()
                .unwrap_or_else(default_vehicle_path),
        )?,
        tlog_dir: tlog_dir(args.tlog_dir.as_ref())?,
        record: args
            .session_dir
            .as_deref()
            .map(crate::record::SessionFolder::at)
            .transpose()
            .map_err(|e| {
                CliError::BadInput(format!("--session-dir: cannot keep the session there: {e}"))
            })?,
    };
    if let Some(s) = args.measure_frames
        && !(s.is_finite() && s > 0.0 && s <= 600.0)
    {
        return Err(CliError::BadInput(format!(
            "--measure-frames: {s} is not a number of seconds from 0 to 600"
        )));
    }
    if let Some(path) = &args.config {
        // Check it now, so a bad file is an error before any window opens.
        crate::files::load_field_config(path)?;
    }
    let endpoints = (args.config.is_some() || args.vehicle.is_some()).then(|| Endpoints {
        field_config: args
            .config
            .as_ref()
            .map_or_else(String::new, |p| p.display().to_string()),
        vehicle: args.vehicle.clone().unwrap_or_default(),
    });
    if let Some(url) = &args.vehicle {
        crate::link::LinkUrl::parse(url)
            .map_err(|e| CliError::BadInput(format!("--vehicle: {e}")))?;
    }
    let options = RunOptions {
        endpoints,
        measure_frames_s: args.measure_frames,
        screenshot: args.screenshot.clone(),
        preview: args.preview.map(|n| usize::from(n) - 1),
    };
    crate::console::run(config, options).map_err(CliError::NoSafeResult)
}

/// The folder the command line names (`--tlog-dir`), or the default in the platform's data
/// directory ([`default_tlog_dir`](crate::director::default_tlog_dir)); shared with `fly`.
pub fn tlog_dir(given: Option<&PathBuf>) -> Result<PathBuf, CliError> {
    match given {
        Some(dir) if dir.as_os_str().is_empty() => {
            Err(CliError::BadInput("--tlog-dir: the folder is empty".into()))
        }
        Some(dir) => Ok(dir.clone()),
        None => crate::director::default_tlog_dir().map_err(CliError::BadInput),
    }
}
