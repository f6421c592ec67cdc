//! COMMAND_LONG and COMMAND_INT: what each MAV_CMD does and the COMMAND_ACK result it gets,
//! as ArduCopter answers (`GCS_MAVLINK_Copter::handle_command_*`, `GCS_Common.cpp`).
//!
//! Owns [`Command`] and `SimSolo::run_command`. Results: ACCEPTED when done; FAILED when the
//! vehicle cannot now (arming checks, takeoff when not armed or already flying, a mode it
//! cannot enter, a message it does not send); DENIED for nonsense values; UNSUPPORTED for a
//! command it does not know, or a parameter value that selects nothing (arm with param1 neither
//! 0 nor 1). Handled: COMPONENT_ARM_DISARM, NAV_TAKEOFF (param7: metres above home), NAV_LAND,
//! NAV_RETURN_TO_LAUNCH, DO_SET_MODE (param1 with MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 the
//! custom mode), DO_CHANGE_SPEED (ground speed), SET_MESSAGE_INTERVAL, REQUEST_MESSAGE,
//! GET_HOME_POSITION, REQUEST_AUTOPILOT_CAPABILITIES, DO_MOUNT_CONTROL (param1 pitch in degrees,
//! param7 the mount mode) and DO_GIMBAL_MANAGER_PITCHYAW (param1 pitch, param3 pitch rate, in
//! degrees). A COMMAND_LONG whose command number the dialect does not know cannot be parsed by
//! the `mavlink` crate, so it is dropped unanswered.

// ArduCopter still honours DO_MOUNT_CONTROL, GET_HOME_POSITION and REQUEST_AUTOPILOT_CAPABILITIES, deprecated in MAVLink: so must its stand-in.
#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::{
    COMMAND_INT_DATA, COMMAND_LONG_DATA, GIMBAL_MANAGER_SET_PITCHYAW_DATA, MavCmd, MavMessage,
    MavModeFlag, MavMountMode, MavResult, MavSeverity,
};

use super::autopilot::{FORCE_ARM, FORCE_DISARM, Notice, Refusal};
use super::modes::{FlightMode, arducopter_mode_name};
use super::telemetry::TelemetryKind;
use super::vehicle::SimSolo;

/// A command, from either message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    pub command: MavCmd,
    pub params: [f32; 7],
}

impl From<&COMMAND_LONG_DATA> for Command {
    fn from(c: &COMMAND_LONG_DATA) -> Self {
        Self {
            command: c.command,
            params: [
                c.param1, c.param2, c.param3, c.param4, c.param5, c.param6, c.param7,
            ],
        }
    }
}

impl From<&COMMAND_INT_DATA> for Command {
    /// x and y as the floats COMMAND_LONG would carry (degE7 or 1e4 m: only the commands that
    /// use them care, and none handled here does).
    fn from(c: &COMMAND_INT_DATA) -> Self {
        Self {
            command: c.command,
            params: [
                c.param1, c.param2, c.param3, c.param4, c.x as f32, c.y as f32, c.z,
            ],
        }
    }
}

fn result_of(outcome: Result<(), Refusal>) -> MavResult {
    match outcome {
        Ok(()) => MavResult::MAV_RESULT_ACCEPTED,
        Err(Refusal::Failed) => MavResult::MAV_RESULT_FAILED,
        Err(Refusal::Denied) => MavResult::MAV_RESULT_DENIED,
    }
}

impl SimSolo {
    /// Run `command`; its result and any messages it asked for.
    pub(super) fn run_command(&mut self, command: &Command) -> (MavResult, Vec<MavMessage>) {
        let p = command.params;
        let s = self.situation_copy();
        let mut extra = Vec::new();
        let result = match command.command {
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                if p[0] == 1.0 {
                    result_of(self.autopilot.arm(p[1] == FORCE_ARM, &s.view()))
                } else if p[0] == 0.0 {
                    result_of(self.autopilot.disarm(p[1] == FORCE_DISARM))
                } else {
                    MavResult::MAV_RESULT_UNSUPPORTED
                }
            }
            MavCmd::MAV_CMD_NAV_TAKEOFF => {
                result_of(self.autopilot.takeoff(f64::from(p[6]), &s.view()))
            }
            MavCmd::MAV_CMD_NAV_LAND => {
                result_of(self.autopilot.set_mode(FlightMode::Land, &s.view()))
            }
            MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH => {
                result_of(self.autopilot.set_mode(FlightMode::Rtl, &s.view()))
            }
            MavCmd::MAV_CMD_DO_SET_MODE => {
                let base = MavModeFlag::from_bits_truncate(p[0] as u8);
                if base.contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) {
                    self.set_custom_mode(p[1] as u32)
                } else {
                    MavResult::MAV_RESULT_UNSUPPORTED
                }
            }
            MavCmd::MAV_CMD_DO_CHANGE_SPEED => match p[0] as i32 {
                0 | 1 => result_of(self.autopilot.change_speed(f64::from(p[1]))),
                _ => MavResult::MAV_RESULT_FAILED,
            },
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => {
                if self.telemetry.set_message_interval(p[0] as u32, p[1]) {
                    MavResult::MAV_RESULT_ACCEPTED
                } else {
                    MavResult::MAV_RESULT_FAILED
                }
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE => {
                match TelemetryKind::from_message_id(p[0] as u32).and_then(|k| self.message(k)) {
                    Some(message) => {
                        extra.push(message);
                        MavResult::MAV_RESULT_ACCEPTED
                    }
                    None => MavResult::MAV_RESULT_FAILED,
                }
            }
            MavCmd::MAV_CMD_GET_HOME_POSITION => {
                extra.extend(self.message(TelemetryKind::HomePosition));
                MavResult::MAV_RESULT_ACCEPTED
            }
            MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
                extra.extend(self.message(TelemetryKind::AutopilotVersion));
                MavResult::MAV_RESULT_ACCEPTED
            }
            MavCmd::MAV_CMD_DO_MOUNT_CONTROL => self.mount_control(&p),
            // param1-4: pitch and yaw (degrees), their rates (degrees per second).
            MavCmd::MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW => {
                let [pitch, yaw, pitch_rate, yaw_rate] =
                    [p[0], p[1], p[2], p[3]].map(|d| f64::from(d).to_radians());
                if self.gimbal_pitch_yaw(pitch, yaw, pitch_rate, yaw_rate) {
                    MavResult::MAV_RESULT_ACCEPTED
                } else {
                    MavResult::MAV_RESULT_FAILED
                }
            }
            _ => MavResult::MAV_RESULT_UNSUPPORTED,
        };
        (result, extra)
    }

    /// DO_SET_MODE / SET_MODE with a custom mode: FAILED (with a notice) for a mode that is not
    /// simulated or not ArduCopter's.
    pub(super) fn set_custom_mode(&mut self, custom_mode: u32) -> MavResult {
        let s = self.situation_copy();
        match FlightMode::from_custom_mode(custom_mode) {
            Some(mode) => result_of(self.autopilot.set_mode(mode, &s.view())),
            None => {
                let text = match arducopter_mode_name(custom_mode) {
                    Some(name) => format!("Mode change failed: {name} not simulated"),
                    None => format!("Mode change failed: no such mode {custom_mode}"),
                };
                self.outbox.push(super::messages::statustext(&Notice {
                    severity: MavSeverity::MAV_SEVERITY_WARNING,
                    text,
                }));
                MavResult::MAV_RESULT_FAILED
            }
        }
    }

    /// Point the gimbal at `pitch_rad`, or (NaN pitch) tilt it at `rate_rad_s`.
    /// GIMBAL_MANAGER_SET_PITCHYAW as ArduCopter's AP_Mount takes it: dropped when it carries
    /// both angles and both rates, otherwise as the command.
    pub(super) fn gimbal_manager(&mut self, m: &GIMBAL_MANAGER_SET_PITCHYAW_DATA) {
        let all = [m.pitch, m.yaw, m.pitch_rate, m.yaw_rate];
        if all.iter().any(|v| v.is_nan()) {
            let [pitch, yaw, pitch_rate, yaw_rate] = all.map(f64::from);
            self.gimbal_pitch_yaw(pitch, yaw, pitch_rate, yaw_rate);
        }
    }

    /// The gimbal manager's rule (AP_Mount): angles when pitch and yaw are both numbers, else
    /// rates when both rates are, else nothing (false). Radians; the yaw itself is not
    /// simulated (the camera looks along the vehicle).
    fn gimbal_pitch_yaw(&mut self, pitch: f64, yaw: f64, pitch_rate: f64, yaw_rate: f64) -> bool {
        if !(pitch.is_nan() || yaw.is_nan()) {
            self.gimbal.point(pitch);
        } else if !(pitch_rate.is_nan() || yaw_rate.is_nan()) {
            self.gimbal.tilt_at(pitch_rate);
        } else {
            return false;
        }
        true
    }

    /// DO_MOUNT_CONTROL: param7 the mount mode (0 RETRACT and 1 NEUTRAL level the camera, other
    /// modes take param1 as the pitch in degrees); roll and yaw are not simulated.
    fn mount_control(&mut self, p: &[f32; 7]) -> MavResult {
        let mode = p[6] as u32;
        if mode == MavMountMode::MAV_MOUNT_MODE_RETRACT as u32
            || mode == MavMountMode::MAV_MOUNT_MODE_NEUTRAL as u32
        {
            self.gimbal.point(0.0);
        } else {
            self.gimbal.point(f64::from(p[0]).to_radians());
        }
        MavResult::MAV_RESULT_ACCEPTED
    }
}
