//! The simulated Piksi IMU (a Bosch BMI160, as on the Piksi Multi): ranges, the MSG_IMU_AUX
//! configuration byte, sensor errors and the scaling of readings to MSG_IMU_RAW's integers.
//!
//! Owns: [`ImuConfig`] and the per-run sensor errors. Readings are the truth's body rate and
//! specific force plus a constant turn-on bias (drawn once per seed) and white noise, rounded to
//! counts of `range / 32768` and saturating at the range like the real part. Defaults follow
//! the real recording `tests/data/sbp/libsbp__filter.sbp`, whose imu_conf is 66 = 0x42: bits 0-3
//! = 2, ±8 g; bits 4-7 = 4, ±125 °/s (not ±500: that would be 2 in the high nibble, 0x22 = 34).
//! Noise figures are the BMI160 datasheet's densities over a 50 Hz bandwidth (accelerometer
//! 180 µg/√Hz, gyro 0.007 °/s/√Hz); the biases are of the size the recording shows at rest
//! (gyro offsets up to ~0.7 °/s, accelerometer ~2 %).

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use sbp::messages::imu::msg_imu_aux::{AccelerometerRange, GyroscopeRange};

use super::truth::{GRAVITY_M_S2, Truth};
use crate::core::geometry::Vec3;

/// Counts per full scale of a signed 16-bit reading.
const FULL_SCALE_COUNTS: f64 = 32768.0;

/// Sensor error sizes (one sigma).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuNoise {
    pub accel_bias_sigma_m_s2: f64,
    pub accel_white_sigma_m_s2: f64,
    pub gyro_bias_sigma_rad_s: f64,
    pub gyro_white_sigma_rad_s: f64,
}

impl Default for ImuNoise {
    fn default() -> Self {
        Self {
            accel_bias_sigma_m_s2: 0.05,
            accel_white_sigma_m_s2: 180e-6 * GRAVITY_M_S2 * 50f64.sqrt(),
            gyro_bias_sigma_rad_s: 0.3f64.to_radians(),
            gyro_white_sigma_rad_s: (0.007 * 50f64.sqrt()).to_radians(),
        }
    }
}

/// Ranges and noise of the IMU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuConfig {
    pub accel_range: AccelerometerRange,
    pub gyro_range: GyroscopeRange,
    pub noise: ImuNoise,
}

impl Default for ImuConfig {
    /// As the recording: ±8 g, ±125 °/s (imu_conf 66).
    fn default() -> Self {
        Self {
            accel_range: AccelerometerRange::_8G,
            gyro_range: GyroscopeRange::_125DegS,
            noise: ImuNoise::default(),
        }
    }
}

impl ImuConfig {
    /// MSG_IMU_AUX's imu_conf: accelerometer range in bits 0-3, gyro range in bits 4-7.
    pub fn imu_conf(&self) -> u8 {
        (self.accel_range as u8) | ((self.gyro_range as u8) << 4)
    }

    /// m/s² per count.
    pub fn accel_m_s2_per_count(&self) -> f64 {
        let range_g = match self.accel_range {
            AccelerometerRange::_2G => 2.0,
            AccelerometerRange::_4G => 4.0,
            AccelerometerRange::_6G => 6.0,
            AccelerometerRange::_8G => 8.0,
            AccelerometerRange::_16G => 16.0,
        };
        range_g * GRAVITY_M_S2 / FULL_SCALE_COUNTS
    }

    /// rad/s per count.
    pub fn gyro_rad_s_per_count(&self) -> f64 {
        let range_deg_s: f64 = match self.gyro_range {
            GyroscopeRange::_2000DegS => 2000.0,
            GyroscopeRange::_1000DegS => 1000.0,
            GyroscopeRange::_500DegS => 500.0,
            GyroscopeRange::_300DegS => 300.0,
            GyroscopeRange::_250DegS => 250.0,
            GyroscopeRange::_125DegS => 125.0,
        };
        range_deg_s.to_radians() / FULL_SCALE_COUNTS
    }
}

/// `value / per_count` rounded and saturated to an i16.
pub fn counts(value: f64, per_count: f64) -> i16 {
    (value / per_count)
        .round()
        .clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
}

fn normal3(rng: &mut impl Rng, sigma: f64) -> Vec3 {
    Vec3::from_fn(|_, _| {
        let n: f64 = StandardNormal.sample(rng);
        sigma * n
    })
}

/// One run's IMU: its configuration and turn-on biases.
#[derive(Clone, Debug, PartialEq)]
pub struct SimImu {
    pub config: ImuConfig,
    accel_bias_m_s2: Vec3,
    gyro_bias_rad_s: Vec3,
}

/// One reading in counts: `(accel xyz, gyro xyz)`.
pub type RawReading = ([i16; 3], [i16; 3]);

impl SimImu {
    pub fn new(config: ImuConfig, rng: &mut impl Rng) -> Self {
        Self {
            accel_bias_m_s2: normal3(rng, config.noise.accel_bias_sigma_m_s2),
            gyro_bias_rad_s: normal3(rng, config.noise.gyro_bias_sigma_rad_s),
            config,
        }
    }

    /// What the IMU reads at `truth`, in counts.
    pub fn read(&self, truth: &Truth, rng: &mut impl Rng) -> RawReading {
        let noise = &self.config.noise;
        let accel = truth.specific_force_body_m_s2
            + self.accel_bias_m_s2
            + normal3(rng, noise.accel_white_sigma_m_s2);
        let gyro = truth.angular_rate_body_rad_s
            + self.gyro_bias_rad_s
            + normal3(rng, noise.gyro_white_sigma_rad_s);
        let (a, g) = (
            self.config.accel_m_s2_per_count(),
            self.config.gyro_rad_s_per_count(),
        );
        (
            [0, 1, 2].map(|i| counts(accel[i], a)),
            [0, 1, 2].map(|i| counts(gyro[i], g)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_configuration_is_the_recordings_66() {
        let config = ImuConfig::default();
        assert_eq!(config.imu_conf(), 66);
        // The sbp crate's own accessors agree on the bit layout.
        let aux = sbp::messages::imu::MsgImuAux {
            sender_id: Some(1),
            imu_type: 0,
            temp: 0,
            imu_conf: 66,
        };
        assert_eq!(aux.accelerometer_range(), Ok(AccelerometerRange::_8G));
        assert_eq!(aux.gyroscope_range(), Ok(GyroscopeRange::_125DegS));
        // 4096 counts per g at ±8 g: the recording's resting -4169 is about -1.02 g.
        assert!((GRAVITY_M_S2 / config.accel_m_s2_per_count() - 4096.0).abs() < 1e-9);
    }

    #[test]
    fn counts_round_and_saturate() {
        assert_eq!(counts(1.0, 0.1), 10);
        assert_eq!(counts(-0.26, 0.1), -3);
        assert_eq!(counts(1e9, 0.1), i16::MAX);
        assert_eq!(counts(-1e9, 0.1), i16::MIN);
    }
}
