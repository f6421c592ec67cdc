//! GNSS fixes from SBP navigation messages: the fix mode in the flags, WGS84 to local ENU (with
//! `map_3d`), NED to ENU, and each fix mode's nominal accuracy (DESIGN section 8).

use map_3d::{Ellipsoid, enu2geodetic, geodetic2enu};

use crate::core::geometry::Vec3;

/// The receiver's fix mode, best first (DESIGN section 7 spells them in `cinepilot track`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FixMode {
    Fixed,
    Float,
    Dgnss,
    Sbas,
    Spp,
    DeadReckoning,
    Invalid,
}

impl FixMode {
    pub fn as_str(self) -> &'static str {
        match self {
            FixMode::Fixed => "fixed",
            FixMode::Float => "float",
            FixMode::Dgnss => "dgnss",
            FixMode::Sbas => "sbas",
            FixMode::Spp => "spp",
            FixMode::DeadReckoning => "dr",
            FixMode::Invalid => "invalid",
        }
    }

    /// Bits 0-2 of MSG_POS_LLH's flags: 0 invalid, 1 SPP, 2 DGNSS, 3 float RTK, 4 fixed RTK,
    /// 5 dead reckoning, 6 SBAS.
    pub fn of_pos_llh(flags: u8) -> Self {
        match flags & 0b111 {
            1 => FixMode::Spp,
            2 => FixMode::Dgnss,
            3 => FixMode::Float,
            4 => FixMode::Fixed,
            5 => FixMode::DeadReckoning,
            6 => FixMode::Sbas,
            _ => FixMode::Invalid,
        }
    }

    /// Bits 0-2 of MSG_BASELINE_NED's flags: 0 invalid, 2 DGNSS, 3 float RTK, 4 fixed RTK.
    pub fn of_baseline(flags: u8) -> Self {
        match flags & 0b111 {
            2 => FixMode::Dgnss,
            3 => FixMode::Float,
            4 => FixMode::Fixed,
            _ => FixMode::Invalid,
        }
    }

    /// Nominal one-sigma accuracy `(horizontal, vertical)` in metres, for when a message gives
    /// none: RTK fixed about 2 cm, float about 0.3 m, single point about 2 m (DESIGN section 8;
    /// DGNSS and SBAS between float and single point; dead reckoning worse).
    pub fn nominal_sigma_m(self) -> Option<(f64, f64)> {
        match self {
            FixMode::Fixed => Some((0.02, 0.03)),
            FixMode::Float => Some((0.3, 0.45)),
            FixMode::Dgnss => Some((0.8, 1.2)),
            FixMode::Sbas => Some((1.2, 1.8)),
            FixMode::Spp => Some((2.0, 3.0)),
            FixMode::DeadReckoning => Some((5.0, 7.5)),
            FixMode::Invalid => None,
        }
    }
}

/// The local ENU frame's origin (the RTK base station, or the first valid fix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeodeticOrigin {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub height_m: f64,
}

impl GeodeticOrigin {
    /// A WGS84 point in this origin's ENU frame, metres.
    pub fn enu_m(&self, lat_deg: f64, lon_deg: f64, height_m: f64) -> Vec3 {
        let (e, n, u) = geodetic2enu(
            lat_deg.to_radians(),
            lon_deg.to_radians(),
            height_m,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            self.height_m,
            Ellipsoid::WGS84,
        );
        Vec3::new(e, n, u)
    }

    /// A point of this origin's ENU frame (metres) in WGS84: `(lat_deg, lon_deg, height_m)`,
    /// the inverse of [`GeodeticOrigin::enu_m`].
    pub fn geodetic(&self, enu_m: Vec3) -> (f64, f64, f64) {
        let (lat_rad, lon_rad, height_m) = enu2geodetic(
            enu_m.x,
            enu_m.y,
            enu_m.z,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            self.height_m,
            Ellipsoid::WGS84,
        );
        (lat_rad.to_degrees(), lon_rad.to_degrees(), height_m)
    }
}

/// North, east, down to east, north, up.
pub fn ned_to_enu(n: f64, e: f64, d: f64) -> Vec3 {
    Vec3::new(e, n, -d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enu_of_small_offsets_matches_the_local_tangent_plane() {
        let origin = GeodeticOrigin {
            lat_deg: 37.4275,
            lon_deg: -122.1697,
            height_m: 30.0,
        };
        assert!(origin.enu_m(37.4275, -122.1697, 30.0).norm() < 1e-6);
        // One microdegree of latitude is about 0.111 m north; 10 m up is 10 m up.
        let north = origin.enu_m(37.427_501, -122.1697, 30.0);
        assert!(
            (north.y - 0.1110).abs() < 1e-3 && north.x.abs() < 1e-6,
            "{north:?}"
        );
        let up = origin.enu_m(37.4275, -122.1697, 40.0);
        assert!((up.z - 10.0).abs() < 1e-6);
    }

    #[test]
    fn geodetic_inverts_enu_to_a_micrometre() {
        let origin = GeodeticOrigin {
            lat_deg: 37.831_231,
            lon_deg: -122.286_51,
            height_m: -17.4,
        };
        for enu in [
            Vec3::zeros(),
            Vec3::new(0.007, -0.004, 1.65),
            Vec3::new(25.0, -40.0, 3.0),
            Vec3::new(-1_500.0, 800.0, -20.0),
        ] {
            let (lat_deg, lon_deg, height_m) = origin.geodetic(enu);
            let back = origin.enu_m(lat_deg, lon_deg, height_m);
            assert!((back - enu).norm() < 1e-6, "{enu:?} -> {back:?}");
        }
        let (lat_deg, _, height_m) = origin.geodetic(Vec3::new(0.0, 111.0, 10.0));
        assert!((lat_deg - origin.lat_deg - 0.001).abs() < 1e-5, "{lat_deg}");
        assert!((height_m - origin.height_m - 10.0).abs() < 1e-3);
    }

    #[test]
    fn flags_map_to_fix_modes() {
        assert_eq!(FixMode::of_pos_llh(0b1000_0100), FixMode::Fixed);
        assert_eq!(FixMode::of_pos_llh(6), FixMode::Sbas);
        assert_eq!(FixMode::of_baseline(1), FixMode::Invalid);
        assert_eq!(FixMode::of_baseline(3), FixMode::Float);
        assert!(FixMode::Fixed < FixMode::Float && FixMode::Spp < FixMode::Invalid);
    }
}
