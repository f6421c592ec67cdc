//! The messages the simulated Solo sends, built from its state: every field set (the crate's
//! generated `Default`s are not zeros), units and frames as ArduCopter fills them.
//!
//! Owns the builders: telemetry ([`SimSolo::message`]), STATUSTEXT, COMMAND_ACK and
//! PARAM_VALUE. The position estimate reported is the truth (the simulator has no EKF error);
//! without a GPS fix GPS_RAW_INT says so, the EKF flags drop their position bits and positions
//! are still sent (ArduCopter dead-reckons).

use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, AUTOPILOT_VERSION_DATA, BATTERY_STATUS_DATA, COMMAND_ACK_DATA,
    EKF_STATUS_REPORT_DATA, EkfStatusFlags, GIMBAL_DEVICE_ATTITUDE_STATUS_DATA,
    GLOBAL_POSITION_INT_DATA, GPS_GLOBAL_ORIGIN_DATA, GPS_RAW_INT_DATA, GimbalDeviceErrorFlags,
    GimbalDeviceFlags, GpsFixType, HEARTBEAT_DATA, HOME_POSITION_DATA, LOCAL_POSITION_NED_DATA,
    MOUNT_STATUS_DATA, MavAutopilot, MavBatteryFunction, MavBatteryType, MavCmd, MavMessage,
    MavModeFlag, MavProtocolCapability, MavResult, MavState, MavSysStatusSensor, MavType,
    PARAM_VALUE_DATA, STATUSTEXT_DATA, SYS_STATUS_DATA, VFR_HUD_DATA,
};

use super::autopilot::Notice;
use super::frames::{
    deg_to_e7, enu_to_ned, heading_cdeg, m_s_to_cm_s_i16, m_to_mm, wrap_pi, wrap_two_pi,
};
use super::params::{Param, Params};
use super::telemetry::TelemetryKind;
use super::vehicle::SimSolo;
use crate::core::flight::GRAVITY_M_S2;
use crate::core::geometry::Vec3;

/// ArduCopter 4.5.7, official release: (major << 24) | (minor << 16) | (patch << 8) | type.
const FLIGHT_SW_VERSION: u32 = (4 << 24) | (5 << 16) | (7 << 8) | 255;

pub fn statustext(notice: &Notice) -> MavMessage {
    MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity: notice.severity,
        text: notice.text.as_str().into(),
    })
}

pub fn command_ack(command: MavCmd, result: MavResult) -> MavMessage {
    MavMessage::COMMAND_ACK(COMMAND_ACK_DATA { command, result })
}

pub fn param_value(params: &Params, param: Param) -> MavMessage {
    MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
        param_value: params.get(param),
        param_count: params.count() as u16,
        param_index: param.index() as u16,
        param_id: param.name().into(),
        param_type: param.kind(),
    })
}

fn sensors() -> MavSysStatusSensor {
    MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_GYRO
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_ACCEL
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_MAG
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_YAW_POSITION
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
        | MavSysStatusSensor::MAV_SYS_STATUS_AHRS
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY
        | MavSysStatusSensor::MAV_SYS_STATUS_PREARM_CHECK
}

impl SimSolo {
    fn time_boot_ms(&self) -> u32 {
        (self.now_s * 1000.0) as u32
    }

    fn battery_percent(&self) -> i8 {
        (self.battery.remaining_fraction() * 100.0).round() as i8
    }

    /// One telemetry message now (`None` for none of that kind).
    pub fn message(&self, kind: TelemetryKind) -> Option<MavMessage> {
        Some(match kind {
            TelemetryKind::Heartbeat => self.heartbeat(),
            TelemetryKind::SysStatus => self.sys_status(),
            TelemetryKind::GpsRawInt => self.gps_raw_int(),
            TelemetryKind::GlobalPositionInt => self.global_position_int(),
            TelemetryKind::LocalPositionNed => self.local_position_ned(),
            TelemetryKind::Attitude => self.attitude(),
            TelemetryKind::VfrHud => self.vfr_hud(),
            TelemetryKind::BatteryStatus => self.battery_status(),
            TelemetryKind::EkfStatusReport => self.ekf_status_report(),
            TelemetryKind::GimbalDeviceAttitudeStatus => self.gimbal_device_attitude_status(),
            TelemetryKind::MountStatus => self.mount_status(),
            // Home is set from the first GPS fix.
            TelemetryKind::HomePosition if !self.gps_fixed() => return None,
            // The EKF origin is set with the first fix, where the vehicle booted (home).
            TelemetryKind::GpsGlobalOrigin if !self.gps_fixed() => return None,
            TelemetryKind::GpsGlobalOrigin => self.gps_global_origin(),
            TelemetryKind::HomePosition => self.home_position(),
            TelemetryKind::AutopilotVersion => self.autopilot_version(),
        })
    }

    fn heartbeat(&self) -> MavMessage {
        let mode = self.autopilot.mode();
        // ArduCopter's GCS_MAVLINK_Copter::base_mode.
        let mut base_mode = MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED
            | MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
            | MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
        if mode.is_guided_flag() {
            base_mode |= MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED;
        }
        if self.autopilot.armed() {
            base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
        }
        let system_status = if self.autopilot.in_failsafe() {
            MavState::MAV_STATE_CRITICAL
        } else if self.autopilot.land_complete() {
            MavState::MAV_STATE_STANDBY
        } else {
            MavState::MAV_STATE_ACTIVE
        };
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: mode.custom_mode(),
            mavtype: MavType::MAV_TYPE_QUADROTOR,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            base_mode,
            system_status,
            mavlink_version: 3,
        })
    }

    fn sys_status(&self) -> MavMessage {
        let present = sensors();
        let mut health = present;
        if !self.gps_fixed() {
            health.remove(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS);
        }
        if !self.estimate_ok() {
            // As ArduCopter: the pre-arm bit is healthy only while the checks pass.
            health.remove(
                MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
                    | MavSysStatusSensor::MAV_SYS_STATUS_PREARM_CHECK,
            );
        }
        MavMessage::SYS_STATUS(SYS_STATUS_DATA {
            onboard_control_sensors_present: present,
            onboard_control_sensors_enabled: present,
            onboard_control_sensors_health: health,
            load: 200,
            voltage_battery: (self.battery.voltage_v() * 1000.0).round() as u16,
            current_battery: (self.battery.current_a() * 100.0).round() as i16,
            drop_rate_comm: 0,
            errors_comm: 0,
            errors_count1: 0,
            errors_count2: 0,
            errors_count3: 0,
            errors_count4: 0,
            battery_remaining: self.battery_percent(),
        })
    }

    fn gps_raw_int(&self) -> MavMessage {
        let p = &self.body.position_m;
        let (lat, lon, height) = self.world.geodetic(p);
        let v = &self.body.velocity_m_s;
        let ground_speed = Vec3::new(v.x, v.y, 0.0).norm();
        let fix = self.gps_fixed();
        MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
            time_usec: (self.now_s * 1e6) as u64,
            lat: deg_to_e7(lat),
            lon: deg_to_e7(lon),
            alt: m_to_mm(height),
            eph: if fix { 70 } else { u16::MAX },
            epv: if fix { 110 } else { u16::MAX },
            vel: (ground_speed * 100.0).round() as u16,
            cog: if ground_speed > 0.2 {
                heading_cdeg(v.x.atan2(v.y))
            } else {
                0
            },
            fix_type: if fix {
                GpsFixType::GPS_FIX_TYPE_3D_FIX
            } else {
                GpsFixType::GPS_FIX_TYPE_NO_FIX
            },
            satellites_visible: if fix { 14 } else { 0 },
        })
    }

    fn global_position_int(&self) -> MavMessage {
        let p = &self.body.position_m;
        let (lat, lon, height) = self.world.geodetic(p);
        let v = enu_to_ned(&self.body.velocity_m_s);
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms: self.time_boot_ms(),
            lat: deg_to_e7(lat),
            lon: deg_to_e7(lon),
            alt: m_to_mm(height),
            relative_alt: m_to_mm(p.z - self.autopilot.home_m().z),
            vx: m_s_to_cm_s_i16(v.x),
            vy: m_s_to_cm_s_i16(v.y),
            vz: m_s_to_cm_s_i16(v.z),
            hdg: heading_cdeg(self.body.heading_rad),
        })
    }

    fn local_position_ned(&self) -> MavMessage {
        let p = enu_to_ned(&self.body.position_m);
        let v = enu_to_ned(&self.body.velocity_m_s);
        MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            time_boot_ms: self.time_boot_ms(),
            x: p.x as f32,
            y: p.y as f32,
            z: p.z as f32,
            vx: v.x as f32,
            vy: v.y as f32,
            vz: v.z as f32,
        })
    }

    fn attitude(&self) -> MavMessage {
        let (roll, pitch, heading) = self.body.euler_rad();
        let rate = &self.body.body_rate_rad_s;
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: self.time_boot_ms(),
            roll: roll as f32,
            pitch: pitch as f32,
            yaw: wrap_pi(heading) as f32,
            rollspeed: rate.x as f32,
            pitchspeed: rate.y as f32,
            yawspeed: rate.z as f32,
        })
    }

    fn vfr_hud(&self) -> MavMessage {
        let v = &self.body.velocity_m_s;
        let air = v - self.wind.velocity_m_s();
        let max_thrust = self.airframe.thrust_to_weight_max * GRAVITY_M_S2;
        let throttle = if self.autopilot.armed() {
            (self.body.thrust_m_s2.norm() / max_thrust * 100.0).round() as u16
        } else {
            0
        };
        MavMessage::VFR_HUD(VFR_HUD_DATA {
            airspeed: Vec3::new(air.x, air.y, 0.0).norm() as f32,
            groundspeed: Vec3::new(v.x, v.y, 0.0).norm() as f32,
            alt: self.world.altitude_m(&self.body.position_m) as f32,
            climb: v.z as f32,
            heading: (wrap_two_pi(self.body.heading_rad).to_degrees().round() as i16) % 360,
            throttle: throttle.min(100),
        })
    }

    fn battery_status(&self) -> MavMessage {
        let mut voltages = [u16::MAX; 10];
        voltages[0] = (self.battery.voltage_v() * 1000.0).round().min(65534.0) as u16;
        MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
            current_consumed: self.battery.consumed_mah().round() as i32,
            energy_consumed: (self.battery.consumed_wh() * 36.0).round() as i32,
            temperature: i16::MAX,
            voltages,
            current_battery: (self.battery.current_a() * 100.0).round() as i16,
            id: 0,
            battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL,
            mavtype: MavBatteryType::MAV_BATTERY_TYPE_LIPO,
            battery_remaining: self.battery_percent(),
        })
    }

    fn ekf_status_report(&self) -> MavMessage {
        let (flags, variance) = if self.estimate_ok() {
            (
                EkfStatusFlags::EKF_ATTITUDE
                    | EkfStatusFlags::EKF_VELOCITY_HORIZ
                    | EkfStatusFlags::EKF_VELOCITY_VERT
                    | EkfStatusFlags::EKF_POS_HORIZ_REL
                    | EkfStatusFlags::EKF_POS_HORIZ_ABS
                    | EkfStatusFlags::EKF_POS_VERT_ABS
                    | EkfStatusFlags::EKF_PRED_POS_HORIZ_REL
                    | EkfStatusFlags::EKF_PRED_POS_HORIZ_ABS,
                0.02,
            )
        } else {
            // What ArduCopter's EKF3 reports without GPS in use (SITL: 0xa7).
            (
                EkfStatusFlags::EKF_ATTITUDE
                    | EkfStatusFlags::EKF_VELOCITY_HORIZ
                    | EkfStatusFlags::EKF_VELOCITY_VERT
                    | EkfStatusFlags::EKF_POS_VERT_ABS
                    | EkfStatusFlags::EKF_CONST_POS_MODE,
                1.5,
            )
        };
        MavMessage::EKF_STATUS_REPORT(EKF_STATUS_REPORT_DATA {
            velocity_variance: variance,
            pos_horiz_variance: variance,
            pos_vert_variance: 0.02,
            compass_variance: 0.01,
            terrain_alt_variance: 0.0,
            flags,
        })
    }

    fn gimbal_device_attitude_status(&self) -> MavMessage {
        // Roll and pitch in the earth frame, yaw relative to the vehicle (the Solo gimbal does
        // not pan): the FRD quaternion of a pure pitch.
        let half = 0.5 * self.gimbal.pitch_rad();
        MavMessage::GIMBAL_DEVICE_ATTITUDE_STATUS(GIMBAL_DEVICE_ATTITUDE_STATUS_DATA {
            time_boot_ms: self.time_boot_ms(),
            q: [half.cos() as f32, 0.0, half.sin() as f32, 0.0],
            angular_velocity_x: 0.0,
            angular_velocity_y: self.gimbal.pitch_rate_rad_s() as f32,
            angular_velocity_z: 0.0,
            failure_flags: GimbalDeviceErrorFlags::empty(),
            flags: GimbalDeviceFlags::GIMBAL_DEVICE_FLAGS_ROLL_LOCK
                | GimbalDeviceFlags::GIMBAL_DEVICE_FLAGS_PITCH_LOCK
                | GimbalDeviceFlags::GIMBAL_DEVICE_FLAGS_YAW_IN_VEHICLE_FRAME,
            target_system: 0,
            target_component: 0,
        })
    }

    fn mount_status(&self) -> MavMessage {
        MavMessage::MOUNT_STATUS(MOUNT_STATUS_DATA {
            pointing_a: (self.gimbal.pitch_rad().to_degrees() * 100.0).round() as i32,
            pointing_b: 0,
            pointing_c: 0,
            target_system: 0,
            target_component: 0,
        })
    }

    fn gps_global_origin(&self) -> MavMessage {
        let (lat, lon, height) = self.world.geodetic(&Vec3::zeros());
        MavMessage::GPS_GLOBAL_ORIGIN(GPS_GLOBAL_ORIGIN_DATA {
            latitude: deg_to_e7(lat),
            longitude: deg_to_e7(lon),
            altitude: m_to_mm(height),
        })
    }

    fn home_position(&self) -> MavMessage {
        let home = self.autopilot.home_m();
        let (lat, lon, height) = self.world.geodetic(&home);
        let local = enu_to_ned(&home);
        MavMessage::HOME_POSITION(HOME_POSITION_DATA {
            latitude: deg_to_e7(lat),
            longitude: deg_to_e7(lon),
            altitude: m_to_mm(height),
            x: local.x as f32,
            y: local.y as f32,
            z: local.z as f32,
            q: [1.0, 0.0, 0.0, 0.0],
            approach_x: 0.0,
            approach_y: 0.0,
            approach_z: 0.0,
        })
    }

    fn autopilot_version(&self) -> MavMessage {
        MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
            capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2
                | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
                | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT,
            uid: 0x501_0000 + u64::from(self.config.system_id),
            flight_sw_version: FLIGHT_SW_VERSION,
            middleware_sw_version: 0,
            os_sw_version: 0,
            board_version: 0,
            vendor_id: 0,
            product_id: 0,
            flight_custom_version: *b"cinepilo",
            middleware_custom_version: [0; 8],
            os_custom_version: [0; 8],
        })
    }
}
