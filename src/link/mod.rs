//! The vehicle link (DESIGN section 9): MAVLink 2 to an ArduCopter vehicle (the 3DR Solo, or
//! ArduCopter's SITL) with the `mavlink` crate's ardupilotmega dialect.
//!
//! Owns: connection strings and sockets (`connection`), framing inbound bytes with counts
//! (`frame`), telemetry logs (`tlog`), the vehicle's state from its telemetry (`vehicle`),
//! trajectory samples as setpoints (`setpoint`), and the live session: reader, heartbeat,
//! commands retried until acknowledged, mode changes confirmed by the heartbeat, parameters
//! confirmed by PARAM_VALUE, and BRAKE (`session`); the director's actions on it (telemetry
//! rates, GUID_TIMEOUT, waiting until the vehicle can arm, arming, take-off, landing, RTL:
//! `actions`) and what arming waits for (`readiness`); streaming a timed trajectory at a steady
//! rate with its guard, jitter and tracking error, and abort-and-hold (`stream`); the guards
//! that stop a stream: lost link, geofence (now or predicted), stale trackers (`guards`);
//! MAVLink 2 signing (`signing`).

pub mod actions;
pub mod connection;
pub mod frame;
pub mod guards;
pub mod readiness;
pub mod session;
pub mod setpoint;
pub mod settle;
pub mod signing;
pub mod stream;
pub mod tlog;
pub mod vehicle;

pub use actions::TakeOffTimeouts;
pub use connection::LinkUrl;
pub use frame::{Frame, LinkStats, MavFramer, encode_v2};
pub use guards::{FENCE_HORIZON_S, all_of, fence_guard, flight_guards, link_guard, tracker_guard};
pub use readiness::{Missing, Readiness};
pub use session::{LinkError, LinkEvent, Session, SessionSettings};
pub use settle::{SettleTolerance, Settled, settle};
pub use stream::{
    AbortHandle, Guard, GuardTick, SetpointSource, Stream, StreamProgress, StreamReport,
    StreamSettings, abort_and_hold,
};
pub use tlog::{TlogCounts, TlogRecord, TlogWriter, read_tlog};
pub use vehicle::{CopterMode, VehicleState};
