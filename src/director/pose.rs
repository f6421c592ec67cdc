//! Where the vehicle's camera is, as a pose to plan from, where it will be once the vehicle has
//! taken off, and how far it is from the subjects.

use crate::core::geometry::{Vec3, horizontal, horizontal_unit};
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

/// Whether the vehicle whose camera is at `pose` stands on the ground: below the geofence's
/// floor, `floor_m`, where nothing is flown.
pub fn on_the_ground(pose: &CameraPose, floor_m: f64) -> bool {
    pose.look_from_m.z < floor_m
}

/// Where the camera of a vehicle standing at `pose` will be once it has taken off to `height_m`
/// (at least the floor, `floor_m`): straight above where it stands.
pub fn lifted_m(pose: &CameraPose, height_m: f64, floor_m: f64) -> Vec3 {
    Vec3::new(
        pose.look_from_m.x,
        pose.look_from_m.y,
        height_m.max(floor_m),
    )
}

/// What the camera of a vehicle standing at `pose` will see once it has taken off to `height_m`:
/// from [`lifted_m`], facing the way the vehicle faces (towards the subjects, where it faces
/// none), tilted to the subjects' mean eye height as far ahead as they are.
pub fn after_takeoff(pose: &CameraPose, height_m: f64, floor_m: f64, scene: &Scene) -> CameraPose {
    let from = lifted_m(pose, height_m, floor_m);
    let [a, b] = &scene.subjects;
    let centre = (a.position_m + b.position_m) / 2.0;
    let towards = horizontal(&(centre - from));
    let ahead = horizontal_unit(&(pose.look_at_m - pose.look_from_m))
        .or_else(|| horizontal_unit(&towards))
        .unwrap_or_else(Vec3::y);
    let mut look_at_m = from + ahead * towards.norm().max(1.0);
    look_at_m.z = centre.z;
    CameraPose {
        look_from_m: from,
        look_at_m,
        fov_rad: pose.fov_rad,
    }
}
