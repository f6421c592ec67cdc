//! [`SimSolo`]: the pure simulated vehicle. Time is an argument, nothing here reads a clock
//! or touches a socket, so the same configuration and the same calls give the same messages.
//!
//! Owns the step: substeps of at most [`PHYSICS_DT_S`] (400 Hz, ArduCopter's main loop rate)
//! in which the wind moves, the autopilot gives its guidance, the position controller and the
//! yaw controller turn it into a thrust vector and a yaw rate, the body moves, the battery and
//! the gimbal follow, and the autopilot sees the result. [`SimSolo::step`] returns what the
//! vehicle sends meanwhile (telemetry that fell due, STATUSTEXTs, HOME_POSITION when home
//! moves); [`SimSolo::handle`] (in `handlers`) takes one message and returns the replies.
//! [`SoloTruth`] is the ground truth, in ENU.

use mavlink::dialects::ardupilotmega::MavMessage;
use nalgebra::UnitQuaternion;

use super::autopilot::{Autopilot, Motors, Situation};
use super::battery::{Battery, Load};
use super::config::SoloConfig;
use super::control::{Desired, Gains, Measured, PositionController, Saturation, thrust_command};
use super::dynamics::{Airframe, Body};
use super::frames::{World, wrap_pi};
use super::gimbal::Gimbal;
use super::guided::YawCommand;
use super::modes::FlightMode;
use super::params::{Param, Params};
use super::telemetry::{Telemetry, TelemetryKind};
use super::wind::{Wind, WindConfig};
use crate::core::flight::GRAVITY_M_S2;
use crate::core::geometry::Vec3;

/// The physics step, s (400 Hz).
pub const PHYSICS_DT_S: f64 = 1.0 / 400.0;
/// Heading error to yaw rate, 1/s.
const YAW_P: f64 = 3.0;
/// Thrust while armed and idling on the ground, in weights (MOT_SPIN_ARM).
const SPIN_ARM_THRUST_TO_WEIGHT: f64 = 0.08;
/// Separates the wind's generator from the Piksi's, for the same seed.
const WIND_SEED_SALT: u64 = 0x5010_0000_0000_0001;

/// Everything true about the vehicle now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoloTruth {
    pub t_s: f64,
    /// ENU metres (the vehicle's centre).
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub accel_m_s2: Vec3,
    /// Compass heading, radians clockwise from north.
    pub heading_rad: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    /// Rotates body (x forward, y right, z down) vectors into ENU.
    pub orientation: UnitQuaternion<f64>,
    /// Body angular rate, rad/s, body axes.
    pub body_rate_rad_s: Vec3,
    pub armed: bool,
    pub mode: FlightMode,
    pub on_ground: bool,
    /// The autopilot's land detector.
    pub land_complete: bool,
    /// Home (RTL's target), ENU metres.
    pub home_m: Vec3,
    /// The position controller's shaped target.
    pub desired: Desired,
    /// The gimbal's earth-frame pitch, negative down.
    pub gimbal_pitch_rad: f64,
    pub battery_remaining: f64,
    pub battery_v: f64,
    pub wind_m_s: Vec3,
    pub position_ok: bool,
}

/// An owned copy of the autopilot's [`Situation`].
#[derive(Clone, Debug)]
pub(super) struct Snapshot {
    now_s: f64,
    body: Body,
    desired: Desired,
    position_ok: bool,
    home_known: bool,
    params: Params,
    battery_v: f64,
    battery_used_mah: f64,
}

impl Snapshot {
    pub(super) fn view(&self) -> Situation<'_> {
        Situation {
            now_s: self.now_s,
            body: &self.body,
            desired: &self.desired,
            position_ok: self.position_ok,
            home_known: self.home_known,
            params: &self.params,
            battery_v: self.battery_v,
            battery_used_mah: self.battery_used_mah,
        }
    }
}

/// The simulated Solo.
#[derive(Clone, Debug)]
pub struct SimSolo {
    pub(super) config: SoloConfig,
    pub(super) world: World,
    pub(super) now_s: f64,
    pub(super) body: Body,
    pub(super) airframe: Airframe,
    pub(super) controller: PositionController,
    pub(super) saturation: Saturation,
    pub(super) autopilot: Autopilot,
    pub(super) params: Params,
    pub(super) battery: Battery,
    pub(super) gimbal: Gimbal,
    pub(super) wind: Wind,
    pub(super) telemetry: Telemetry,
    pub(super) heading_target_rad: f64,
    pub(super) position_ok: bool,
    pub(super) outbox: Vec<MavMessage>,
    /// The mode the last heartbeat sent for a mode change told (see `collect_events`).
    pub(super) announced_mode: FlightMode,
}

impl SimSolo {
    pub fn new(config: SoloConfig) -> Self {
        let params = Params::new(&config.profile);
        let body = Body::resting(config.start_m, config.start_heading_rad);
        let measured = Measured {
            position_m: body.position_m,
            velocity_m_s: body.velocity_m_s,
        };
        let profile = &config.profile;
        Self {
            world: World { home: config.home },
            now_s: 0.0,
            heading_target_rad: body.heading_rad,
            controller: PositionController::new(&measured),
            saturation: Saturation::default(),
            autopilot: Autopilot::new(config.start_m),
            announced_mode: FlightMode::Stabilize,
            battery: Battery::new(config.battery, params.f(Param::BattCapacity)),
            gimbal: Gimbal::new(
                profile.gimbal_pitch_min_rad,
                profile.gimbal_pitch_max_rad,
                profile.max_gimbal_rate_rad_s,
            ),
            wind: Wind::new(config.wind, config.seed ^ WIND_SEED_SALT),
            telemetry: Telemetry::new(),
            airframe: config.airframe,
            params,
            body,
            position_ok: true,
            outbox: Vec::new(),
            config,
        }
    }

    pub fn config(&self) -> &SoloConfig {
        &self.config
    }

    /// Seconds since boot.
    pub fn now_s(&self) -> f64 {
        self.now_s
    }

    pub fn mode(&self) -> FlightMode {
        self.autopilot.mode()
    }

    pub fn armed(&self) -> bool {
        self.autopilot.armed()
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn set_wind(&mut self, wind: WindConfig) {
        self.wind.set(wind);
    }

    pub fn wind(&self) -> WindConfig {
        self.wind.config()
    }

    /// Whether the position estimate (GPS) is available: off simulates a GPS failure.
    pub fn set_position_ok(&mut self, ok: bool) {
        self.position_ok = ok;
    }

    /// Whether the GPS has a 3D fix: once booted far enough (`SoloConfig::boot`), unless failed.
    pub(super) fn gps_fixed(&self) -> bool {
        self.position_ok && self.now_s >= self.config.boot.gps_fix_after_s
    }

    /// Whether the EKF has an absolute position (what GUIDED, LOITER, RTL and arming in them
    /// need).
    pub(super) fn estimate_ok(&self) -> bool {
        self.gps_fixed() && self.now_s >= self.config.boot.position_estimate_after_s
    }

    pub fn truth(&self) -> SoloTruth {
        let (roll_rad, pitch_rad, heading_rad) = self.body.euler_rad();
        SoloTruth {
            t_s: self.now_s,
            position_m: self.body.position_m,
            velocity_m_s: self.body.velocity_m_s,
            accel_m_s2: self.body.accel_m_s2,
            heading_rad,
            roll_rad,
            pitch_rad,
            orientation: self.body.orientation,
            body_rate_rad_s: self.body.body_rate_rad_s,
            armed: self.autopilot.armed(),
            mode: self.autopilot.mode(),
            on_ground: self.body.on_ground,
            land_complete: self.autopilot.land_complete(),
            home_m: self.autopilot.home_m(),
            desired: *self.controller.desired(),
            gimbal_pitch_rad: self.gimbal.pitch_rad(),
            battery_remaining: self.battery.remaining_fraction(),
            battery_v: self.battery.voltage_v(),
            wind_m_s: self.wind.velocity_m_s(),
            position_ok: self.estimate_ok(),
        }
    }

    /// A copy of what the autopilot decides from (a copy, so the autopilot can be borrowed
    /// mutably beside it).
    pub(super) fn situation_copy(&self) -> Snapshot {
        Snapshot {
            now_s: self.now_s,
            body: self.body,
            desired: *self.controller.desired(),
            position_ok: self.estimate_ok(),
            home_known: self.gps_fixed(),
            params: self.params.clone(),
            battery_v: self.battery.voltage_v(),
            battery_used_mah: self.battery.consumed_mah(),
        }
    }

    fn measured(&self) -> Measured {
        Measured {
            position_m: self.body.position_m,
            velocity_m_s: self.body.velocity_m_s,
        }
    }

    fn gains(&self) -> Gains {
        let p = &self.params;
        Gains {
            pos_xy_p: p.f(Param::PscPosxyP),
            vel_xy_p: p.f(Param::PscVelxyP),
            vel_xy_i: p.f(Param::PscVelxyI),
            pos_z_p: p.f(Param::PscPoszP),
            vel_z_p: p.f(Param::PscVelzP),
            ..Gains::default()
        }
    }

    /// Advance by `dt_s` (any size: it is cut into 400 Hz steps) and return what the vehicle
    /// sent meanwhile.
    pub fn step(&mut self, dt_s: f64) -> Vec<MavMessage> {
        let mut remaining_s = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        let mut out = std::mem::take(&mut self.outbox);
        while remaining_s > 1e-12 {
            let h = remaining_s.min(PHYSICS_DT_S);
            self.tick(h);
            remaining_s -= h;
            out.append(&mut self.outbox);
            for kind in self.telemetry.due(self.now_s) {
                out.extend(self.message(kind));
            }
        }
        out
    }

    /// Queue the notices, mode changes and home changes of the autopilot as messages. A mode
    /// change sends a heartbeat at once, as ArduCopter does (its mode shows 3 ms after a
    /// SET_MODE on SITL, whose heartbeat is otherwise 1 Hz).
    pub(super) fn collect_events(&mut self) {
        if self.autopilot.mode() != self.announced_mode {
            self.announced_mode = self.autopilot.mode();
            self.outbox.extend(self.message(TelemetryKind::Heartbeat));
        }
        for notice in self.autopilot.take_notices() {
            let message = super::messages::statustext(&notice);
            self.outbox.push(message);
        }
        if self.autopilot.take_home_changed() {
            self.outbox
                .extend(self.message(TelemetryKind::HomePosition));
        }
    }

    fn tick(&mut self, dt_s: f64) {
        self.wind.step(dt_s);
        let measured = self.measured();
        if self.autopilot.take_restart() {
            let accel = self.body.accel_m_s2;
            self.controller.reset_to(&measured, &accel);
        }
        let snapshot = self.situation_copy();
        let guidance = self.autopilot.guidance(&snapshot.view());
        let g = GRAVITY_M_S2;
        let upright = |thrust_to_weight: f64| Vec3::new(0.0, 0.0, thrust_to_weight * g);
        let max_tilt_rad = (self.params.f(Param::AngleMax) / 100.0).to_radians();
        let (thrust, load) = match guidance.motors {
            Motors::Off => {
                self.controller.reset_all(&measured);
                (Vec3::zeros(), Load::Disarmed)
            }
            Motors::GroundIdle => {
                self.controller.reset_all(&measured);
                (upright(SPIN_ARM_THRUST_TO_WEIGHT), Load::Idle)
            }
            Motors::ZeroThrottle => {
                self.controller.reset_to(&measured, &Vec3::zeros());
                let t = self.airframe.thrust_to_weight_min;
                (
                    upright(t),
                    Load::Flying {
                        thrust_to_weight: t,
                    },
                )
            }
            Motors::Flying => {
                let gains = self.gains();
                let accel = self.controller.update(
                    &guidance.input,
                    &guidance.limits,
                    &gains,
                    &measured,
                    self.saturation,
                    dt_s,
                );
                let (thrust, saturation) = thrust_command(
                    &accel,
                    max_tilt_rad,
                    self.airframe.thrust_to_weight_min,
                    self.airframe.thrust_to_weight_max,
                );
                self.saturation = saturation;
                let thrust_to_weight = self.body.thrust_m_s2.norm() / g;
                (thrust, Load::Flying { thrust_to_weight })
            }
        };
        let yaw_rate = self.yaw_rate_command(guidance.yaw, guidance.motors, dt_s);
        let ground_m = self.config.start_m.z;
        let wind = self.wind.velocity_m_s();
        self.body
            .step(&self.airframe, &thrust, yaw_rate, &wind, ground_m, dt_s);
        self.battery.step(load, dt_s);
        self.gimbal.step(dt_s);
        self.now_s += dt_s;
        let snapshot = self.situation_copy();
        self.autopilot.after_step(&snapshot.view());
        self.collect_events();
    }

    /// The yaw controller: the heading target follows the command, the rate closes the error.
    fn yaw_rate_command(&mut self, command: YawCommand, motors: Motors, dt_s: f64) -> f64 {
        if motors != Motors::Flying {
            self.heading_target_rad = self.body.heading_rad;
            return 0.0;
        }
        let feed_forward = match command {
            YawCommand::Hold => 0.0,
            YawCommand::Heading {
                heading_rad,
                rate_rad_s,
            } => {
                self.heading_target_rad = heading_rad;
                rate_rad_s
            }
            YawCommand::Rate { rate_rad_s } => {
                self.heading_target_rad += rate_rad_s * dt_s;
                rate_rad_s
            }
        };
        self.heading_target_rad = wrap_pi(self.heading_target_rad);
        let max = self.config.profile.max_yaw_rate_rad_s;
        let error = wrap_pi(self.heading_target_rad - self.body.heading_rad);
        (feed_forward + YAW_P * error).clamp(-max, max)
    }
}
