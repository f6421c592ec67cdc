//! Property tests of the canonical shots over thousands of random scenes per shot type.
//!
//! Every check recomputes what it asserts from the returned pose with its own copy of the
//! normative projection (DESIGN section 3), so a wrong composer cannot vouch for itself.
//! Scenes that admit no safe composition are allowed to fail with a reason, but the failure rate
//! per type is bounded, so a composer that gives up too easily fails here too.

use std::cell::Cell;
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

fn library() -> ShotLibrary {
    load_shot_library(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shots.toml")).unwrap()
}

/// A random but plausible scene: two people 0.3-12 m apart, on level ground or a stage, any
/// heading, gaze anywhere (slightly up or down), any camera from 30 to 120 degrees.
fn scene_strategy() -> impl Strategy<Value = (Scene, usize)> {
    let subject = (
        -0.25f64..0.25,                // gaze elevation
        0.0f64..std::f64::consts::TAU, // gaze heading
        1.2f64..2.0,                   // height
        0.5f64..3.0,                   // d_min
    );
    (
        (-20.0f64..20.0, -20.0f64..20.0, 0.0f64..1.5), // A's ground position, stage height
        (0.3f64..12.0, 0.0f64..std::f64::consts::TAU, -0.8f64..0.8), // separation, bearing, height step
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
            match compose(&scene, &library, &request) {
                Ok(shot) => {
                    check_common(&shot, &scene, &library)?;
                    check(&scene, primary, &library, &shot)
                }
                Err(
                    ShotError::CannotCompose { reason, .. }
                    | ShotError::CannotMakeSafe { reason, .. },
                ) => {
                    ensure(!reason.is_empty(), || "an error without a reason".into())?;
                    failures.set(failures.get() + 1);
                    Ok(())
                }
                Err(e) => Err(TestCaseError::fail(format!("unexpected error {e}"))),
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
    let (ox, _, oz) = proj(&o.position_m);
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
    check_heads(
        shot,
        scene,
        &p.position_m,
        p.head_height_m(),
        library.distances.heads(spec.distance),
        spec.phi_deg != 0.0,
    )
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

#[test]
fn external() {
    run_type(ShotType::External, 0.30, |s, p, l, shot| {
        check_over_shoulder(s, p, l, shot, ShotType::External)
    });
}

#[test]
fn external_above() {
    run_type(ShotType::ExternalAbove, 0.25, |s, p, l, shot| {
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
