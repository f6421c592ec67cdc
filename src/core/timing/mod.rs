//! Timing and flyability of a transition (paper sections 5 and 7.3, DESIGN sections 5 and 6):
//! the easing, the camera move in time with its derivatives, and the shortest duration that
//! keeps every vehicle and cinematic limit.
//!
//! Owns: the degree-9 smoothstep, the chain rule from the blend's `u` to time, yaw and gimbal
//! pitch with their rates, the duration bisection and the fixed-rate samples. Pure: no clock;
//! time is an argument.

pub mod duration;
pub mod easing;
pub mod trajectory;

pub use duration::{DEFAULT_RATE_HZ, TimedTrajectory, Timing, TimingError, time_move};
pub use trajectory::{CameraMove, MoveGeometry, TrajectorySample};
