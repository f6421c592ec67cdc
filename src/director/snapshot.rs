//! What the director publishes and what it starts with: the [`Snapshot`] the UI reads, its
//! shot options, preview and flight state, and the [`DirectorConfig`].

use std::sync::Arc;

use crate::core::flight::{MovePace, VehicleProfile};
use crate::core::geometry::Side;
use crate::core::model::{CameraPose, Scene};
use crate::core::plan::Plan;
use crate::core::projection::ScreenPoint;
use crate::core::shots::{ShotLibrary, ShotType};

/// What the console starts with.
#[derive(Clone, Debug)]
pub struct DirectorConfig {
    pub scene: Scene,
    pub library: ShotLibrary,
    pub profile: VehicleProfile,
    /// Where the session's `.tlog` goes.
    pub tlog_dir: std::path::PathBuf,
}

/// One shot the director can pick: its label ("internal Ana"), and the composed pose or why
/// there is none.
#[derive(Clone, Debug)]
pub struct ShotOption {
    pub label: String,
    pub shot: ShotType,
    pub primary: Option<usize>,
    pub pose: Result<CameraPose, String>,
    /// Where the shot puts its framed point (the primary's eyes, or the mean of both) on its
    /// frame.
    pub target: Option<ScreenPoint>,
}

/// A planned transition, shown before anything flies.
#[derive(Clone, Debug)]
pub struct Preview {
    pub label: String,
    /// The shot's target point on its frame.
    pub target: Option<ScreenPoint>,
    pub plan: Plan,
    /// The scene it was planned in (tracked subjects, spheres with the flight margin).
    pub planning_scene: Scene,
    pub side: Side,
    /// How it was timed: as a filmed move, or as repositioning (the vehicle's limits only).
    pub pace: MovePace,
}

/// Where the flight is.
#[derive(Clone, Debug, PartialEq)]
pub enum FlightState {
    /// Connecting to the vehicle and the trackers.
    Starting,
    Idle,
    Planning {
        label: String,
    },
    Flying {
        label: String,
        sent: usize,
        planned: usize,
        tracking_error_m: Option<f64>,
    },
    /// Abort-and-hold: BRAKE sent; `confirmed_ms` once the heartbeat shows it.
    Holding {
        confirmed_ms: Option<f64>,
    },
    /// A director action (take-off, landing, RTL) is under way.
    Acting {
        what: String,
    },
}

/// Everything the UI shows, published by the worker.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The subjects as tracked now (true spheres, grown by the trackers' uncertainty).
    pub scene: Scene,
    pub side: Option<Side>,
    pub shots: Vec<ShotOption>,
    pub preview: Option<Arc<Preview>>,
    pub flight: FlightState,
    /// The vehicle's camera in the world frame, when known.
    pub camera: Option<CameraPose>,
    /// Where the vehicle has been during the current or last transition.
    pub flown_m: Vec<crate::core::geometry::Vec3>,
    pub log: Vec<String>,
    /// The latest warnings, each with its number (counted from 1 since the start).
    pub warnings: Vec<(u64, String)>,
    /// How many warnings there have been.
    pub warnings_seen: u64,
}
