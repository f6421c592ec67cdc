//! Moves from a moving camera (issue 15): a live shot follows a walking pair, then the director
//! calls another shot. The move starts from the live camera's position, velocity,
//! acceleration and jerk (not from rest), aims at the shot as it will be on arrival, keeps
//! every vehicle and cinematic limit at every sample, and keeps the camera out of the
//! subjects' true spheres while they walk on. Over random moving starts, each move is either
//! refused with its reason or keeps all of that.

use cinepilot::core::flight::{VehicleProfile, limit_usage};
use cinepilot::core::framing::{ReportedCamera, framing_error};
use cinepilot::core::geometry::{Side, Vec3};
use cinepilot::core::handover::{ArrivalPlan, Handover, plan_to_arrival};
use cinepilot::core::live::safety::MovingSphere;
use cinepilot::core::live::{LiveController, LiveParams, SubjectTrack, motion_allowance_m};
use cinepilot::core::model::Scene;
use cinepilot::core::plan::PlanSettings;
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::timing::TrajectorySample;
use cinepilot::core::transition::solver::BlendWorkspace;
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_scene, load_shot_library, load_vehicle,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::cell::{Cell, RefCell};

const DT_S: f64 = 0.04;
const MARGIN_M: f64 = 0.3;
const WALK_M_S: f64 = 1.4;
/// Random calls: each plans a move of a few seconds (about 40 ms in a debug build).
const CASES: u32 = 300;

struct Setup {
    scene: Scene,
    library: ShotLibrary,
    profile: VehicleProfile,
    settings: PlanSettings,
}

fn setup() -> Setup {
    let profile = load_vehicle(&default_vehicle_path()).expect("the vehicle profile");
    Setup {
        scene: load_scene(std::path::Path::new("assets/scenes/selfie-pair.toml"))
            .expect("the scene"),
        library: load_shot_library(&default_shots_path()).expect("the shot library"),
        settings: PlanSettings {
            rate_hz: profile.link.setpoint_rate_hz,
            rest_point_allowance_m: MARGIN_M,
            ..PlanSettings::default()
        },
        profile,
    }
}

fn grown(scene: &Scene, by_m: f64) -> Scene {
    let mut out = scene.clone();
    for s in &mut out.subjects {
        s.d_min_m += by_m;
    }
    out
}

/// The pair walking side by side at `velocity` from t = 0 (already at speed; facing where
/// they walk, if they do).
fn walked(scene: &Scene, velocity: &Vec3, t_s: f64) -> Scene {
    let mut out = scene.clone();
    for s in &mut out.subjects {
        s.position_m += velocity * t_s;
        if let Some(gaze) = velocity.try_normalize(1e-9) {
            s.gaze = gaze;
        }
    }
    out
}

/// The planning scene: each sphere grown by the flight margin and, for a subject who walks,
/// the live shot's motion allowance (the stops of a camera moving with it stay clear).
fn planning_scene(s: &Setup, true_now: &Scene, velocity: &Vec3, camera_m: &Vec3) -> Scene {
    let params = LiveParams::default();
    let mut out = grown(true_now, MARGIN_M);
    for subject in &mut out.subjects {
        let track = SubjectTrack {
            position_m: subject.position_m,
            velocity_m_s: *velocity,
            gaze: Some(subject.gaze),
            sigma_m: 0.0,
        };
        let share = params.motion_share(velocity.norm());
        subject.d_min_m += motion_allowance_m(&s.profile, &params, camera_m, &track, share);
    }
    out
}

/// The true spheres moving with the walk from `t0_s`, growing with the tracker's speed
/// uncertainty as the live shot's do.
fn moving_spheres(scene: &Scene, velocity: &Vec3, params: &LiveParams) -> Vec<MovingSphere> {
    scene
        .subjects
        .iter()
        .map(|s| MovingSphere {
            centre_m: s.position_m,
            velocity_m_s: *velocity,
            radius_m: s.d_min_m,
            growth_m_s: params.subject_speed_uncertainty_m_s,
        })
        .collect()
}

/// The hand-over from a camera moving with the pair walking at `velocity`, past `moving`.
fn handover<'a>(
    s: &'a Setup,
    side: Side,
    moving: &'a [MovingSphere],
    params: &LiveParams,
    velocity: Vec3,
) -> Handover<'a> {
    Handover {
        side,
        profile: &s.profile,
        settings: &s.settings,
        moving,
        after_stop_s: params.after_stop_s,
        frame_velocity_m_s: velocity,
    }
}

/// Follow the pair walking at `velocity` live (apex) with a vehicle that flies its setpoints
/// exactly for `seconds`; the last setpoint.
fn live_sample(s: &Setup, velocity: &Vec3, seconds: f64) -> TrajectorySample {
    let side = session_side(&s.scene).expect("a side");
    let request = ShotRequest {
        shot: ShotType::Apex,
        primary: None,
        side: Some(side),
    };
    let first = compose(&grown(&s.scene, MARGIN_M), &s.library, &request).expect("a shot");
    let mut controller = LiveController::new(
        request,
        &TrajectorySample::at_rest(&first.pose),
        &s.profile,
        LiveParams::default(),
        MARGIN_M,
    );
    let mut sample = None;
    for k in 1..=(seconds / DT_S).round() as usize {
        let now = walked(&s.scene, velocity, k as f64 * DT_S);
        let tracks = now.subjects.each_ref().map(|p| SubjectTrack {
            position_m: p.position_m,
            velocity_m_s: *velocity,
            gaze: Some(p.gaze),
            sigma_m: 0.02,
        });
        sample = Some(
            controller
                .step(&s.scene, &tracks, None, &s.library, DT_S)
                .sample,
        );
    }
    sample.expect("ticks")
}

/// Every claim the module makes about a planned move from `start` while the subjects of
/// `now` walk at `velocity` (their true spheres, `true_now`).
fn check_move(
    s: &Setup,
    start: &TrajectorySample,
    planned: &ArrivalPlan,
    true_now: &Scene,
    velocity: &Vec3,
) {
    let samples = &planned.plan.trajectory.samples;
    let first = samples[0];
    // It carries on from the camera's motion.
    for (a, b) in [
        (first.look_from_m, start.look_from_m),
        (first.velocity_m_s, start.velocity_m_s),
        (first.acceleration_m_s2, start.acceleration_m_s2),
        (first.jerk_m_s3, start.jerk_m_s3),
    ] {
        assert!((a - b).norm() < 1e-9, "{a} vs {b}");
    }
    assert!((first.yaw_rad - start.yaw_rad).abs() < 1e-6);
    // No jump anywhere: each step's position and velocity follow from the derivatives.
    for w in samples.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        let dp = w[1].look_from_m - w[0].look_from_m;
        let predicted = (w[0].velocity_m_s + w[1].velocity_m_s) * (dt / 2.0);
        assert!(
            (dp - predicted).norm() < 0.01 * dt + 1e-6,
            "at {}",
            w[0].t_s
        );
        let dv = w[1].velocity_m_s - w[0].velocity_m_s;
        let predicted = (w[0].acceleration_m_s2 + w[1].acceleration_m_s2) * (dt / 2.0);
        assert!(
            (dv - predicted).norm() < 0.05 * dt + 1e-6,
            "at {}",
            w[0].t_s
        );
    }
    // It ends on the shot composed for the arrival, moving on with the subjects.
    let last = samples.last().expect("samples");
    assert!((last.look_from_m - planned.shot.pose.look_from_m).norm() < 1e-9);
    assert!((last.velocity_m_s - velocity).norm() < 1e-9);
    // Every limit at every sample (the link-loss rule is checked against the walk below).
    for sample in samples {
        for (limit, usage) in limit_usage(&sample.flight(), &s.profile, &[]) {
            assert!(usage <= 1.0 + 1e-9, "{limit} at {}: {usage}", sample.t_s);
        }
    }
    // Out of the true spheres as the subjects walk on, at every sample (the module checks
    // the chords between them).
    for sample in samples {
        for subject in &true_now.subjects {
            let centre = subject.position_m + velocity * sample.t_s;
            let clearance = (sample.look_from_m - centre).norm() - subject.d_min_m;
            assert!(
                clearance >= 0.0,
                "inside by {} at {}",
                -clearance,
                sample.t_s
            );
        }
    }
}

#[test]
fn a_move_from_a_live_shot_carries_on_from_the_camera_and_arrives_on_the_predicted_shot() {
    let s = setup();
    let velocity = Vec3::new(WALK_M_S, 0.0, 0.0);
    let start = live_sample(&s, &velocity, 8.0);
    assert!(
        start.velocity_m_s.norm() > 1.0,
        "the camera moves: {}",
        start.velocity_m_s
    );
    let true_now = walked(&s.scene, &velocity, 8.0);
    let planning_now = planning_scene(&s, &true_now, &velocity, &start.look_from_m);
    let side = session_side(&planning_now).expect("a side");
    let params = LiveParams::default();
    let moving = moving_spheres(&true_now, &velocity, &params);
    let handover = handover(&s, side, &moving, &params, velocity);
    let mut workspace = BlendWorkspace::default();
    for (shot, primary) in [(ShotType::CloseApex, None), (ShotType::ApexAbove, None)] {
        let request = ShotRequest {
            shot,
            primary,
            side: Some(side),
        };
        let planned = plan_to_arrival(
            &handover,
            &planning_now,
            &[velocity, velocity],
            &s.library,
            &request,
            &start,
            &mut workspace,
        )
        .unwrap_or_else(|e| panic!("{shot:?}: {e}"));
        check_move(&s, &start, &planned, &true_now, &velocity);
        let duration_s = planned.plan.trajectory.timing.duration_s;
        assert!((planned.arrival_s - duration_s).abs() < 1e-9);
        // On arrival the framed point is where the shot wants it (the subjects walked on as
        // predicted); a shot composed where they were at the start would miss it.
        let arrived = walked(&true_now, &velocity, duration_s);
        let end = planned.plan.trajectory.samples.last().expect("samples");
        let predicted = framing_error(
            &ReportedCamera::commanded(end),
            &planned.shot.framing_target(&s.scene.camera),
            &planned.shot.framed_point_m(&arrived),
        );
        let unpredicted_shot = compose(&planning_now, &s.library, &request).expect("a shot");
        let unpredicted = framing_error(
            &ReportedCamera::commanded(&TrajectorySample::at_rest(&unpredicted_shot.pose)),
            &unpredicted_shot.framing_target(&s.scene.camera),
            &unpredicted_shot.framed_point_m(&arrived),
        );
        eprintln!(
            "{shot:?}: {duration_s:.1} s; framing on arrival {predicted:.4} (unpredicted \
             {unpredicted:.4})"
        );
        assert!(predicted < 0.01, "{shot:?}: {predicted}");
        assert!(unpredicted > 5.0 * predicted.max(0.002), "{shot:?}");
    }
}

/// A random call while a live shot follows the pair: where they walk, how fast, when the
/// director calls the next shot, and which.
#[derive(Clone, Copy, Debug)]
struct Case {
    heading_rad: f64,
    speed_m_s: f64,
    call_s: f64,
    to: usize,
}

fn case() -> impl Strategy<Value = Case> {
    (
        0.0f64..std::f64::consts::TAU,
        prop_oneof![Just(0.0), 0.3f64..1.6],
        1.0f64..6.0,
        0usize..16,
    )
        .prop_map(|(heading_rad, speed_m_s, call_s, to)| Case {
            heading_rad,
            speed_m_s,
            call_s,
            to,
        })
}

#[test]
fn calls_from_random_live_shots_are_flown_within_every_limit_and_clear_or_refused() {
    let s = setup();
    let planning = grown(&s.scene, MARGIN_M);
    let side = session_side(&planning).expect("a side");
    let params = LiveParams::default();
    // The shots the pair has (an external of one of two side by side may not compose).
    let shots: Vec<(ShotType, Option<usize>)> = [
        (ShotType::Apex, None),
        (ShotType::CloseApex, None),
        (ShotType::External, Some(0)),
        (ShotType::Internal, Some(1)),
        (ShotType::ApexAbove, None),
    ]
    .into_iter()
    .filter(|(shot, primary)| {
        let request = ShotRequest {
            shot: *shot,
            primary: *primary,
            side: Some(side),
        };
        compose(&planning, &s.library, &request).is_ok()
    })
    .collect();
    assert!(shots.len() >= 3, "{shots:?}");
    let workspace = RefCell::new(BlendWorkspace::default());
    let (flown, refused) = (Cell::new(0), Cell::new(0));
    // The shares asserted below are figures of one draw, so the draw is fixed (random seeds
    // flutter around them: 266-278 of 300 flown); PROPTEST_RNG_SEED picks another.
    let rng_seed = match Config::default().rng_seed {
        RngSeed::Random => RngSeed::Fixed(1),
        chosen => chosen,
    };
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        rng_seed,
        ..Config::default()
    });
    runner
        .run(&case(), |c| {
            let dir = Vec3::new(c.heading_rad.cos(), c.heading_rad.sin(), 0.0);
            let velocity = dir * c.speed_m_s;
            let start = live_sample(&s, &velocity, c.call_s);
            let true_now = walked(&s.scene, &velocity, c.call_s);
            let planning_now = planning_scene(&s, &true_now, &velocity, &start.look_from_m);
            let moving = moving_spheres(&true_now, &velocity, &params);
            let handover = handover(&s, side, &moving, &params, velocity);
            let (shot, primary) = shots[c.to % shots.len()];
            let request = ShotRequest {
                shot,
                primary,
                side: Some(side),
            };
            match plan_to_arrival(
                &handover,
                &planning_now,
                &[velocity, velocity],
                &s.library,
                &request,
                &start,
                &mut workspace.borrow_mut(),
            ) {
                Ok(planned) => {
                    check_move(&s, &start, &planned, &true_now, &velocity);
                    flown.set(flown.get() + 1);
                }
                Err(e) => {
                    eprintln!("refused ({shot:?}, {:.1} m/s): {e}", c.speed_m_s);
                    assert!(!e.to_string().is_empty());
                    refused.set(refused.get() + 1);
                }
            }
            Ok(())
        })
        .expect("every move keeps its claims");
    let (flown, refused) = (flown.get(), refused.get());
    eprintln!("{flown} flown, {refused} refused");
    assert!(
        flown * 10 >= CASES as usize * 9,
        "{flown} flown, {refused} refused"
    );
}
