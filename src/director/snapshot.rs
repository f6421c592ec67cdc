//! What the director publishes and what it starts with: the [`Snapshot`] the UI reads, its
//! shot options, preview and flight state, and the [`DirectorConfig`].

use std::sync::Arc;

use crate::core::flight::{MovePace, VehicleProfile};
use crate::core::framing::FramingTarget;
use crate::core::geometry::Side;
use crate::core::live::LiveMode;
use crate::core::model::{CameraPose, Scene};
use crate::core::plan::Plan;
use crate::core::projection::ScreenPoint;
use crate::core::shots::{ShotLibrary, ShotRequest, ShotType};

/// What the console starts with.
#[derive(Clone, Debug)]
pub struct DirectorConfig {
    pub scene: Scene,
    pub library: ShotLibrary,
    pub profile: VehicleProfile,
    /// Where the session's `.tlog` goes (without a record).
    pub tlog_dir: std::path::PathBuf,
    /// The session's record (`--session-dir`): its `vehicle.tlog` instead of one in
    /// `tlog_dir`, each tracker's bytes as received, and the event log of everything the
    /// director logs (each line, each warning, with its time).
    pub record: Option<crate::record::SessionFolder>,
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
    /// The composition's target for the framed point, what the framing error is measured
    /// against (DESIGN section 10).
    pub framing: Option<FramingTarget>,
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
    /// The shot it flies to (kept live on arrival where live shots are on).
    pub request: ShotRequest,
    pub framing: FramingTarget,
    /// Planned from the camera's motion (a live shot's setpoint), not from rest.
    pub from_motion: bool,
}

/// A live shot as the console shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveView {
    /// The shot flown to or kept.
    pub label: String,
    /// Still flying the move to it.
    pub moving: bool,
    pub mode: LiveMode,
    /// What the live shot says now (following, yielding, backing away, warning, hold).
    pub status: Option<String>,
    /// The status is a warning (a subject comes at the camera faster than it can back away).
    pub warning: bool,
    /// How often the move was planned again while it flew (the prediction changed).
    pub replans: usize,
}

/// Live shots and the framing error, for the console.
#[derive(Clone, Debug, Default)]
pub struct LiveSnapshot {
    /// Whether a move's shot is kept live when it arrives.
    pub enabled: bool,
    pub view: Option<LiveView>,
    /// The framing error (DESIGN section 10) of the shot flown to or kept, over the last
    /// seconds: (seconds since the stream started, frame widths).
    pub framing: Vec<(f64, f64)>,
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
    pub live: LiveSnapshot,
}
