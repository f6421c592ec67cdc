//! The subjects a flight plans around (for `fly` and the console): the scene's, or with a field configuration each one moved
//! to where its tracker says it is (its sphere grown by the tracker's uncertainty), and every
//! sphere grown by the flight margin.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::core::geometry::Vec3;
use crate::core::live::SubjectTrack;
use crate::core::model::Scene;
use crate::tracking::{TrackingHub, tracked_subject};

/// The scene's subjects that have a tracker in `hub`, by name.
pub fn tracked_roles(scene: &Scene, hub: &TrackingHub) -> Vec<String> {
    let names: Vec<String> = hub.snapshots().iter().map(|s| s.name.clone()).collect();
    scene
        .subjects
        .iter()
        .filter(|s| names.contains(&s.name))
        .map(|s| s.name.clone())
        .collect()
}

/// Wait until every tracker of `roles` has a state that is not stale.
pub fn wait_for_trackers(
    hub: &TrackingHub,
    roles: &[String],
    timeout: Duration,
) -> Result<(), String> {
    let deadline = Instant::now() + timeout;
    loop {
        let now = Instant::now();
        let waiting: Vec<String> = hub
            .snapshots()
            .iter()
            .filter(|s| roles.contains(&s.name) && s.is_stale(now))
            .map(|s| s.name.clone())
            .collect();
        if waiting.is_empty() {
            return Ok(());
        }
        if now > deadline {
            return Err(format!(
                "no fresh RTK state from the tracker of {} in {} s",
                waiting.join(", "),
                timeout.as_secs()
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The scene to plan the next move in: each tracked subject where its tracker says (refused if
/// its tracker is stale now), then every sphere grown by `margin_m`.
pub fn planning_scene(
    scene: &Scene,
    hub: Option<&Arc<TrackingHub>>,
    margin_m: f64,
) -> Result<Scene, String> {
    let mut planning = scene.clone();
    if let Some(hub) = hub {
        let now = Instant::now();
        for snapshot in hub.snapshots() {
            let Some(subject) = planning
                .subjects
                .iter_mut()
                .find(|s| s.name == snapshot.name)
            else {
                continue;
            };
            match (&snapshot.state, snapshot.is_stale(now)) {
                (Some(state), false) => *subject = tracked_subject(subject, state),
                _ => {
                    return Err(format!(
                        "the tracker of {} is stale: no move is planned around it",
                        snapshot.name
                    ));
                }
            }
        }
    }
    for s in &mut planning.subjects {
        s.d_min_m += margin_m;
    }
    Ok(planning)
}

/// Each subject of `scene` as its tracker in `hub` says now (carried to now by its velocity),
/// or as in `previous` where it has no fresh state (a stale one keeps its last track: the
/// stream's tracker guard stops the flight).
pub fn tracks_now(
    scene: &Scene,
    hub: &TrackingHub,
    previous: &[SubjectTrack; 2],
) -> [SubjectTrack; 2] {
    let mut tracks = *previous;
    let now = Instant::now();
    for snapshot in hub.snapshots() {
        let Some(i) = scene.subject_index(&snapshot.name) else {
            continue;
        };
        if let (Some(state), Some(age_s)) = (&snapshot.state, snapshot.age_s(now)) {
            tracks[i] = SubjectTrack {
                position_m: state.position_m + state.velocity_m_s * age_s,
                velocity_m_s: state.velocity_m_s,
                gaze: state.gaze.or(tracks[i].gaze),
                sigma_m: state.sigma_m,
            };
        }
    }
    tracks
}

/// The scene's subjects standing where it puts them, as tracks.
pub fn standing_tracks(scene: &Scene) -> [SubjectTrack; 2] {
    scene.subjects.each_ref().map(|s| SubjectTrack {
        position_m: s.position_m,
        velocity_m_s: Vec3::zeros(),
        gaze: Some(s.gaze),
        sigma_m: 0.0,
    })
}
