//! A simulated 3DR Solo (issue 5): ArduCopter's behaviour, for what cinepilot uses of it, over
//! MAVLink 2 on loopback, with the ground truth beside it.
//!
//! Files, one concern each. The pure core (time is an argument, no I/O):
//! - `dynamics`: the body (point mass, lagged thrust vector, drag against the wind, ground);
//! - `control`: the position controller (ArduCopter's kinematic shaping, then position P and
//!   velocity PI with acceleration feed-forward) and the thrust and tilt limits;
//! - `wind`: mean wind plus seeded Gauss-Markov gusts;
//! - `battery`, `gimbal`: the pack's drain and voltage; the gimbal's rate-limited tilt;
//! - `modes`, `guided`, `autopilot`, `rtl`, `safety`: the flight modes, GUIDED's setpoints and
//!   GUID_TIMEOUT, the state machine (arming, takeoff, BRAKE, LOITER, LAND), RTL's phases, and
//!   the land detector, auto-disarm and failsafes;
//! - `params`: the ArduCopter parameters it reads, settable over MAVLink;
//! - `vehicle`: [`SimSolo`], which steps all of the above at 400 Hz, and [`SoloTruth`];
//! - MAVLink at the boundary: `frames` (ENU <-> NED and WGS84), `setpoints`
//!   (SET_POSITION_TARGET_* decoding), `commands` (COMMAND_LONG / COMMAND_INT and their ACKs),
//!   `handlers` ([`SimSolo::handle`]), `messages` (what it sends), `telemetry` (when);
//! - `config`: [`SoloConfig`] and its defaults.
//!
//! And the I/O: `server` ([`SoloServer`], the `sim-solo` thread on a loopback UDP socket) and
//! `onboard_piksi` (the simulated Piksi the drone carries, following its true pose).

pub mod autopilot;
pub mod battery;
pub mod commands;
pub mod config;
pub mod control;
pub mod dynamics;
pub mod frames;
pub mod gimbal;
pub mod guided;
pub mod handlers;
pub mod messages;
pub mod modes;
pub mod onboard_piksi;
pub mod params;
pub mod rtl;
pub mod safety;
#[cfg(test)]
mod scenarios;
pub mod server;
pub mod setpoints;
pub mod telemetry;
pub mod vehicle;
pub mod wind;

pub use autopilot::{FORCE_ARM, FORCE_DISARM};
pub use config::{
    BootTimes, DEFAULT_GCS_PORT, DEFAULT_HOME, SoloConfig, SoloPiksiConfig, solo_profile,
};
pub use control::Gains;
pub use dynamics::Airframe;
pub use modes::FlightMode;
pub use params::{Param, Params};
pub use server::{SoloControl, SoloServer, SoloStats};
pub use telemetry::{Stream, TelemetryKind};
pub use vehicle::{PHYSICS_DT_S, SimSolo, SoloTruth};
pub use wind::WindConfig;
