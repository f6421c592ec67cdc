//! The vehicle link (DESIGN section 9): MAVLink 2 to an ArduCopter vehicle (the 3DR Solo, or
//! ArduCopter's SITL) with the `mavlink` crate's ardupilotmega dialect.
//!
//! Owns, so far: framing inbound bytes with counts (`frame`) and telemetry logs (`tlog`).
//! Connection, vehicle state, commands, setpoint streaming and abort-and-hold follow (issue 5).

pub mod frame;
pub mod tlog;

pub use frame::{Frame, LinkStats, MavFramer, encode_v2};
pub use tlog::{TlogCounts, TlogRecord, TlogWriter, read_tlog};
