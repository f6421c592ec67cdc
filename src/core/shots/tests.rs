//! Over-the-shoulder compositions on hand-made scenes: the pitch search of issue 14 point 5.

use super::*;
use crate::core::model::{SceneInput, SubjectInput};

fn bundled_library() -> ShotLibrary {
    toml::from_str::<ShotLibrary>(include_str!("../../../assets/shots.toml"))
        .expect("the bundled library parses")
        .validate()
        .expect("the bundled library is valid")
}

/// Two people of 1.75 m on flat ground `separation_m` apart along x, facing north (session side
/// +1), 60-degree lens, small safety spheres.
fn pair(separation_m: f64) -> Scene {
    let subject = |name: &str, x: f64| SubjectInput {
        name: name.into(),
        position_m: [x, 0.0, 1.75 - 0.5 * 1.75 / 7.5],
        gaze: [0.0, 1.0, 0.0],
        height_m: 1.75,
        d_min_m: 0.5,
    };
    SceneInput {
        fov_max_deg: 60.0,
        aspect: 16.0 / 9.0,
        subjects: vec![subject("A", 0.0), subject("B", separation_m)],
    }
    .validate()
    .expect("a valid scene")
}

fn external_above(scene: &Scene, library: &ShotLibrary) -> Result<Shot, ShotError> {
    compose(
        scene,
        library,
        &ShotRequest {
            shot: ShotType::ExternalAbove,
            primary: Some(0),
            side: None,
        },
    )
}

fn pitch_deg(shot: &Shot) -> f64 {
    (shot.pose.look_at_m - shot.pose.look_from_m)
        .normalize()
        .z
        .asin()
        .to_degrees()
}

#[test]
fn external_above_turns_shallower_when_its_own_pitch_cannot_frame_both() {
    let scene = pair(1.8);
    let mut fixed = bundled_library();
    for spec in &mut fixed.shots {
        spec.phi_range_deg = None;
    }
    // At -40 degrees alone the other subject cannot be framed below the primary: impossible.
    let Err(ShotError::CannotCompose { reason, .. }) = external_above(&scene, &fixed) else {
        panic!("composed at -40 degrees with people 1.8 m apart");
    };
    assert!(
        reason.contains("at pitch -40.0°") && reason.contains("outside its part of the frame"),
        "{reason}"
    );
    // The bundled range lets it turn shallower, onto the 5-degree grid.
    let shot = external_above(&scene, &bundled_library()).expect("a shallower pitch works");
    let pitch = pitch_deg(&shot);
    assert!(pitch > -40.0 && pitch <= -25.0 + 1e-9, "pitch {pitch}");
    assert!(((pitch + 40.0) / 5.0 - ((pitch + 40.0) / 5.0).round()).abs() < 1e-9);
    let (p, o) = (&shot.subjects[0], &shot.subjects[1]);
    let (pe, oe) = (p.eye_screen.unwrap(), o.eye_screen.unwrap());
    assert!((pe.x - 2.0 / 3.0).abs() < 1e-6 && (pe.y - 1.0 / 3.0).abs() < 1e-6);
    assert!((oe.x - 0.2).abs() < 1e-6, "{oe:?}");
    assert!(oe.y >= 1.0 / 3.0 && oe.y <= 0.92, "{oe:?}");
    assert!((shot.heads_below_eye_line - 4.0).abs() < 1e-6);
    assert!(
        !shot
            .warnings
            .iter()
            .any(|w| matches!(w, ShotWarning::OutOfFrame { .. })),
        "{:?}",
        shot.warnings
    );
}

#[test]
fn external_above_of_people_far_apart_is_impossible_with_the_reason() {
    // 4 m apart, a medium frame about 1.4 m tall at the primary: even at -25 degrees the other
    // subject is ~1.7 m below the primary across the optical axis.
    let Err(ShotError::CannotCompose { reason, .. }) =
        external_above(&pair(4.0), &bundled_library())
    else {
        panic!("composed an external-above of people 4 m apart");
    };
    assert!(
        reason.contains("at any pitch from -55.0° to -25.0°")
            && reason.contains("y in [0.333, 0.920]")
            && reason.contains("outside its part of the frame"),
        "{reason}"
    );
}

#[test]
fn pitch_candidates_start_at_the_shots_own_and_keep_to_the_range() {
    let deg = |nominal, range| -> Vec<f64> {
        over_shoulder::pitch_candidates_rad(nominal, range)
            .into_iter()
            .map(|p| (p.to_degrees() * 1e9).round() / 1e9)
            .collect()
    };
    assert_eq!(
        deg(-40.0, [-55.0, -25.0]),
        [-40.0, -35.0, -45.0, -30.0, -50.0, -25.0, -55.0]
    );
    // Bounds off the grid are tried too, in order of distance.
    assert_eq!(
        deg(-40.0, [-52.5, -37.0]),
        [-40.0, -37.0, -45.0, -50.0, -52.5]
    );
    assert_eq!(deg(0.0, [-10.0, 10.0]), [0.0, -5.0, 5.0, -10.0, 10.0]);
    assert_eq!(deg(-40.0, [-40.0, -40.0]), [-40.0]);
}
