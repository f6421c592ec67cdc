//! The per-tracker estimator on hand-built streams: orientation from MSG_ORIENT_QUAT, heading
//! from motion and from a configured bearing, the lever arm applied with the orientation, the
//! sender filter, and a gap between fixes marking the state stale.

#[path = "support/sbp_epochs.rs"]
mod sbp_epochs;

use cinepilot::tracking::{TrackedState, Tracker, TrackerSettings};
use nalgebra::{UnitQuaternion, Vector3};
use sbp::Sbp;
use sbp::messages::navigation::MsgVelNed;
use sbp::messages::orientation::MsgOrientQuat;
use sbp_epochs::{SENDER, epoch};

fn run(tracker: &mut Tracker, messages: &[Sbp]) -> Vec<TrackedState> {
    messages.iter().flat_map(|m| tracker.ingest(m)).collect()
}

/// An epoch walking north at `speed_m_s` (the velocity message says so; positions follow).
fn walking_epoch(k: u32, speed_m_s: f64) -> Vec<Sbp> {
    let north_mm = (speed_m_s * 100.0 * f64::from(k)) as i32;
    let mut messages = epoch(500_000 + 100 * k, north_mm);
    for m in &mut messages {
        if let Sbp::MsgVelNed(v) = m {
            *v = MsgVelNed {
                n: (speed_m_s * 1000.0) as i32,
                ..v.clone()
            };
        }
    }
    messages
}

#[test]
fn orient_quat_gives_the_gaze_and_turns_the_lever_arm() {
    let mut settings = TrackerSettings::named("Ana");
    // Antenna 10 cm behind and 20 cm above the head centre.
    settings.lever_arm_m = Vector3::new(0.1, 0.0, 0.2);
    let mut tracker = Tracker::new(settings);
    // Body (x forward, y right, z down) facing north and level, relative to NED: yaw 0.
    let q = UnitQuaternion::<f64>::identity();
    let scale = 2f64.powi(31);
    let quat = Sbp::MsgOrientQuat(MsgOrientQuat {
        sender_id: Some(SENDER),
        tow: 600_000,
        w: (q.w * scale).min(f64::from(i32::MAX)) as i32,
        x: 0,
        y: 0,
        z: 0,
        w_accuracy: 0.0,
        x_accuracy: 0.0,
        y_accuracy: 0.0,
        z_accuracy: 0.0,
        flags: 1,
    });
    let mut messages = epoch(600_000, 0);
    // The receiver must be known first: its position message comes before the quaternion.
    messages.insert(2, quat);
    let states = run(&mut tracker, &messages);
    let state = states.last().expect("a state");
    let gaze = state.gaze.expect("the receiver gives the orientation");
    assert!(
        (gaze - Vector3::y()).norm() < 1e-6,
        "facing north: {gaze:?}"
    );
    // Forward 10 cm is north, down 20 cm is down.
    let expected = Vector3::new(0.0, 0.1, -0.2);
    assert!(
        (state.position_m - expected).norm() < 1e-3,
        "{:?}",
        state.position_m
    );
    assert!(
        state.sigma_m < 0.05,
        "no lever-arm doubt: {}",
        state.sigma_m
    );
}

#[test]
fn walking_sets_the_heading_and_an_unknown_heading_widens_sigma() {
    let mut settings = TrackerSettings::named("Ana");
    settings.lever_arm_m = Vector3::new(0.15, 0.0, 0.2);
    let mut tracker = Tracker::new(settings);
    let standing: Vec<Sbp> = (0..3).flat_map(|k| walking_epoch(k, 0.0)).collect();
    let states = run(&mut tracker, &standing);
    let still = states.last().expect("a state");
    assert!(still.gaze.is_none());
    assert!(
        still.sigma_m >= 0.15,
        "the lever arm's horizontal part is unknown: {}",
        still.sigma_m
    );
    let walking: Vec<Sbp> = (3..30).flat_map(|k| walking_epoch(k, 1.5)).collect();
    let states = run(&mut tracker, &walking);
    let moving = states.last().expect("a state");
    let gaze = moving.gaze.expect("walking gives the heading");
    assert!(
        (gaze - Vector3::y()).norm() < 0.05,
        "walking north: {gaze:?}"
    );
    assert!(moving.sigma_m < 0.1, "{}", moving.sigma_m);
}

#[test]
fn a_configured_bearing_gives_the_gaze_before_any_motion() {
    let mut settings = TrackerSettings::named("Ana");
    // Facing east: ENU yaw 0.
    settings.initial_yaw_rad = Some(0.0);
    let mut tracker = Tracker::new(settings);
    let states = run(&mut tracker, &epoch(700_000, 0));
    let gaze = states[0].gaze.expect("configured");
    assert!((gaze - Vector3::x()).norm() < 1e-9, "{gaze:?}");
}

#[test]
fn another_sender_is_ignored_and_a_gap_marks_the_state_stale() {
    let mut settings = TrackerSettings::named("Ana");
    settings.sender_id = Some(SENDER + 1);
    let mut tracker = Tracker::new(settings);
    assert!(run(&mut tracker, &epoch(800_000, 0)).is_empty());
    assert_eq!(tracker.counts.other_sender, 4);

    let mut tracker = Tracker::new(TrackerSettings::named("Ana"));
    let first = run(&mut tracker, &epoch(800_000, 0));
    assert!(!first[0].stale);
    // The next fix comes 0.8 s later: over the 0.5 s limit.
    let late = run(&mut tracker, &epoch(800_800, 0));
    assert!(!late[0].stale, "a fix now: {:?}", late[0]);
    // An epoch with no valid fix after the gap predicts and is stale.
    let none = run(&mut tracker, &sbp_epochs::epoch_in_mode(801_400, 0, 0));
    assert!(none[0].stale && none[0].fix_age_s > 0.5, "{:?}", none[0]);
}
