//! A simulated Piksi Multi on a subject's helmet (issue 4): the SBP stream a real receiver
//! sends, with the errors of the paper's Table 1, and the ground truth beside it.
//!
//! Files, one concern each:
//! - `generator`: [`SimPiksi`], the pure seeded generator (schedule, fix modes, forcing and
//!   recovery) and its [`PiksiConfig`];
//! - `motion`: the motion scripts (standing, swaying, walking, head turn, interactive, and
//!   external: following pose samples pushed in, as a simulated vehicle carrying it does);
//! - `path`: the path script, a unicycle walker through a list of legs, started on command;
//! - `jet`: values with their first and second derivatives, so scripts, velocities and IMU
//!   readings agree;
//! - `truth`: the [`Truth`] at an instant (head, antenna, attitude, body rate, specific force);
//! - `noise`: the [`NoiseProfile`]s and their Gauss-Markov error processes (the numbers and
//!   why are in its doc);
//! - `imu`: the IMU's ranges, errors and counts;
//! - `messages`: the SBP messages and their field encodings;
//! - `link`: packet loss and extra delay;
//! - `udp`: [`PiksiEmitter`], the thread that paces the generator to the wall clock and sends
//!   datagrams to loopback, with its [`PiksiControl`].

pub mod generator;
pub mod imu;
pub mod jet;
pub mod link;
pub mod messages;
pub mod motion;
pub mod noise;
pub mod path;
pub mod truth;
pub mod udp;

use std::net::SocketAddr;

pub use generator::{FixRequest, PiksiConfig, SimPiksi};
pub use imu::{ImuConfig, ImuNoise};
pub use link::LinkImpairment;
pub use messages::{EpochStyle, NavMessage};
pub use motion::{EYE_HEIGHT_M, Motion, MotionScript, MotionTarget, PoseSample};
pub use noise::{AxisNoise, CEP95_OVER_SIGMA, ModeNoise, NoiseProfile};
pub use path::{PathLeg, PathScript};
pub use truth::{GRAVITY_M_S2, Truth};
pub use udp::{EmitterStats, PiksiControl, PiksiEmitter};

/// What can go wrong setting up or steering a simulated receiver.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("the simulator sends only to loopback (127.0.0.1), not to {0}")]
    NotLoopback(SocketAddr),
    #[error("only an interactive motion script takes a target")]
    NotInteractive,
    #[error("only an external motion script takes pose samples")]
    NotExternal,
    #[error("only a path motion script can be started")]
    NotPath,
    #[error("simulator socket or thread: {0}")]
    Io(#[from] std::io::Error),
}
