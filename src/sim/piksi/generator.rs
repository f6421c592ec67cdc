//! [`SimPiksi`]: the pure, seeded generator of one simulated Piksi Multi's SBP stream.
//!
//! Owns the schedule and the receiver's state: the fix mode (forced or automatic, with float
//! before fixed after an outage), the running error processes and the IMU. Time is an argument
//! (seconds since the start of the run), never the clock; nothing here does I/O, so the same
//! configuration and the same calls give the same messages, byte for byte.
//!
//! Schedule, on a 100 Hz tick (as the real recordings): MSG_IMU_RAW every tick; every 10th tick
//! (10 Hz) the navigation epoch MSG_GPS_TIME, MSG_POS_LLH, MSG_VEL_NED, MSG_BASELINE_NED (in the
//! configured firmware's order and shape); every 100th tick (1 Hz) MSG_IMU_AUX and
//! MSG_HEARTBEAT. Within a tick, in that order.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use sbp::Sbp;

use super::SimError;
use super::imu::{ImuConfig, SimImu};
use super::messages::{self, EpochSolution, EpochStyle, WEEK_MS};
use super::motion::{Motion, MotionScript, MotionTarget, PoseSample, Trajectory};
use super::noise::{ErrorProcess, NoiseProfile};
use super::truth::{Truth, truth_of};
use crate::core::geometry::Vec3;
use crate::tracking::{FixMode, GeodeticOrigin};

/// IMU samples per second; the schedule's tick.
pub const IMU_RATE_HZ: u64 = 100;
/// Ticks per navigation epoch (10 Hz).
const TICKS_PER_EPOCH: u64 = 10;
/// Ticks per second (IMU_AUX, heartbeat).
const TICKS_PER_SECOND: u64 = IMU_RATE_HZ;
const EPOCH_S: f64 = TICKS_PER_EPOCH as f64 / IMU_RATE_HZ as f64;
const MS_PER_TICK: u64 = 1000 / IMU_RATE_HZ;

/// Which fix mode the receiver reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FixRequest {
    /// The best the profile reaches; after an outage RTK reports float for
    /// `float_before_fixed_s` before it fixes again.
    #[default]
    Auto,
    /// Forced (a mode the profile lacks falls back to the best it has below it).
    Fixed,
    Float,
    Spp,
    /// No fix at all: POS_LLH, VEL_NED and BASELINE_NED with flags 0.
    NoFix,
}

/// Everything that defines a simulated receiver and its wearer.
#[derive(Clone, Debug, PartialEq)]
pub struct PiksiConfig {
    pub sender_id: u16,
    pub profile: NoiseProfile,
    pub motion: Motion,
    /// The ENU origin, the RTK base station.
    pub origin: GeodeticOrigin,
    /// From the antenna (and the IMU under it) to the head centre at eye level, body axes (x
    /// forward, y right, z down), metres: the tracker's `lever_arm_m` convention.
    pub lever_arm_m: Vec3,
    pub imu: ImuConfig,
    pub seed: u64,
    /// GPS week and time of week (ms) at t = 0.
    pub gps_week: u16,
    pub start_tow_ms: u32,
    /// How the firmware sends an epoch (a Piksi Multi's by default).
    pub epoch_style: EpochStyle,
}

impl PiksiConfig {
    /// Defaults: the head centre 22 cm below the antenna (as the field file's example), the recording's IMU ranges, and the
    /// IMU recording's GPS week 2259 and time of week 178 220.4 s.
    pub fn new(
        sender_id: u16,
        profile: NoiseProfile,
        motion: Motion,
        origin: GeodeticOrigin,
        seed: u64,
    ) -> Self {
        Self {
            sender_id,
            profile,
            motion,
            origin,
            lever_arm_m: Vec3::new(0.0, 0.0, 0.22),
            imu: ImuConfig::default(),
            seed,
            gps_week: 2259,
            start_tow_ms: 178_220_400,
            epoch_style: EpochStyle::PIKSI_MULTI,
        }
    }
}

/// One error process per mode the profile has; all run all the time so that forcing a mode
/// changes nothing else about the run.
#[derive(Clone, Debug)]
struct ModeErrors {
    fixed: Option<ErrorProcess>,
    float: Option<ErrorProcess>,
    spp: ErrorProcess,
}

impl ModeErrors {
    fn new(profile: &NoiseProfile, rng: &mut impl Rng) -> Self {
        Self {
            fixed: profile.fixed.map(|n| ErrorProcess::new(n, rng)),
            float: profile.float.map(|n| ErrorProcess::new(n, rng)),
            spp: ErrorProcess::new(profile.spp, rng),
        }
    }

    fn all(&mut self) -> impl Iterator<Item = &mut ErrorProcess> {
        self.fixed
            .iter_mut()
            .chain(self.float.iter_mut())
            .chain(std::iter::once(&mut self.spp))
    }

    /// Step every process, sample every process, return `mode`'s sample.
    fn next(&mut self, dt_s: Option<f64>, mode: FixMode, rng: &mut impl Rng) -> Option<Vec3> {
        let mut samples = Vec::with_capacity(3);
        for p in self.all() {
            if let Some(dt_s) = dt_s {
                p.step(dt_s, rng);
            }
            samples.push(p.sample_m(rng));
        }
        let index = match mode {
            FixMode::Fixed => self.fixed.as_ref().map(|_| 0),
            FixMode::Float => self
                .float
                .as_ref()
                .map(|_| usize::from(self.fixed.is_some())),
            FixMode::Invalid => None,
            _ => Some(samples.len() - 1),
        };
        index.map(|i| samples[i])
    }
}

/// A simulated Piksi Multi on a helmet: call [`SimPiksi::advance_to`] with increasing times.
#[derive(Clone, Debug)]
pub struct SimPiksi {
    config: PiksiConfig,
    trajectory: Trajectory,
    next_tick: u64,
    now_s: f64,
    fix_request: FixRequest,
    mode: FixMode,
    float_since_s: Option<f64>,
    errors: ModeErrors,
    imu: SimImu,
    position_rng: Xoshiro256PlusPlus,
    velocity_rng: Xoshiro256PlusPlus,
    imu_rng: Xoshiro256PlusPlus,
}

impl SimPiksi {
    pub fn new(config: PiksiConfig) -> Self {
        let mut master = Xoshiro256PlusPlus::seed_from_u64(config.seed);
        let mut stream = || Xoshiro256PlusPlus::seed_from_u64(master.next_u64());
        let (mut position_rng, velocity_rng, mut imu_rng) = (stream(), stream(), stream());
        Self {
            trajectory: Trajectory::new(config.motion.clone()),
            next_tick: 0,
            now_s: 0.0,
            fix_request: FixRequest::Auto,
            mode: config.profile.best_mode(),
            float_since_s: None,
            errors: ModeErrors::new(&config.profile, &mut position_rng),
            imu: SimImu::new(config.imu, &mut imu_rng),
            position_rng,
            velocity_rng,
            imu_rng,
            config,
        }
    }

    pub fn config(&self) -> &PiksiConfig {
        &self.config
    }

    /// The latest time advanced to.
    pub fn now_s(&self) -> f64 {
        self.now_s
    }

    /// When the next message is due.
    pub fn next_due_s(&self) -> f64 {
        tick_s(self.next_tick)
    }

    /// The mode of the latest epoch (the profile's best before the first).
    pub fn fix_mode(&self) -> FixMode {
        self.mode
    }

    pub fn fix_request(&self) -> FixRequest {
        self.fix_request
    }

    /// Force a fix mode from the next epoch on, or [`FixRequest::Auto`] to recover.
    pub fn set_fix(&mut self, request: FixRequest) {
        self.fix_request = request;
    }

    /// Walk to `target` from now on (interactive scripts only).
    pub fn set_target(&mut self, target: MotionTarget) -> Result<(), SimError> {
        if self.trajectory.set_target(self.now_s, target) {
            Ok(())
        } else {
            Err(SimError::NotInteractive)
        }
    }

    /// Start the path at `t_s`, or now if that has passed (path scripts only): `Ok(true)` if it
    /// started, `Ok(false)` if it had already started (starting again is ignored).
    pub fn start_path(&mut self, t_s: f64) -> Result<bool, SimError> {
        if !matches!(self.config.motion.script, MotionScript::Path(_)) {
            return Err(SimError::NotPath);
        }
        Ok(self.trajectory.start_path(t_s.max(self.now_s)))
    }

    /// Move as `motion` from now on (a path starts at once): the console's simulator playing
    /// a scene script.
    pub fn play(&mut self, motion: Motion) {
        self.trajectory = Trajectory::new(motion.clone());
        self.config.motion = motion;
        if matches!(self.config.motion.script, MotionScript::Path(_)) {
            self.trajectory.start_path(self.now_s);
        }
    }

    /// When the path was started, if it has been.
    pub fn path_started_s(&self) -> Option<f64> {
        self.trajectory.path_started_s()
    }

    /// Follow an externally supplied pose from now on (external scripts only).
    pub fn push_pose(&mut self, sample: PoseSample) -> Result<(), SimError> {
        if self.trajectory.push_pose(sample) {
            Ok(())
        } else {
            Err(SimError::NotExternal)
        }
    }

    /// The ground truth at `t_s`.
    pub fn truth(&self, t_s: f64) -> Truth {
        truth_of(t_s, &self.trajectory.at(t_s), &self.config.lever_arm_m)
    }

    /// Every message due at or before `t_s` not yet produced, with its due time (seconds
    /// since the start).
    pub fn advance_to(&mut self, t_s: f64) -> Vec<(f64, Sbp)> {
        let mut out = Vec::new();
        self.now_s = self.now_s.max(t_s);
        while tick_s(self.next_tick) <= t_s + 1e-9 {
            self.tick(&mut out);
            self.next_tick += 1;
        }
        out
    }

    fn tick(&mut self, out: &mut Vec<(f64, Sbp)>) {
        let tick = self.next_tick;
        let t_s = tick_s(tick);
        let truth = self.truth(t_s);
        let sender = self.config.sender_id;
        let (week, tow_ms) = self.gps_time(tick);
        let reading = self.imu.read(&truth, &mut self.imu_rng);
        out.push((t_s, messages::imu_raw(sender, tow_ms as f64, &reading)));
        if tick.is_multiple_of(TICKS_PER_EPOCH) {
            let solution = self.epoch(tick, t_s, &truth, week, tow_ms);
            let style = self.config.epoch_style;
            out.extend(messages::epoch_messages(&solution, &style).map(|m| (t_s, m)));
        }
        if tick.is_multiple_of(TICKS_PER_SECOND) {
            out.push((t_s, messages::imu_aux(sender, self.config.imu.imu_conf())));
            out.push((t_s, messages::heartbeat(sender)));
        }
    }

    fn gps_time(&self, tick: u64) -> (u16, u32) {
        let ms = u64::from(self.config.start_tow_ms) + tick * MS_PER_TICK;
        let week = u64::from(self.config.gps_week) + ms / WEEK_MS;
        (week as u16, (ms % WEEK_MS) as u32)
    }

    fn next_mode(&self, t_s: f64) -> FixMode {
        let profile = &self.config.profile;
        match self.fix_request {
            FixRequest::Fixed => profile.reachable(FixMode::Fixed),
            FixRequest::Float => profile.reachable(FixMode::Float),
            FixRequest::Spp => FixMode::Spp,
            FixRequest::NoFix => FixMode::Invalid,
            FixRequest::Auto => {
                let best = profile.best_mode();
                let converging = best == FixMode::Fixed
                    && self.mode != FixMode::Fixed
                    && profile.float.is_some()
                    && profile.float_before_fixed_s > 0.0;
                if !converging {
                    return best;
                }
                match (self.mode, self.float_since_s) {
                    (FixMode::Float, Some(since_s))
                        if t_s - since_s >= profile.float_before_fixed_s - 1e-9 =>
                    {
                        FixMode::Fixed
                    }
                    _ => FixMode::Float,
                }
            }
        }
    }

    fn epoch(
        &mut self,
        tick: u64,
        t_s: f64,
        truth: &Truth,
        week: u16,
        tow_ms: u32,
    ) -> EpochSolution {
        let mode = self.next_mode(t_s);
        if mode == FixMode::Float && self.mode != FixMode::Float {
            self.float_since_s = Some(t_s);
        }
        self.mode = mode;
        let dt_s = (tick > 0).then_some(EPOCH_S);
        let error_m = self.errors.next(dt_s, mode, &mut self.position_rng);
        let profile = &self.config.profile;
        let (vh, vv) = (
            profile.velocity_horizontal_sigma_m_s,
            profile.velocity_vertical_sigma_m_s,
        );
        let sigmas = [vh, vh, vv];
        let velocity_noise = Vec3::from_fn(|i, _| {
            let n: f64 = StandardNormal.sample(&mut self.velocity_rng);
            sigmas[i] * n
        });
        let measured_m = truth.antenna_m + error_m.unwrap_or_else(Vec3::zeros);
        let (lat_deg, lon_deg, height_m) = self.config.origin.geodetic(measured_m);
        EpochSolution {
            sender_id: self.config.sender_id,
            week,
            tow_ms,
            mode: if error_m.is_some() {
                mode
            } else {
                FixMode::Invalid
            },
            lat_deg,
            lon_deg,
            height_m,
            baseline_enu_m: measured_m,
            velocity_enu_m_s: truth.antenna_velocity_m_s + velocity_noise,
            noise: profile.mode(mode).copied(),
            velocity_sigma_m_s: (vh, vv),
        }
    }
}

fn tick_s(tick: u64) -> f64 {
    tick as f64 / IMU_RATE_HZ as f64
}
