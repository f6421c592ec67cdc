//! Property tests of the canonical shots over thousands of random scenes per shot type.
//!
//! Every check recomputes what it asserts from the returned pose with its own copy of the
//! normative projection (DESIGN section 3), so a wrong composer cannot vouch for itself.
//! Scenes that admit no safe composition are allowed to fail with a reason, but the failure rate
//! per type is bounded, so a composer that gives up too easily fails here too; over-the-shoulder
//! refusals are also checked against a brute-force search for a pose
//! (`support/over_shoulder_oracle.rs`).

use std::cell::Cell;
use std::ops::Range;
use std::path::Path;

use cinepilot::core::geometry::{Side, Vec3};
use cinepilot::core::model::{Scene, SceneInput, SubjectInput};
use cinepilot::core::shots::{
    Shot, ShotError, ShotLibrary, ShotRequest, ShotType, ShotWarning, compose,
};
use cinepilot::files::load_shot_library;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

const CASES: u32 = 2000;

#[path = "support/over_shoulder_oracle.rs"]
mod over_shoulder_oracle;
use over_shoulder_oracle::Oracle;

fn library() -> ShotLibrary {
    load_shot_library(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shots.toml")).unwrap()
}

/// A random but plausible scene: two people 0.3-12 m apart, on level ground or a stage, any
/// heading, gaze anywhere (slightly up or down), any camera from 30 to 120 degrees.
fn scene_strategy() -> impl Strategy<Value = (Scene, usize)> {
    scenes_apart(0.3..12.0)
}

/// As [`scene_strategy`], with the people `separation_m` apart (horizontally).
fn scenes_apart(separation_m: Range<f64>) -> impl Strategy<Value = (Scene, usize)> {
    let subject = (
        -0.25f64..0.25,                // gaze elevation
        0.0f64..std::f64::consts::TAU, // gaze heading
        1.2f64..2.0,                   // height
        0.5f64..3.0,                   // d_min
    );
    (
        (-20.0f64..20.0, -20.0f64..20.0, 0.0f64..1.5), // A's ground position, stage height
        // separation, bearing, height step
        (separation_m, 0.0f64..std::f64::consts::TAU, -0.8f64..0.8),
        subject.clone(),
        subject,
        (
            30.0f64..120.0,
            prop_oneof![Just(4.0 / 3.0), Just(16.0 / 9.0), Just(2.0)],
        ),
        0usize..2,
    )
        .prop_map(
            |((ax, ay, stage), (sep, bearing, step), sa, sb, (fov, aspect), primary)| {
                let make =
                    |name: &str, ground: Vec3, (el, hd, h, d): (f64, f64, f64, f64)| SubjectInput {
                        name: name.into(),
                        position_m: [ground.x, ground.y, ground.z + h - 0.5 * h / 7.5],
                        gaze: [el.cos() * hd.cos(), el.cos() * hd.sin(), el.sin()],
                        height_m: h,
                        d_min_m: d,
                    };
                let ga = Vec3::new(ax, ay, stage);
                let gb = ga + Vec3::new(sep * bearing.cos(), sep * bearing.sin(), step);
                let input = SceneInput {
                    fov_max_deg: fov,
                    aspect,
                    subjects: vec![make("A", ga, sa), make("B", gb, sb)],
                };
                (
                    input.validate().expect("generated scenes are valid"),
                    primary,
                )
            },
        )
}

/// DESIGN section 3, written out again: (screen x, screen y, depth).
fn project(
    look_from: &Vec3,
    look_at: &Vec3,
    fov_rad: f64,
    aspect: f64,
    x: &Vec3,
) -> (f64, f64, f64) {
    let f = (look_at - look_from).normalize();
    let r = f.cross(&Vec3::z()).normalize();
    let u = r.cross(&f);
    let d = x - look_from;
    let (xc, yc, zc) = (d.dot(&r), d.dot(&u), d.dot(&f));
    let th = (0.5 * fov_rad).tan();
    let tv = th / aspect;
    (0.5 + 0.5 * (xc / zc) / th, 0.5 - 0.5 * (yc / zc) / tv, zc)
}

/// The session side, recomputed: sign of the sum of gaze . n, ties to +1.
fn session_sign(scene: &Scene) -> f64 {
    let [a, b] = &scene.subjects;
    let n = Vec3::z().cross(&(b.position_m - a.position_m)).normalize();
    if a.gaze.dot(&n) + b.gaze.dot(&n) < 0.0 {
        -1.0
    } else {
        1.0
    }
}

fn line_normal(scene: &Scene) -> Vec3 {
    let [a, b] = &scene.subjects;
    Vec3::z().cross(&(b.position_m - a.position_m)).normalize()
}

fn heads_below(shot: &Shot, scene: &Scene, framed: &Vec3, head_h: f64) -> f64 {
    let (_, y, z) = project(
        &shot.pose.look_from_m,
        &shot.pose.look_at_m,
        shot.pose.fov_rad,
        scene.camera.aspect,
        framed,
    );
    let tv = (0.5 * shot.pose.fov_rad).tan() / scene.camera.aspect;
    (1.0 - y) * 2.0 * tv * z / head_h
}

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Result<(), TestCaseError> {
    if ok {
        Ok(())
    } else {
        Err(TestCaseError::fail(what()))
    }
}

/// The checks every returned shot must pass: safety, crop, session side, honest warnings.
fn check_common(shot: &Shot, scene: &Scene, library: &ShotLibrary) -> Result<(), TestCaseError> {
    let pose = &shot.pose;
    for s in &scene.subjects {
        let d = (pose.look_from_m - s.position_m).norm();
        ensure(d >= s.d_min_m, || {
            format!("camera {d} m from {}, inside d_min {}", s.name, s.d_min_m)
        })?;
    }
    ensure(
        pose.fov_rad <= scene.camera.fov_max_rad * (1.0 + 1e-12),
        || "alpha > alpha_max".into(),
    )?;
    ensure(pose.fov_rad > 0.0, || "non-positive field of view".into())?;
    let offset = (pose.look_from_m - scene.subjects[0].position_m).dot(&line_normal(scene));
    ensure(offset * session_sign(scene) > 0.0, || {
        format!("camera off the session side (offset {offset})")
    })?;
    ensure(shot.side.sign() == session_sign(scene), || {
        "reported side is not the session side".into()
    })?;
    let low = shot.crop.resolution() < library.framing.warn_resolution_below;
    let warned = shot
        .warnings
        .iter()
        .any(|w| matches!(w, ShotWarning::LowResolution { .. }));
    ensure(low == warned, || {
        format!(
            "low-resolution warning {warned} for resolution {}",
            shot.crop.resolution()
        )
    })?;
    Ok(())
}

fn check_heads(
    shot: &Shot,
    scene: &Scene,
    framed: &Vec3,
    head_h: f64,
    nominal: f64,
    pitched: bool,
) -> Result<(), TestCaseError> {
    if pitched {
        return Ok(());
    }
    let heads = heads_below(shot, scene, framed, head_h);
    if shot.widened {
        ensure(heads >= nominal * 0.98, || {
            format!("widened shot shows {heads} < {nominal} heads")
        })
    } else {
        ensure((heads / nominal - 1.0).abs() <= 0.02, || {
            format!("{heads} heads below the eye line, want {nominal}")
        })
    }
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= 0.005
}

/// The shot, or `None` for a refusal that gives its reason; any other error fails the case.
fn composed_or_refused(result: Result<Shot, ShotError>) -> Result<Option<Shot>, TestCaseError> {
    match result {
        Ok(shot) => Ok(Some(shot)),
        Err(ShotError::CannotCompose { reason, .. } | ShotError::CannotMakeSafe { reason, .. }) => {
            ensure(!reason.is_empty(), || "an error without a reason".into())?;
            Ok(None)
        }
        Err(e) => Err(TestCaseError::fail(format!("unexpected error {e}"))),
    }
}

/// Run `check` on CASES random scenes for `shot`; bound the share of scenes with no shot.
fn run_type(
    shot_type: ShotType,
    max_failure_share: f64,
    check: impl Fn(&Scene, usize, &ShotLibrary, &Shot) -> Result<(), TestCaseError>,
) {
    let library = library();
    let failures = Cell::new(0u32);
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&scene_strategy(), |(scene, primary)| {
            let request = ShotRequest {
                shot: shot_type,
                primary: Some(primary),
                side: None,
            };
            match composed_or_refused(compose(&scene, &library, &request))? {
                Some(shot) => {
                    check_common(&shot, &scene, &library)?;
                    check(&scene, primary, &library, &shot)
                }
                None => {
                    failures.set(failures.get() + 1);
                    Ok(())
                }
            }
        })
        .unwrap();
    let share = f64::from(failures.get()) / f64::from(CASES);
    eprintln!(
        "{shot_type}: {} of {CASES} random scenes have no safe composition",
        failures.get()
    );
    assert!(
        share <= max_failure_share,
        "{shot_type}: {:.1}% of scenes had no shot (bound {:.1}%)",
        100.0 * share,
        100.0 * max_failure_share
    );
}

fn check_two_subject(
    scene: &Scene,
    library: &ShotLibrary,
    shot: &Shot,
    shot_type: ShotType,
) -> Result<(), TestCaseError> {
    let spec = library.spec(shot_type).unwrap();
    let [a, b] = &scene.subjects;
    let mean = 0.5 * (a.position_m + b.position_m);
    let (x, y, _) = project(
        &shot.pose.look_from_m,
        &shot.pose.look_at_m,
        shot.pose.fov_rad,
        scene.camera.aspect,
        &mean,
    );
    ensure(near(x, spec.target[0]) && near(y, spec.target[1]), || {
        format!("mean eye point at ({x}, {y})")
    })?;
    let head_h = 0.5 * (a.head_height_m() + b.head_height_m());
    check_heads(
        shot,
        scene,
        &mean,
        head_h,
        library.distances.heads(spec.distance),
        spec.phi_deg != 0.0,
    )?;
    if shot.widened {
        // Widened to fit: both eye points are inside the frame.
        for s in &scene.subjects {
            let (x, _, z) = project(
                &shot.pose.look_from_m,
                &shot.pose.look_at_m,
                shot.pose.fov_rad,
                scene.camera.aspect,
                &s.position_m,
            );
            ensure(z > 0.0 && (0.0..=1.0).contains(&x), || {
                format!("{} at x = {x} after widening", s.name)
            })?;
        }
    }
    Ok(())
}

/// Where the other subject's eye point must be in an over-the-shoulder shot, restated from the
/// library's fields: `framing.frame_margin` inside every edge, and inside `other_y_range` where
/// the shot gives one. Returns `([left, right], [top, bottom])`.
fn other_window(library: &ShotLibrary, shot_type: ShotType) -> ([f64; 2], [f64; 2]) {
    let m = library.framing.frame_margin;
    let spec = library.spec(shot_type).unwrap();
    let y = spec.other_y_range.unwrap_or([m, 1.0 - m]);
    ([m, 1.0 - m], [y[0].max(m), y[1].min(1.0 - m)])
}

/// Pitch of the shot's camera, degrees.
fn pitch_deg(shot: &Shot) -> f64 {
    (shot.pose.look_at_m - shot.pose.look_from_m)
        .normalize()
        .z
        .asin()
        .to_degrees()
}

/// Issue 14 point 5: an over-the-shoulder shot frames the primary at its third and the other
/// subject's eye point inside its window (so both eye points are inside [0, 1] x [0, 1]), the
/// other in front of the camera and in the opposite half, at the shot's pitch or inside its range,
/// at the shot size (held by the crop, whatever the pitch).
fn check_over_shoulder(
    scene: &Scene,
    primary: usize,
    library: &ShotLibrary,
    shot: &Shot,
    shot_type: ShotType,
) -> Result<(), TestCaseError> {
    let spec = library.spec(shot_type).unwrap();
    let (p, o) = (&scene.subjects[primary], &scene.subjects[1 - primary]);
    let proj = |x: &Vec3| {
        project(
            &shot.pose.look_from_m,
            &shot.pose.look_at_m,
            shot.pose.fov_rad,
            scene.camera.aspect,
            x,
        )
    };
    let (px, py, _) = proj(&p.position_m);
    let (ox, oy, oz) = proj(&o.position_m);
    ensure(oz > 0.0, || {
        format!("the other subject is behind the camera (depth {oz})")
    })?;
    ensure((ox - 0.5) * (px - 0.5) < 0.0, || {
        format!("primary at x = {px}, other at x = {ox}: same half")
    })?;
    let (tx, tox) = if px < 0.5 {
        (spec.target[0], spec.other_target_x.unwrap())
    } else {
        (1.0 - spec.target[0], 1.0 - spec.other_target_x.unwrap())
    };
    ensure(near(px, tx) && near(py, spec.target[1]), || {
        format!("primary at ({px}, {py}), want ({tx}, {})", spec.target[1])
    })?;
    ensure(near(ox, tox), || format!("other at x = {ox}, want {tox}"))?;
    let ([left, right], [top, bottom]) = other_window(library, shot_type);
    let tol = 1e-9;
    ensure(
        ox >= left - tol && ox <= right + tol && oy >= top - tol && oy <= bottom + tol,
        || {
            format!(
                "{}'s eye point at ({ox}, {oy}) is outside [{left}, {right}] x [{top}, {bottom}] \
                 (pitch {} deg)",
                o.name,
                pitch_deg(shot)
            )
        },
    )?;
    ensure(
        !shot
            .warnings
            .iter()
            .any(|w| matches!(w, ShotWarning::OutOfFrame { .. })),
        || "an over-the-shoulder shot warns of eyes out of frame".into(),
    )?;
    if shot_type == ShotType::ExternalAbove {
        ensure(oy > py, || {
            format!(
                "from above, the other subject's eyes (y {oy}) are not below the primary's ({py})"
            )
        })?;
    }
    let [low, high] = spec.phi_range_deg.unwrap_or([spec.phi_deg; 2]);
    let pitch = pitch_deg(shot);
    ensure(pitch >= low - 1e-6 && pitch <= high + 1e-6, || {
        format!("pitch {pitch} deg outside [{low}, {high}]")
    })?;
    check_heads(
        shot,
        scene,
        &p.position_m,
        p.head_height_m(),
        library.distances.heads(spec.distance),
        false,
    )
}

/// Over-the-shoulder shots of people 0.5-6 m apart, each scene with both primaries and on both
/// sides of the line: every shot produced passes [`check_over_shoulder`] and stands on the side
/// asked for, off the line of action. Returns (requests, impossible, smallest camera offset from
/// the line in metres).
fn over_shoulder_in_frame(shot_type: ShotType) -> (u32, u32, f64) {
    let library = library();
    let impossible = Cell::new(0u32);
    let min_offset_m = Cell::new(f64::INFINITY);
    let mut runner = TestRunner::new(Config {
        cases: CASES / 2,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&scenes_apart(0.5..6.0), |(scene, _)| {
            let session = session_sign(&scene);
            for primary in 0..2 {
                for sign in [session, -session] {
                    let side = if sign > 0.0 {
                        Side::Positive
                    } else {
                        Side::Negative
                    };
                    let request = ShotRequest {
                        shot: shot_type,
                        primary: Some(primary),
                        side: Some(side),
                    };
                    match composed_or_refused(compose(&scene, &library, &request))? {
                        Some(shot) => {
                            check_over_shoulder(&scene, primary, &library, &shot, shot_type)?;
                            let offset = (shot.pose.look_from_m - scene.subjects[0].position_m)
                                .dot(&line_normal(&scene));
                            ensure(offset * sign > 0.0, || {
                                format!("camera off side {sign} (offset {offset} m)")
                            })?;
                            min_offset_m.set(min_offset_m.get().min(offset.abs()));
                        }
                        None => impossible.set(impossible.get() + 1),
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    let requests = 4 * (CASES / 2);
    eprintln!(
        "{shot_type}, people 0.5-6 m apart, both primaries and sides: {} of {requests} requests \
         impossible ({:.1}%); camera at least {:.3} m off the line of action",
        impossible.get(),
        100.0 * f64::from(impossible.get()) / f64::from(requests),
        min_offset_m.get()
    );
    (requests, impossible.get(), min_offset_m.get())
}

/// The composer's pitches, restated from its documentation: the shot's own, the bounds of its
/// range, and every 5 degrees from its own between them.
fn pitch_grid_deg(library: &ShotLibrary, shot_type: ShotType) -> Vec<f64> {
    let spec = library.spec(shot_type).unwrap();
    let [low, high] = spec.phi_range_deg.unwrap_or([spec.phi_deg; 2]);
    let mut grid = vec![spec.phi_deg, low, high];
    for k in 1..36 {
        for p in [
            spec.phi_deg - 5.0 * f64::from(k),
            spec.phi_deg + 5.0 * f64::from(k),
        ] {
            if (low..=high).contains(&p) {
                grid.push(p);
            }
        }
    }
    grid
}

/// Scenes of people `separation_m` apart, both primaries, on the session side: wherever the
/// brute-force [`Oracle`] finds a pose that keeps every rule with a margin, the composer must
/// produce the shot. Returns (requests, composed, found by the oracle).
fn impossible_only_where_nothing_exists(
    shot_type: ShotType,
    separation_m: Range<f64>,
    cases: u32,
) -> (u32, u32, u32) {
    let library = library();
    let spec = library.spec(shot_type).unwrap().clone();
    let pitches = pitch_grid_deg(&library, shot_type);
    let (composed, found) = (Cell::new(0u32), Cell::new(0u32));
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&scenes_apart(separation_m), |(scene, _)| {
            for primary in 0..2 {
                let (p, o) = (&scene.subjects[primary], &scene.subjects[1 - primary]);
                let tan_half_h_max = (0.5 * scene.camera.fov_max_rad).tan();
                let tan_half_v = tan_half_h_max / scene.camera.aspect;
                let desired_depth_m = library.distances.heads(spec.distance) * p.head_height_m()
                    / (2.0 * (1.0 - spec.target[1]) * tan_half_v);
                let oracle = Oracle {
                    primary_eye_m: p.position_m,
                    other_eye_m: o.position_m,
                    spheres: scene.subjects.each_ref().map(|s| (s.position_m, s.d_min_m)),
                    into_side: line_normal(&scene) * session_sign(&scene),
                    line_point_m: scene.subjects[0].position_m,
                    aspect: scene.camera.aspect,
                    tan_half_h_max,
                    desired_depth_m,
                    max_depth_m: desired_depth_m / library.framing.min_resolution,
                    primary_target: (spec.target[0], spec.target[1]),
                    other_x: spec.other_target_x.unwrap(),
                    other_y: other_window(&library, shot_type).1,
                };
                let request = ShotRequest {
                    shot: shot_type,
                    primary: Some(primary),
                    side: None,
                };
                let result = compose(&scene, &library, &request);
                let exists = oracle.find(&pitches);
                composed.set(composed.get() + u32::from(result.is_ok()));
                found.set(found.get() + u32::from(exists.is_some()));
                if let (Some((pitch, camera)), Err(e)) = (exists, &result) {
                    return Err(TestCaseError::fail(format!(
                        "{shot_type} of {}: reported impossible ({e}), but a camera at {camera:?} \
                         pitched {pitch} deg frames both",
                        p.name
                    )));
                }
            }
            Ok(())
        })
        .unwrap();
    let requests = 2 * cases;
    eprintln!(
        "{shot_type}: of {requests} requests the brute-force search found {} with margins, the \
         composer made {}",
        found.get(),
        composed.get()
    );
    (requests, composed.get(), found.get())
}

#[test]
fn external_is_impossible_only_where_no_pose_exists() {
    let (_, _, found) = impossible_only_where_nothing_exists(ShotType::External, 0.5..6.0, 40);
    assert!(found > 0, "the search found nothing to compare with");
}

#[test]
fn external_above_is_impossible_only_where_no_pose_exists() {
    let (_, _, found) = impossible_only_where_nothing_exists(ShotType::ExternalAbove, 1.0..3.0, 40);
    assert!(found > 0, "the search found nothing to compare with");
}

#[test]
fn external_frames_both_eye_points() {
    let (requests, impossible, _) = over_shoulder_in_frame(ShotType::External);
    assert!(f64::from(impossible) <= 0.35 * f64::from(requests));
}

#[test]
fn external_above_frames_both_eye_points() {
    let (requests, impossible, _) = over_shoulder_in_frame(ShotType::ExternalAbove);
    assert!(f64::from(impossible) <= 0.9 * f64::from(requests));
}

#[test]
fn apex() {
    run_type(ShotType::Apex, 0.005, |s, _, l, shot| {
        check_two_subject(s, l, shot, ShotType::Apex)
    });
}

#[test]
fn close_apex() {
    run_type(ShotType::CloseApex, 0.005, |s, _, l, shot| {
        check_two_subject(s, l, shot, ShotType::CloseApex)
    });
}

#[test]
fn apex_above() {
    run_type(ShotType::ApexAbove, 0.005, |s, _, l, shot| {
        check_two_subject(s, l, shot, ShotType::ApexAbove)
    });
}

#[test]
fn internal() {
    run_type(ShotType::Internal, 0.01, |scene, primary, library, shot| {
        let spec = library.spec(ShotType::Internal).unwrap();
        let p = &scene.subjects[primary];
        let proj = |x: &Vec3| {
            project(
                &shot.pose.look_from_m,
                &shot.pose.look_at_m,
                shot.pose.fov_rad,
                scene.camera.aspect,
                x,
            )
        };
        let (x, y, _) = proj(&p.position_m);
        // Lead room: facing screen right (gaze . r > 0) puts the eyes on the left third.
        let f = (shot.pose.look_at_m - shot.pose.look_from_m).normalize();
        let r = f.cross(&Vec3::z()).normalize();
        let tx = if p.gaze.dot(&r) >= 0.0 {
            spec.target[0]
        } else {
            1.0 - spec.target[0]
        };
        ensure(near(x, tx) && near(y, spec.target[1]), || {
            format!(
                "primary eyes at ({x}, {y}), want ({tx}, {})",
                spec.target[1]
            )
        })?;
        check_heads(
            shot,
            scene,
            &p.position_m,
            p.head_height_m(),
            library.distances.heads(spec.distance),
            spec.phi_deg != 0.0,
        )?;
        let visible = p.gaze.dot(&(shot.pose.look_from_m - p.position_m)) > 0.0;
        let horizontal_gaze = Vec3::new(p.gaze.x, p.gaze.y, 0.0);
        let faces_session_side =
            horizontal_gaze.dot(&(line_normal(scene) * session_sign(scene))) > 0.0;
        ensure(!faces_session_side || visible, || {
            "the primary faces the session side but its face is not visible".into()
        })?;
        let warned = shot
            .warnings
            .iter()
            .any(|w| matches!(w, ShotWarning::FaceNotVisible { .. }));
        ensure(warned != visible, || {
            format!("face visible {visible} but warning {warned}")
        })
    });
}

// The failure bounds of the over-the-shoulder types are loose because most of these scenes
// (people up to 12 m apart, on stages up to 0.8 m higher) admit no pose that frames both eye
// points: `*_is_impossible_only_where_no_pose_exists` checks the composer's refusals against a
// brute-force search instead.
#[test]
fn external() {
    run_type(ShotType::External, 0.45, |s, p, l, shot| {
        check_over_shoulder(s, p, l, shot, ShotType::External)
    });
}

#[test]
fn external_above() {
    run_type(ShotType::ExternalAbove, 0.95, |s, p, l, shot| {
        check_over_shoulder(s, p, l, shot, ShotType::ExternalAbove)
    });
}

#[test]
fn crossing_the_line_moves_every_shot_to_the_other_side() {
    let library = library();
    let mut runner = TestRunner::new(Config {
        cases: 300,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&scene_strategy(), |(scene, primary)| {
            let side = if session_sign(&scene) > 0.0 {
                Side::Negative
            } else {
                Side::Positive
            };
            for shot_type in ShotType::ALL {
                let request = ShotRequest {
                    shot: shot_type,
                    primary: Some(primary),
                    side: Some(side),
                };
                if let Ok(shot) = compose(&scene, &library, &request) {
                    let offset = (shot.pose.look_from_m - scene.subjects[0].position_m)
                        .dot(&line_normal(&scene));
                    ensure(offset * side.sign() > 0.0, || {
                        format!("{shot_type} not on the requested side")
                    })?;
                }
            }
            Ok(())
        })
        .unwrap();
}
