//! Timing and flyability of a transition (paper sections 5 and 7.3, DESIGN sections 5, 6 and 9):
//! the easing, the camera move in time with its derivatives, and the shortest duration that
//! keeps every vehicle and cinematic limit and the link-loss rule (every sample's drift-and-brake
//! segment outside every safety sphere).
//!
//! Owns: the degree-9 smoothstep, the chain rule from the blend's `u` to time, yaw and gimbal
//! pitch with their rates, the duration search and the fixed-rate samples. Pure: no clock;
//! time is an argument.

pub mod duration;
pub mod easing;
pub mod trajectory;

pub use duration::{
    DEFAULT_RATE_HZ, TimedTrajectory, Timing, TimingError, commanded, time_move, time_move_around,
};
pub use trajectory::{CameraMove, MoveGeometry, TrajectorySample, ViewAngles};
