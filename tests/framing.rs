//! The framing error (DESIGN section 10) on composed shots: a camera standing exactly at a
//! composed pose, reporting its yaw and gimbal pitch, frames the shot's framed point on its
//! target (error under 1e-9 frame widths) for every shot of the 64 benchmark scenes, and the
//! target is DESIGN section 4's (a third, or the middle, at y = 1/3); a level camera off its
//! pose by a known yaw reads about the error the projection predicts.

use cinepilot::core::framing::{FramingTarget, ReportedCamera, framing_error};
use cinepilot::core::model::Scene;
use cinepilot::core::shots::{Shot, ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::files::{default_shots_path, load_shot_library};

#[path = "../benches/support/scenes.rs"]
mod scenes;

/// The camera a vehicle standing at the shot's pose would report, and the shot's framing.
fn reported(shot: &Shot, aspect: f64) -> (ReportedCamera, FramingTarget) {
    let f = (shot.pose.look_at_m - shot.pose.look_from_m).normalize();
    (
        ReportedCamera {
            position_m: shot.pose.look_from_m,
            yaw_rad: f.y.atan2(f.x),
            gimbal_pitch_rad: f.z.asin(),
        },
        FramingTarget {
            target_x: shot.framed_target.0,
            target_y: shot.framed_target.1,
            fov_rad: shot.pose.fov_rad,
            aspect,
        },
    )
}

/// The framed point: the primary's eye point, or the mean eye point (DESIGN section 10).
fn framed_point(scene: &Scene, shot: &Shot) -> cinepilot::core::geometry::Vec3 {
    match (shot.shot, shot.primary) {
        (ShotType::Apex | ShotType::CloseApex | ShotType::ApexAbove, _) | (_, None) => {
            0.5 * (scene.subjects[0].position_m + scene.subjects[1].position_m)
        }
        (_, Some(p)) => scene.subjects[p].position_m,
    }
}

fn library() -> ShotLibrary {
    load_shot_library(&default_shots_path()).expect("the shot library")
}

#[test]
fn a_camera_at_the_composed_pose_frames_the_point_on_its_target() {
    let library = library();
    let mut checked = 0;
    for scene in scenes::scenes() {
        let Ok(side) = session_side(&scene) else {
            continue;
        };
        for shot_type in ShotType::ALL {
            for primary in [Some(0), Some(1)] {
                let request = ShotRequest {
                    shot: shot_type,
                    primary,
                    side: Some(side),
                };
                let Ok(shot) = compose(&scene, &library, &request) else {
                    continue;
                };
                let (x, y) = shot.framed_target;
                assert!((y - 1.0 / 3.0).abs() < 1e-12, "{shot_type:?}: target y {y}");
                assert!(
                    [1.0 / 3.0, 0.5, 2.0 / 3.0]
                        .iter()
                        .any(|t| (x - t).abs() < 1e-12),
                    "{shot_type:?}: target x {x}"
                );
                let (camera, target) = reported(&shot, scene.camera.aspect);
                let e = framing_error(&camera, &target, &framed_point(&scene, &shot));
                assert!(e < 1e-9, "{shot_type:?} {primary:?}: e = {e}");
                // Yawed by 2 degrees, a level shot's framed point moves about 0.5 tan(d) / t_h
                // across (its height changes to second order); from above, yaw turns it less.
                if camera.gimbal_pitch_rad.abs() > 10f64.to_radians() {
                    checked += 1;
                    continue;
                }
                let d = 2f64.to_radians();
                let yawed = ReportedCamera {
                    yaw_rad: camera.yaw_rad + d,
                    ..camera
                };
                let e = framing_error(&yawed, &target, &framed_point(&scene, &shot));
                let expected = 0.5 * d.tan() / (0.5 * shot.pose.fov_rad).tan();
                assert!(
                    (e - expected).abs() < 0.1 * expected + 0.01,
                    "{shot_type:?} {primary:?}: yawed by 2 deg reads {e}, about {expected}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 300, "only {checked} shots composed");
}
