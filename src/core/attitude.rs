//! Attitude of a tracker from its IMU (DESIGN section 8): a complementary filter on SO(3) that
//! integrates the gyro, pulls roll and pitch toward the accelerometer's gravity direction, learns
//! the gyro bias while the tracker is at rest, and takes its heading from outside.
//!
//! Frames: the body frame is the Piksi's IMU frame, x forward (the gaze), y right, z down. The
//! attitude `q` rotates body vectors into ENU. At rest the accelerometer measures the specific
//! force, `R^T (0, 0, +g)`, which in this body frame is about `(0, 0, -g)` when level.
//!
//! Heading: a Piksi has no usable magnetometer on a helmet or next to motors, so yaw is not
//! observable from the IMU alone. It comes either from a configured bearing (the subject faces a
//! known direction when tracking starts) or from motion (while the tracker moves faster than a
//! walking threshold, the course over ground is taken as the facing direction); between such
//! references the gyro carries it. Until one of them has been seen the heading is unknown and the
//! gaze is not published. Pure: time steps and references are arguments.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::core::geometry::Vec3;

/// Standard gravity, m/s^2.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// Gains and thresholds of the filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeGains {
    /// Proportional gain of the gravity correction, rad/s per unit of direction error.
    pub gravity_gain: f64,
    /// The accelerometer is trusted only while its magnitude is within this fraction of g.
    pub gravity_tolerance: f64,
    /// First-order rate at which the gyro bias follows the gyro at rest, 1/s.
    pub bias_rate_per_s: f64,
    /// At rest means: gyro minus bias under this, rad/s, and accelerometer within tolerance.
    pub rest_rate_rad_s: f64,
    /// Rate at which the heading follows a reference, 1/s.
    pub heading_rate_per_s: f64,
}

impl Default for AttitudeGains {
    fn default() -> Self {
        Self {
            gravity_gain: 2.0,
            gravity_tolerance: 0.1,
            bias_rate_per_s: 0.5,
            rest_rate_rad_s: 3f64.to_radians(),
            heading_rate_per_s: 1.0,
        }
    }
}

/// Body-to-ENU attitude with the gyro bias and whether the heading is known.
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeFilter {
    pub attitude: UnitQuaternion<f64>,
    /// Estimated gyro bias, body axes, rad/s.
    pub gyro_bias_rad_s: Vec3,
    pub heading_known: bool,
    pub gains: AttitudeGains,
    initialised: bool,
}

impl AttitudeFilter {
    pub fn new(gains: AttitudeGains) -> Self {
        Self {
            attitude: UnitQuaternion::identity(),
            gyro_bias_rad_s: Vec3::zeros(),
            heading_known: false,
            gains,
            initialised: false,
        }
    }

    /// Whether a first accelerometer sample has levelled the filter.
    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// Start level (body z down) facing east, for a tracker without an IMU whose heading comes
    /// from elsewhere. No-op once initialised.
    pub fn assume_level(&mut self) {
        if !self.initialised {
            self.attitude =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
            self.initialised = true;
        }
    }

    /// Fuse one IMU sample taken `dt_s` after the previous one: gyro (body, rad/s) and
    /// accelerometer (body specific force, m/s^2).
    pub fn update(&mut self, dt_s: f64, gyro_rad_s: &Vec3, accel_m_s2: &Vec3) {
        let accel_norm = accel_m_s2.norm();
        let gravity_ok = (accel_norm / GRAVITY_M_S2 - 1.0).abs() < self.gains.gravity_tolerance;
        if !self.initialised {
            if gravity_ok {
                self.attitude = level_from_accel(accel_m_s2);
                self.initialised = true;
            }
            return;
        }
        if !(dt_s > 0.0 && dt_s < 0.5) {
            return;
        }
        let rate = gyro_rad_s - self.gyro_bias_rad_s;
        let mut correction = Vec3::zeros();
        if gravity_ok {
            // Where the specific force should point in the body frame (up), against where it does.
            let expected = self.attitude.inverse() * Vector3::z();
            let measured = accel_m_s2 / accel_norm;
            correction = measured.cross(&expected) * self.gains.gravity_gain;
            if rate.norm() < self.gains.rest_rate_rad_s {
                let k = (self.gains.bias_rate_per_s * dt_s).min(1.0);
                self.gyro_bias_rad_s += (gyro_rad_s - self.gyro_bias_rad_s) * k;
            }
        }
        let omega = rate + correction;
        self.attitude *= UnitQuaternion::from_scaled_axis(omega * dt_s);
        self.attitude.renormalize();
    }

    /// The bearing of the body x axis projected on the ground: radians from east toward north
    /// (ENU yaw). `None` when x is vertical.
    pub fn yaw_rad(&self) -> Option<f64> {
        let x = self.attitude * Vector3::x();
        (x.x.hypot(x.y) > 1e-6).then(|| x.y.atan2(x.x))
    }

    /// Pull the heading toward `yaw_rad` (ENU yaw of the body x axis): at once when the heading
    /// is still unknown, else at the heading rate over `dt_s`.
    pub fn reference_heading(&mut self, yaw_rad: f64, dt_s: f64) {
        let Some(current) = self.yaw_rad() else {
            return;
        };
        let error = wrap_pi(yaw_rad - current);
        let fraction = if self.heading_known {
            (self.gains.heading_rate_per_s * dt_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), error * fraction);
        self.attitude = turn * self.attitude;
        self.heading_known = true;
    }

    /// The gaze (body x axis in ENU), when the heading is known.
    pub fn gaze(&self) -> Option<Vec3> {
        (self.initialised && self.heading_known).then(|| self.attitude * Vector3::x())
    }
}

/// The attitude with yaw 0 (body x toward east) whose gravity matches the accelerometer.
fn level_from_accel(accel_m_s2: &Vec3) -> UnitQuaternion<f64> {
    // Body up is the measured specific force; find the rotation taking it to ENU up, then turn
    // about up so that body x projects on east.
    let up_body = Unit::new_normalize(*accel_m_s2);
    let tilt =
        UnitQuaternion::rotation_between_axis(&up_body, &Vector3::z_axis()).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
    let x = tilt * Vector3::x();
    let yaw = x.y.atan2(x.x);
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -yaw) * tilt
}

/// An angle wrapped to (-pi, pi].
pub fn wrap_pi(angle_rad: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let wrapped = (angle_rad + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
    if wrapped <= -std::f64::consts::PI {
        wrapped + tau
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Specific force in the body frame of a tracker whose attitude is `q`, at rest.
    fn at_rest(q: &UnitQuaternion<f64>) -> Vec3 {
        q.inverse() * Vector3::new(0.0, 0.0, GRAVITY_M_S2)
    }

    #[test]
    fn level_at_rest_reads_minus_g_on_body_z() {
        // Body z down: a level tracker is rotated pi about x from ENU.
        let level = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let f = at_rest(&level);
        assert!((f.z + GRAVITY_M_S2).abs() < 1e-12, "{f:?}");
        let mut filter = AttitudeFilter::new(AttitudeGains::default());
        filter.update(0.01, &Vec3::zeros(), &f);
        let down = filter.attitude * Vector3::z();
        assert!((down.z + 1.0).abs() < 1e-9, "{down:?}");
        assert!(filter.gaze().is_none(), "heading unknown");
    }

    #[test]
    fn a_tilt_is_recovered_and_a_gyro_bias_is_learnt_at_rest() {
        let truth = UnitQuaternion::from_euler_angles(std::f64::consts::PI + 0.2, -0.1, 0.7);
        let bias = Vec3::new(0.004, -0.003, 0.006);
        let mut filter = AttitudeFilter::new(AttitudeGains::default());
        filter.update(0.01, &bias, &at_rest(&truth));
        filter.reference_heading(0.7, 0.0);
        for _ in 0..3000 {
            filter.update(0.01, &bias, &at_rest(&truth));
        }
        let error = (filter.attitude.inverse() * truth).angle();
        assert!(error < 0.01, "attitude error {error} rad");
        assert!((filter.gyro_bias_rad_s - bias).norm() < 2e-4);
    }

    #[test]
    fn the_gyro_carries_a_turn_and_a_heading_reference_pulls_it() {
        let level = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let mut filter = AttitudeFilter::new(AttitudeGains::default());
        filter.update(0.01, &Vec3::zeros(), &at_rest(&level));
        filter.reference_heading(0.0, 0.0);
        // Body z is down: a positive yaw rate about body z turns the gaze clockwise (toward south).
        let mut truth = level;
        let rate = Vec3::new(0.0, 0.0, 0.5);
        for _ in 0..100 {
            truth *= UnitQuaternion::from_scaled_axis(rate * 0.01);
            filter.update(0.01, &rate, &at_rest(&truth));
        }
        let yaw = filter.yaw_rad().expect("level");
        assert!((yaw + 0.5).abs() < 1e-3, "yaw {yaw}");
        filter.reference_heading(1.0, 10.0);
        assert!((filter.yaw_rad().unwrap() - 1.0).abs() < 1e-9);
        assert!(wrap_pi(3.0 * std::f64::consts::PI).abs() - std::f64::consts::PI < 1e-12);
    }
}
