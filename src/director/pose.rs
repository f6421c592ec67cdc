//! Where the vehicle's camera is, as a pose to plan from, and how far it is from the subjects.

use crate::core::geometry::Vec3;
use crate::core::model::{CameraPose, Scene};
use crate::link::Session;
use crate::link::setpoint::WorldFrame;

/// Distance from the camera to its look-at point when the vehicle's own pose starts a move.
const LOOK_DISTANCE_M: f64 = 5.0;

/// The vehicle's current camera pose in the world frame.
pub fn current_pose(session: &Session, world: &WorldFrame, scene: &Scene) -> Option<CameraPose> {
    let state = session.state();
    let (from, _, _) = world.vehicle_m(&state)?;
    let yaw_ned = state.attitude.map_or(0.0, |a| a.value.yaw_rad);
    let yaw_enu = std::f64::consts::FRAC_PI_2 - yaw_ned;
    let pitch = state.gimbal_pitch_rad.map_or(0.0, |g| g.value);
    let dir = Vec3::new(
        pitch.cos() * yaw_enu.cos(),
        pitch.cos() * yaw_enu.sin(),
        pitch.sin(),
    );
    Some(CameraPose {
        look_from_m: from,
        look_at_m: from + dir * LOOK_DISTANCE_M,
        fov_rad: scene.camera.fov_max_rad,
    })
}

/// Closest approach of `p` to any safety sphere (distance minus d_min), metres.
pub fn clearance_m(scene: &Scene, p: &Vec3) -> f64 {
    scene
        .subjects
        .iter()
        .map(|s| (p - s.position_m).norm() - s.d_min_m)
        .fold(f64::INFINITY, f64::min)
}
