//! The stream's guards (issue 5's watchdogs): what stops a transition while it streams, so that
//! the caller holds the vehicle (abort-and-hold, as far as the link allows).
//!
//! Owns: the lost-link guard (nothing from the vehicle for [`LINK_LOST_AFTER`]), the geofence
//! guard (the vehicle outside the fence now, or predicted to be within a horizon), the tracker
//! guard (a subject's tracker stale or degraded), and [`all_of`], which asks each in turn. Each
//! is a [`Guard`]: asked before every setpoint, it names the reason to stop.
//!
//! The geofence prediction is relative to the plan, which the planner already keeps inside the
//! fence: the vehicle's position `h` seconds on is predicted as where the plan will be then,
//! plus how far the vehicle is off the plan now, plus how fast that is growing,
//! `plan(t + h) + (p - plan(t)) + (v - plan'(t)) h`. A vehicle that follows its plan never trips
//! it, however close to the fence the plan runs; one that a gust or a bad estimate carries
//! towards the fence trips it up to `h` seconds before it gets there. And since the stop that
//! follows is BRAKE, which runs on along the velocity (see `core::flight::link_loss`), the
//! guard also trips when braking from where the vehicle will be at the next tick would stop
//! it outside the fence.

use std::sync::Arc;
use std::time::Instant;

use crate::core::flight::VehicleProfile;
use crate::core::flight::link_loss::{Setpoint, abort_stop_m};
use crate::core::flight::link_profile::LinkProfile;
use crate::core::flight::profile::Geofence;
use crate::core::geometry::Vec3;
use crate::core::timing::TimedTrajectory;
use crate::link::session::{LINK_LOST_AFTER, Session};
use crate::link::stream::{Guard, GuardTick};
use crate::tracking::TrackingHub;

/// How far ahead the geofence guard looks by default, seconds.
pub const FENCE_HORIZON_S: f64 = 1.0;

/// Stops the stream when the link is lost: nothing from the vehicle for [`LINK_LOST_AFTER`].
pub fn link_guard(session: Arc<Session>) -> Guard {
    Box::new(move |_tick| {
        let silent_s = session.state().silent_s(Instant::now())?;
        (silent_s > LINK_LOST_AFTER.as_secs_f64())
            .then(|| format!("link lost: nothing from the vehicle for {silent_s:.1} s"))
    })
}

/// Stops the stream when the vehicle's reported position is outside `fence` (ENU around the
/// base station), is predicted to be within `horizon_s`, or would be once BRAKE (as `link`
/// bounds its run) stopped it from the next tick (see the module documentation).
pub fn fence_guard(
    session: Arc<Session>,
    fence: Geofence,
    horizon_s: f64,
    link: LinkProfile,
) -> Guard {
    Box::new(move |tick: &GuardTick| {
        let (position, velocity, _) = tick.world.vehicle_m(&session.state())?;
        if let Some(breach) = fence.breach(&position) {
            return Some(format!("geofence: the vehicle is {breach}"));
        }
        let next = Setpoint {
            position_m: position + velocity / tick.trajectory.rate_hz,
            velocity_m_s: velocity,
            acceleration_m_s2: Vec3::zeros(),
        };
        let (_, stop) = abort_stop_m(&next, &link);
        if let Some(breach) = fence.breach(&stop) {
            return Some(format!("geofence: braking would stop the vehicle {breach}"));
        }
        let (predicted, h) =
            predicted_position_m(tick.trajectory, tick.index, &position, &velocity, horizon_s)?;
        fence
            .breach(&predicted)
            .map(|breach| format!("geofence: in {h:.1} s the vehicle would be {breach}"))
    })
}

/// Where the vehicle at `position_m` moving at `velocity_m_s` is predicted to be `horizon_s`
/// after sample `index` of `trajectory` (or at its end, if sooner), and after how long:
/// `plan(t + h) + (p - plan(t)) + (v - plan'(t)) h`. Pure.
pub fn predicted_position_m(
    trajectory: &TimedTrajectory,
    index: usize,
    position_m: &Vec3,
    velocity_m_s: &Vec3,
    horizon_s: f64,
) -> Option<(Vec3, f64)> {
    let samples = &trajectory.samples;
    let now = samples.get(index)?;
    let steps = (horizon_s * trajectory.rate_hz).round().max(0.0) as usize;
    let ahead = samples.get(index + steps).or(samples.last())?;
    let h = ahead.t_s - now.t_s;
    let predicted =
        ahead.look_from_m + (position_m - now.look_from_m) + (velocity_m_s - now.velocity_m_s) * h;
    Some((predicted, h))
}

/// Stops the stream when the tracker of any of `roles` (the subjects filmed) is stale or
/// degraded: no state, a state older than its stale limit, or a fix below RTK float.
pub fn tracker_guard(hub: Arc<TrackingHub>, roles: Vec<String>) -> Guard {
    Box::new(move |_tick| {
        let now = Instant::now();
        for snapshot in hub.snapshots() {
            if !roles.contains(&snapshot.name) || !snapshot.is_stale(now) {
                continue;
            }
            let why = match (&snapshot.state, snapshot.age_s(now)) {
                (None, _) | (_, None) => "no state yet".to_string(),
                (Some(state), Some(_)) if state.stale => {
                    format!("fix degraded to {:?}", state.fix)
                }
                (Some(_), Some(age)) => format!("no state for {age:.1} s"),
            };
            return Some(format!("tracker {}: {why}", snapshot.name));
        }
        None
    })
}

/// Every flight's guards: the link, the profile's geofence (now, predicted a second ahead, and
/// where BRAKE would stop), and, with a tracking service, the trackers of `roles` (the subjects
/// filmed).
pub fn flight_guards(
    session: &Arc<Session>,
    profile: &VehicleProfile,
    trackers: Option<(&Arc<TrackingHub>, &[String])>,
) -> Guard {
    let mut all = vec![
        link_guard(session.clone()),
        fence_guard(
            session.clone(),
            profile.geofence.clone(),
            FENCE_HORIZON_S,
            profile.link.clone(),
        ),
    ];
    if let Some((hub, roles)) = trackers {
        all.push(tracker_guard(hub.clone(), roles.to_vec()));
    }
    all_of(all)
}

/// One guard asking each of `guards` in turn; the first reason wins.
pub fn all_of(mut guards: Vec<Guard>) -> Guard {
    Box::new(move |tick| guards.iter_mut().find_map(|g| g(tick)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::timing::{Timing, TrajectorySample};

    /// East at 2 m/s for 4 s, sampled at 25 Hz.
    fn east() -> TimedTrajectory {
        let samples = (0..=100)
            .map(|k| {
                let t = k as f64 / 25.0;
                TrajectorySample {
                    t_s: t,
                    look_from_m: Vec3::new(2.0 * t, 0.0, 3.0),
                    velocity_m_s: Vec3::new(2.0, 0.0, 0.0),
                    acceleration_m_s2: Vec3::zeros(),
                    jerk_m_s3: Vec3::zeros(),
                    look_at_m: Vec3::new(2.0 * t + 5.0, 0.0, 0.0),
                    yaw_rad: 0.0,
                    yaw_rate_rad_s: 0.0,
                    gimbal_pitch_rad: 0.0,
                    gimbal_rate_rad_s: 0.0,
                    view_pitch_rad: 0.0,
                    fov_rad: 1.0,
                }
            })
            .collect();
        TimedTrajectory {
            timing: Timing {
                shortest_duration_s: 4.0,
                duration_s: 4.0,
                pace_factor: 1.0,
                binding_limit: None,
                peak_usage: Vec::new(),
                gimbal_saturation_rad: 0.0,
            },
            rate_hz: 25.0,
            samples,
        }
    }

    #[test]
    fn a_vehicle_on_its_plan_is_predicted_where_the_plan_goes() {
        let plan = east();
        let on_plan = &plan.samples[25];
        let (p, h) =
            predicted_position_m(&plan, 25, &on_plan.look_from_m, &on_plan.velocity_m_s, 1.0)
                .unwrap();
        assert!((h - 1.0).abs() < 1e-12);
        assert!((p - plan.samples[50].look_from_m).norm() < 1e-12, "{p:?}");
    }

    #[test]
    fn a_vehicle_pushed_off_its_plan_is_predicted_further_off() {
        let plan = east();
        let now = &plan.samples[25];
        // 0.5 m north of the plan and drifting north at 1 m/s: 1.5 m north in a second.
        let position = now.look_from_m + Vec3::new(0.0, 0.5, 0.0);
        let velocity = now.velocity_m_s + Vec3::new(0.0, 1.0, 0.0);
        let (p, _) = predicted_position_m(&plan, 25, &position, &velocity, 1.0).unwrap();
        assert!((p - (plan.samples[50].look_from_m + Vec3::new(0.0, 1.5, 0.0))).norm() < 1e-12);
        // Near the end the horizon is what is left of the plan.
        let (_, h) = predicted_position_m(&plan, 90, &position, &velocity, 1.0).unwrap();
        assert!((h - 0.4).abs() < 1e-9, "{h}");
        assert!(predicted_position_m(&plan, 101, &position, &velocity, 1.0).is_none());
    }
}
