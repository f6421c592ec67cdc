//! The autopilot's watchdogs (part of `impl Autopilot`, run after every physics step): the
//! land detector, landing and auto-disarm, crashes, and the failsafes.
//!
//! Landed means on the ground for LAND_DETECTOR_TRIGGER_SEC (1 s); LAND, and RTL's descent,
//! disarm then; otherwise a vehicle landed and not taking off disarms after DISARM_DELAY. A
//! touchdown faster than 3 m/s is a crash ("Crash: Disarming"). In flight: no position estimate
//! in a mode that needs one switches to LAND (FS_EKF_ACTION 1); a battery under BATT_LOW_VOLT for
//! BATT_LOW_TIMER (10 s) runs BATT_FS_LOW_ACT, under BATT_CRT_VOLT BATT_FS_CRT_ACT (1 LAND, 2 RTL,
//! or LAND without a position estimate), each once, with ArduCopter's "Battery 1 is low" text.

use mavlink::dialects::ardupilotmega::MavSeverity;

use super::autopilot::{Autopilot, Situation};
use super::modes::FlightMode;
use super::params::Param;
use super::rtl::RtlPhase;

/// LAND_DETECTOR_TRIGGER_SEC.
const LAND_DETECT_S: f64 = 1.0;
/// A touchdown faster than this is a crash, m/s.
const CRASH_SPEED_M_S: f64 = 3.0;
/// BATT_LOW_TIMER.
const BATTERY_TIMER_S: f64 = 10.0;

/// How far the battery failsafe has gone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub enum BatteryState {
    #[default]
    Ok,
    Low,
    Critical,
}

impl Autopilot {
    /// After the physics step: the land detector, landing and auto-disarm, crashes, failsafes.
    pub fn after_step(&mut self, s: &Situation) {
        let on_ground = s.body.on_ground;
        if on_ground
            && !self.was_on_ground
            && self.armed
            && s.body.touchdown_speed_m_s > CRASH_SPEED_M_S
        {
            self.say(MavSeverity::MAV_SEVERITY_EMERGENCY, "Crash: Disarming");
            self.do_disarm();
        }
        self.was_on_ground = on_ground;
        if on_ground {
            let since = *self.ground_since_s.get_or_insert(s.now_s);
            if s.now_s - since >= LAND_DETECT_S {
                self.land_complete = true;
            }
        } else {
            self.ground_since_s = None;
            self.land_complete = false;
        }
        self.landed_disarm(s);
        self.failsafes(s);
    }

    fn landed_disarm(&mut self, s: &Situation) {
        let landing = self.mode == FlightMode::Land
            || (self.mode == FlightMode::Rtl && self.rtl == RtlPhase::Descend);
        if !(self.armed && self.land_complete) {
            self.disarm_clock_s = None;
            return;
        }
        if landing {
            self.do_disarm();
            return;
        }
        if self.mode == FlightMode::Guided && self.guided.is_taking_off() {
            self.disarm_clock_s = None;
            return;
        }
        let since = *self.disarm_clock_s.get_or_insert(s.now_s);
        let delay_s = s.params.f(Param::DisarmDelay);
        if delay_s > 0.0 && s.now_s - since >= delay_s {
            self.do_disarm();
        }
    }

    fn failsafes(&mut self, s: &Situation) {
        let flying = self.armed && !self.land_complete;
        if flying && !s.position_ok && self.mode.requires_position() {
            self.say(
                MavSeverity::MAV_SEVERITY_CRITICAL,
                "EKF Failsafe: changed to LAND mode",
            );
            self.enter(FlightMode::Land, s);
        }
        let below = |limit_v: f64, since: &mut Option<f64>| {
            if limit_v > 0.0 && s.battery_v < limit_v {
                s.now_s - *since.get_or_insert(s.now_s) >= BATTERY_TIMER_S
            } else {
                *since = None;
                false
            }
        };
        let low = below(s.params.f(Param::BattLowVolt), &mut self.low_since_s);
        let critical = below(s.params.f(Param::BattCrtVolt), &mut self.critical_since_s);
        let (state, word, action) = if critical {
            (BatteryState::Critical, "critical", Param::BattFsCrtAct)
        } else if low {
            (BatteryState::Low, "low", Param::BattFsLowAct)
        } else {
            return;
        };
        if state <= self.battery {
            return;
        }
        self.battery = state;
        self.say(
            MavSeverity::MAV_SEVERITY_CRITICAL,
            format!(
                "Battery 1 is {word} {:.2}V used {:.0} mAh",
                s.battery_v, s.battery_used_mah
            ),
        );
        if !flying {
            return;
        }
        let target = match s.params.get(action) as i32 {
            1 => FlightMode::Land,
            2 if s.position_ok => FlightMode::Rtl,
            2 => FlightMode::Land,
            _ => return,
        };
        let already = self.mode == FlightMode::Land || self.mode == target;
        if !already {
            self.enter(target, s);
        }
    }
}
