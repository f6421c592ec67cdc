//! What the console knows about the vehicle, from its telemetry, each item with the time it
//! arrived (so the UI shows its age and the watchdogs see silence).
//!
//! Owns the reading of HEARTBEAT (mode, armed, status), GLOBAL_POSITION_INT, LOCAL_POSITION_NED,
//! ATTITUDE, SYS_STATUS, BATTERY_STATUS, GPS_RAW_INT, HOME_POSITION, GPS_GLOBAL_ORIGIN (the EKF
//! origin), EKF_STATUS_REPORT, gimbal status (GIMBAL_DEVICE_ATTITUDE_STATUS, MOUNT_STATUS),
//! STATUSTEXT (with its severity), COMMAND_ACK and PARAM_VALUE. Pure: the arrival time is an
//! argument.

use std::time::Instant;

use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage, MavModeFlag, MavResult};

/// ArduCopter's custom flight modes that the console uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CopterMode {
    Stabilize,
    Guided,
    Loiter,
    Rtl,
    Land,
    Brake,
    Other(u32),
}

impl CopterMode {
    pub fn of_custom(custom_mode: u32) -> Self {
        match custom_mode {
            0 => CopterMode::Stabilize,
            4 => CopterMode::Guided,
            5 => CopterMode::Loiter,
            6 => CopterMode::Rtl,
            9 => CopterMode::Land,
            17 => CopterMode::Brake,
            other => CopterMode::Other(other),
        }
    }

    pub fn custom(self) -> u32 {
        match self {
            CopterMode::Stabilize => 0,
            CopterMode::Guided => 4,
            CopterMode::Loiter => 5,
            CopterMode::Rtl => 6,
            CopterMode::Land => 9,
            CopterMode::Brake => 17,
            CopterMode::Other(m) => m,
        }
    }
}

/// A value and when it arrived.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stamped<T> {
    pub value: T,
    pub at: Instant,
}

impl<T> Stamped<T> {
    pub fn age_s(&self, now: Instant) -> f64 {
        now.saturating_duration_since(self.at).as_secs_f64()
    }
}

/// The vehicle's heartbeat.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heartbeat {
    pub mode: CopterMode,
    pub armed: bool,
    pub system_status: u8,
}

/// Position in WGS84 and relative to home, with NED velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlobalPosition {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_msl_m: f64,
    pub relative_alt_m: f64,
    pub velocity_ned_m_s: [f64; 3],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attitude {
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Battery {
    pub voltage_v: f64,
    /// Percent remaining, when the vehicle says.
    pub remaining_pct: Option<u8>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gps {
    pub fix_type: u8,
    pub satellites: u8,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Home {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_msl_m: f64,
}

impl Home {
    /// From MAVLink's integers: degrees times 1e7 and millimetres above mean sea level.
    fn from_mavlink(latitude_e7: i32, longitude_e7: i32, altitude_mm: i32) -> Self {
        Self {
            lat_deg: f64::from(latitude_e7) * 1e-7,
            lon_deg: f64::from(longitude_e7) * 1e-7,
            alt_msl_m: f64::from(altitude_mm) / 1000.0,
        }
    }
}

/// SYS_STATUS's sensor bits: which sensors and checks the autopilot has, uses and finds healthy
/// (`MAV_SYS_STATUS_SENSOR`, including `MAV_SYS_STATUS_PREARM_CHECK`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sensors {
    pub present: u32,
    pub enabled: u32,
    pub health: u32,
}

/// One STATUSTEXT line with its MAV_SEVERITY (0 emergency ... 7 debug).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatusText {
    pub severity: u8,
    pub text: String,
}

impl StatusText {
    /// MAV_SEVERITY_WARNING or worse: what the vehicle says when it refuses something.
    pub fn is_warning(&self) -> bool {
        self.severity <= 4
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandAck {
    pub command: MavCmd,
    pub result: MavResult,
}

/// Everything known, each with its arrival time.
#[derive(Clone, Debug, Default)]
pub struct VehicleState {
    pub heartbeat: Option<Stamped<Heartbeat>>,
    pub position: Option<Stamped<GlobalPosition>>,
    /// LOCAL_POSITION_NED: position and velocity, metres and m/s.
    pub local_ned: Option<Stamped<[f64; 6]>>,
    pub attitude: Option<Stamped<Attitude>>,
    pub battery: Option<Stamped<Battery>>,
    pub gps: Option<Stamped<Gps>>,
    pub home: Option<Stamped<Home>>,
    /// The EKF origin (GPS_GLOBAL_ORIGIN): where LOCAL_POSITION_NED and local setpoints are
    /// measured from.
    pub ekf_origin: Option<Stamped<Home>>,
    /// EKF_STATUS_REPORT's flags.
    pub ekf_flags: Option<Stamped<u16>>,
    /// SYS_STATUS's sensor bits.
    pub sensors: Option<Stamped<Sensors>>,
    /// Gimbal pitch, radians.
    pub gimbal_pitch_rad: Option<Stamped<f64>>,
    pub last_ack: Option<Stamped<CommandAck>>,
    /// The latest PARAM_VALUE: name and value.
    pub last_param: Option<Stamped<(String, f32)>>,
    /// STATUSTEXT lines, oldest first (the last 50).
    pub status_texts: Vec<Stamped<StatusText>>,
    /// When anything last came from the autopilot (its heartbeat or any of its telemetry).
    pub heard_at: Option<Instant>,
}

const STATUS_TEXTS_KEPT: usize = 50;

fn stamp<T>(at: Instant, value: T) -> Option<Stamped<T>> {
    Some(Stamped { value, at })
}

/// A CharArray's text up to its first NUL.
fn text_of(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

impl VehicleState {
    /// Take one message from the vehicle (system and component already checked by the caller).
    pub fn update(&mut self, message: &MavMessage, at: Instant) {
        match message {
            MavMessage::HEARTBEAT(h) => {
                self.heartbeat = stamp(
                    at,
                    Heartbeat {
                        mode: CopterMode::of_custom(h.custom_mode),
                        armed: h
                            .base_mode
                            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
                        system_status: h.system_status as u8,
                    },
                );
            }
            MavMessage::GLOBAL_POSITION_INT(p) => {
                self.position = stamp(
                    at,
                    GlobalPosition {
                        lat_deg: f64::from(p.lat) * 1e-7,
                        lon_deg: f64::from(p.lon) * 1e-7,
                        alt_msl_m: f64::from(p.alt) / 1000.0,
                        relative_alt_m: f64::from(p.relative_alt) / 1000.0,
                        velocity_ned_m_s: [
                            f64::from(p.vx) / 100.0,
                            f64::from(p.vy) / 100.0,
                            f64::from(p.vz) / 100.0,
                        ],
                    },
                );
            }
            MavMessage::LOCAL_POSITION_NED(p) => {
                self.local_ned = stamp(at, [p.x, p.y, p.z, p.vx, p.vy, p.vz].map(f64::from));
            }
            MavMessage::ATTITUDE(a) => {
                self.attitude = stamp(
                    at,
                    Attitude {
                        roll_rad: f64::from(a.roll),
                        pitch_rad: f64::from(a.pitch),
                        yaw_rad: f64::from(a.yaw),
                    },
                );
            }
            MavMessage::SYS_STATUS(s) => {
                self.sensors = stamp(
                    at,
                    Sensors {
                        present: s.onboard_control_sensors_present.bits(),
                        enabled: s.onboard_control_sensors_enabled.bits(),
                        health: s.onboard_control_sensors_health.bits(),
                    },
                );
                let remaining = (s.battery_remaining >= 0).then_some(s.battery_remaining as u8);
                self.battery = stamp(
                    at,
                    Battery {
                        voltage_v: f64::from(s.voltage_battery) / 1000.0,
                        remaining_pct: remaining,
                    },
                );
            }
            MavMessage::BATTERY_STATUS(b) => {
                let remaining = (b.battery_remaining >= 0).then_some(b.battery_remaining as u8);
                let cells: f64 = b
                    .voltages
                    .iter()
                    .filter(|&&mv| mv != u16::MAX)
                    .map(|&mv| f64::from(mv) / 1000.0)
                    .sum();
                let voltage_v = self.battery.map_or(cells, |old| {
                    if cells > 0.0 {
                        cells
                    } else {
                        old.value.voltage_v
                    }
                });
                self.battery = stamp(
                    at,
                    Battery {
                        voltage_v,
                        remaining_pct: remaining,
                    },
                );
            }
            MavMessage::GPS_RAW_INT(g) => {
                self.gps = stamp(
                    at,
                    Gps {
                        fix_type: g.fix_type as u8,
                        satellites: g.satellites_visible,
                    },
                );
            }
            MavMessage::HOME_POSITION(h) => {
                self.home = stamp(at, Home::from_mavlink(h.latitude, h.longitude, h.altitude));
            }
            MavMessage::GPS_GLOBAL_ORIGIN(o) => {
                self.ekf_origin =
                    stamp(at, Home::from_mavlink(o.latitude, o.longitude, o.altitude));
            }
            MavMessage::EKF_STATUS_REPORT(e) => self.ekf_flags = stamp(at, e.flags.bits()),
            MavMessage::GIMBAL_DEVICE_ATTITUDE_STATUS(g) => {
                let [w, x, y, z] = g.q.map(f64::from);
                let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    w, x, y, z,
                ));
                self.gimbal_pitch_rad = stamp(at, q.euler_angles().1);
            }
            MavMessage::MOUNT_STATUS(m) => {
                self.gimbal_pitch_rad = stamp(at, (f64::from(m.pointing_a) / 100.0).to_radians());
            }
            MavMessage::STATUSTEXT(s) => {
                self.status_texts.push(Stamped {
                    value: StatusText {
                        severity: s.severity as u8,
                        text: text_of(&s.text[..]),
                    },
                    at,
                });
                if self.status_texts.len() > STATUS_TEXTS_KEPT {
                    self.status_texts.remove(0);
                }
            }
            MavMessage::COMMAND_ACK(a) => {
                self.last_ack = stamp(
                    at,
                    CommandAck {
                        command: a.command,
                        result: a.result,
                    },
                );
            }
            MavMessage::PARAM_VALUE(p) => {
                self.last_param = stamp(at, (text_of(&p.param_id[..]), p.param_value));
            }
            _ => {}
        }
    }

    /// Seconds since the last heartbeat.
    pub fn heartbeat_age_s(&self, now: Instant) -> Option<f64> {
        self.heartbeat.map(|h| h.age_s(now))
    }

    /// Seconds since anything came from the autopilot: what says whether the link is up. A
    /// 1 Hz heartbeat alone cannot: one lost heartbeat brings its age to 2 s, while the 10 Hz
    /// position stream shows the link is up; when the link is down, everything stops at once.
    pub fn silent_s(&self, now: Instant) -> Option<f64> {
        self.heard_at
            .map(|at| now.saturating_duration_since(at).as_secs_f64())
    }

    pub fn mode(&self) -> Option<CopterMode> {
        self.heartbeat.map(|h| h.value.mode)
    }

    /// The warnings (MAV_SEVERITY_WARNING or worse) that arrived at or after `since`, oldest
    /// first: what the vehicle said about a refusal.
    pub fn warnings_since(&self, since: Instant) -> Vec<String> {
        self.status_texts
            .iter()
            .filter(|t| t.at >= since && t.value.is_warning())
            .map(|t| t.value.text.clone())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn custom_modes_round_trip() {
        for m in [0, 4, 5, 6, 9, 17, 3] {
            assert_eq!(CopterMode::of_custom(m).custom(), m);
        }
        assert_eq!(CopterMode::of_custom(17), CopterMode::Brake);
    }
}
