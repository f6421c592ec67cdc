//! The autopilot's state machine: arming, flight modes and what each asks of the position
//! controller. RTL's phases are in `rtl`, the land detector, auto-disarm and failsafes in
//! `safety` (both `impl Autopilot`).
//!
//! Owns [`Autopilot`]. Each physics step the vehicle asks it for [`Guidance`] (the motors'
//! state, the controller's input and limits, the yaw command) and afterwards tells it what
//! happened (`Autopilot::after_step`). Behaviour, after ArduCopter (the parameters named are in
//! `params`):
//!
//! - Arming only in GUIDED or LOITER with a position estimate (force-arming, param2 = 2989,
//!   skips the estimate check); home is reset to where it arms. Disarming in the air is refused
//!   unless forced (21196). Landed and not taking off, it disarms after DISARM_DELAY.
//! - GUIDED: see `guided`. Takeoff (from landed, armed, to a height above the current one) climbs
//!   at WPNAV_SPEED_UP; on the ground other setpoints are kept but do not fly.
//! - LOITER: holds position; without a transmitter the throttle stick reads zero, which LOITER
//!   takes as "descend at PILOT_SPEED_DN" (0 = PILOT_SPEED_UP), so it sinks, lands and, after
//!   DISARM_DELAY, disarms.
//! - BRAKE: shapes the velocity to zero as ArduCopter's `shape_vel_accel` does, with the
//!   acceleration limit BRAKE_MODE_DECEL_RATE (7.5 m/s^2) and the position controller's jerk
//!   (PSC_JERK_XY, PSC_JERK_Z: 5 m/s^3), then holds where it stopped. Its gain is
//!   jerk / acceleration, 5 / 7.5 per second, and in the linear region (below 11 m/s) the speed
//!   decays with a 1.5 s time constant: the vehicle runs on about 1.5 s times its speed, in
//!   the horizontal as a climb does in the vertical (ArduCopter SITL: 1.17 m on from 0.85 m/s).
//!   Where the lean limit cannot give the shaped deceleration (above about 5 m/s at 20 deg) the
//!   vehicle lags its stop and overshoots it.
//! - LAND: holds position and descends at LAND_SPEED_HIGH (0 = WPNAV_SPEED_DN) above
//!   LAND_ALT_LOW, LAND_SPEED below; disarms once landed.
//! - RTL: climbs to max(RTL_ALT, current + RTL_CLIMB_MIN) (never down), flies home at RTL_SPEED
//!   (0 = WPNAV_SPEED), waits RTL_LOIT_TIME, lands as LAND does.
//! - STABILIZE: zero throttle (no transmitter): on the ground it cannot arm; in the air it falls.
//! - Land detector: on the ground for a second; a touchdown faster than 3 m/s is a crash
//!   (disarm). Failsafes in flight: no position estimate in a mode that needs one -> LAND
//!   (FS_EKF_ACTION 1); battery under BATT_LOW_VOLT for 10 s -> BATT_FS_LOW_ACT, under
//!   BATT_CRT_VOLT -> BATT_FS_CRT_ACT (1 LAND, 2 RTL).
//!
//! Every change of mode or arming, and every failure, is also a [`Notice`] (a STATUSTEXT).

use mavlink::dialects::ardupilotmega::MavSeverity;

use super::control::{
    ControlInput, Desired, HorizontalInput, HorizontalLimits, ShapeLimits, VerticalInput,
    VerticalLimits,
};
use super::dynamics::Body;
use super::guided::{Guided, GuidedSetpoint, YawCommand, YawSetpoint};
use super::modes::FlightMode;
use super::params::{Param, Params};
use super::rtl::{RtlPhase, return_height_m};
use super::safety::BatteryState;
use crate::core::geometry::Vec3;

/// ArduCopter's BRAKE_MODE_DECEL_RATE, m/s^2.
pub const BRAKE_DECEL_M_S2: f64 = 7.5;
/// ArduCopter's BRAKE_MODE_SPEED_Z, m/s.
const BRAKE_SPEED_Z_M_S: f64 = 2.5;
/// The magic param2 values of MAV_CMD_COMPONENT_ARM_DISARM.
pub const FORCE_ARM: f32 = 2989.0;
pub const FORCE_DISARM: f32 = 21196.0;
/// Desired-state tolerances for "the shaped target has arrived".
pub(super) const ARRIVED_M: f64 = 0.02;
pub(super) const STILL_M_S: f64 = 0.05;

/// A status message for the ground station.
#[derive(Clone, Debug, PartialEq)]
pub struct Notice {
    pub severity: MavSeverity,
    pub text: String,
}

/// What the motors do this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motors {
    Off,
    /// Armed, landed, propellers idling.
    GroundIdle,
    /// Armed, airborne, throttle at zero (STABILIZE without a transmitter).
    ZeroThrottle,
    Flying,
}

/// The autopilot's answer for one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guidance {
    pub motors: Motors,
    pub input: ControlInput,
    pub limits: ShapeLimits,
    pub yaw: YawCommand,
}

/// What the autopilot sees.
#[derive(Clone, Copy, Debug)]
pub struct Situation<'a> {
    pub now_s: f64,
    pub body: &'a Body,
    pub desired: &'a Desired,
    pub position_ok: bool,
    /// Whether home has been set (from the first GPS fix).
    pub home_known: bool,
    pub params: &'a Params,
    pub battery_v: f64,
    pub battery_used_mah: f64,
}

/// Why a command was refused (the COMMAND_ACK result ArduCopter gives it).
#[derive(Clone, Debug, PartialEq)]
pub enum Refusal {
    /// MAV_RESULT_FAILED: the vehicle cannot do it now.
    Failed,
    /// MAV_RESULT_DENIED: the request itself is unacceptable.
    Denied,
}

#[derive(Clone, Debug)]
pub struct Autopilot {
    pub(super) mode: FlightMode,
    pub(super) armed: bool,
    pub(super) home_m: Vec3,
    pub(super) home_changed: bool,
    pub(super) land_complete: bool,
    pub(super) ground_since_s: Option<f64>,
    pub(super) was_on_ground: bool,
    pub(super) disarm_clock_s: Option<f64>,
    pub(super) guided: Guided,
    pub(super) rtl: RtlPhase,
    pub(super) speed_override_m_s: Option<f64>,
    pub(super) restart_shaping: bool,
    pub(super) notices: Vec<Notice>,
    pub(super) battery: BatteryState,
    pub(super) low_since_s: Option<f64>,
    pub(super) critical_since_s: Option<f64>,
    /// When the failing pre-arm checks are next reported (ArduCopter: every 30 s).
    pub(super) next_prearm_report_s: f64,
}

/// ArduCopter reports failing pre-arm checks this often while disarmed.
const PREARM_REPORT_EVERY_S: f64 = 30.0;

/// Why arming in GUIDED or LOITER would fail now, in ArduCopter's words ("Arm: ..." when
/// asked, "PreArm: ..." in the periodic report), if it would.
pub(super) fn arming_blocked(s: &Situation) -> Option<&'static str> {
    if !s.home_known {
        Some("AHRS: waiting for home")
    } else if !s.position_ok {
        Some("Need Position Estimate")
    } else {
        None
    }
}

fn notice(severity: MavSeverity, text: impl Into<String>) -> Notice {
    Notice {
        severity,
        text: text.into(),
    }
}

impl Autopilot {
    /// Disarmed in STABILIZE, landed, home at `home_m`.
    pub fn new(home_m: Vec3) -> Self {
        Self {
            mode: FlightMode::Stabilize,
            armed: false,
            home_m,
            home_changed: true,
            land_complete: true,
            ground_since_s: Some(0.0),
            was_on_ground: true,
            disarm_clock_s: None,
            guided: Guided::entered(0.0),
            rtl: RtlPhase::Descend,
            speed_override_m_s: None,
            restart_shaping: false,
            notices: Vec::new(),
            battery: BatteryState::Ok,
            low_since_s: None,
            critical_since_s: None,
            next_prearm_report_s: PREARM_REPORT_EVERY_S,
        }
    }

    pub fn mode(&self) -> FlightMode {
        self.mode
    }

    pub fn armed(&self) -> bool {
        self.armed
    }

    pub fn land_complete(&self) -> bool {
        self.land_complete
    }

    pub fn home_m(&self) -> Vec3 {
        self.home_m
    }

    /// Whether any failsafe has fired (the heartbeat's MAV_STATE_CRITICAL).
    pub fn in_failsafe(&self) -> bool {
        self.battery != BatteryState::Ok
    }

    pub fn guided(&self) -> &Guided {
        &self.guided
    }

    /// True once after home moved (HOME_POSITION is then sent).
    pub fn take_home_changed(&mut self) -> bool {
        std::mem::take(&mut self.home_changed)
    }

    /// True once after a mode or sub-mode change: the shaping restarts from the vehicle.
    pub fn take_restart(&mut self) -> bool {
        std::mem::take(&mut self.restart_shaping)
    }

    pub fn take_notices(&mut self) -> Vec<Notice> {
        std::mem::take(&mut self.notices)
    }

    pub(super) fn say(&mut self, severity: MavSeverity, text: impl Into<String>) {
        self.notices.push(notice(severity, text));
    }

    /// Switch mode as a ground station asks: refused (with a notice) if the vehicle is armed
    /// and the mode needs a position estimate there is none of (disarmed, ArduCopter takes any
    /// mode and leaves it to the arming checks). The same mode again changes nothing.
    pub fn set_mode(&mut self, mode: FlightMode, s: &Situation) -> Result<(), Refusal> {
        if mode == self.mode {
            return Ok(());
        }
        if self.armed && mode.requires_position() && !s.position_ok {
            self.say(
                MavSeverity::MAV_SEVERITY_WARNING,
                format!("Mode change failed: {} requires position", mode.name()),
            );
            return Err(Refusal::Failed);
        }
        self.enter(mode, s);
        Ok(())
    }

    /// Enter `mode` unconditionally (failsafes use this).
    pub(super) fn enter(&mut self, mode: FlightMode, s: &Situation) {
        self.mode = mode;
        self.restart_shaping = true;
        self.speed_override_m_s = None;
        match mode {
            FlightMode::Guided => self.guided = Guided::entered(s.now_s),
            FlightMode::Rtl => {
                let above_home_m = s.body.position_m.z - self.home_m.z;
                let height_m = self.home_m.z + return_height_m(s.params, above_home_m);
                self.rtl = if self.land_complete {
                    RtlPhase::Descend
                } else {
                    RtlPhase::Climb { height_m }
                };
            }
            _ => {}
        }
        self.say(
            MavSeverity::MAV_SEVERITY_INFO,
            format!("Mode {}", mode.name()),
        );
    }

    /// While disarmed, what would stop arming, every [`PREARM_REPORT_EVERY_S`].
    fn report_prearm(&mut self, s: &Situation) {
        if s.now_s < self.next_prearm_report_s {
            return;
        }
        self.next_prearm_report_s = s.now_s + PREARM_REPORT_EVERY_S;
        if !self.armed
            && let Some(reason) = arming_blocked(s)
        {
            self.say(
                MavSeverity::MAV_SEVERITY_CRITICAL,
                format!("PreArm: {reason}"),
            );
        }
    }

    /// MAV_CMD_COMPONENT_ARM_DISARM with param1 = 1.
    pub fn arm(&mut self, forced: bool, s: &Situation) -> Result<(), Refusal> {
        if self.armed {
            return Ok(());
        }
        if !self.mode.allows_arming() {
            self.say(MavSeverity::MAV_SEVERITY_CRITICAL, "Arm: Mode not armable");
            return Err(Refusal::Failed);
        }
        if !forced && let Some(reason) = arming_blocked(s) {
            self.say(MavSeverity::MAV_SEVERITY_CRITICAL, format!("Arm: {reason}"));
            return Err(Refusal::Failed);
        }
        self.armed = true;
        if s.body.on_ground {
            self.home_m = s.body.position_m;
            self.home_changed = true;
        }
        self.disarm_clock_s = None;
        self.restart_shaping = true;
        self.say(MavSeverity::MAV_SEVERITY_INFO, "Arming motors");
        Ok(())
    }

    /// MAV_CMD_COMPONENT_ARM_DISARM with param1 = 0: refused in the air unless forced.
    pub fn disarm(&mut self, forced: bool) -> Result<(), Refusal> {
        if !self.armed {
            return Ok(());
        }
        if !forced && !self.land_complete {
            self.say(
                MavSeverity::MAV_SEVERITY_WARNING,
                "Disarm: not landed (force with 21196)",
            );
            return Err(Refusal::Failed);
        }
        self.do_disarm();
        Ok(())
    }

    pub(super) fn do_disarm(&mut self) {
        self.armed = false;
        self.disarm_clock_s = None;
        self.say(MavSeverity::MAV_SEVERITY_INFO, "Disarming motors");
    }

    /// MAV_CMD_NAV_TAKEOFF: GUIDED, armed, landed, to above where it is.
    pub fn takeoff(&mut self, height_m: f64, s: &Situation) -> Result<(), Refusal> {
        if !height_m.is_finite() {
            return Err(Refusal::Denied);
        }
        let ok = self.mode == FlightMode::Guided
            && self.armed
            && self.land_complete
            && height_m > s.body.position_m.z - self.home_m.z;
        if !ok {
            return Err(Refusal::Failed);
        }
        self.guided
            .takeoff(s.body.position_m, self.home_m.z + height_m, s.now_s);
        self.restart_shaping = true;
        self.disarm_clock_s = None;
        Ok(())
    }

    /// A SET_POSITION_TARGET_*: taken in GUIDED only (ignored otherwise, as ArduCopter does).
    pub fn guided_setpoint(
        &mut self,
        setpoint: GuidedSetpoint,
        yaw: YawSetpoint,
        now_s: f64,
    ) -> bool {
        if self.mode != FlightMode::Guided {
            return false;
        }
        if self.guided.set(setpoint, yaw, now_s) {
            self.restart_shaping = true;
        }
        true
    }

    /// An unusable setpoint in GUIDED: stop and hold (ArduCopter re-initialises the mode).
    pub fn guided_stop(&mut self, now_s: f64) {
        if self.mode == FlightMode::Guided {
            self.guided = Guided::entered(now_s);
            self.restart_shaping = true;
        }
    }

    /// MAV_CMD_DO_CHANGE_SPEED (horizontal ground speed), until the next mode change.
    pub fn change_speed(&mut self, speed_m_s: f64) -> Result<(), Refusal> {
        if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
            return Err(Refusal::Failed);
        }
        self.speed_override_m_s = Some(speed_m_s);
        Ok(())
    }

    fn wpnav_limits(&self, p: &Params) -> ShapeLimits {
        ShapeLimits {
            horizontal: HorizontalLimits {
                speed_m_s: self
                    .speed_override_m_s
                    .unwrap_or(p.f(Param::WpnavSpeed) / 100.0)
                    .max(0.01),
                accel_m_s2: (p.f(Param::WpnavAccel) / 100.0).max(0.01),
                jerk_m_s3: p.f(Param::PscJerkXy).max(0.01),
            },
            vertical: VerticalLimits {
                climb_m_s: (p.f(Param::WpnavSpeedUp) / 100.0).max(0.01),
                descent_m_s: (p.f(Param::WpnavSpeedDn) / 100.0).max(0.01),
                accel_m_s2: (p.f(Param::WpnavAccelZ) / 100.0).max(0.01),
                jerk_m_s3: p.f(Param::PscJerkZ).max(0.01),
            },
            limit_total: true,
        }
    }

    pub(super) fn land_speed_m_s(&self, s: &Situation) -> f64 {
        let p = s.params;
        let height_m = s.body.position_m.z - self.home_m.z;
        let speed_cm_s = if height_m > p.f(Param::LandAltLow) / 100.0 {
            match p.f(Param::LandSpeedHigh) {
                high if high > 0.0 => high,
                _ => p.f(Param::WpnavSpeedDn),
            }
        } else {
            p.f(Param::LandSpeed)
        };
        (speed_cm_s / 100.0).max(0.05)
    }

    fn hold_horizontal(s: &Situation) -> HorizontalInput {
        if s.position_ok {
            HorizontalInput::Velocity {
                velocity_m_s: Vec3::zeros(),
                accel_m_s2: Vec3::zeros(),
            }
        } else {
            HorizontalInput::Level
        }
    }

    /// What to do this step.
    pub fn guidance(&mut self, s: &Situation) -> Guidance {
        self.report_prearm(s);
        let mut limits = self.wpnav_limits(s.params);
        let hold = ControlInput {
            horizontal: Self::hold_horizontal(s),
            vertical: VerticalInput::Climb { climb_m_s: 0.0 },
        };
        let grounded = |motors| Guidance {
            motors,
            input: hold,
            limits,
            yaw: YawCommand::Hold,
        };
        if !self.armed {
            return grounded(Motors::Off);
        }
        let landed = self.land_complete;
        match self.mode {
            FlightMode::Stabilize => grounded(if landed {
                Motors::GroundIdle
            } else {
                Motors::ZeroThrottle
            }),
            FlightMode::Guided => {
                if landed && !self.guided.is_taking_off() {
                    return grounded(Motors::GroundIdle);
                }
                let timeout_s = s.params.guided_timeout_s();
                if let Some(target_m) = self.guided.takeoff_height_m() {
                    let d = s.desired;
                    if (d.position_m.z - target_m).abs() < ARRIVED_M
                        && d.velocity_m_s.norm() < STILL_M_S
                    {
                        self.guided.mark_takeoff_complete();
                    }
                }
                limits.limit_total = self.guided.takeoff_height_m().is_some();
                Guidance {
                    motors: Motors::Flying,
                    input: self
                        .guided
                        .input(s.now_s, timeout_s, &s.desired.velocity_m_s),
                    limits,
                    yaw: self.guided.yaw(s.now_s, timeout_s),
                }
            }
            FlightMode::Loiter => {
                if landed {
                    return grounded(Motors::GroundIdle);
                }
                let sink_m_s = match s.params.f(Param::PilotSpeedDn) {
                    dn if dn > 0.0 => dn,
                    _ => s.params.f(Param::PilotSpeedUp),
                } / 100.0;
                limits.vertical.descent_m_s = sink_m_s.max(0.01);
                self.flying(
                    hold.horizontal,
                    VerticalInput::Climb {
                        climb_m_s: -sink_m_s,
                    },
                    limits,
                )
            }
            FlightMode::Brake => {
                if landed {
                    return grounded(Motors::GroundIdle);
                }
                // The position controller's jerk (PSC_JERK_XY, set by wpnav_limits) stays:
                // with BRAKE_MODE_DECEL_RATE its shaping gain is 5 / 7.5 per second.
                limits.horizontal.accel_m_s2 = BRAKE_DECEL_M_S2;
                limits.vertical.climb_m_s = BRAKE_SPEED_Z_M_S;
                limits.vertical.descent_m_s = BRAKE_SPEED_Z_M_S;
                limits.vertical.accel_m_s2 = BRAKE_DECEL_M_S2;
                self.flying(hold.horizontal, hold.vertical, limits)
            }
            FlightMode::Land => {
                if landed {
                    return grounded(Motors::GroundIdle);
                }
                let speed = self.land_speed_m_s(s);
                limits.vertical.descent_m_s = speed;
                self.flying(
                    hold.horizontal,
                    VerticalInput::Climb { climb_m_s: -speed },
                    limits,
                )
            }
            FlightMode::Rtl => self.rtl_guidance(s, limits, hold),
        }
    }

    pub(super) fn flying(
        &self,
        horizontal: HorizontalInput,
        vertical: VerticalInput,
        limits: ShapeLimits,
    ) -> Guidance {
        Guidance {
            motors: Motors::Flying,
            input: ControlInput {
                horizontal,
                vertical,
            },
            limits,
            yaw: YawCommand::Hold,
        }
    }
}
