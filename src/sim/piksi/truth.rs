//! The ground truth of a simulated helmet at one instant, from a motion script's jets and the
//! lever arm: head centre, antenna, their velocities, the attitude, the body angular rate and
//! the specific force the IMU feels.
//!
//! Frames: ENU for the world (x east, y north, z up), the Piksi IMU frame for the body (x forward
//! along the gaze, y right, z down). The IMU sits with the antenna on top of the helmet, so its
//! specific force includes the lever arm's centripetal and tangential terms (they come from
//! differentiating the antenna's position, not from a formula that could disagree with it).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::jet::{Jet, Jet3, accel3, add3, rate3, value3};
use super::motion::HeadJets;
use crate::core::geometry::Vec3;

/// Standard gravity, m/s².
pub const GRAVITY_M_S2: f64 = 9.80665;

/// Everything true about the helmet at `t_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    pub t_s: f64,
    /// Head centre (eye level), ENU metres.
    pub head_m: Vec3,
    pub head_velocity_m_s: Vec3,
    /// GNSS antenna phase centre, ENU metres (where the receiver measures).
    pub antenna_m: Vec3,
    pub antenna_velocity_m_s: Vec3,
    pub antenna_accel_m_s2: Vec3,
    /// Rotates body (x forward, y right, z down) vectors into ENU.
    pub orientation: UnitQuaternion<f64>,
    /// Compass heading of the gaze, radians clockwise from north.
    pub heading_rad: f64,
    pub pitch_rad: f64,
    pub roll_rad: f64,
    /// Body angular rate (what an ideal gyro reads), rad/s in body axes.
    pub angular_rate_body_rad_s: Vec3,
    /// Specific force at the IMU (what an ideal accelerometer reads), m/s² in body axes: about
    /// (0, 0, -g) at rest and level.
    pub specific_force_body_m_s2: Vec3,
}

impl Truth {
    /// The heading as an ENU yaw (radians from east toward north), in (-pi, pi].
    pub fn enu_yaw_rad(&self) -> f64 {
        super::motion::wrap_pi(std::f64::consts::FRAC_PI_2 - self.heading_rad)
    }

    /// The gaze (body x) in ENU, a unit vector.
    pub fn gaze(&self) -> Vec3 {
        self.orientation * Vec3::x()
    }
}

/// Body-to-ENU rotation as jets: ENU = M · Rz(heading) Ry(pitch) Rx(roll) with M taking NED to ENU.
fn enu_from_body(pose: &HeadJets) -> [[Jet; 3]; 3] {
    let (sy, cy) = (pose.heading_rad.sin(), pose.heading_rad.cos());
    let (sp, cp) = (pose.pitch_rad.sin(), pose.pitch_rad.cos());
    let (sr, cr) = (pose.roll_rad.sin(), pose.roll_rad.cos());
    let north = [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr];
    let east = [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr];
    let down = [-sp, cp * sr, cp * cr];
    [east, north, down.map(|j| -j)]
}

fn apply(r: &[[Jet; 3]; 3], body: &Vec3) -> Jet3 {
    r.map(|row| row[0] * body.x + row[1] * body.y + row[2] * body.z)
}

/// The truth of `pose` at `t_s`, the head centre `lever_arm_m` (body axes) from the antenna.
pub fn truth_of(t_s: f64, pose: &HeadJets, lever_arm_m: &Vec3) -> Truth {
    let r = enu_from_body(pose);
    let antenna = add3(&pose.head_m, &apply(&r, &-lever_arm_m));
    let matrix = Matrix3::from_fn(|i, j| r[i][j].value);
    let orientation =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(matrix));
    let (roll, pitch, heading) = (pose.roll_rad, pose.pitch_rad, pose.heading_rad);
    let (sr, cr) = roll.value.sin_cos();
    let (sp, cp) = pitch.value.sin_cos();
    let angular_rate_body_rad_s = Vec3::new(
        roll.rate - heading.rate * sp,
        pitch.rate * cr + heading.rate * cp * sr,
        -pitch.rate * sr + heading.rate * cp * cr,
    );
    let antenna_accel_m_s2 = accel3(&antenna);
    let gravity = Vec3::new(0.0, 0.0, -GRAVITY_M_S2);
    let specific_force_body_m_s2 = orientation.inverse() * (antenna_accel_m_s2 - gravity);
    Truth {
        t_s,
        head_m: value3(&pose.head_m),
        head_velocity_m_s: rate3(&pose.head_m),
        antenna_m: value3(&antenna),
        antenna_velocity_m_s: rate3(&antenna),
        antenna_accel_m_s2,
        orientation,
        heading_rad: heading.value,
        pitch_rad: pitch.value,
        roll_rad: roll.value,
        angular_rate_body_rad_s,
        specific_force_body_m_s2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::piksi::motion::{Motion, MotionScript, Trajectory};

    #[test]
    fn level_and_still_reads_minus_one_g_and_faces_its_heading() {
        let t = Trajectory::new(Motion::new(MotionScript::Standing, Vec3::zeros(), 0.5));
        let truth = truth_of(0.0, &t.at(0.0), &Vec3::new(0.0, 0.0, 0.15));
        assert!(
            (truth.specific_force_body_m_s2 - Vec3::new(0.0, 0.0, -GRAVITY_M_S2)).norm() < 1e-12
        );
        assert!((truth.antenna_m - truth.head_m - Vec3::new(0.0, 0.0, 0.15)).norm() < 1e-12);
        assert!((truth.gaze() - Vec3::new(0.5f64.sin(), 0.5f64.cos(), 0.0)).norm() < 1e-12);
        let yaw = truth.enu_yaw_rad();
        assert!((truth.gaze() - Vec3::new(yaw.cos(), yaw.sin(), 0.0)).norm() < 1e-12);
        // Body y is to the right of the gaze.
        let right = truth.orientation * Vec3::y();
        assert!((right - Vec3::new(0.5f64.cos(), -0.5f64.sin(), 0.0)).norm() < 1e-12);
    }

    #[test]
    fn every_script_is_consistent_with_its_own_derivatives() {
        let lever = Vec3::new(-0.02, 0.01, -0.15);
        let scripts = [
            MotionScript::Swaying,
            MotionScript::walking(),
            MotionScript::head_turn(),
        ];
        let h = 1e-4;
        for script in scripts {
            let traj = Trajectory::new(Motion::new(script.clone(), Vec3::new(1.0, 2.0, 0.0), 1.0));
            let at = |t: f64| truth_of(t, &traj.at(t), &lever);
            for t_s in [0.3, 1.7, 4.2] {
                let (a, b, c) = (at(t_s - h), at(t_s), at(t_s + h));
                let v = (c.antenna_m - a.antenna_m) / (2.0 * h);
                let acc = (c.antenna_m - 2.0 * b.antenna_m + a.antenna_m) / (h * h);
                assert!((v - b.antenna_velocity_m_s).norm() < 1e-6, "{script:?} v");
                assert!((acc - b.antenna_accel_m_s2).norm() < 1e-3, "{script:?} a");
                // The body rate rotates the attitude: q(t+h) ≈ q(t) · exp(ω h).
                let step = UnitQuaternion::from_scaled_axis(b.angular_rate_body_rad_s * (2.0 * h));
                let predicted = a.orientation * step;
                assert!(predicted.angle_to(&c.orientation) < 1e-7, "{script:?} ω");
            }
        }
    }
}
