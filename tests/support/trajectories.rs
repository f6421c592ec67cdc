//! Hand-built timed trajectories at 25 Hz (the setpoint rate) for the link's tests and bench:
//! a function of time gives each sample's position, velocity, acceleration, look-at point and
//! gimbal pitch; the rest of the sample (yaw east, no rates, no jerk) is fixed.

#![allow(dead_code)]

use cinepilot::core::geometry::Vec3;
use cinepilot::core::timing::{TimedTrajectory, Timing, TrajectorySample};

pub const RATE_HZ: f64 = 25.0;

/// What a sample holds that the test chooses.
pub struct Point {
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub acceleration_m_s2: Vec3,
    pub look_at_m: Vec3,
    pub gimbal_pitch_rad: f64,
}

/// `seconds` of samples at 25 Hz, `point(t)` at each.
pub fn at_25_hz(seconds: f64, point: impl Fn(f64) -> Point) -> TimedTrajectory {
    let n = (seconds * RATE_HZ) as usize;
    let samples = (0..=n)
        .map(|k| {
            let t = k as f64 / RATE_HZ;
            let p = point(t);
            TrajectorySample {
                t_s: t,
                look_from_m: p.position_m,
                velocity_m_s: p.velocity_m_s,
                acceleration_m_s2: p.acceleration_m_s2,
                jerk_m_s3: Vec3::zeros(),
                look_at_m: p.look_at_m,
                yaw_rad: 0.0,
                yaw_rate_rad_s: 0.0,
                gimbal_pitch_rad: p.gimbal_pitch_rad,
                gimbal_rate_rad_s: 0.0,
                view_pitch_rad: p.gimbal_pitch_rad,
                fov_rad: 0.8,
            }
        })
        .collect();
    TimedTrajectory {
        timing: Timing {
            shortest_duration_s: seconds,
            duration_s: seconds,
            pace_factor: 1.0,
            binding_limit: None,
            peak_usage: Vec::new(),
            gimbal_saturation_rad: 0.0,
        },
        rate_hz: RATE_HZ,
        samples,
    }
}

/// East at a constant `speed_m_s` from `start_m` for `seconds`, looking 5 m ahead at eye level.
pub fn straight(start_m: Vec3, speed_m_s: f64, seconds: f64) -> TimedTrajectory {
    at_25_hz(seconds, |t| Point {
        position_m: start_m + Vec3::new(speed_m_s * t, 0.0, 0.0),
        velocity_m_s: Vec3::new(speed_m_s, 0.0, 0.0),
        acceleration_m_s2: Vec3::zeros(),
        look_at_m: Vec3::new(start_m.x + speed_m_s * t + 5.0, start_m.y, 1.6),
        gimbal_pitch_rad: -0.1,
    })
}
