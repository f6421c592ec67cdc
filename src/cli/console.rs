//! `cinepilot` with no subcommand (or `cinepilot console`): the director console on the
//! built-in simulated field.

use std::path::PathBuf;

use clap::Args;

use crate::cli::{CliError, bundled_scene_path};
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
    /// Where the session's .tlog goes.
    #[arg(long, value_name = "DIR", default_value = "tlogs")]
    pub tlog_dir: PathBuf,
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
        tlog_dir: if args.tlog_dir.as_os_str().is_empty() {
            PathBuf::from("tlogs")
        } else {
            args.tlog_dir.clone()
        },
    };
    crate::console::run(config).map_err(CliError::NoSafeResult)
}
