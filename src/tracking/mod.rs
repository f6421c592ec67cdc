//! Tracking (DESIGN section 8): Piksi SBP streams from the subjects' helmets and the drone.
//!
//! Owns: decoding SBP (our framing, the `sbp` crate's payloads) with counts; fix modes and WGS84
//! to ENU; IMU scaling; gathering navigation epochs; each tracker's estimator (the core's
//! Kalman and attitude filters fed by the messages); and the service's threads and bounded
//! events. An adapter around the core: bytes and messages in, tracked states out.

pub mod decode;
pub mod epoch;
pub mod events;
pub mod fix;
pub mod imu;
pub mod scene;
pub mod service;
pub mod source;
pub mod tracker;

pub use decode::{StreamStats, decode_all, type_name};
pub use events::{Delivery, EVENTS_KEPT, TrackingEvent};
pub use fix::{FixMode, GeodeticOrigin, ned_to_enu};
pub use scene::{UNCERTAINTY_SIGMAS, tracked_subject};
pub use service::{LinkState, TrackerSnapshot, TrackerSpec, TrackingHub, Waker};
pub use source::{Pace, Source};
pub use tracker::{TrackedState, Tracker, TrackerSettings};
