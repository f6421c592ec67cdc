//! Flight limits (DESIGN section 6): what a camera trajectory asks of the vehicle, and whether
//! the vehicle can give it.
//!
//! Owns: the differential-flatness map from a C4 position trajectory's derivatives to thrust,
//! tilt, thrust-to-weight and roll/pitch body rate ([`flatness`]), link-loss safety (where the
//! vehicle comes to rest if the setpoint stream dies, kept out of every safety sphere:
//! [`link_loss`]), the link's settings ([`link_profile`]), how live shots follow moving subjects
//! ([`live_params`]), and the vehicle profile with its named
//! limits and the per-sample check of every limit ([`profile`]). Pure: reading a profile from disk is
//! `files::vehicle_file`'s job, choosing a duration from these checks is the timing layer's.

pub mod flatness;
pub mod link_loss;
pub mod link_profile;
pub mod live_params;
pub mod profile;

pub use flatness::{Effort, FlatOutput, GRAVITY_M_S2, effort};
pub use link_profile::{GimbalProtocol, LinkProfile};
pub use profile::{FlightSample, LIMIT_COUNT, Limit, MovePace, VehicleProfile, limit_usage};
