//! The Solo's body: a point mass with a lagged thrust vector, linear drag against the wind,
//! a yaw axis and flat ground.
//!
//! Owns [`Airframe`] (the physical constants) and [`Body`] (the state and its step). The
//! attitude is not integrated from torques: the thrust vector follows its command with a
//! first-order lag (horizontal `attitude_time_constant_s`, standing in for ArduCopter's input
//! shaping ATC_INPUT_TC and the angle and rate loops; vertical `thrust_time_constant_s` for
//! the motors), and the attitude is whatever tilts the body's -z axis onto that thrust at the
//! current heading. Drag is `k (v - wind)`, the profile's `drag_per_s`. The ground is the plane
//! `z = ground_m` (home's height): the vehicle rests on it when thrust cannot lift it, and a
//! descent into it is a touchdown (its speed is kept, so a crash can be told from a landing).
//! Pure and deterministic: time is the `dt_s` argument.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::frames::{enu_to_ned, wrap_two_pi};
use crate::core::flight::{GRAVITY_M_S2, VehicleProfile};
use crate::core::geometry::Vec3;

/// Below this thrust (m/s^2) the attitude is taken as level (no direction to tilt toward).
const MIN_THRUST_FOR_ATTITUDE_M_S2: f64 = 0.5;

/// The physical constants of the simulated vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Airframe {
    /// Lag of the horizontal thrust (the lean) behind its command, s (ATC_INPUT_TC 0.15 plus
    /// the attitude loops).
    pub attitude_time_constant_s: f64,
    /// Lag of the vertical thrust (motor spin-up), s.
    pub thrust_time_constant_s: f64,
    /// Lag of the yaw rate behind its command, s.
    pub yaw_time_constant_s: f64,
    /// The most thrust the motors give, in weights: the Solo parameter file's MOT_THST_HOVER
    /// 0.37 makes it about 1 / 0.37 = 2.7.
    pub thrust_to_weight_max: f64,
    /// The least thrust while armed and flying (MOT_SPIN_MIN), in weights.
    pub thrust_to_weight_min: f64,
    /// Horizontal drag, 1/s (the profile's `drag_per_s`).
    pub drag_per_s: f64,
    /// Vertical drag, 1/s.
    pub vertical_drag_per_s: f64,
}

impl Airframe {
    /// The Solo: the profile's drag, 2.7 g of thrust, a quarter weight at spin-min.
    pub fn solo(profile: &VehicleProfile) -> Self {
        Self {
            attitude_time_constant_s: 0.15,
            thrust_time_constant_s: 0.05,
            yaw_time_constant_s: 0.15,
            thrust_to_weight_max: 2.7,
            thrust_to_weight_min: 0.25,
            drag_per_s: profile.drag_per_s,
            vertical_drag_per_s: profile.drag_per_s,
        }
    }
}

/// The body's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// ENU metres.
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    /// Of the last step, ENU m/s^2.
    pub accel_m_s2: Vec3,
    /// The thrust (specific force) the motors give now, ENU m/s^2.
    pub thrust_m_s2: Vec3,
    /// Compass heading, radians clockwise from north, [0, 2 pi).
    pub heading_rad: f64,
    /// d(heading)/dt, rad/s (clockwise seen from above).
    pub yaw_rate_rad_s: f64,
    /// Rotates body (x forward, y right, z down) vectors into ENU.
    pub orientation: UnitQuaternion<f64>,
    /// Body angular rate, rad/s in body axes.
    pub body_rate_rad_s: Vec3,
    pub on_ground: bool,
    /// The vertical speed of the latest touchdown, m/s (positive down).
    pub touchdown_speed_m_s: f64,
}

impl Body {
    /// At rest on the ground at `position_m`, facing `heading_rad`.
    pub fn resting(position_m: Vec3, heading_rad: f64) -> Self {
        Self {
            position_m,
            velocity_m_s: Vec3::zeros(),
            accel_m_s2: Vec3::zeros(),
            thrust_m_s2: Vec3::zeros(),
            heading_rad: wrap_two_pi(heading_rad),
            yaw_rate_rad_s: 0.0,
            orientation: orientation_of(&Vec3::zeros(), heading_rad),
            body_rate_rad_s: Vec3::zeros(),
            on_ground: true,
            touchdown_speed_m_s: 0.0,
        }
    }

    /// Roll, pitch and yaw (NED Euler angles, yaw = heading), radians.
    pub fn euler_rad(&self) -> (f64, f64, f64) {
        let (roll, pitch, _) = ned_orientation(&self.orientation).euler_angles();
        (roll, pitch, self.heading_rad)
    }

    /// Advance by `dt_s` with the motors asked for `thrust_command_m_s2` (ENU specific force)
    /// and the yaw rate `yaw_rate_command_rad_s`, in `wind_m_s`, over ground at `ground_m`.
    pub fn step(
        &mut self,
        airframe: &Airframe,
        thrust_command_m_s2: &Vec3,
        yaw_rate_command_rad_s: f64,
        wind_m_s: &Vec3,
        ground_m: f64,
        dt_s: f64,
    ) {
        let lag = |tau: f64| 1.0 - (-dt_s / tau.max(1e-4)).exp();
        let (k_xy, k_z) = (
            lag(airframe.attitude_time_constant_s),
            lag(airframe.thrust_time_constant_s),
        );
        let error = thrust_command_m_s2 - self.thrust_m_s2;
        self.thrust_m_s2 += Vec3::new(error.x * k_xy, error.y * k_xy, error.z * k_z);

        let previous = self.orientation;
        let air = self.velocity_m_s - wind_m_s;
        let drag = Vec3::new(
            air.x * airframe.drag_per_s,
            air.y * airframe.drag_per_s,
            air.z * airframe.vertical_drag_per_s,
        );
        let accel = self.thrust_m_s2 - Vec3::new(0.0, 0.0, GRAVITY_M_S2) - drag;
        if self.on_ground && accel.z <= 0.0 {
            // Resting: the ground takes the weight, friction holds the feet.
            self.velocity_m_s = Vec3::zeros();
            self.accel_m_s2 = Vec3::zeros();
            self.position_m.z = ground_m;
            self.yaw_rate_rad_s = 0.0;
            self.orientation = orientation_of(&Vec3::zeros(), self.heading_rad);
        } else {
            self.on_ground = false;
            self.position_m += self.velocity_m_s * dt_s + accel * (0.5 * dt_s * dt_s);
            self.velocity_m_s += accel * dt_s;
            self.accel_m_s2 = accel;
            self.yaw_rate_rad_s +=
                (yaw_rate_command_rad_s - self.yaw_rate_rad_s) * lag(airframe.yaw_time_constant_s);
            self.heading_rad = wrap_two_pi(self.heading_rad + self.yaw_rate_rad_s * dt_s);
            if self.position_m.z <= ground_m {
                self.touchdown_speed_m_s = -self.velocity_m_s.z;
                self.position_m.z = ground_m;
                self.velocity_m_s = Vec3::zeros();
                self.accel_m_s2 = Vec3::zeros();
                self.yaw_rate_rad_s = 0.0;
                self.on_ground = true;
            }
            let tilt_toward = if self.on_ground {
                Vec3::zeros()
            } else {
                self.thrust_m_s2
            };
            self.orientation = orientation_of(&tilt_toward, self.heading_rad);
        }
        self.body_rate_rad_s = if dt_s > 0.0 {
            (previous.inverse() * self.orientation).scaled_axis() / dt_s
        } else {
            Vec3::zeros()
        };
    }
}

/// The body-to-ENU rotation whose -z axis points along `thrust_m_s2` and whose forward axis
/// faces `heading_rad` (level when the thrust is too small to say).
pub fn orientation_of(thrust_m_s2: &Vec3, heading_rad: f64) -> UnitQuaternion<f64> {
    let down = if thrust_m_s2.norm() > MIN_THRUST_FOR_ATTITUDE_M_S2 {
        -thrust_m_s2.normalize()
    } else {
        Vec3::new(0.0, 0.0, -1.0)
    };
    let forward_flat = Vec3::new(heading_rad.sin(), heading_rad.cos(), 0.0);
    let right = down.cross(&forward_flat).normalize();
    let forward = right.cross(&down);
    let matrix = Matrix3::from_columns(&[forward, right, down]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(matrix))
}

/// The same attitude as a body-to-NED rotation (for Euler angles and MAVLink quaternions).
pub fn ned_orientation(body_to_enu: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let m = body_to_enu.to_rotation_matrix();
    let columns: Vec<Vec3> = (0..3)
        .map(|j| enu_to_ned(&m.matrix().column(j).into_owned()))
        .collect();
    let matrix = Matrix3::from_columns(&columns);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(matrix))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn airframe() -> Airframe {
        Airframe {
            attitude_time_constant_s: 0.15,
            thrust_time_constant_s: 0.05,
            yaw_time_constant_s: 0.15,
            thrust_to_weight_max: 2.7,
            thrust_to_weight_min: 0.25,
            drag_per_s: 0.13,
            vertical_drag_per_s: 0.13,
        }
    }

    #[test]
    fn leaning_east_rolls_right_when_facing_north() {
        let q = orientation_of(&Vec3::new(1.0, 0.0, GRAVITY_M_S2), 0.0);
        let (roll, pitch, yaw) = ned_orientation(&q).euler_angles();
        assert!((roll - (1.0 / GRAVITY_M_S2).atan()).abs() < 1e-9, "{roll}");
        assert!(pitch.abs() < 1e-9 && yaw.abs() < 1e-9);
        // Facing east and leaning east is nose down.
        let q = orientation_of(
            &Vec3::new(1.0, 0.0, GRAVITY_M_S2),
            std::f64::consts::FRAC_PI_2,
        );
        let (roll, pitch, yaw) = ned_orientation(&q).euler_angles();
        assert!(
            roll.abs() < 1e-9 && pitch < -0.1 && (yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9
        );
    }

    #[test]
    fn hover_thrust_holds_and_less_falls_to_a_touchdown() {
        let a = airframe();
        let mut body = Body::resting(Vec3::zeros(), 1.0);
        let hover = Vec3::new(0.0, 0.0, GRAVITY_M_S2);
        // Just the weight: stays on the ground.
        for _ in 0..400 {
            body.step(&a, &hover, 0.0, &Vec3::zeros(), 0.0, 0.0025);
        }
        assert!(body.on_ground && body.position_m == Vec3::zeros());
        // More: lifts off and climbs.
        for _ in 0..400 {
            body.step(&a, &(hover * 1.2), 0.0, &Vec3::zeros(), 0.0, 0.0025);
        }
        assert!(!body.on_ground && body.position_m.z > 0.5);
        // None: falls back.
        for _ in 0..2000 {
            body.step(&a, &Vec3::zeros(), 0.0, &Vec3::zeros(), 0.0, 0.0025);
        }
        assert!(body.on_ground && body.touchdown_speed_m_s > 2.0);
    }

    #[test]
    fn wind_drags_a_hovering_body_downwind_toward_the_wind_speed() {
        let a = airframe();
        let mut body = Body::resting(Vec3::new(0.0, 0.0, 10.0), 0.0);
        body.on_ground = false;
        body.thrust_m_s2 = Vec3::new(0.0, 0.0, GRAVITY_M_S2);
        let hover = body.thrust_m_s2;
        for _ in 0..40_000 {
            body.step(&a, &hover, 0.0, &Vec3::new(3.0, 0.0, 0.0), -100.0, 0.0025);
        }
        assert!(
            (body.velocity_m_s.x - 3.0).abs() < 0.01,
            "{:?}",
            body.velocity_m_s
        );
    }
}
