//! Everything that defines a simulated Solo: [`SoloConfig`] with its defaults, and the
//! simulated Piksi it may carry ([`SoloPiksiConfig`]).
//!
//! The defaults: home (the ENU origin, the EKF origin and the RTK base) where `cinepilot sim
//! piksi` puts its base by default; the bundled Solo profile (`assets/vehicles/solo.toml`,
//! compiled in); calm air; the GCS at 127.0.0.1:14550 (the Solo's usual port); no Piksi.

use std::net::{Ipv4Addr, SocketAddr};
use std::path::Path;

use super::battery::BatteryModel;
use super::dynamics::Airframe;
use super::wind::WindConfig;
use crate::core::flight::VehicleProfile;
use crate::core::geometry::Vec3;
use crate::files::parse_vehicle;
use crate::sim::piksi::NoiseProfile;
use crate::tracking::GeodeticOrigin;

/// The Solo's usual GCS port.
pub const DEFAULT_GCS_PORT: u16 = 14550;

/// The default home: the simulated Piksi's default base station.
pub const DEFAULT_HOME: GeodeticOrigin = GeodeticOrigin {
    lat_deg: 37.4275,
    lon_deg: -122.1697,
    height_m: 30.0,
};

/// The bundled Solo profile.
pub fn solo_profile() -> VehicleProfile {
    parse_vehicle(
        Path::new("assets/vehicles/solo.toml"),
        include_str!("../../../assets/vehicles/solo.toml"),
    )
    .expect("the bundled Solo profile is valid (checked by the tests)")
}

/// A simulated Piksi Multi on the drone, following its true pose.
#[derive(Clone, Debug, PartialEq)]
pub struct SoloPiksiConfig {
    /// Where its SBP datagrams go (loopback only).
    pub target: SocketAddr,
    pub sender_id: u16,
    pub noise: NoiseProfile,
    /// From the antenna to the vehicle's centre, body axes (x forward, y right, z down), m:
    /// the antenna sits on top of the Solo, 10 cm above its centre by default.
    pub lever_arm_m: Vec3,
}

impl SoloPiksiConfig {
    /// RTK, sender 0x5010, antenna 10 cm above the centre.
    pub fn rtk(target: SocketAddr) -> Self {
        Self {
            target,
            sender_id: 0x5010,
            noise: NoiseProfile::rtk(),
            lever_arm_m: Vec3::new(0.0, 0.0, 0.1),
        }
    }
}

/// Everything that defines one simulated Solo.
#[derive(Clone, Debug, PartialEq)]
pub struct SoloConfig {
    /// Where it boots: home, the EKF origin of LOCAL_POSITION_NED and the ENU origin.
    pub home: GeodeticOrigin,
    /// Where it stands at boot, ENU metres (on the ground: z is the ground's height).
    pub start_m: Vec3,
    /// Compass heading at boot, radians clockwise from north.
    pub start_heading_rad: f64,
    /// The limits it flies within (speeds, lean, gimbal range: the parameters' defaults).
    pub profile: VehicleProfile,
    /// Its physics; `Airframe::solo(&profile)` by default (change it with the profile).
    pub airframe: Airframe,
    pub battery: BatteryModel,
    pub wind: WindConfig,
    /// Seeds the gusts and the Piksi's errors.
    pub seed: u64,
    /// Where telemetry goes (loopback only); replies also go to whoever last sent.
    pub gcs_addr: SocketAddr,
    pub system_id: u8,
    pub component_id: u8,
    pub piksi: Option<SoloPiksiConfig>,
    /// How it boots: seconds until its GPS has a 3D fix (home is set then) and until its EKF
    /// has an absolute position (it can arm in GUIDED then). Both 0 by default (ready at
    /// once); [`BootTimes::ARDUCOPTER_SITL`] is what the real autopilot's SITL measures.
    pub boot: BootTimes,
}

/// Seconds from boot to a GPS 3D fix and to an armable position estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BootTimes {
    pub gps_fix_after_s: f64,
    pub position_estimate_after_s: f64,
}

impl BootTimes {
    /// Ready at once.
    pub const READY: BootTimes = BootTimes {
        gps_fix_after_s: 0.0,
        position_estimate_after_s: 0.0,
    };
    /// ArduCopter 4.7 SITL at speed-up 1 (`../shared/sitl`): a 3D fix after ~7 s, the EKF
    /// using GPS after ~38 s.
    pub const ARDUCOPTER_SITL: BootTimes = BootTimes {
        gps_fix_after_s: 7.0,
        position_estimate_after_s: 38.0,
    };
}

impl SoloConfig {
    /// The defaults with telemetry to `gcs_addr`.
    pub fn with_gcs(gcs_addr: SocketAddr) -> Self {
        Self {
            gcs_addr,
            ..Self::default()
        }
    }
}

impl Default for SoloConfig {
    fn default() -> Self {
        let profile = solo_profile();
        Self {
            home: DEFAULT_HOME,
            start_m: Vec3::zeros(),
            start_heading_rad: 0.0,
            airframe: Airframe::solo(&profile),
            profile,
            battery: BatteryModel::default(),
            wind: WindConfig::calm(),
            seed: 1,
            gcs_addr: (Ipv4Addr::LOCALHOST, DEFAULT_GCS_PORT).into(),
            system_id: 1,
            component_id: 1,
            piksi: None,
            boot: BootTimes::READY,
        }
    }
}
