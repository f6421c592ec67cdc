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
//! walking threshold, the course over ground is taken as the facing direction). With a gyro the
//! gyro carries the heading (a turn shows at once, without lag) and a reference only corrects its
//! drift: slowly ([`AttitudeGains::heading_rate_per_s`]) and only while it agrees with the gyro's
//! heading within [`AttitudeGains::heading_gate_rad`] (a walker looking aside, or at a partner
//! while circling, is not turned toward the path). Without a gyro the reference is the heading.
//! Until one reference has been seen the heading is unknown and the gaze is not published.
//!
//! Gyro bias: learnt only at rest, which is the gyro under [`AttitudeGains::rest_rate_rad_s`]
//! and the accelerometer at g for [`AttitudeGains::rest_hold_s`] in a row; a slow turn on the
//! spot is not rest (learning it as bias would carry the turn on as drift).
//! Pure: time steps and references are arguments.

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
    /// ... for this long without a break before the bias is learnt, seconds.
    pub rest_hold_s: f64,
    /// Rate at which a gyro-carried heading follows a reference, 1/s (drift correction).
    pub heading_rate_per_s: f64,
    /// A reference further than this from a gyro-carried heading is not used, radians.
    pub heading_gate_rad: f64,
}

impl Default for AttitudeGains {
    fn default() -> Self {
        Self {
            gravity_gain: 2.0,
            gravity_tolerance: 0.1,
            bias_rate_per_s: 0.5,
            // The BMI160's bias is a fraction of a degree per second; a person's slow turn on
            // the spot is several.
            rest_rate_rad_s: 1f64.to_radians(),
            rest_hold_s: 0.5,
            // The gyro's drift is slow: a 10 s time constant holds a 0.3 deg/s bias to a
            // few degrees while a walker's look aside barely moves the heading.
            heading_rate_per_s: 0.1,
            heading_gate_rad: 30f64.to_radians(),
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
    /// Whether a gyro carries the attitude (false for [`AttitudeFilter::assume_level`]).
    has_gyro: bool,
    /// How long the tracker has been at rest without a break, seconds.
    rest_s: f64,
}

impl AttitudeFilter {
    pub fn new(gains: AttitudeGains) -> Self {
        Self {
            attitude: UnitQuaternion::identity(),
            gyro_bias_rad_s: Vec3::zeros(),
            heading_known: false,
            gains,
            initialised: false,
            has_gyro: false,
            rest_s: 0.0,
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
                self.has_gyro = true;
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
        }
        if gravity_ok && rate.norm() < self.gains.rest_rate_rad_s {
            self.rest_s += dt_s;
            if self.rest_s >= self.gains.rest_hold_s {
                let k = (self.gains.bias_rate_per_s * dt_s).min(1.0);
                self.gyro_bias_rad_s += (gyro_rad_s - self.gyro_bias_rad_s) * k;
            }
        } else {
            self.rest_s = 0.0;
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

    /// Set the heading to `yaw_rad` (ENU yaw of the body x axis) at once: a configured bearing.
    pub fn set_heading(&mut self, yaw_rad: f64) {
        self.turn_heading_toward(yaw_rad, 1.0);
    }

    /// A heading reference over `dt_s` (the course over ground): the heading itself without a
    /// gyro or while the heading is unknown; else a drift correction at the heading rate, used
    /// only within the gate. Whether it was used.
    pub fn reference_heading(&mut self, yaw_rad: f64, dt_s: f64) -> bool {
        if !self.heading_known || !self.has_gyro {
            return self.turn_heading_toward(yaw_rad, 1.0);
        }
        let Some(current) = self.yaw_rad() else {
            return false;
        };
        if wrap_pi(yaw_rad - current).abs() > self.gains.heading_gate_rad {
            return false;
        }
        let fraction = (self.gains.heading_rate_per_s * dt_s).clamp(0.0, 1.0);
        self.turn_heading_toward(yaw_rad, fraction)
    }

    /// Turn the heading by `fraction` of the way to `yaw_rad`; false where x is vertical.
    fn turn_heading_toward(&mut self, yaw_rad: f64, fraction: f64) -> bool {
        let Some(current) = self.yaw_rad() else {
            return false;
        };
        let error = wrap_pi(yaw_rad - current);
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), error * fraction);
        self.attitude = turn * self.attitude;
        self.heading_known = true;
        true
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
        filter.set_heading(0.7);
        for _ in 0..3000 {
            filter.update(0.01, &bias, &at_rest(&truth));
        }
        // The tilt (the up direction in the body) is observable and recovered; the heading drifts by the bias until it is
        // learnt (the rest hold, then the learning's time constant), and no more.
        let down = |q: &UnitQuaternion<f64>| q.inverse() * Vector3::z();
        let tilt_error = down(&filter.attitude).angle(&down(&truth));
        assert!(tilt_error < 1e-3, "tilt error {tilt_error} rad");
        let gains = AttitudeGains::default();
        let drift_bound = bias.norm() * (gains.rest_hold_s + 1.0 / gains.bias_rate_per_s);
        let error = (filter.attitude.inverse() * truth).angle();
        assert!(
            error < drift_bound,
            "attitude error {error} rad, bound {drift_bound}"
        );
        assert!((filter.gyro_bias_rad_s - bias).norm() < 2e-4);
    }

    #[test]
    fn a_slow_turn_on_the_spot_is_not_learnt_as_gyro_bias() {
        // Turning 10 degrees at 3.3 deg/s (a person turning to the camera) used to count as
        // rest: the bias took the turn and the heading drifted on at a degree per second.
        let level = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let mut filter = AttitudeFilter::new(AttitudeGains::default());
        filter.update(0.01, &Vec3::zeros(), &at_rest(&level));
        filter.set_heading(0.0);
        let mut truth = level;
        let turn_rad_s = 3.3f64.to_radians();
        for k in 0..1500 {
            let t_s = k as f64 * 0.01;
            let rate = if (2.0..5.0).contains(&t_s) {
                Vec3::new(0.0, 0.0, turn_rad_s)
            } else {
                Vec3::zeros()
            };
            truth *= UnitQuaternion::from_scaled_axis(rate * 0.01);
            filter.update(0.01, &rate, &at_rest(&truth));
        }
        let error = (filter.attitude.inverse() * truth).angle().to_degrees();
        assert!(error < 0.2, "{error} degrees off after 10 s standing");
        assert!(filter.gyro_bias_rad_s.norm() < 1e-4);
    }

    #[test]
    fn the_gyro_carries_a_turn_and_a_heading_reference_pulls_it() {
        let level = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let mut filter = AttitudeFilter::new(AttitudeGains::default());
        filter.update(0.01, &Vec3::zeros(), &at_rest(&level));
        filter.set_heading(0.0);
        // Body z is down: a positive yaw rate about body z turns the gaze clockwise (toward south).
        let mut truth = level;
        let rate = Vec3::new(0.0, 0.0, 0.5);
        for _ in 0..100 {
            truth *= UnitQuaternion::from_scaled_axis(rate * 0.01);
            filter.update(0.01, &rate, &at_rest(&truth));
        }
        let yaw = filter.yaw_rad().expect("level");
        assert!((yaw + 0.5).abs() < 1e-3, "yaw {yaw}");
        // A reference within the gate pulls it all the way over a long enough time.
        filter.reference_heading(-0.3, 100.0);
        assert!((filter.yaw_rad().unwrap() + 0.3).abs() < 1e-9);
        // One beyond the gate is a look aside, not drift: the gyro's heading stands.
        assert!(!filter.reference_heading(1.0, 100.0));
        assert!((filter.yaw_rad().unwrap() + 0.3).abs() < 1e-9);
        filter.set_heading(1.0);
        assert!((filter.yaw_rad().unwrap() - 1.0).abs() < 1e-9);
        assert!(wrap_pi(3.0 * std::f64::consts::PI).abs() - std::f64::consts::PI < 1e-12);
    }
}
