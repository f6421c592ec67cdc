//! A camera move (the solved blend with its look-at and field-of-view ends) and its samples in
//! time: the look-from path is `sigma(e(t / T))`, and look-at and field of view are interpolated
//! linearly and eased with the same `e` (DESIGN section 5).
//!
//! Everything that does not depend on the duration `T` is computed once per instant as a
//! [`MoveGeometry`] (the path's derivatives in `u` and the easing's in `tau = t / T`); a sample at
//! any `T` then follows from the chain rule with no further trigonometry, which is what makes
//! the duration search cheap.

use crate::core::flight::{FlatOutput, FlightSample};
use crate::core::geometry::Vec3;
use crate::core::model::CameraPose;
use crate::core::timing::easing::smoothstep9;
use crate::core::transition::basis::BasisPaths;
use crate::core::transition::blend::{BlendProblem, State};

/// The untimed geometry of one transition.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraMove {
    pub problem: BlendProblem,
    pub paths: BasisPaths,
    pub w: Vec<State>,
    pub v: Vec<f64>,
    /// Look-at at the start and at the end.
    pub look_at_m: [Vec3; 2],
    /// Horizontal field of view at the start and at the end.
    pub fov_rad: [f64; 2],
}

/// One instant of a move, independent of its duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveGeometry {
    /// `t / T`.
    pub tau: f64,
    /// `e(tau)` and its first three derivatives in `tau`.
    pub ease: [f64; 4],
    /// `sigma(u)` and its first three derivatives in `u`, at `u = e(tau)`.
    pub sigma_m: [Vec3; 4],
    pub look_at_m: Vec3,
    /// `look_at(end) - look_at(start)`.
    pub look_at_delta_m: Vec3,
    pub fov_rad: f64,
}

/// One sample of a timed camera trajectory: what the vehicle link streams and the console
/// previews.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectorySample {
    pub t_s: f64,
    pub look_from_m: Vec3,
    pub velocity_m_s: Vec3,
    pub acceleration_m_s2: Vec3,
    pub jerk_m_s3: Vec3,
    pub look_at_m: Vec3,
    /// Heading of the view direction, counter-clockwise from east (the vehicle's yaw: the
    /// gimbal only pitches).
    pub yaw_rad: f64,
    pub yaw_rate_rad_s: f64,
    /// The gimbal's commanded world pitch; negative looks down. The view direction's pitch,
    /// except where that passes the gimbal's stop by a hair and the gimbal holds at the stop
    /// (see `duration::GIMBAL_SATURATION_MAX_RAD`).
    pub gimbal_pitch_rad: f64,
    pub gimbal_rate_rad_s: f64,
    /// The view direction's world pitch (what the frame would need).
    pub view_pitch_rad: f64,
    pub fov_rad: f64,
}

impl CameraMove {
    /// The move's geometry at `tau = t / T` in `[0, 1]`.
    pub fn geometry(&self, tau: f64) -> MoveGeometry {
        let e = smoothstep9(tau);
        let u = e[0].clamp(0.0, 1.0);
        let w = self.problem.w_derivatives_at(&self.w, &self.v, u);
        let sigma = self.paths.blend_derivatives(u, &w);
        let delta = self.look_at_m[1] - self.look_at_m[0];
        MoveGeometry {
            tau,
            ease: [e[0], e[1], e[2], e[3]],
            sigma_m: [sigma[0], sigma[1], sigma[2], sigma[3]],
            look_at_m: self.look_at_m[0] + delta * u,
            look_at_delta_m: delta,
            fov_rad: self.fov_rad[0] + (self.fov_rad[1] - self.fov_rad[0]) * u,
        }
    }
}

impl MoveGeometry {
    /// How fast the look-at moves at this instant of a move that lasts `duration_s`, m/s.
    pub fn look_at_rate_m_s(&self, duration_s: f64) -> Vec3 {
        if duration_s > 0.0 {
            self.look_at_delta_m * (self.ease[1] / duration_s)
        } else {
            Vec3::zeros()
        }
    }

    /// The sample at this instant of a move that lasts `duration_s` (> 0; a move of zero
    /// duration is at rest).
    pub fn at_duration(&self, duration_s: f64) -> TrajectorySample {
        let [_, e1, e2, e3] = self.ease;
        let [p, s1, s2, s3] = self.sigma_m;
        let (du, ddu, dddu) = if duration_s > 0.0 {
            (
                e1 / duration_s,
                e2 / duration_s.powi(2),
                e3 / duration_s.powi(3),
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        let velocity = s1 * du;
        let acceleration = s2 * (du * du) + s1 * ddu;
        let jerk = s3 * du.powi(3) + s2 * (3.0 * du * ddu) + s1 * dddu;
        let look_at_rate = self.look_at_rate_m_s(duration_s);
        let view = ViewAngles::of(&p, &velocity, &self.look_at_m, &look_at_rate);
        TrajectorySample {
            t_s: self.tau * duration_s,
            look_from_m: p,
            velocity_m_s: velocity,
            acceleration_m_s2: acceleration,
            jerk_m_s3: jerk,
            look_at_m: self.look_at_m,
            yaw_rad: view.yaw_rad,
            yaw_rate_rad_s: view.yaw_rate_rad_s,
            gimbal_pitch_rad: view.pitch_rad,
            gimbal_rate_rad_s: view.pitch_rate_rad_s,
            view_pitch_rad: view.pitch_rad,
            fov_rad: self.fov_rad,
        }
    }
}

/// The view direction's heading (counter-clockwise from east) and world pitch, and their rates,
/// of a camera at `look_from_m` moving at `velocity_m_s` that looks at `look_at_m` moving at
/// `look_at_rate_m_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewAngles {
    pub yaw_rad: f64,
    pub yaw_rate_rad_s: f64,
    pub pitch_rad: f64,
    pub pitch_rate_rad_s: f64,
}

impl ViewAngles {
    pub fn of(
        look_from_m: &Vec3,
        velocity_m_s: &Vec3,
        look_at_m: &Vec3,
        look_at_rate_m_s: &Vec3,
    ) -> Self {
        let view = look_at_m - look_from_m;
        let view_rate = look_at_rate_m_s - velocity_m_s;
        let horizontal_sq = view.x * view.x + view.y * view.y;
        let horizontal = horizontal_sq.sqrt();
        let yaw_rate_rad_s = if horizontal_sq > 0.0 {
            (view.x * view_rate.y - view.y * view_rate.x) / horizontal_sq
        } else {
            0.0
        };
        let norm_sq = horizontal_sq + view.z * view.z;
        let pitch_rate_rad_s = if horizontal > 0.0 {
            let horizontal_rate = (view.x * view_rate.x + view.y * view_rate.y) / horizontal;
            (horizontal * view_rate.z - view.z * horizontal_rate) / norm_sq
        } else {
            0.0
        };
        Self {
            yaw_rad: view.y.atan2(view.x),
            yaw_rate_rad_s,
            pitch_rad: view.z.atan2(horizontal),
            pitch_rate_rad_s,
        }
    }
}

impl TrajectorySample {
    /// A camera at rest at `pose` (at `t = 0`), looking along it.
    pub fn at_rest(pose: &CameraPose) -> Self {
        let view = ViewAngles::of(
            &pose.look_from_m,
            &Vec3::zeros(),
            &pose.look_at_m,
            &Vec3::zeros(),
        );
        Self {
            t_s: 0.0,
            look_from_m: pose.look_from_m,
            velocity_m_s: Vec3::zeros(),
            acceleration_m_s2: Vec3::zeros(),
            jerk_m_s3: Vec3::zeros(),
            look_at_m: pose.look_at_m,
            yaw_rad: view.yaw_rad,
            yaw_rate_rad_s: 0.0,
            gimbal_pitch_rad: view.pitch_rad,
            gimbal_rate_rad_s: 0.0,
            view_pitch_rad: view.pitch_rad,
            fov_rad: pose.fov_rad,
        }
    }

    /// The camera pose at this sample.
    pub fn pose(&self) -> CameraPose {
        CameraPose {
            look_from_m: self.look_from_m,
            look_at_m: self.look_at_m,
            fov_rad: self.fov_rad,
        }
    }

    /// The sample as the vehicle-limit check sees it.
    pub fn flight(&self) -> FlightSample {
        FlightSample {
            position_m: self.look_from_m,
            flat: FlatOutput {
                velocity_m_s: self.velocity_m_s,
                acceleration_m_s2: self.acceleration_m_s2,
                jerk_m_s3: self.jerk_m_s3,
            },
            yaw_rate_rad_s: self.yaw_rate_rad_s,
            gimbal_pitch_rad: self.gimbal_pitch_rad,
            gimbal_rate_rad_s: self.gimbal_rate_rad_s,
        }
    }
}
