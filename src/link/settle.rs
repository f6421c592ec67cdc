//! Waiting for the vehicle to come to rest on a point (the end of a move, the take-off height)
//! before the next move is planned from where it is: a vehicle still converging on its last
//! setpoint (ArduCopter overshoots a stop by a few tenths of a metre and returns at a few
//! cm/s) would otherwise start the next move moving, and off its plan.

use std::time::{Duration, Instant};

use crate::core::geometry::Vec3;
use crate::link::session::Session;
use crate::link::setpoint::WorldFrame;

/// When the vehicle counts as at rest on its point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettleTolerance {
    pub within_m: f64,
    pub below_m_s: f64,
}

impl Default for SettleTolerance {
    fn default() -> Self {
        Self {
            within_m: 0.05,
            below_m_s: 0.05,
        }
    }
}

/// How the wait ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settled {
    pub settled: bool,
    pub waited_s: f64,
    /// The last reported distance to the point and speed.
    pub off_m: f64,
    pub speed_m_s: f64,
}

/// Wait (at most `timeout`) until the vehicle's reported position is within the tolerance of
/// `point_m` and its speed below it; `stop` ends the wait early (an abort).
pub fn settle(
    session: &Session,
    world: &WorldFrame,
    point_m: &Vec3,
    tolerance: SettleTolerance,
    timeout: Duration,
    stop: impl Fn() -> bool,
) -> Settled {
    let started = Instant::now();
    let mut last = (f64::INFINITY, f64::INFINITY);
    loop {
        if let Some((position_m, velocity_m_s, _)) = world.vehicle_m(&session.state()) {
            last = ((position_m - point_m).norm(), velocity_m_s.norm());
        }
        let settled = last.0 <= tolerance.within_m && last.1 <= tolerance.below_m_s;
        let waited = started.elapsed();
        if settled || waited >= timeout || stop() {
            return Settled {
                settled,
                waited_s: waited.as_secs_f64(),
                off_m: last.0,
                speed_m_s: last.1,
            };
        }
        session.wait_for_news((timeout - waited).min(Duration::from_millis(100)));
    }
}
