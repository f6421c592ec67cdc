//! Motion scripts for a simulated helmet: where the head centre is and which way it faces, as
//! smooth functions of time.
//!
//! Owns: the scripts (standing, swaying, walking a loop, a head-turn sweep, and an interactive
//! walk toward a settable target) and their evaluation as jets ([`super::jet`]), so every
//! position comes with its exact velocity and acceleration and every angle with its rates. All
//! scripts are C2 or smoother: sums of sines, and for the interactive mode quintic segments that
//! start from the current position, velocity and acceleration. The external script is driven
//! from outside (a simulated vehicle carrying the receiver) with [`PoseSample`]s; the path
//! script ([`super::path`]) walks a list of legs once started ([`Trajectory::start_path`]).
//! Angles: `heading_rad` is the compass heading of the gaze (clockwise from north), `pitch_rad`
//! nose up, `roll_rad` right side down (the Piksi body frame: x forward, y right, z down;
//! yaw-pitch-roll from NED).

use std::f64::consts::{FRAC_PI_2, TAU};

use super::jet::{Jet, Jet3};
use super::path::{PathPlan, PathScript};
use crate::core::geometry::Vec3;

/// Default eye height of the head centre above the ground, metres.
pub const EYE_HEIGHT_M: f64 = 1.65;
/// A walker's step, metres: the head bobs once a step.
pub(super) const STEP_LENGTH_M: f64 = 0.65;
/// Amplitude of the walking head bob, metres.
pub(super) const HEAD_BOB_M: f64 = 0.015;

/// What the subject does.
#[derive(Clone, Debug, PartialEq)]
pub enum MotionScript {
    /// Perfectly still, level, facing the start heading.
    Standing,
    /// Standing with a small periodic sway of body and head: ±3 cm sideways with ±2° roll at
    /// 0.25 Hz, ±1.5 cm fore and aft with ±1.5° pitch at 0.17 Hz, ±3° of yaw at 0.1 Hz.
    Swaying,
    /// Walking a circle clockwise (seen from above) at a steady speed, facing the walking
    /// direction, with a 1.5 cm vertical head bob at the step frequency (0.65 m steps).
    Walking { radius_m: f64, speed_m_s: f64 },
    /// Standing, sweeping the heading `± amplitude_rad` sinusoidally about the start heading.
    HeadTurn { amplitude_rad: f64, period_s: f64 },
    /// Standing until told to go: each [`MotionTarget`] starts a quintic walk from the current
    /// state to the target, peaking near `speed_m_s` and turning at most about `yaw_rate_rad_s`.
    Interactive { speed_m_s: f64, yaw_rate_rad_s: f64 },
    /// Driven from outside ([`Trajectory::push_pose`]): the pose at `t` is the latest
    /// [`PoseSample`] at or before `t` carried forward by its rates (position to second order);
    /// before the first sample, standing at the start. Samples place the head centre itself (no
    /// eye height is added): the point the lever arm leads to from the antenna.
    External,
    /// Standing at the start until [`Trajectory::start_path`], then walking the legs as a
    /// unicycle ([`super::path`]); the heading is the gaze.
    Path(PathScript),
}

impl MotionScript {
    /// A 5 m loop at 1.2 m/s.
    pub fn walking() -> Self {
        MotionScript::Walking {
            radius_m: 5.0,
            speed_m_s: 1.2,
        }
    }

    /// ±60° every 5 s (peaks at 75°/s, inside the default ±125°/s gyro range).
    pub fn head_turn() -> Self {
        MotionScript::HeadTurn {
            amplitude_rad: 60f64.to_radians(),
            period_s: 5.0,
        }
    }

    /// Walks at 1.2 m/s, turns at up to 60°/s.
    pub fn interactive() -> Self {
        MotionScript::Interactive {
            speed_m_s: 1.2,
            yaw_rate_rad_s: 60f64.to_radians(),
        }
    }
}

/// A script placed in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    pub script: MotionScript,
    /// The ground point under the head centre at t = 0, ENU metres.
    pub start_ground_m: Vec3,
    /// Compass heading at t = 0, radians clockwise from north.
    pub start_heading_rad: f64,
    /// Head centre above the ground.
    pub eye_height_m: f64,
}

impl Motion {
    /// `script` starting at `start_ground_m` facing `start_heading_rad`, eyes at 1.65 m.
    pub fn new(script: MotionScript, start_ground_m: Vec3, start_heading_rad: f64) -> Self {
        Self {
            script,
            start_ground_m,
            start_heading_rad,
            eye_height_m: EYE_HEIGHT_M,
        }
    }
}

/// Where the interactive subject should walk to and face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionTarget {
    /// ENU metres; the head centre ends `eye_height_m` above it.
    pub ground_m: Vec3,
    pub heading_rad: f64,
}

/// One pose of an externally driven wearer ([`MotionScript::External`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseSample {
    pub t_s: f64,
    /// The head centre (for a vehicle: its centre), ENU metres.
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub accel_m_s2: Vec3,
    /// Compass heading (clockwise from north), pitch (nose up) and roll (right side down).
    pub heading_rad: f64,
    pub pitch_rad: f64,
    pub roll_rad: f64,
    /// Their time derivatives.
    pub heading_rate_rad_s: f64,
    pub pitch_rate_rad_s: f64,
    pub roll_rate_rad_s: f64,
}

/// Pose samples an external trajectory keeps (the older are dropped).
const MAX_POSE_SAMPLES: usize = 1024;

/// The head centre (ENU) and the Euler angles, as jets at one time.
#[derive(Clone, Copy, Debug)]
pub struct HeadJets {
    pub head_m: Jet3,
    pub heading_rad: Jet,
    pub pitch_rad: Jet,
    pub roll_rad: Jet,
}

/// A quintic from `(p0, v0, a0)` to `(p1, 0, 0)` over `duration_s`, then holding `p1`. From
/// rest (`v0 = a0 = 0`) it is the C2 smoothstep `p0 + (p1 - p0)(10u³ - 15u⁴ + 6u⁵)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Quintic {
    coefficients: [f64; 6],
    duration_s: f64,
    end: f64,
}

impl Quintic {
    pub(super) fn new(start: Jet, end: f64, duration_s: f64) -> Self {
        let t = duration_s;
        let d = end - start.value;
        let (v0, a0) = (start.rate, start.accel);
        Self {
            coefficients: [
                start.value,
                v0,
                a0 / 2.0,
                (20.0 * d - 12.0 * v0 * t - 3.0 * a0 * t * t) / (2.0 * t.powi(3)),
                (-30.0 * d + 16.0 * v0 * t + 3.0 * a0 * t * t) / (2.0 * t.powi(4)),
                (12.0 * d - 6.0 * v0 * t - a0 * t * t) / (2.0 * t.powi(5)),
            ],
            duration_s,
            end,
        }
    }

    /// At `tau_s` after the segment's start (never negative).
    pub(super) fn at(&self, tau_s: f64) -> Jet {
        if tau_s >= self.duration_s {
            return Jet::constant(self.end);
        }
        let c = &self.coefficients;
        let tau = tau_s.max(0.0);
        let value = c.iter().rev().fold(0.0, |acc, k| acc * tau + k);
        let rate =
            c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
        let accel = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
        Jet { value, rate, accel }
    }

    /// The integral of the value from the segment's start to `tau_s` (0 for `tau_s <= 0`), the
    /// held end counting after the segment. A zero-length segment is its end from the start.
    pub(super) fn integral(&self, tau_s: f64) -> f64 {
        let tau_s = tau_s.max(0.0);
        if self.duration_s <= 0.0 {
            return self.end * tau_s;
        }
        let inside_s = tau_s.min(self.duration_s);
        let inside = (self.coefficients.iter().enumerate().rev())
            .fold(0.0, |acc, (k, c)| acc * inside_s + c / (k + 1) as f64)
            * inside_s;
        inside + self.end * (tau_s - inside_s)
    }
}

/// One interactive walk: ground east, north, up and heading.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    start_s: f64,
    axes: [Quintic; 4],
}

/// A [`Motion`] being run: the script plus the interactive plan so far.
#[derive(Clone, Debug)]
pub struct Trajectory {
    motion: Motion,
    /// Interactive walks, by start time; truth before the first is the start pose.
    segments: Vec<Segment>,
    /// External poses, by time.
    poses: std::collections::VecDeque<PoseSample>,
    /// A path script laid out from the start heading, and when it was started.
    path: Option<PathPlan>,
    path_started_s: Option<f64>,
}

/// Rest-to-rest quintics peak at 15/8 of their mean rate.
const QUINTIC_PEAK_OVER_MEAN: f64 = 1.875;
/// The shortest interactive segment.
const MIN_SEGMENT_S: f64 = 0.5;

impl Trajectory {
    pub fn new(motion: Motion) -> Self {
        let path = match &motion.script {
            MotionScript::Path(script) => Some(PathPlan::new(script, motion.start_heading_rad)),
            _ => None,
        };
        Self {
            motion,
            segments: Vec::new(),
            poses: std::collections::VecDeque::new(),
            path,
            path_started_s: None,
        }
    }

    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Add an external pose (external scripts only; false otherwise). A sample older than the
    /// latest replaces the samples after it.
    pub fn push_pose(&mut self, sample: PoseSample) -> bool {
        if self.motion.script != MotionScript::External {
            return false;
        }
        while self.poses.back().is_some_and(|p| p.t_s >= sample.t_s) {
            self.poses.pop_back();
        }
        self.poses.push_back(sample);
        while self.poses.len() > MAX_POSE_SAMPLES {
            self.poses.pop_front();
        }
        true
    }

    /// The external pose at `t_s`, if any sample has come.
    fn external_at(&self, t_s: f64) -> Option<HeadJets> {
        let after = self.poses.partition_point(|p| p.t_s <= t_s);
        let sample = self.poses.get(after.saturating_sub(1))?;
        let dt = (t_s - sample.t_s).max(0.0);
        let axis = |k: usize| Jet {
            value: sample.position_m[k]
                + sample.velocity_m_s[k] * dt
                + 0.5 * sample.accel_m_s2[k] * dt * dt,
            rate: sample.velocity_m_s[k] + sample.accel_m_s2[k] * dt,
            accel: sample.accel_m_s2[k],
        };
        let angle = |value: f64, rate: f64| Jet {
            value: value + rate * dt,
            rate,
            accel: 0.0,
        };
        Some(HeadJets {
            head_m: [axis(0), axis(1), axis(2)],
            heading_rad: angle(sample.heading_rad, sample.heading_rate_rad_s),
            pitch_rad: angle(sample.pitch_rad, sample.pitch_rate_rad_s),
            roll_rad: angle(sample.roll_rad, sample.roll_rate_rad_s),
        })
    }

    /// Start the path at `t_s` (path scripts only, once: false otherwise).
    pub fn start_path(&mut self, t_s: f64) -> bool {
        if self.path.is_none() || self.path_started_s.is_some() || !t_s.is_finite() {
            return false;
        }
        self.path_started_s = Some(t_s);
        true
    }

    /// When the path was started, if it has been.
    pub fn path_started_s(&self) -> Option<f64> {
        self.path_started_s
    }

    /// The path's head centre and angles at `t_s`, once started (`None` before).
    fn path_at(&self, t_s: f64) -> Option<HeadJets> {
        let plan = self.path.as_ref()?;
        let started_s = self.path_started_s.filter(|s| *s <= t_s)?;
        let pose = plan.at(t_s - started_s);
        let m = &self.motion;
        let base = m.start_ground_m + Vec3::new(0.0, 0.0, m.eye_height_m);
        Some(HeadJets {
            head_m: [0, 1, 2].map(|k| pose.offset_m[k] + base[k]),
            heading_rad: pose.gaze_heading_rad,
            pitch_rad: Jet::constant(0.0),
            roll_rad: Jet::constant(0.0),
        })
    }

    /// Start walking to `target` at `now_s` (interactive scripts only; false otherwise).
    pub fn set_target(&mut self, now_s: f64, target: MotionTarget) -> bool {
        let MotionScript::Interactive {
            speed_m_s,
            yaw_rate_rad_s,
        } = self.motion.script
        else {
            return false;
        };
        let (ground, heading) = self.interactive_at(now_s);
        let distance_m =
            (target.ground_m - Vec3::new(ground[0].value, ground[1].value, ground[2].value)).norm();
        let turn_rad = wrap_pi(target.heading_rad - heading.value);
        let duration_s = (QUINTIC_PEAK_OVER_MEAN * distance_m / speed_m_s.max(1e-3))
            .max(QUINTIC_PEAK_OVER_MEAN * turn_rad.abs() / yaw_rate_rad_s.max(1e-3))
            .max(MIN_SEGMENT_S);
        let axes = [
            Quintic::new(ground[0], target.ground_m.x, duration_s),
            Quintic::new(ground[1], target.ground_m.y, duration_s),
            Quintic::new(ground[2], target.ground_m.z, duration_s),
            Quintic::new(heading, heading.value + turn_rad, duration_s),
        ];
        self.segments.retain(|s| s.start_s < now_s);
        self.segments.push(Segment {
            start_s: now_s,
            axes,
        });
        true
    }

    /// The interactive ground point and heading at `t_s`.
    fn interactive_at(&self, t_s: f64) -> (Jet3, Jet) {
        match self.segments.iter().rev().find(|s| s.start_s <= t_s) {
            Some(segment) => {
                let tau_s = t_s - segment.start_s;
                let [e, n, u, h] = segment.axes.map(|q| q.at(tau_s));
                ([e, n, u], h)
            }
            None => (
                super::jet::constant3(self.motion.start_ground_m),
                Jet::constant(self.motion.start_heading_rad),
            ),
        }
    }

    /// The head centre and angles at `t_s` (seconds since the start).
    pub fn at(&self, t_s: f64) -> HeadJets {
        let m = &self.motion;
        let t = Jet::time(t_s);
        let eye = Vec3::new(0.0, 0.0, m.eye_height_m);
        let still = |ground: Vec3| super::jet::constant3(ground + eye);
        let level = |head_m: Jet3, heading_rad: Jet| HeadJets {
            head_m,
            heading_rad,
            pitch_rad: Jet::constant(0.0),
            roll_rad: Jet::constant(0.0),
        };
        match m.script {
            MotionScript::Standing => {
                level(still(m.start_ground_m), Jet::constant(m.start_heading_rad))
            }
            MotionScript::HeadTurn {
                amplitude_rad,
                period_s,
            } => level(
                still(m.start_ground_m),
                (t * (TAU / period_s)).sin() * amplitude_rad + m.start_heading_rad,
            ),
            MotionScript::Swaying => self.sway(t),
            MotionScript::Walking {
                radius_m,
                speed_m_s,
            } => {
                // Around a circle clockwise: bearing beta from the centre, heading beta + 90°.
                let beta0 = m.start_heading_rad - FRAC_PI_2;
                let centre = m.start_ground_m - radius_m * Vec3::new(beta0.sin(), beta0.cos(), 0.0);
                let beta = t * (speed_m_s / radius_m) + beta0;
                let step_hz = speed_m_s / STEP_LENGTH_M;
                let bob = (t * (TAU * step_hz)).sin() * HEAD_BOB_M;
                let head_m = [
                    beta.sin() * radius_m + centre.x,
                    beta.cos() * radius_m + centre.y,
                    bob + (centre.z + m.eye_height_m),
                ];
                level(head_m, beta + FRAC_PI_2)
            }
            MotionScript::Interactive { .. } => {
                let (ground, heading) = self.interactive_at(t_s);
                let head_m = [ground[0], ground[1], ground[2] + m.eye_height_m];
                level(head_m, heading)
            }
            MotionScript::External => self.external_at(t_s).unwrap_or_else(|| {
                level(still(m.start_ground_m), Jet::constant(m.start_heading_rad))
            }),
            MotionScript::Path(_) => self.path_at(t_s).unwrap_or_else(|| {
                level(still(m.start_ground_m), Jet::constant(m.start_heading_rad))
            }),
        }
    }

    fn sway(&self, t: Jet) -> HeadJets {
        let m = &self.motion;
        let side = (t * (TAU * 0.25)).sin();
        let fore = (t * (TAU * 0.17) + 0.7).sin();
        let (forward, right) = (
            Vec3::new(m.start_heading_rad.sin(), m.start_heading_rad.cos(), 0.0),
            Vec3::new(m.start_heading_rad.cos(), -m.start_heading_rad.sin(), 0.0),
        );
        let base = m.start_ground_m + Vec3::new(0.0, 0.0, m.eye_height_m);
        let axis = |k: usize| side * (0.03 * right[k]) + fore * (0.015 * forward[k]) + base[k];
        HeadJets {
            head_m: [axis(0), axis(1), axis(2)],
            heading_rad: (t * (TAU * 0.1)).sin() * 3f64.to_radians() + m.start_heading_rad,
            // Leaning forward tips the nose down; leaning right rolls right.
            pitch_rad: fore * -1.5f64.to_radians(),
            roll_rad: side * 2f64.to_radians(),
        }
    }
}

/// An angle wrapped to (-pi, pi] (the core's).
pub use crate::core::attitude::wrap_pi;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintics_meet_their_boundary_conditions() {
        let start = Jet {
            value: 1.0,
            rate: 0.8,
            accel: -0.3,
        };
        let q = Quintic::new(start, 4.0, 2.5);
        assert_eq!(q.at(0.0), start);
        let end = q.at(2.5 - 1e-9);
        assert!((end.value - 4.0).abs() < 1e-8 && end.rate.abs() < 1e-7 && end.accel.abs() < 1e-6);
        assert_eq!(q.at(3.0), Jet::constant(4.0));
    }

    #[test]
    fn walking_faces_the_walking_direction_at_its_speed() {
        let motion = Motion::new(MotionScript::walking(), Vec3::new(2.0, 3.0, 0.0), 0.4);
        let trajectory = Trajectory::new(motion);
        let start = trajectory.at(0.0);
        assert!(
            (super::super::jet::value3(&start.head_m) - Vec3::new(2.0, 3.0, EYE_HEIGHT_M)).norm()
                < 1e-12
        );
        for t_s in [0.0, 3.3, 17.0] {
            let pose = trajectory.at(t_s);
            let v = super::super::jet::rate3(&pose.head_m);
            let horizontal = Vec3::new(v.x, v.y, 0.0);
            assert!((horizontal.norm() - 1.2).abs() < 1e-9);
            let heading = pose.heading_rad.value;
            let facing = Vec3::new(heading.sin(), heading.cos(), 0.0);
            assert!((horizontal.normalize() - facing).norm() < 1e-9, "t {t_s}");
        }
    }

    #[test]
    fn interactive_walks_to_its_target_and_only_interactive_takes_one() {
        let target = MotionTarget {
            ground_m: Vec3::new(6.0, -2.0, 0.0),
            heading_rad: -2.0,
        };
        let mut standing = Trajectory::new(Motion::new(MotionScript::Standing, Vec3::zeros(), 0.0));
        assert!(!standing.set_target(1.0, target));
        let mut t = Trajectory::new(Motion::new(MotionScript::interactive(), Vec3::zeros(), 3.0));
        assert!(t.set_target(1.0, target));
        // Re-plan halfway, to the same target: the state carries over smoothly (C2).
        let before = t.at(3.0 - 1e-9);
        assert!(t.set_target(3.0, target));
        let after = t.at(3.0);
        for k in 0..3 {
            assert!((before.head_m[k].value - after.head_m[k].value).abs() < 1e-6);
            assert!((before.head_m[k].rate - after.head_m[k].rate).abs() < 1e-6);
            assert!((before.head_m[k].accel - after.head_m[k].accel).abs() < 1e-6);
        }
        let end = t.at(60.0);
        let head = super::super::jet::value3(&end.head_m);
        assert!((head - Vec3::new(6.0, -2.0, EYE_HEIGHT_M)).norm() < 1e-9);
        assert!((wrap_pi(end.heading_rad.value + 2.0)).abs() < 1e-9);
        // It walks, it does not run.
        let peak = (0..600)
            .map(|i| super::super::jet::rate3(&t.at(1.0 + i as f64 * 0.05).head_m).norm())
            .fold(0.0, f64::max);
        assert!(peak < 1.3, "peak {peak} m/s");
    }

    #[test]
    fn external_poses_are_carried_forward_and_only_external_takes_them() {
        let sample = PoseSample {
            t_s: 1.0,
            position_m: Vec3::new(1.0, 2.0, 3.0),
            velocity_m_s: Vec3::new(1.0, 0.0, 0.0),
            accel_m_s2: Vec3::new(0.0, 2.0, 0.0),
            heading_rad: 0.5,
            pitch_rad: 0.1,
            roll_rad: -0.1,
            heading_rate_rad_s: 0.2,
            pitch_rate_rad_s: 0.0,
            roll_rate_rad_s: 0.0,
        };
        let mut standing = Trajectory::new(Motion::new(MotionScript::Standing, Vec3::zeros(), 0.0));
        assert!(!standing.push_pose(sample));
        let mut t = Trajectory::new(Motion::new(MotionScript::External, Vec3::zeros(), 0.3));
        let before = t.at(0.5);
        assert_eq!(
            super::super::jet::value3(&before.head_m),
            Vec3::new(0.0, 0.0, EYE_HEIGHT_M)
        );
        assert!(t.push_pose(sample));
        let pose = t.at(1.5);
        let head = super::super::jet::value3(&pose.head_m);
        assert!(
            (head - Vec3::new(1.5, 2.25, 3.0)).norm() < 1e-12,
            "{head:?}"
        );
        assert!((super::super::jet::rate3(&pose.head_m) - Vec3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
        assert!((pose.heading_rad.value - 0.6).abs() < 1e-12);
        // A newer sample takes over; an older one replaces what came after it.
        assert!(t.push_pose(PoseSample { t_s: 2.0, ..sample }));
        assert!((super::super::jet::value3(&t.at(2.0).head_m) - sample.position_m).norm() < 1e-12);
        assert!(t.push_pose(PoseSample {
            t_s: 0.5,
            position_m: Vec3::zeros(),
            ..sample
        }));
        assert_eq!(t.poses.len(), 1);
    }

    #[test]
    fn wrap_pi_wraps() {
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap_pi(TAU + 0.25) - 0.25).abs() < 1e-12);
    }
}
