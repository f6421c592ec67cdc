//! The simulated Solo's parameters: the ArduCopter parameters its behaviour reads, with
//! ArduCopter's names, units and types, readable and settable over MAVLink.
//!
//! Owns the closed list ([`Param`]), the defaults (ArduCopter's, or the vehicle profile's where
//! the profile is the vehicle's configuration: speeds, acceleration, lean, gimbal range) and the
//! table ([`Params`]). Values are stored as the wire's f32; integer parameters are rounded when
//! set, as ArduPilot casts a PARAM_SET's float to the parameter's type.

use mavlink::dialects::ardupilotmega::MavParamType;

use crate::core::flight::VehicleProfile;

/// One simulated parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    /// s: GUIDED carries the last setpoint on this long without a new one (min 0.1).
    GuidTimeout,
    /// cm/s, horizontal speed of GUIDED's and RTL's shaping.
    WpnavSpeed,
    WpnavSpeedUp,
    WpnavSpeedDn,
    /// cm/s^2, horizontal acceleration limit of the shaping.
    WpnavAccel,
    WpnavAccelZ,
    /// m/s^3.
    PscJerkXy,
    PscJerkZ,
    PscPosxyP,
    PscVelxyP,
    PscVelxyI,
    PscPoszP,
    PscVelzP,
    /// cdeg, the largest lean.
    AngleMax,
    /// cm/s: the climb and (PILOT_SPEED_DN, 0 = same as up) sink rates at full stick.
    PilotSpeedUp,
    PilotSpeedDn,
    /// cm/s below LAND_ALT_LOW; LAND_SPEED_HIGH above it (0 = WPNAV_SPEED_DN).
    LandSpeed,
    LandSpeedHigh,
    /// cm.
    LandAltLow,
    /// cm, the return altitude (0 = current).
    RtlAlt,
    /// cm, the least RTL climbs.
    RtlClimbMin,
    /// cm/s (0 = WPNAV_SPEED).
    RtlSpeed,
    /// ms over home before descending.
    RtlLoitTime,
    /// s landed before disarming (0 = never).
    DisarmDelay,
    /// mAh.
    BattCapacity,
    /// V.
    BattLowVolt,
    BattCrtVolt,
    /// 0 none, 1 LAND, 2 RTL.
    BattFsLowAct,
    BattFsCrtAct,
    /// cdeg, gimbal tilt range.
    MntAngminTil,
    MntAngmaxTil,
    SysidThismav,
}

impl Param {
    pub const ALL: [Param; 32] = [
        Param::GuidTimeout,
        Param::WpnavSpeed,
        Param::WpnavSpeedUp,
        Param::WpnavSpeedDn,
        Param::WpnavAccel,
        Param::WpnavAccelZ,
        Param::PscJerkXy,
        Param::PscJerkZ,
        Param::PscPosxyP,
        Param::PscVelxyP,
        Param::PscVelxyI,
        Param::PscPoszP,
        Param::PscVelzP,
        Param::AngleMax,
        Param::PilotSpeedUp,
        Param::PilotSpeedDn,
        Param::LandSpeed,
        Param::LandSpeedHigh,
        Param::LandAltLow,
        Param::RtlAlt,
        Param::RtlClimbMin,
        Param::RtlSpeed,
        Param::RtlLoitTime,
        Param::DisarmDelay,
        Param::BattCapacity,
        Param::BattLowVolt,
        Param::BattCrtVolt,
        Param::BattFsLowAct,
        Param::BattFsCrtAct,
        Param::MntAngminTil,
        Param::MntAngmaxTil,
        Param::SysidThismav,
    ];

    /// ArduCopter's name.
    pub fn name(self) -> &'static str {
        match self {
            Param::GuidTimeout => "GUID_TIMEOUT",
            Param::WpnavSpeed => "WPNAV_SPEED",
            Param::WpnavSpeedUp => "WPNAV_SPEED_UP",
            Param::WpnavSpeedDn => "WPNAV_SPEED_DN",
            Param::WpnavAccel => "WPNAV_ACCEL",
            Param::WpnavAccelZ => "WPNAV_ACCEL_Z",
            Param::PscJerkXy => "PSC_JERK_XY",
            Param::PscJerkZ => "PSC_JERK_Z",
            Param::PscPosxyP => "PSC_POSXY_P",
            Param::PscVelxyP => "PSC_VELXY_P",
            Param::PscVelxyI => "PSC_VELXY_I",
            Param::PscPoszP => "PSC_POSZ_P",
            Param::PscVelzP => "PSC_VELZ_P",
            Param::AngleMax => "ANGLE_MAX",
            Param::PilotSpeedUp => "PILOT_SPEED_UP",
            Param::PilotSpeedDn => "PILOT_SPEED_DN",
            Param::LandSpeed => "LAND_SPEED",
            Param::LandSpeedHigh => "LAND_SPEED_HIGH",
            Param::LandAltLow => "LAND_ALT_LOW",
            Param::RtlAlt => "RTL_ALT",
            Param::RtlClimbMin => "RTL_CLIMB_MIN",
            Param::RtlSpeed => "RTL_SPEED",
            Param::RtlLoitTime => "RTL_LOIT_TIME",
            Param::DisarmDelay => "DISARM_DELAY",
            Param::BattCapacity => "BATT_CAPACITY",
            Param::BattLowVolt => "BATT_LOW_VOLT",
            Param::BattCrtVolt => "BATT_CRT_VOLT",
            Param::BattFsLowAct => "BATT_FS_LOW_ACT",
            Param::BattFsCrtAct => "BATT_FS_CRT_ACT",
            Param::MntAngminTil => "MNT_ANGMIN_TIL",
            Param::MntAngmaxTil => "MNT_ANGMAX_TIL",
            Param::SysidThismav => "SYSID_THISMAV",
        }
    }

    /// The type ArduPilot declares it with (and reports in PARAM_VALUE).
    pub fn kind(self) -> MavParamType {
        use MavParamType::*;
        match self {
            Param::BattFsLowAct | Param::BattFsCrtAct => MAV_PARAM_TYPE_INT8,
            Param::AngleMax
            | Param::PilotSpeedUp
            | Param::PilotSpeedDn
            | Param::LandSpeed
            | Param::LandSpeedHigh
            | Param::LandAltLow
            | Param::DisarmDelay
            | Param::MntAngminTil
            | Param::MntAngmaxTil
            | Param::SysidThismav => MAV_PARAM_TYPE_INT16,
            Param::RtlAlt
            | Param::RtlClimbMin
            | Param::RtlSpeed
            | Param::RtlLoitTime
            | Param::BattCapacity => MAV_PARAM_TYPE_INT32,
            _ => MAV_PARAM_TYPE_REAL32,
        }
    }

    pub fn index(self) -> usize {
        Self::ALL.iter().position(|p| *p == self).unwrap_or(0)
    }

    /// By name (exact, as MAVLink sends it: upper case, at most 16 characters).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The default, given the vehicle's profile.
    pub fn default_for(self, profile: &VehicleProfile) -> f32 {
        let cm = |m: f64| (m * 100.0).round() as f32;
        let cdeg = |rad: f64| (rad.to_degrees() * 100.0).round() as f32;
        match self {
            Param::GuidTimeout => 3.0,
            Param::WpnavSpeed => cm(profile.max_horizontal_speed_m_s),
            Param::WpnavSpeedUp => cm(profile.max_climb_rate_m_s),
            Param::WpnavSpeedDn => cm(profile.max_descent_rate_m_s),
            Param::WpnavAccel => cm(profile.max_acceleration_m_s2),
            Param::WpnavAccelZ => 100.0,
            Param::PscJerkXy | Param::PscJerkZ => 5.0,
            Param::PscPosxyP | Param::PscPoszP => 1.0,
            Param::PscVelxyP => 1.41,
            Param::PscVelxyI => 0.51,
            Param::PscVelzP => 5.0,
            Param::AngleMax => cdeg(profile.max_tilt_rad),
            Param::PilotSpeedUp => 250.0,
            Param::PilotSpeedDn => 0.0,
            Param::LandSpeed => 50.0,
            Param::LandSpeedHigh => 0.0,
            Param::LandAltLow => 1000.0,
            Param::RtlAlt => 1500.0,
            Param::RtlClimbMin => 0.0,
            Param::RtlSpeed => 0.0,
            Param::RtlLoitTime => 5000.0,
            Param::DisarmDelay => 10.0,
            Param::BattCapacity => 5200.0,
            Param::BattLowVolt => 14.0,
            Param::BattCrtVolt => 13.5,
            Param::BattFsLowAct => 2.0,
            Param::BattFsCrtAct => 1.0,
            Param::MntAngminTil => cdeg(profile.gimbal_pitch_min_rad),
            Param::MntAngmaxTil => cdeg(profile.gimbal_pitch_max_rad),
            Param::SysidThismav => 1.0,
        }
    }
}

/// The parameter table.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    values: [f32; Param::ALL.len()],
}

impl Params {
    pub fn new(profile: &VehicleProfile) -> Self {
        Self {
            values: Param::ALL.map(|p| p.default_for(profile)),
        }
    }

    pub fn get(&self, param: Param) -> f32 {
        self.values[param.index()]
    }

    /// As f64, for the physics.
    pub fn f(&self, param: Param) -> f64 {
        f64::from(self.get(param))
    }

    /// Set (integers rounded); a value that is not finite is refused.
    pub fn set(&mut self, param: Param, value: f32) -> bool {
        if !value.is_finite() {
            return false;
        }
        self.values[param.index()] = match param.kind() {
            MavParamType::MAV_PARAM_TYPE_REAL32 => value,
            _ => value.round(),
        };
        true
    }

    pub fn count(&self) -> usize {
        self.values.len()
    }

    /// GUID_TIMEOUT as ArduCopter applies it: never under 0.1 s.
    pub fn guided_timeout_s(&self) -> f64 {
        self.f(Param::GuidTimeout).max(0.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::parse_vehicle;

    fn profile() -> VehicleProfile {
        parse_vehicle(
            std::path::Path::new("solo.toml"),
            include_str!("../../../assets/vehicles/solo.toml"),
        )
        .unwrap()
    }

    #[test]
    fn names_are_unique_and_fit_sixteen_characters() {
        let names: std::collections::HashSet<_> = Param::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(names.len(), Param::ALL.len());
        for (i, p) in Param::ALL.iter().enumerate() {
            assert!(p.name().len() <= 16);
            assert_eq!(p.index(), i);
            assert_eq!(Param::from_name(p.name()), Some(*p));
        }
    }

    #[test]
    fn defaults_follow_the_profile_and_integers_round() {
        let mut params = Params::new(&profile());
        assert_eq!(params.get(Param::GuidTimeout), 3.0);
        assert_eq!(params.get(Param::AngleMax), 2000.0);
        assert_eq!(params.get(Param::WpnavSpeed), 1000.0);
        assert!(params.set(Param::RtlAlt, 2000.4));
        assert_eq!(params.get(Param::RtlAlt), 2000.0);
        assert!(params.set(Param::GuidTimeout, 0.05));
        assert_eq!(params.guided_timeout_s(), 0.1);
        assert!(!params.set(Param::GuidTimeout, f32::NAN));
    }
}
