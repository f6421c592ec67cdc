//! The MAVLink boundary's frames and units: ENU metres inside the simulator, NED and WGS84
//! integers on the wire.
//!
//! Owns the conversions and nothing else: ENU <-> NED vectors, compass heading <-> ENU yaw,
//! WGS84 degrees <-> the 1e7-scaled integers of `*_INT` messages, and the local frames ArduCopter
//! accepts (NED from the EKF origin, which here is the configured home). The geodesy itself is
//! [`GeodeticOrigin`]'s (`map_3d`). Altitudes: the simulator has no geoid, so "MSL" altitudes
//! on the wire are the WGS84 heights of the home's frame; relative altitudes are above home.

use std::f64::consts::{FRAC_PI_2, TAU};

use crate::core::geometry::Vec3;
use crate::tracking::GeodeticOrigin;

/// Degrees to the `*_INT` messages' 1e7-scaled integers.
const DEG_E7: f64 = 1e7;

/// An ENU vector in NED: (north, east, down).
pub fn enu_to_ned(v: &Vec3) -> Vec3 {
    Vec3::new(v.y, v.x, -v.z)
}

/// A NED vector (north, east, down) in ENU.
pub fn ned_to_enu(v: &Vec3) -> Vec3 {
    Vec3::new(v.y, v.x, -v.z)
}

/// An angle wrapped to (-pi, pi] (the core's).
pub use crate::core::attitude::wrap_pi;

/// `angle_rad` wrapped to [0, 2 pi).
pub fn wrap_two_pi(angle_rad: f64) -> f64 {
    angle_rad.rem_euclid(TAU)
}

/// A compass heading (clockwise from north, MAVLink's yaw) as an ENU yaw (from east toward
/// north), and back: the map is its own inverse.
pub fn heading_to_enu_yaw(heading_rad: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - heading_rad)
}

/// Degrees as a `*_INT` latitude or longitude (saturating, NaN to 0).
pub fn deg_to_e7(deg: f64) -> i32 {
    (deg * DEG_E7).round() as i32
}

pub fn e7_to_deg(e7: i32) -> f64 {
    f64::from(e7) / DEG_E7
}

/// Metres as millimetres, saturating.
pub fn m_to_mm(m: f64) -> i32 {
    (m * 1000.0).round() as i32
}

/// Metres per second as centimetres per second, saturating to i16.
pub fn m_s_to_cm_s_i16(v_m_s: f64) -> i16 {
    (v_m_s * 100.0)
        .round()
        .clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
}

/// Radians as centidegrees in [0, 36000): MAVLink's `hdg`.
pub fn heading_cdeg(heading_rad: f64) -> u16 {
    let cdeg = (wrap_two_pi(heading_rad).to_degrees() * 100.0).round() as u32;
    (cdeg % 36_000) as u16
}

/// The vehicle's world: ENU metres around `home`, which is also ArduCopter's EKF origin, so
/// LOCAL_POSITION_NED and SET_POSITION_TARGET_LOCAL_NED are NED metres from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct World {
    pub home: GeodeticOrigin,
}

impl World {
    /// `(lat_deg, lon_deg, height_m)` of an ENU point.
    pub fn geodetic(&self, enu_m: &Vec3) -> (f64, f64, f64) {
        self.home.geodetic(*enu_m)
    }

    /// An ENU point from WGS84 degrees and a height above home.
    pub fn enu_from_relative(&self, lat_deg: f64, lon_deg: f64, above_home_m: f64) -> Vec3 {
        let mut enu = self.home.enu_m(lat_deg, lon_deg, self.home.height_m);
        enu.z = above_home_m;
        enu
    }

    /// An ENU point from WGS84 degrees and the wire's absolute ("MSL") altitude.
    pub fn enu_from_absolute(&self, lat_deg: f64, lon_deg: f64, altitude_m: f64) -> Vec3 {
        self.enu_from_relative(lat_deg, lon_deg, altitude_m - self.home.height_m)
    }

    /// The wire's absolute altitude of an ENU point, metres.
    pub fn altitude_m(&self, enu_m: &Vec3) -> f64 {
        self.home.height_m + enu_m.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> World {
        World {
            home: GeodeticOrigin {
                lat_deg: 37.4275,
                lon_deg: -122.1697,
                height_m: 30.0,
            },
        }
    }

    #[test]
    fn ned_and_enu_are_the_same_vectors() {
        let enu = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(enu_to_ned(&enu), Vec3::new(2.0, 1.0, -3.0));
        assert_eq!(ned_to_enu(&enu_to_ned(&enu)), enu);
    }

    #[test]
    fn headings_and_yaws_agree() {
        assert!((heading_to_enu_yaw(0.0) - FRAC_PI_2).abs() < 1e-12);
        assert!(heading_to_enu_yaw(FRAC_PI_2).abs() < 1e-12);
        assert_eq!(heading_cdeg(-0.5f64.to_radians()), 35_950);
        assert_eq!(heading_cdeg(TAU), 0);
    }

    #[test]
    fn points_survive_the_round_trip_through_the_wire() {
        let w = world();
        let p = Vec3::new(12.3, -45.6, 7.8);
        let (lat, lon, height) = w.geodetic(&p);
        let back =
            w.enu_from_absolute(e7_to_deg(deg_to_e7(lat)), e7_to_deg(deg_to_e7(lon)), height);
        // 1e-7 degrees is about 1 cm.
        assert!((back - p).norm() < 0.02, "{back:?}");
        assert!((w.altitude_m(&p) - 37.8).abs() < 1e-9);
    }
}
