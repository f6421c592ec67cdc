//! The operator's deadband and lead on one subject: where a live shot takes a subject to be.
//!
//! A standing subject's anchor moves only by what the subject moves beyond the deadband
//! (backlash: the anchor is dragged, never jumps), so sway and tracker noise move nothing; as
//! the subject's filtered speed rises from standing to walking the deadband shrinks smoothly to
//! nothing and the anchor is the track itself. Its gaze is held the same way in angle. The
//! prediction carries the anchor ahead by the filtered velocity, weighted by the same motion
//! share (a standing subject's noisy velocity predicts nothing).

use crate::core::geometry::{Vec3, horizontal_unit};
use crate::core::live::LiveParams;

/// A subject as its tracker says now (filtered), in the scene's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubjectTrack {
    /// The eye point, ENU metres.
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    /// Unit gaze (from the IMU heading or the motion); `None` where unknown.
    pub gaze: Option<Vec3>,
    /// The position's one-sigma uncertainty, metres.
    pub sigma_m: f64,
}

/// Where the shot takes one subject to be, and which way it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    pub position_m: Vec3,
    /// Gaze heading, radians counter-clockwise from east.
    pub heading_rad: f64,
    /// The motion share at the last update (0 standing, 1 walking).
    pub motion_share: f64,
}

fn heading_of(gaze: &Vec3) -> Option<f64> {
    horizontal_unit(gaze).map(|g| g.y.atan2(g.x))
}

/// `angle` wrapped into (-pi, pi].
pub fn wrap_rad(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(std::f64::consts::TAU);
    if wrapped > std::f64::consts::PI {
        wrapped - std::f64::consts::TAU
    } else {
        wrapped
    }
}

impl Anchor {
    /// An anchor on `track`, facing its gaze (or `fallback_gaze`).
    pub fn new(track: &SubjectTrack, fallback_gaze: &Vec3) -> Self {
        Self {
            position_m: track.position_m,
            heading_rad: track
                .gaze
                .as_ref()
                .and_then(heading_of)
                .or_else(|| heading_of(fallback_gaze))
                .unwrap_or(0.0),
            motion_share: 0.0,
        }
    }

    /// Follow `track` one tick.
    pub fn follow(&mut self, track: &SubjectTrack, params: &LiveParams) {
        let share = params.motion_share(track.velocity_m_s.norm());
        self.motion_share = share;
        let band_m = params.deadband_m * (1.0 - share);
        let off = track.position_m - self.position_m;
        let off_m = off.norm();
        if off_m > band_m {
            self.position_m = track.position_m - off * (band_m / off_m);
        }
        if let Some(heading) = track.gaze.as_ref().and_then(heading_of) {
            let band_rad = params.gaze_deadband_rad * (1.0 - share);
            let turn = wrap_rad(heading - self.heading_rad);
            if turn.abs() > band_rad {
                self.heading_rad = wrap_rad(heading - turn.signum() * band_rad);
            }
        }
    }

    /// The anchor `ahead_s` on, carried by `track`'s velocity as far as the subject walks.
    pub fn predicted_m(&self, track: &SubjectTrack, ahead_s: f64) -> Vec3 {
        self.position_m + track.velocity_m_s * (self.motion_share * ahead_s)
    }

    /// The unit gaze of the anchor (horizontal).
    pub fn gaze(&self) -> Vec3 {
        Vec3::new(self.heading_rad.cos(), self.heading_rad.sin(), 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(position_m: Vec3, velocity_m_s: Vec3, heading_rad: f64) -> SubjectTrack {
        SubjectTrack {
            position_m,
            velocity_m_s,
            gaze: Some(Vec3::new(heading_rad.cos(), heading_rad.sin(), 0.0)),
            sigma_m: 0.02,
        }
    }

    #[test]
    fn sway_inside_the_deadband_moves_nothing() {
        let params = LiveParams::default();
        let start = track(Vec3::new(1.0, 2.0, 1.6), Vec3::zeros(), 0.3);
        let mut anchor = Anchor::new(&start, &Vec3::x());
        for k in 0..500 {
            let t = k as f64 * 0.04;
            let sway = Vec3::new(0.03 * (1.6 * t).sin(), 0.015 * (1.1 * t).cos(), 0.0);
            let v = Vec3::new(0.05 * (1.6 * t).cos(), 0.0, 0.0);
            let heading = 0.3 + 3f64.to_radians() * (0.6 * t).sin();
            anchor.follow(&track(start.position_m + sway, v, heading), &params);
        }
        assert_eq!(anchor.position_m, start.position_m);
        assert_eq!(anchor.heading_rad, 0.3);
        assert_eq!(anchor.predicted_m(&start, 1.0), start.position_m);
    }

    #[test]
    fn a_walking_subject_is_followed_exactly_and_led() {
        let params = LiveParams::default();
        let v = Vec3::new(1.4, 0.0, 0.0);
        let mut anchor = Anchor::new(&track(Vec3::zeros(), Vec3::zeros(), 0.0), &Vec3::x());
        let mut last = track(Vec3::zeros(), v, 0.0);
        for k in 0..50 {
            last = track(v * (k as f64 * 0.04), v, 0.0);
            anchor.follow(&last, &params);
        }
        assert!((anchor.position_m - last.position_m).norm() < 1e-12);
        let ahead = anchor.predicted_m(&last, 0.5);
        assert!((ahead - (last.position_m + v * 0.5)).norm() < 1e-12);
    }

    #[test]
    fn a_standing_subject_that_steps_drags_the_anchor_by_the_excess() {
        let params = LiveParams::default();
        let mut anchor = Anchor::new(&track(Vec3::zeros(), Vec3::zeros(), 0.0), &Vec3::x());
        anchor.follow(
            &track(Vec3::new(0.5, 0.0, 0.0), Vec3::zeros(), 0.0),
            &params,
        );
        assert!((anchor.position_m.x - (0.5 - params.deadband_m)).abs() < 1e-12);
        // Turning 30 degrees moves the gaze by the excess over the gaze deadband.
        anchor.follow(
            &track(
                Vec3::new(0.5, 0.0, 0.0),
                Vec3::zeros(),
                std::f64::consts::FRAC_PI_6,
            ),
            &params,
        );
        assert!(
            (anchor.heading_rad - (std::f64::consts::FRAC_PI_6 - params.gaze_deadband_rad)).abs()
                < 1e-9
        );
        assert!((wrap_rad(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
    }
}
