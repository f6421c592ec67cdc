//! Piksi IMU messages in SI units: MSG_IMU_AUX's range configuration scales MSG_IMU_RAW's
//! integers; MSG_IMU_RAW's time of week (with its time-status bits) becomes seconds; and
//! MSG_ORIENT_QUAT's NED-referenced quaternion becomes a body-to-ENU attitude.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use sbp::messages::imu::{MsgImuAux, MsgImuRaw};
use sbp::messages::orientation::MsgOrientQuat;

use crate::core::attitude::GRAVITY_M_S2;
use crate::core::geometry::Vec3;

/// How MSG_IMU_RAW's integers scale, from MSG_IMU_AUX's `imu_conf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuScale {
    /// m/s^2 per count.
    pub accel_m_s2: f64,
    /// rad/s per count.
    pub gyro_rad_s: f64,
}

impl ImuScale {
    /// Bits 0-3: accelerometer range 0 = ±2 g, 1 = ±4 g, 2 = ±8 g, 3 = ±16 g; bits 4-7: gyro
    /// range 0 = ±2000, 1 = ±1000, 2 = ±500, 3 = ±250, 4 = ±125 degrees per second. `None` for
    /// a range the message does not define.
    pub fn of_conf(imu_conf: u8) -> Option<Self> {
        let accel_range_g = match imu_conf & 0x0f {
            0 => 2.0,
            1 => 4.0,
            2 => 8.0,
            3 => 16.0,
            _ => return None,
        };
        let gyro_range_deg_s = match imu_conf >> 4 {
            0 => 2000.0,
            1 => 1000.0,
            2 => 500.0,
            3 => 250.0,
            4 => 125.0,
            _ => return None,
        };
        Some(Self {
            accel_m_s2: accel_range_g * GRAVITY_M_S2 / 32768.0,
            gyro_rad_s: f64::to_radians(gyro_range_deg_s) / 32768.0,
        })
    }

    pub fn of_aux(aux: &MsgImuAux) -> Option<Self> {
        Self::of_conf(aux.imu_conf)
    }

    /// `(gyro rad/s, specific force m/s^2)`, body axes.
    pub fn sample(&self, raw: &MsgImuRaw) -> (Vec3, Vec3) {
        let gyro = Vec3::new(raw.gyr_x.into(), raw.gyr_y.into(), raw.gyr_z.into());
        let accel = Vec3::new(raw.acc_x.into(), raw.acc_y.into(), raw.acc_z.into());
        (gyro * self.gyro_rad_s, accel * self.accel_m_s2)
    }
}

/// MSG_IMU_RAW's time in seconds (its own clock: GNSS time of week or the receiver's local time,
/// per bits 30-31, which only differences use).
pub fn imu_time_s(raw: &MsgImuRaw) -> f64 {
    let ms = f64::from(raw.tow & 0x3fff_ffff) + f64::from(raw.tow_f) / 256.0;
    ms / 1000.0
}

/// MSG_ORIENT_QUAT (body relative to local NED, components scaled by 2^-31) as the body-to-ENU
/// attitude. `None` for a zero quaternion.
pub fn attitude_of_orient_quat(msg: &MsgOrientQuat) -> Option<UnitQuaternion<f64>> {
    let scale = 2f64.powi(-31);
    let q = Quaternion::new(
        f64::from(msg.w) * scale,
        f64::from(msg.x) * scale,
        f64::from(msg.y) * scale,
        f64::from(msg.z) * scale,
    );
    if q.norm() < 0.5 {
        return None;
    }
    let ned_from_body = UnitQuaternion::from_quaternion(q);
    Some(enu_from_ned() * ned_from_body)
}

/// The rotation taking NED vectors to ENU: pi about (1, 1, 0) / sqrt 2.
pub fn enu_from_ned() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0)),
        std::f64::consts::PI,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recorded_configuration_is_8_g_and_125_degrees_per_second() {
        let scale = ImuScale::of_conf(66).expect("defined");
        assert!((scale.accel_m_s2 * 4096.0 - GRAVITY_M_S2).abs() < 1e-9);
        assert!((scale.gyro_rad_s * 32768.0 - 125f64.to_radians()).abs() < 1e-12);
        assert!(ImuScale::of_conf(0x0f).is_none());
    }

    #[test]
    fn ned_to_enu_swaps_north_and_east_and_flips_down() {
        let v = enu_from_ned() * Vector3::new(1.0, 2.0, 3.0);
        assert!((v - Vector3::new(2.0, 1.0, -3.0)).norm() < 1e-12, "{v:?}");
    }
}
