//! Live shots in closed loop with a vehicle that flies its setpoints exactly (the controller's
//! own quality; the simulated Solo and the real autopilot are flown by `report live` and the
//! fly tests): the framing error of DESIGN section 10 against the subjects' true positions, and
//! the clearance to their true spheres, on scripted motion.

use cinepilot::core::framing::{FramingSummary, ReportedCamera, framing_error};
use cinepilot::core::geometry::Vec3;
use cinepilot::core::live::{LiveController, LiveParams, LiveStatus, SubjectTrack};
use cinepilot::core::model::Scene;
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::timing::TrajectorySample;
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_scene, load_shot_library, load_vehicle,
};
use cinepilot::sim::SceneScript;
use cinepilot::sim::piksi::jet::{rate3, value3};
use cinepilot::sim::piksi::motion::Trajectory;

const DT_S: f64 = 0.04;
/// The flight margin `fly` plans with (`director::FLIGHT_MARGIN_M`).
const MARGIN_M: f64 = 0.3;

/// A subject's true state at one time.
#[derive(Clone, Copy)]
struct Truth {
    position_m: Vec3,
    velocity_m_s: Vec3,
    heading_rad: f64,
}

struct Outcome {
    framing: FramingSummary,
    min_clearance_m: f64,
    holds: usize,
    /// The tightest crop flown: the least share of the sensor's width kept.
    min_resolution: f64,
}

fn library() -> ShotLibrary {
    load_shot_library(&default_shots_path()).expect("the shot library")
}

/// The shot's first pose (as the move that reached it planned it).
fn first_pose(scene: &Scene, shot: ShotType) -> Vec3 {
    let side = session_side(scene).expect("a side");
    let request = ShotRequest {
        shot,
        primary: None,
        side: Some(side),
    };
    let mut planning = scene.clone();
    for s in &mut planning.subjects {
        s.d_min_m += MARGIN_M;
    }
    compose(&planning, &library(), &request)
        .expect("a shot")
        .pose
        .look_from_m
}

/// The subjects of `scene` moving as `script` says (started at t = 0), as truths.
fn scripted(scene: &Scene, shot: ShotType, script: SceneScript) -> impl Fn(f64) -> [Truth; 2] {
    let mut walkers = script
        .motions(scene, first_pose(scene, shot))
        .map(Trajectory::new);
    for w in &mut walkers {
        w.start_path(0.0);
    }
    move |t: f64| {
        walkers.each_ref().map(|w| {
            let jets = w.at(t);
            Truth {
                position_m: value3(&jets.head_m),
                velocity_m_s: rate3(&jets.head_m),
                // Compass (clockwise from north) to ENU (counter-clockwise from east).
                heading_rad: std::f64::consts::FRAC_PI_2 - jets.heading_rad.value,
            }
        })
    }
}

/// Fly `shot` live for `seconds` while the subjects move as `truth` says.
fn fly_live(
    scene: &Scene,
    shot: ShotType,
    truth: impl Fn(f64) -> [Truth; 2],
    seconds: f64,
) -> Outcome {
    let library = library();
    let profile = load_vehicle(&default_vehicle_path()).expect("the vehicle profile");
    let side = session_side(scene).expect("a side");
    let request = ShotRequest {
        shot,
        primary: None,
        side: Some(side),
    };
    // The move that reached the shot planned it around spheres grown by the flight margin.
    let mut planning = scene.clone();
    for s in &mut planning.subjects {
        s.d_min_m += MARGIN_M;
    }
    let first = compose(&planning, &library, &request).expect("a shot");
    let start = TrajectorySample::at_rest(&first.pose);
    let mut controller =
        LiveController::new(request, &start, &profile, LiveParams::default(), MARGIN_M);
    let mut errors = Vec::new();
    let mut min_clearance_m = f64::INFINITY;
    let mut holds = 0;
    let mut min_resolution = f64::INFINITY;
    let tan_half_max = (0.5 * scene.camera.fov_max_rad).tan();
    let ticks = (seconds / DT_S).round() as usize;
    for k in 1..=ticks {
        let t = k as f64 * DT_S;
        let now = truth(t);
        let tracks = now.map(|s| SubjectTrack {
            position_m: s.position_m,
            velocity_m_s: s.velocity_m_s,
            gaze: Some(Vec3::new(s.heading_rad.cos(), s.heading_rad.sin(), 0.0)),
            sigma_m: 0.02,
        });
        let tick = controller.step(scene, &tracks, None, &library, DT_S);
        if matches!(tick.status, LiveStatus::Hold(_)) {
            holds += 1;
        }
        min_resolution = min_resolution.min((0.5 * tick.framing.fov_rad).tan() / tan_half_max);
        let camera = ReportedCamera {
            position_m: tick.sample.look_from_m,
            yaw_rad: tick.sample.yaw_rad,
            gimbal_pitch_rad: tick.sample.gimbal_pitch_rad,
        };
        let framed = 0.5 * (now[0].position_m + now[1].position_m);
        errors.push(framing_error(&camera, &tick.framing, &framed));
        for (s, subject) in now.iter().zip(&scene.subjects) {
            min_clearance_m = min_clearance_m
                .min((tick.sample.look_from_m - s.position_m).norm() - subject.d_min_m);
        }
    }
    Outcome {
        framing: FramingSummary::of(&errors).expect("ticks"),
        min_clearance_m,
        holds,
        min_resolution,
    }
}

/// Both walking side by side at `speed` along `heading` (ENU, from east), from rest with a
/// 1 s smooth start.
fn side_by_side(scene: &Scene, speed_m_s: f64, heading_rad: f64) -> impl Fn(f64) -> [Truth; 2] {
    let starts = scene.subjects.each_ref().map(|s| s.position_m);
    let dir = Vec3::new(heading_rad.cos(), heading_rad.sin(), 0.0);
    move |t: f64| {
        // Smooth start over 1 s: speed ramps as smoothstep.
        let ramp_s = 1.0;
        let (distance_m, v) = if t < ramp_s {
            let u = t / ramp_s;
            (
                speed_m_s * ramp_s * (u * u * u - 0.5 * u * u * u * u),
                speed_m_s * (3.0 * u * u - 2.0 * u * u * u),
            )
        } else {
            (speed_m_s * (t - 0.5 * ramp_s), speed_m_s)
        };
        starts.map(|p| Truth {
            position_m: p + dir * distance_m,
            velocity_m_s: dir * v,
            heading_rad,
        })
    }
}

fn selfie_pair() -> Scene {
    load_scene(std::path::Path::new("assets/scenes/selfie-pair.toml")).expect("the scene")
}

#[test]
fn a_pair_walking_at_1_4_m_s_stays_framed_within_the_targets() {
    let scene = selfie_pair();
    for shot in [ShotType::Apex, ShotType::CloseApex] {
        // Sideways, across the camera's view (east).
        let out = fly_live(&scene, shot, side_by_side(&scene, 1.4, 0.0), 12.0);
        eprintln!(
            "{shot:?}: framing rms {:.4} p95 {:.4} max {:.4}, clearance {:.2} m",
            out.framing.rms, out.framing.p95, out.framing.max, out.min_clearance_m
        );
        assert!(out.framing.rms <= 0.02, "{shot:?}: rms {}", out.framing.rms);
        assert!(out.framing.p95 <= 0.04, "{shot:?}: p95 {}", out.framing.p95);
        assert!(out.min_clearance_m >= 0.0);
        assert_eq!(out.holds, 0);
    }
}

#[test]
fn scripted_walks_are_framed_within_the_targets_and_kept_clear() {
    let scene = selfie_pair();
    for (script, rms_max, p95_max) in [
        (SceneScript::WalkTogether, 0.02, 0.04),
        (SceneScript::StopAndGo, 0.02, 0.04),
        (SceneScript::Jog, 0.05, 1.0),
        // Half a turn round each other in 3 s: the camera goes round at what the yaw rate
        // allows (the size gives), the placement holds.
        (SceneScript::Circling, 0.02, 0.04),
    ] {
        let seconds = script.duration_s(&scene, first_pose(&scene, ShotType::Apex)) + 2.0;
        let out = fly_live(
            &scene,
            ShotType::Apex,
            scripted(&scene, ShotType::Apex, script),
            seconds,
        );
        eprintln!(
            "{script}: framing rms {:.4} p95 {:.4} max {:.4}, clearance {:.2} m, holds {}",
            out.framing.rms, out.framing.p95, out.framing.max, out.min_clearance_m, out.holds
        );
        assert!(
            out.framing.rms <= rms_max,
            "{script}: rms {}",
            out.framing.rms
        );
        assert!(
            out.framing.p95 <= p95_max,
            "{script}: p95 {}",
            out.framing.p95
        );
        assert!(
            out.min_clearance_m >= 0.0,
            "{script}: clearance {}",
            out.min_clearance_m
        );
        assert_eq!(out.holds, 0, "{script}");
    }
}

#[test]
fn every_script_keeps_the_camera_out_of_the_true_spheres() {
    let scene = selfie_pair();
    for script in SceneScript::ALL {
        for shot in [ShotType::Apex, ShotType::CloseApex] {
            let seconds = script.duration_s(&scene, first_pose(&scene, shot)) + 2.0;
            let out = fly_live(&scene, shot, scripted(&scene, shot, script), seconds);
            eprintln!(
                "{script} {shot:?}: framing rms {:.4} p95 {:.4}, clearance {:.2} m, holds {}, \
                 crop {:.2}",
                out.framing.rms,
                out.framing.p95,
                out.min_clearance_m,
                out.holds,
                out.min_resolution
            );
            assert!(
                out.min_clearance_m >= 0.0,
                "{script} {shot:?}: clearance {}",
                out.min_clearance_m
            );
            // Held back from people walking at it, the shot once cropped to a fifth of the
            // sensor's width (the close apex of walk-together); the size gives instead.
            let floor = LiveParams::default().min_resolution;
            assert!(
                out.min_resolution >= floor - 1e-6,
                "{script} {shot:?}: cropped to {:.2} of the width",
                out.min_resolution
            );
        }
    }
}
