//! RTL's phases (ArduCopter `ModeRTL`): climb to the return height where it is, fly home at
//! that height, wait RTL_LOIT_TIME, descend and land as LAND does.
//!
//! Owns [`RtlPhase`], the return height and the phase machine, as part of the autopilot
//! (`impl Autopilot`). A phase ends when the position controller's shaped target has arrived
//! (within 2 cm, slower than 5 cm/s), not when the vehicle has: the vehicle follows it.

use super::autopilot::{ARRIVED_M, Autopilot, Guidance, Motors, STILL_M_S, Situation};
use super::control::{ControlInput, Desired, HorizontalInput, ShapeLimits, VerticalInput};
use super::guided::YawCommand;
use super::params::{Param, Params};
use crate::core::geometry::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RtlPhase {
    Climb { height_m: f64 },
    Return { height_m: f64 },
    Loiter { height_m: f64, since_s: f64 },
    Descend,
}

/// The return height above home: max(RTL_ALT, here + RTL_CLIMB_MIN), never below here (RTL_ALT
/// 0 means the current height); `here_m` is above home too.
pub fn return_height_m(params: &Params, here_m: f64) -> f64 {
    let rtl_m = params.f(Param::RtlAlt) / 100.0;
    let climb_m = params.f(Param::RtlClimbMin) / 100.0;
    if rtl_m > 0.0 {
        rtl_m.max(here_m + climb_m)
    } else {
        here_m + climb_m
    }
}

impl Autopilot {
    pub(super) fn rtl_guidance(
        &mut self,
        s: &Situation,
        mut limits: ShapeLimits,
        hold: ControlInput,
    ) -> Guidance {
        if self.land_complete {
            self.rtl = RtlPhase::Descend;
            return Guidance {
                motors: Motors::GroundIdle,
                input: hold,
                limits,
                yaw: YawCommand::Hold,
            };
        }
        let d = s.desired;
        let home = self.home_m;
        let at_home = |d: &Desired| {
            Vec3::new(d.position_m.x - home.x, d.position_m.y - home.y, 0.0).norm() < ARRIVED_M
                && d.velocity_m_s.norm() < STILL_M_S
        };
        if let Some(speed) = match s.params.f(Param::RtlSpeed) {
            v if v > 0.0 => Some(v / 100.0),
            _ => None,
        } {
            limits.horizontal.speed_m_s = self.speed_override_m_s.unwrap_or(speed);
        }
        let home_track = |height_m: f64| ControlInput {
            horizontal: HorizontalInput::Track {
                position_m: home,
                velocity_m_s: Vec3::zeros(),
                accel_m_s2: Vec3::zeros(),
            },
            vertical: VerticalInput::Track {
                height_m,
                climb_m_s: 0.0,
                accel_m_s2: 0.0,
            },
        };
        self.rtl = match self.rtl {
            RtlPhase::Climb { height_m }
                if (d.position_m.z - height_m).abs() < ARRIVED_M
                    && d.velocity_m_s.norm() < STILL_M_S =>
            {
                RtlPhase::Return { height_m }
            }
            RtlPhase::Return { height_m } if at_home(d) => RtlPhase::Loiter {
                height_m,
                since_s: s.now_s,
            },
            RtlPhase::Loiter { since_s, .. }
                if s.now_s - since_s >= s.params.f(Param::RtlLoitTime) / 1000.0 =>
            {
                RtlPhase::Descend
            }
            phase => phase,
        };
        let input = match self.rtl {
            RtlPhase::Climb { height_m } => ControlInput {
                horizontal: hold.horizontal,
                vertical: VerticalInput::Track {
                    height_m,
                    climb_m_s: 0.0,
                    accel_m_s2: 0.0,
                },
            },
            RtlPhase::Return { height_m } | RtlPhase::Loiter { height_m, .. } => {
                home_track(height_m)
            }
            RtlPhase::Descend => {
                let speed = self.land_speed_m_s(s);
                limits.vertical.descent_m_s = speed;
                ControlInput {
                    horizontal: home_track(0.0).horizontal,
                    vertical: VerticalInput::Climb { climb_m_s: -speed },
                }
            }
        };
        Guidance {
            motors: Motors::Flying,
            input,
            limits,
            yaw: YawCommand::Hold,
        }
    }
}
