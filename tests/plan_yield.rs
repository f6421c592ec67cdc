//! A move from where a flying vehicle really is: a few centimetres inside the flight margin
//! (ArduCopter stops within a few centimetres of a shot that stands on the margin sphere), or
//! inside a true sphere (a subject walked at it). Such a start is planned, not refused: the
//! sphere it stands in yields to the start's distance, so the camera never comes closer to that
//! subject than it already is, keeps every other grown sphere, and ends on the shot; the
//! link-loss rule holds around the true spheres. Property-tested over random starts in the
//! bundled scenes, to every composable shot.

use std::path::Path;

use cinepilot::core::geometry::{Side, Vec3};
use cinepilot::core::model::{CameraPose, Scene};
use cinepilot::core::plan::{PlanError, plan_move};
use cinepilot::core::shots::{ShotRequest, ShotType, compose, session_side};
use cinepilot::core::transition::solver::BlendWorkspace;
use cinepilot::director::{FLIGHT_MARGIN_M, flight_plan_settings};
use cinepilot::files::{load_scene, load_shot_library, load_vehicle};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

const SCENES: [&str; 4] = ["dance-duet", "graduation", "playing-catch", "selfie-pair"];
const SHOTS: [ShotType; 6] = [
    ShotType::Apex,
    ShotType::CloseApex,
    ShotType::Internal,
    ShotType::External,
    ShotType::ApexAbove,
    ShotType::ExternalAbove,
];

fn asset(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(path)
}

/// The scene with every sphere grown by the flight margin, as the director plans.
fn planning(scene: &Scene) -> Scene {
    let mut grown = scene.clone();
    for s in &mut grown.subjects {
        s.d_min_m += FLIGHT_MARGIN_M;
    }
    grown
}

#[derive(Debug, Default)]
struct Tally {
    planned: usize,
    inside_true: usize,
    no_blend: usize,
    not_flyable: usize,
}

#[test]
fn a_start_inside_a_sphere_is_planned_and_never_comes_closer_to_that_subject() {
    let library = load_shot_library(&asset("shots.toml")).unwrap();
    let profile = load_vehicle(&asset("vehicles/solo.toml")).unwrap();
    let settings = flight_plan_settings(&profile);
    let scenes: Vec<Scene> = SCENES
        .iter()
        .map(|n| load_scene(&asset(&format!("scenes/{n}.toml"))).unwrap())
        .collect();
    let tally = std::cell::RefCell::new(Tally::default());
    let workspace = std::cell::RefCell::new(BlendWorkspace::default());
    let strategy = (
        0..SCENES.len(),
        0usize..2,
        0..SHOTS.len(),
        0usize..2,
        0.0f64..std::f64::consts::TAU,
        -0.2f64..0.6,
        // How far inside the grown sphere: the margin band, and up to 0.6 m into the true one.
        0.0f64..(FLIGHT_MARGIN_M + 0.6),
    );
    let mut runner = TestRunner::new(Config {
        cases: 400,
        ..Config::default()
    });
    runner
        .run(
            &strategy,
            |(k, inside, shot, primary, bearing, elevation, depth_m)| {
                let scene = &scenes[k];
                let grown = planning(scene);
                let centre = grown.subjects[inside].position_m;
                let radius_m = grown.subjects[inside].d_min_m - depth_m;
                let dir = Vec3::new(
                    elevation.cos() * bearing.cos(),
                    elevation.cos() * bearing.sin(),
                    elevation.sin(),
                );
                let start = centre + radius_m * dir;
                let other = &grown.subjects[1 - inside];
                // Only one sphere at a time here, and a camera above the ground.
                prop_assume!((start - other.position_m).norm() > other.d_min_m + 0.01);
                prop_assume!(start.z > 1.0);
                let side = session_side(&grown).unwrap_or(Side::Positive);
                let request = ShotRequest {
                    shot: SHOTS[shot],
                    primary: Some(primary),
                    side: Some(side),
                };
                let Ok(to) = compose(&grown, &library, &request) else {
                    return Ok(());
                };
                let from = CameraPose {
                    look_from_m: start,
                    look_at_m: to.pose.look_at_m,
                    fov_rad: to.pose.fov_rad,
                };
                let plan = match plan_move(
                    &grown,
                    &from,
                    &to.pose,
                    side,
                    &profile,
                    &settings,
                    &mut workspace.borrow_mut(),
                ) {
                    Ok(plan) => plan,
                    Err(PlanError::Invalid(e)) => {
                        return Err(TestCaseError::fail(format!("refused: {e}")));
                    }
                    Err(PlanError::NoSafeBlend { .. }) => {
                        tally.borrow_mut().no_blend += 1;
                        return Ok(());
                    }
                    Err(PlanError::NotFlyable(_)) => {
                        tally.borrow_mut().not_flyable += 1;
                        return Ok(());
                    }
                    Err(PlanError::MovingStart(e)) => {
                        return Err(TestCaseError::fail(format!("a move from rest: {e}")));
                    }
                };
                tally.borrow_mut().planned += 1;
                let start_m = (start - centre).norm();
                let true_m = scene.subjects[inside].d_min_m;
                if start_m < true_m {
                    tally.borrow_mut().inside_true += 1;
                }
                prop_assert_eq!(plan.yielded.len(), 1);
                prop_assert_eq!(plan.yielded[0].subject, inside);
                prop_assert_eq!(plan.yielded[0].inside_true_sphere(), start_m < true_m);
                let samples = &plan.trajectory.samples;
                prop_assert!((samples[0].look_from_m - start).norm() < 1e-6);
                let end = samples.last().unwrap().look_from_m;
                prop_assert!((end - to.pose.look_from_m).norm() < 1e-6);
                // The plan's own path, densely: 10 points between each pair of samples.
                for pair in samples.windows(2) {
                    for s in 0..=10 {
                        let f = f64::from(s) / 10.0;
                        let p = pair[0].look_from_m * (1.0 - f) + pair[1].look_from_m * f;
                        let to_inside = (p - centre).norm();
                        let to_other = (p - other.position_m).norm();
                        // Chords between samples cut inside the arc by at most a few mm.
                        prop_assert!(
                            to_inside >= start_m - 0.005,
                            "{} m from the subject it started {} m from",
                            to_inside,
                            start_m
                        );
                        prop_assert!(
                            to_other >= other.d_min_m - 0.005,
                            "{} m into the other grown sphere",
                            other.d_min_m - to_other
                        );
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let tally = tally.into_inner();
    eprintln!("{tally:?}");
    // Most such starts plan; those that do not are told why (no refusal of the start itself).
    let tried = tally.planned + tally.no_blend + tally.not_flyable;
    assert!(tally.planned as f64 >= 0.8 * tried as f64, "{tally:?}");
    assert!(tally.inside_true >= 50, "{tally:?}");
}
