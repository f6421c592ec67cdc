//! The director's session, without the UI: what `cinepilot fly` and the console both do.
//!
//! Owns: the flight margin and planning settings for flight, the planning scene around tracked
//! subjects (`subjects`), the vehicle's camera pose (`pose`), the built-in simulated field
//! (`field`: a simulated Solo and a simulated Piksi per subject on loopback), and the
//! [`Director`] (`service`, with its `worker` thread and the `snapshot` types it publishes):
//! composing the shots, planning previews, flying them with their guards and running the
//! director's explicit actions, publishing a wait-free [`Snapshot`] for the UI; abort-and-hold
//! never waits for the worker; and where the session's files go by default
//! ([`default_tlog_dir`]).

pub mod field;
pub mod live;
pub mod pose;
pub mod service;
pub mod snapshot;
pub mod subjects;
mod worker;

pub use service::Director;
pub use snapshot::{
    DirectorConfig, FlightState, LiveSnapshot, LiveView, Preview, ShotOption, Snapshot,
};

use std::path::PathBuf;

use crate::core::flight::VehicleProfile;
use crate::core::plan::PlanSettings;

/// Shots and plans keep this much further from every subject than its d_min, metres: the
/// vehicle follows its setpoints to within centimetres in calm air (0.1 m with acceleration
/// feed-forward, as measured on ArduCopter SITL) and gusts add more, so a plan that grazes a
/// sphere would be flown a little inside it.
pub const FLIGHT_MARGIN_M: f64 = 0.3;

/// Planning settings for flight: setpoints at the profile's rate, and the link-loss excursion
/// kept out of the true spheres (the planning spheres are grown by [`FLIGHT_MARGIN_M`]).
pub fn flight_plan_settings(profile: &VehicleProfile) -> PlanSettings {
    PlanSettings {
        rate_hz: profile.link.setpoint_rate_hz,
        rest_point_allowance_m: FLIGHT_MARGIN_M,
        ..PlanSettings::default()
    }
}

/// The default folder for the sessions' `.tlog`s: `tlogs` in the platform's data directory for
/// cinepilot (`$XDG_DATA_HOME/cinepilot`, by default `~/.local/share/cinepilot`, on Linux;
/// `~/Library/Application Support/cinepilot` on macOS; `%APPDATA%\cinepilot\data` on
/// Windows), where eframe keeps the console's settings too. An error where the platform gives
/// no home directory.
pub fn default_tlog_dir() -> Result<PathBuf, String> {
    directories::ProjectDirs::from("", "", "cinepilot")
        .map(|dirs| dirs.data_dir().join("tlogs"))
        .ok_or_else(|| {
            "no home directory to keep the tlogs in: give a folder with --tlog-dir DIR".into()
        })
}
