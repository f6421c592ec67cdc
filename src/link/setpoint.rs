//! Trajectory samples as ArduCopter setpoints (DESIGN section 9): the world is ENU around the
//! base station; MAVLink wants WGS84 with altitude relative to home, NED velocities and
//! accelerations, and yaw clockwise from north. Pure: no I/O.
//!
//! Position: SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED, from the vehicle's EKF origin
//! (GPS_GLOBAL_ORIGIN), with position, velocity and acceleration feed-forward, yaw and yaw rate
//! all used (type_mask 0). ArduCopter takes all three only from that message
//! (`set_destination_posvelaccel`): from SET_POSITION_TARGET_GLOBAL_INT it takes position and
//! velocity and silently drops the acceleration (`set_destination_posvel`), which on its SITL
//! made a move lag its plan by ~0.25 s and overshoot each stop by ~0.2 m. Where the EKF origin
//! is not known (firmware that does not report it), GLOBAL_INT in
//! MAV_FRAME_GLOBAL_RELATIVE_ALT_INT is the fallback, acceleration and all. Gimbal
//! pitch: GIMBAL_MANAGER_SET_PITCHYAW (gimbal protocol v2) or COMMAND_LONG
//! MAV_CMD_DO_MOUNT_CONTROL (older firmware, the Solo's gimbal), never the old MOUNT_CONTROL
//! message, which current ArduCopter ignores.

// MAV_MOUNT_MODE is deprecated in MAVLink but is MAV_CMD_DO_MOUNT_CONTROL's mode parameter.
#[allow(deprecated)]
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, GIMBAL_MANAGER_SET_PITCHYAW_DATA, GimbalManagerFlags, MavCmd, MavFrame,
    MavMessage, MavMountMode, PositionTargetTypemask, SET_POSITION_TARGET_GLOBAL_INT_DATA,
    SET_POSITION_TARGET_LOCAL_NED_DATA,
};

use crate::core::geometry::Vec3;
use crate::core::timing::TrajectorySample;
use crate::tracking::GeodeticOrigin;

/// How the gimbal is commanded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GimbalCommand {
    ManagerV2,
    MountControl,
}

impl From<crate::core::flight::link_profile::GimbalProtocol> for GimbalCommand {
    fn from(protocol: crate::core::flight::link_profile::GimbalProtocol) -> Self {
        use crate::core::flight::link_profile::GimbalProtocol;
        match protocol {
            GimbalProtocol::GimbalManagerV2 => GimbalCommand::ManagerV2,
            GimbalProtocol::MountControl => GimbalCommand::MountControl,
        }
    }
}

/// Where the ENU world sits for the vehicle: the base station (the ENU origin), home (the point
/// relative altitudes are measured from) and the EKF origin (the zero of its local frame), both
/// in ENU metres via the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldFrame {
    pub origin: GeodeticOrigin,
    /// Home in ENU metres (its up component is the zero of relative altitude).
    pub home_m: Vec3,
    /// The EKF origin in ENU metres, its height on home's scale (home's up component plus the
    /// two heights' difference above mean sea level); `None` where the vehicle has not said.
    pub ekf_origin_m: Option<Vec3>,
}

impl WorldFrame {
    /// The frame of a vehicle whose home (and EKF origin, where reported) `state` holds, with
    /// `origin` as the ENU origin (`None`: home itself is the origin).
    pub fn of_vehicle(
        origin: Option<GeodeticOrigin>,
        state: &crate::link::VehicleState,
    ) -> Option<WorldFrame> {
        let home = state.home.as_ref()?.value;
        let origin = origin.unwrap_or(GeodeticOrigin {
            lat_deg: home.lat_deg,
            lon_deg: home.lon_deg,
            height_m: home.alt_msl_m,
        });
        let home_m = origin.enu_m(home.lat_deg, home.lon_deg, home.alt_msl_m);
        let ekf_origin_m = state.ekf_origin.as_ref().map(|o| {
            let horizontal = origin.enu_m(o.value.lat_deg, o.value.lon_deg, origin.height_m);
            Vec3::new(
                horizontal.x,
                horizontal.y,
                home_m.z + o.value.alt_msl_m - home.alt_msl_m,
            )
        });
        Some(WorldFrame {
            origin,
            home_m,
            ekf_origin_m,
        })
    }

    /// The vehicle's reported position and velocity (GLOBAL_POSITION_INT) in ENU metres and
    /// m/s, with when it arrived.
    pub fn vehicle_m(
        &self,
        state: &crate::link::VehicleState,
    ) -> Option<(Vec3, Vec3, std::time::Instant)> {
        let p = state.position.as_ref()?;
        let mut enu = self
            .origin
            .enu_m(p.value.lat_deg, p.value.lon_deg, self.origin.height_m);
        enu.z = self.home_m.z + p.value.relative_alt_m;
        let [n, e, d] = p.value.velocity_ned_m_s;
        Some((enu, Vec3::new(e, n, -d), p.at))
    }
}

/// Who the setpoints are for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Target {
    pub system_id: u8,
    pub component_id: u8,
}

/// ENU yaw (counter-clockwise from east) as MAVLink yaw (clockwise from north), radians in
/// (-pi, pi].
pub fn ned_yaw_rad(enu_yaw_rad: f64) -> f64 {
    crate::core::attitude::wrap_pi(std::f64::consts::FRAC_PI_2 - enu_yaw_rad)
}

/// ENU to NED components.
pub fn enu_to_ned(v: &Vec3) -> [f32; 3] {
    [v.y as f32, v.x as f32, -v.z as f32]
}

/// The position setpoint for one sample; `boot_ms` is the time since the link started. In the
/// EKF's local frame where its origin is known, else in WGS84 (see the module's doc).
// MAV_FRAME_GLOBAL_RELATIVE_ALT_INT is what ArduCopter's GUIDED mode documents for this message.
#[allow(deprecated)]
pub fn position_target(
    sample: &TrajectorySample,
    world: &WorldFrame,
    target: Target,
    boot_ms: u32,
) -> MavMessage {
    let [vx, vy, vz] = enu_to_ned(&sample.velocity_m_s);
    let [afx, afy, afz] = enu_to_ned(&sample.acceleration_m_s2);
    let yaw = ned_yaw_rad(sample.yaw_rad) as f32;
    let yaw_rate = -sample.yaw_rate_rad_s as f32;
    if let Some(ekf_origin_m) = world.ekf_origin_m {
        // Within a few hundred metres the base station's tangent plane and the EKF's differ by
        // well under a millimetre.
        let [x, y, z] = enu_to_ned(&(sample.look_from_m - ekf_origin_m));
        return MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
            time_boot_ms: boot_ms,
            x,
            y,
            z,
            vx,
            vy,
            vz,
            afx,
            afy,
            afz,
            yaw,
            yaw_rate,
            type_mask: PositionTargetTypemask::empty(),
            target_system: target.system_id,
            target_component: target.component_id,
            coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
        });
    }
    let (lat_deg, lon_deg, _) = world.origin.geodetic(sample.look_from_m);
    MavMessage::SET_POSITION_TARGET_GLOBAL_INT(SET_POSITION_TARGET_GLOBAL_INT_DATA {
        time_boot_ms: boot_ms,
        lat_int: (lat_deg * 1e7).round() as i32,
        lon_int: (lon_deg * 1e7).round() as i32,
        alt: (sample.look_from_m.z - world.home_m.z) as f32,
        vx,
        vy,
        vz,
        afx,
        afy,
        afz,
        yaw,
        yaw_rate,
        type_mask: PositionTargetTypemask::empty(),
        target_system: target.system_id,
        target_component: target.component_id,
        coordinate_frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    })
}

/// The gimbal command for one sample (pitch only: the vehicle's yaw points the camera).
// MAV_CMD_DO_MOUNT_CONTROL is deprecated in MAVLink but is what older firmware (the Solo's
// gimbal) understands.
#[allow(deprecated)]
pub fn gimbal_target(
    sample: &TrajectorySample,
    command: GimbalCommand,
    target: Target,
) -> MavMessage {
    match command {
        GimbalCommand::ManagerV2 => {
            MavMessage::GIMBAL_MANAGER_SET_PITCHYAW(GIMBAL_MANAGER_SET_PITCHYAW_DATA {
                // Yaw in the vehicle's frame (not locked to north), straight ahead: the vehicle's
                // own yaw points the camera. ArduCopter's AP_Mount takes an angle only when both
                // pitch and yaw are given (a NaN yaw drops the whole message).
                flags: GimbalManagerFlags::empty(),
                pitch: sample.gimbal_pitch_rad as f32,
                yaw: 0.0,
                pitch_rate: f32::NAN,
                yaw_rate: f32::NAN,
                target_system: target.system_id,
                target_component: target.component_id,
                gimbal_device_id: 0,
            })
        }
        GimbalCommand::MountControl => MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: sample.gimbal_pitch_rad.to_degrees() as f32,
            param2: 0.0,
            param3: 0.0,
            param4: 0.0,
            param5: 0.0,
            param6: 0.0,
            param7: MavMountMode::MAV_MOUNT_MODE_MAVLINK_TARGETING as u8 as f32,
            command: MavCmd::MAV_CMD_DO_MOUNT_CONTROL,
            target_system: target.system_id,
            target_component: target.component_id,
            confirmation: 0,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_and_axes_convert_to_ned() {
        // Facing east is ENU yaw 0 and NED yaw pi/2; facing north is ENU pi/2, NED 0.
        assert!((ned_yaw_rad(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(ned_yaw_rad(std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(enu_to_ned(&Vec3::new(1.0, 2.0, 3.0)), [2.0, 1.0, -3.0]);
    }

    #[test]
    fn the_gimbal_manager_gets_an_angle_command_arducopter_accepts() {
        let z = Vec3::zeros();
        let sample = TrajectorySample {
            t_s: 0.0,
            look_from_m: z,
            velocity_m_s: z,
            acceleration_m_s2: z,
            jerk_m_s3: z,
            look_at_m: z,
            yaw_rad: 1.0,
            yaw_rate_rad_s: 0.1,
            gimbal_pitch_rad: -0.5,
            gimbal_rate_rad_s: 0.05,
            view_pitch_rad: -0.5,
            fov_rad: 1.0,
        };
        let target = Target {
            system_id: 1,
            component_id: 1,
        };
        let MavMessage::GIMBAL_MANAGER_SET_PITCHYAW(m) =
            gimbal_target(&sample, GimbalCommand::ManagerV2, target)
        else {
            panic!("not a gimbal manager message");
        };
        // AP_Mount uses the angles only when pitch and yaw are both numbers, and drops a
        // message that also carries both rates.
        assert_eq!((m.pitch, m.yaw), (-0.5, 0.0));
        assert!(m.pitch_rate.is_nan() && m.yaw_rate.is_nan());
        assert!(
            !m.flags
                .contains(GimbalManagerFlags::GIMBAL_MANAGER_FLAGS_YAW_LOCK)
        );
    }

    fn moving_sample() -> TrajectorySample {
        TrajectorySample {
            t_s: 0.0,
            look_from_m: Vec3::new(3.0, 4.0, 5.0),
            velocity_m_s: Vec3::new(1.0, 0.5, 0.2),
            acceleration_m_s2: Vec3::new(0.3, -0.2, 0.1),
            jerk_m_s3: Vec3::zeros(),
            look_at_m: Vec3::zeros(),
            yaw_rad: 0.0,
            yaw_rate_rad_s: 0.0,
            gimbal_pitch_rad: 0.0,
            gimbal_rate_rad_s: 0.0,
            view_pitch_rad: 0.0,
            fov_rad: 1.0,
        }
    }

    #[test]
    fn with_the_ekf_origin_setpoints_go_in_its_local_frame_with_their_acceleration() {
        let target = Target {
            system_id: 1,
            component_id: 1,
        };
        let origin = GeodeticOrigin {
            lat_deg: 37.4275,
            lon_deg: -122.1697,
            height_m: 30.0,
        };
        let world = WorldFrame {
            origin,
            home_m: Vec3::new(0.5, -1.0, 0.2),
            ekf_origin_m: Some(Vec3::new(1.0, 2.0, -0.5)),
        };
        let MavMessage::SET_POSITION_TARGET_LOCAL_NED(m) =
            position_target(&moving_sample(), &world, target, 0)
        else {
            panic!("not a local setpoint");
        };
        // North, east, down from the EKF origin; NED velocity and acceleration.
        assert_eq!((m.x, m.y, m.z), (2.0, 2.0, -5.5));
        assert_eq!((m.vx, m.vy, m.vz), (0.5, 1.0, -0.2));
        assert_eq!((m.afx, m.afy, m.afz), (-0.2, 0.3, -0.1));
        assert_eq!(m.type_mask, PositionTargetTypemask::empty());
        assert_eq!(m.coordinate_frame, MavFrame::MAV_FRAME_LOCAL_NED);
        // Without it, WGS84 with the altitude above home.
        let world = WorldFrame {
            ekf_origin_m: None,
            ..world
        };
        let MavMessage::SET_POSITION_TARGET_GLOBAL_INT(g) =
            position_target(&moving_sample(), &world, target, 0)
        else {
            panic!("not a global setpoint");
        };
        assert!((g.alt - 4.8).abs() < 1e-6);
    }
}
