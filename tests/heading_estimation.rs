//! Where the tracked people face (issue 15, "Where people face"): the gaze the trackers publish
//! against the simulator's true gaze, for every scene script, through the product's tracking
//! path (SBP encoded, framed, tracked).
//!
//! Three set-ups: the field's (the Piksi's IMU, a bearing configured at the start, the heading
//! from motion on: what `SubjectTrackers` and a field file give); the IMU without a bearing (the
//! heading comes from the first walk); and no IMU at all (the course over ground is all there is).
//! The figures are per epoch over both subjects, from the start of the paths to two seconds after
//! the last one stops; degrees.

use cinepilot::core::geometry::Vec3;
use cinepilot::files::load_scene;
use cinepilot::report::tracking::{REPORT_ORIGIN, SimulatedTracker, tracker_settings};
use cinepilot::sim::SceneScript;
use cinepilot::sim::piksi::{NoiseProfile, PiksiConfig};
use cinepilot::tracking::TrackerSettings;

/// Standing before the paths start, seconds (the filters settle, the gyro bias is learnt).
const LEAD_IN_S: f64 = 2.0;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Setup {
    /// The IMU, a configured bearing, heading from motion.
    Field,
    /// The IMU, no bearing.
    NoBearing,
    /// No IMU, no bearing: the course over ground.
    NoImu,
}

/// One epoch: seconds since the paths started, the published ENU yaw (None: unknown), the true
/// one, the true horizontal speed (m/s).
type Sample = (f64, Option<f64>, f64, f64);

fn scene() -> cinepilot::core::model::Scene {
    load_scene(std::path::Path::new("assets/scenes/selfie-pair.toml")).expect("the asset loads")
}

fn yaw_of(v: &Vec3) -> f64 {
    v.y.atan2(v.x)
}

fn wrap_deg(a_rad: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    ((a_rad + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI).to_degrees()
}

/// Each subject's samples of `script` under `setup`.
fn run(script: SceneScript, setup: Setup) -> Vec<Vec<Sample>> {
    let scene = scene();
    let camera_m = Vec3::new(0.5, 7.0, 2.5);
    let duration_s = script.duration_s(&scene, camera_m) + 2.0;
    script
        .motions(&scene, camera_m)
        .into_iter()
        .enumerate()
        .map(|(i, motion)| {
            let sender = 20 + i as u16;
            let config = PiksiConfig::new(
                sender,
                NoiseProfile::rtk(),
                motion,
                REPORT_ORIGIN,
                3 + i as u64,
            );
            let field = tracker_settings(&config, "s");
            let settings = TrackerSettings {
                initial_yaw_rad: match setup {
                    Setup::Field => field.initial_yaw_rad,
                    Setup::NoBearing | Setup::NoImu => None,
                },
                ..field
            };
            assert!(settings.heading_from_motion, "the field's default");
            let mut tracker = SimulatedTracker::with_settings(config, settings);
            if setup == Setup::NoImu {
                tracker = tracker.without_imu();
            }
            tracker.advance_to(LEAD_IN_S);
            let _standing = tracker.start_path(LEAD_IN_S).is_err();
            tracker
                .advance_to(LEAD_IN_S + duration_s)
                .into_iter()
                .map(|e| {
                    (
                        e.sim_t_s - LEAD_IN_S,
                        e.state.gaze.as_ref().map(yaw_of),
                        yaw_of(&e.truth.gaze()),
                        e.truth.head_velocity_m_s.xy().norm(),
                    )
                })
                .collect()
        })
        .collect()
}

/// Sorted absolute errors of the samples with a published gaze.
fn errors_deg(samples: &[Vec<Sample>]) -> Vec<f64> {
    let mut errors: Vec<f64> = samples
        .iter()
        .flatten()
        .filter_map(|(_, est, truth, _)| est.map(|e| wrap_deg(e - truth).abs()))
        .collect();
    errors.sort_by(f64::total_cmp);
    errors
}

fn p95(sorted: &[f64]) -> f64 {
    sorted[((sorted.len() as f64 * 0.95).ceil() as usize).clamp(1, sorted.len()) - 1]
}

/// The delay (a whole number of 0.1 s epochs) that best lines the published heading up with the
/// true one: the lag, seconds.
fn lag_s(samples: &[Sample]) -> f64 {
    let known: Vec<&Sample> = samples.iter().filter(|s| s.1.is_some()).collect();
    (0..=15)
        .map(|k| {
            let sum: f64 = known
                .iter()
                .skip(k)
                .zip(&known)
                .map(|(now, earlier)| wrap_deg(now.1.unwrap() - earlier.2).powi(2))
                .sum();
            (k, sum / (known.len() - k) as f64)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k as f64 * 0.1)
        .expect("delays")
}

#[test]
fn with_the_imu_the_gaze_follows_every_script_within_a_few_degrees() {
    for script in SceneScript::ALL {
        let samples = run(script, Setup::Field);
        let errors = errors_deg(&samples);
        assert_eq!(
            errors.len(),
            samples.iter().map(Vec::len).sum::<usize>(),
            "never unknown"
        );
        let (p95, max) = (p95(&errors), errors[errors.len() - 1]);
        println!("{script}: p95 {p95:.1} max {max:.1} deg");
        // A slow turn on the spot once became gyro bias (Theo's 10 degrees at 3 deg/s in
        // walk-together left 17 degrees of drift); a walk beside the partner's gaze (circling)
        // must not be pulled toward the path.
        assert!(
            p95 <= 3.0 && max <= 5.0,
            "{script}: p95 {p95:.1}, max {max:.1} deg"
        );
    }
}

#[test]
fn with_the_imu_a_turn_shows_without_lag() {
    for script in [SceneScript::WalkTogether, SceneScript::Circling] {
        for (i, subject) in run(script, Setup::Field).iter().enumerate() {
            let lag = lag_s(subject);
            assert!(lag <= 0.1, "{script} subject {i}: lag {lag:.1} s");
        }
    }
}

#[test]
fn without_a_bearing_the_first_walk_gives_the_heading_and_the_gyro_keeps_it() {
    let samples = run(SceneScript::StopAndGo, Setup::NoBearing);
    for subject in &samples {
        let walks = subject.iter().position(|s| s.3 > 0.1).expect("a walk");
        let first = subject
            .iter()
            .position(|s| s.1.is_some())
            .expect("the walk gives it");
        let after_s = subject[first].0 - subject[walks].0;
        assert!(after_s <= 1.0, "known {after_s:.1} s into the walk");
        assert!(
            subject[first..].iter().all(|s| s.1.is_some()),
            "kept through the stops"
        );
    }
    let errors = errors_deg(&samples);
    assert!(p95(&errors) <= 3.0, "p95 {:.1}", p95(&errors));
}

#[test]
fn without_an_imu_the_course_is_the_heading_without_the_old_second_of_lag() {
    let samples = run(SceneScript::WalkTogether, Setup::NoImu);
    let errors = errors_deg(&samples);
    // With a first-order pull at 1/s the 45 degree turn left the gaze 12 degrees behind (p95).
    assert!(p95(&errors) <= 4.0, "p95 {:.1}", p95(&errors));
    for (i, subject) in samples.iter().enumerate() {
        let lag = lag_s(subject);
        assert!(lag <= 0.3, "subject {i}: lag {lag:.1} s");
    }
}
