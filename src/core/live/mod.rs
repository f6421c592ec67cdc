//! Live shots (DESIGN section 10): keeping a shot's composition while the subjects move, as a
//! camera operator would, and safely. Pure: no I/O, no clock; the adapters feed it the
//! subjects' tracked states at the stream rate and send what it returns.
//!
//! Owns: the operator's deadband and lead on each subject ([`anchor`]), aiming the framed
//! point at its target from wherever the camera is ([`aim`]), the smooth, limited following of
//! the re-composed pose ([`follow`]), the safety of every instant against moving, growing
//! spheres ([`safety`]) and the controller that ties them together, one tick at a time
//! ([`LiveController`]). Its parameters ([`LiveParams`]) are data in the vehicle profile's
//! `[live]` table.
//!
//! One tick: each subject's anchor follows its track only past the deadband while it stands
//! (sway and tracker noise move nothing) and exactly while it walks; the shot is re-composed
//! on the anchors carried `lead_s` ahead by the subjects' filtered velocities, on the session's
//! side of the line of action (which turns as the pair turns); the camera's reference follows
//! that pose with a jerk-limited triple-pole tracker fed forward with the pose's own velocity
//! (the lead); the view is aimed so that the framed point sits at its target from where the
//! reference is, within the cinematic yaw and gimbal rates. Where the limits cannot keep up,
//! size yields first (the camera lags, the aim keeps the placement), then placement (the aim
//! is rate-limited); the tick says so. Last, the safety filter: the stop the vehicle would
//! make from the new setpoint (the stream dying, or the director's BRAKE) must stay outside
//! every sphere moving with its subject's predicted velocity and growing with its speed
//! uncertainty; a setpoint that fails is bent towards an escape (away from the subjects and
//! up), and where no candidate passes, the tick says hold (BRAKE).

pub mod aim;
pub mod anchor;
mod controller;
pub mod follow;
pub mod safety;

pub use crate::core::flight::live_params::{LiveParams, YieldOrder};
pub use controller::{
    LiveController, LiveMode, LiveStatus, LiveTick, SubjectTrack, motion_allowance_m,
};
