//! [`SimSolo::handle`]: one inbound MAVLink message in, the replies out.
//!
//! Owns the dispatch and the small protocols: commands (see `commands`) with their
//! COMMAND_ACK, SET_MODE, setpoints (see `setpoints`), parameters (PARAM_REQUEST_READ by name
//! or index, PARAM_REQUEST_LIST, PARAM_SET, each answered with PARAM_VALUE; unknown names get
//! no answer, as ArduCopter gives none), REQUEST_DATA_STREAM, and the gimbal
//! (GIMBAL_MANAGER_SET_PITCHYAW). Messages addressed to another system are ignored, and so is
//! the old MOUNT_CONTROL message (current ArduCopter does). SET_MODE gets no COMMAND_ACK:
//! ArduCopter acks it with command id 11, which the `mavlink` crate's MavCmd cannot carry; its
//! result shows in the heartbeat (and a failure in a STATUSTEXT). Anything else is ignored.

// ArduCopter still honours SET_MODE and REQUEST_DATA_STREAM, deprecated in MAVLink: so must its stand-in.
#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::{
    MavMessage, MavModeFlag, PARAM_REQUEST_READ_DATA, PARAM_SET_DATA,
};

use super::commands::Command;
use super::messages::{command_ack, param_value};
use super::params::Param;
use super::setpoints::{Decoded, Pose, decode_global, decode_local};
use super::vehicle::SimSolo;

impl SimSolo {
    fn for_me(&self, target_system: u8) -> bool {
        target_system == 0 || target_system == self.config.system_id
    }

    /// Take one message; return the replies (acks, requested messages, STATUSTEXTs).
    pub fn handle(&mut self, message: &MavMessage) -> Vec<MavMessage> {
        let mut replies = match message {
            MavMessage::COMMAND_LONG(c) if self.for_me(c.target_system) => {
                let (result, extra) = self.run_command(&Command::from(c));
                let mut out = vec![command_ack(c.command, result)];
                out.extend(extra);
                out
            }
            MavMessage::COMMAND_INT(c) if self.for_me(c.target_system) => {
                let (result, extra) = self.run_command(&Command::from(c));
                let mut out = vec![command_ack(c.command, result)];
                out.extend(extra);
                out
            }
            MavMessage::SET_MODE(m) if self.for_me(m.target_system) => {
                if m.base_mode
                    .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
                {
                    self.set_custom_mode(m.custom_mode);
                }
                Vec::new()
            }
            MavMessage::SET_POSITION_TARGET_GLOBAL_INT(m) if self.for_me(m.target_system) => {
                let decoded = decode_global(m, &self.world, &self.pose());
                self.take_setpoint(decoded);
                Vec::new()
            }
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(m) if self.for_me(m.target_system) => {
                let decoded = decode_local(m, &self.pose());
                self.take_setpoint(decoded);
                Vec::new()
            }
            MavMessage::PARAM_REQUEST_READ(m) if self.for_me(m.target_system) => {
                self.param_read(m).into_iter().collect()
            }
            MavMessage::PARAM_REQUEST_LIST(m) if self.for_me(m.target_system) => Param::ALL
                .iter()
                .map(|p| param_value(&self.params, *p))
                .collect(),
            MavMessage::PARAM_SET(m) if self.for_me(m.target_system) => {
                self.param_set(m).into_iter().collect()
            }
            MavMessage::REQUEST_DATA_STREAM(m) if self.for_me(m.target_system) => {
                self.telemetry
                    .set_stream(m.req_stream_id, m.req_message_rate, m.start_stop != 0);
                Vec::new()
            }
            MavMessage::GIMBAL_MANAGER_SET_PITCHYAW(m) if self.for_me(m.target_system) => {
                self.gimbal_manager(m);
                Vec::new()
            }
            _ => Vec::new(),
        };
        self.collect_events();
        replies.append(&mut self.outbox);
        replies
    }

    fn pose(&self) -> Pose {
        Pose {
            position_m: self.body.position_m,
            heading_rad: self.body.heading_rad,
            home_m: self.autopilot.home_m(),
        }
    }

    fn take_setpoint(&mut self, decoded: Decoded) {
        let now_s = self.now_s;
        match decoded {
            Decoded::Setpoint(setpoint, yaw) => {
                self.autopilot.guided_setpoint(setpoint, yaw, now_s);
            }
            Decoded::Stop => {
                self.autopilot.guided_stop(now_s);
            }
            Decoded::Ignore => {}
        }
    }

    fn param_read(&self, m: &PARAM_REQUEST_READ_DATA) -> Option<MavMessage> {
        let param = if m.param_index >= 0 {
            Param::ALL.get(m.param_index as usize).copied()
        } else {
            m.param_id.to_str().ok().and_then(Param::from_name)
        }?;
        Some(param_value(&self.params, param))
    }

    fn param_set(&mut self, m: &PARAM_SET_DATA) -> Option<MavMessage> {
        let param = m.param_id.to_str().ok().and_then(Param::from_name)?;
        if !self.params.set(param, m.param_value) {
            return None;
        }
        match param {
            Param::BattCapacity => self.battery.set_capacity_mah(self.params.f(param)),
            Param::MntAngminTil | Param::MntAngmaxTil => self.gimbal.set_range(
                (self.params.f(Param::MntAngminTil) / 100.0).to_radians(),
                (self.params.f(Param::MntAngmaxTil) / 100.0).to_radians(),
            ),
            _ => {}
        }
        Some(param_value(&self.params, param))
    }
}
