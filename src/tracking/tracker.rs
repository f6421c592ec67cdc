//! One tracker's estimate from its SBP messages (DESIGN section 8): epochs become position and
//! velocity fixes in ENU, fused by the core's Kalman filter; IMU samples (or MSG_ORIENT_QUAT)
//! become the attitude; the lever arm maps the antenna to the head centre; each completed epoch
//! yields a [`TrackedState`]. No I/O and no clock: messages come in, states go out, and the
//! stream's own GPS time is the time base.
//!
//! Which epochs are published (the module `epoch` says when one is complete): those holding a
//! position message with its time, whatever its fix (an epoch of MSG_GPS_TIME alone, or of
//! messages without a solution, publishes nothing), and only later than the last one published,
//! so states are monotone in time. Until the receiver's sender is known (the first MSG_POS_LLH),
//! its navigation messages are held, and replayed into that first epoch once it is.
//!
//! Position: MSG_BASELINE_NED while its fix is RTK float or fixed, MSG_POS_LLH otherwise. The
//! baseline is relative to the base station; its ENU position is anchored once, at the first
//! epoch where both messages hold an RTK fix (`base = llh - baseline`), which handles any
//! baseline length (the relay recording's is 99.7 km). With a field configuration the origin is
//! the base station, so the anchor should be near zero; a mismatch over 1 m is reported.
//! Measurement noise is the message's own accuracy figure where it gives one (`h_accuracy`,
//! `v_accuracy`, millimetres, one sigma per axis), else the fix mode's nominal accuracy.

use nalgebra::{UnitQuaternion, Vector3};
use sbp::Sbp;

use crate::core::attitude::{AttitudeFilter, AttitudeGains};
use crate::core::estimation::KinematicFilter;
use crate::core::geometry::Vec3;
use crate::tracking::epoch::{Epoch, EpochAssembler, EpochCounts, is_navigation, sender_of};
use crate::tracking::fix::{FixMode, GeodeticOrigin, ned_to_enu};
use crate::tracking::imu::{ImuScale, attitude_of_orient_quat, imu_time_s};

/// Seconds in a GPS week.
const WEEK_S: f64 = 604_800.0;
/// Base station anchors further than this from the configured origin are reported, metres.
const BASE_MISMATCH_M: f64 = 1.0;
/// Navigation messages held until the receiver's sender is known (one epoch's worth, and more).
const HELD_BEFORE_LOCK: usize = 8;

/// How one tracker is set up (from the field configuration, or defaults for a bare stream).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerSettings {
    /// The role: a subject's name or "drone".
    pub name: String,
    /// Only messages from this SBP sender are used; `None` locks onto the sender of the first
    /// position message.
    pub sender_id: Option<u16>,
    /// Antenna to head centre at eye level, body frame (x forward, y right, z down), metres.
    pub lever_arm_m: Vec3,
    /// The facing direction when tracking starts, ENU yaw (radians from east toward north), for
    /// trackers whose heading cannot come from motion at first.
    pub initial_yaw_rad: Option<f64>,
    /// Whether the course over ground sets the heading while the tracker moves.
    pub heading_from_motion: bool,
    /// Horizontal speed above which the course over ground is a heading reference, m/s.
    pub motion_heading_speed_m_s: f64,
    /// The ENU origin (base station); `None`: the first valid MSG_POS_LLH fix.
    pub origin: Option<GeodeticOrigin>,
    /// White-acceleration spectral density of the filter, m^2/s^3.
    pub process_noise: f64,
    /// A gap between position fixes longer than this marks the state stale, seconds.
    pub stale_after_s: f64,
}

impl TrackerSettings {
    pub fn named(name: &str) -> Self {
        Self {
            name: name.to_string(),
            sender_id: None,
            lever_arm_m: Vec3::zeros(),
            initial_yaw_rad: None,
            heading_from_motion: true,
            motion_heading_speed_m_s: 0.8,
            origin: None,
            process_noise: 1.0,
            stale_after_s: 0.5,
        }
    }
}

/// The filtered state of a tracker after one epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedState {
    pub tracker: String,
    /// GPS time of week of the epoch, seconds.
    pub t_s: f64,
    /// Head centre at eye level (antenna plus lever arm), ENU metres.
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    /// This epoch's fix mode.
    pub fix: FixMode,
    /// One-sigma position uncertainty, metres: the filter's largest per-axis sigma, never less
    /// than the latest fix's own (receiver errors are correlated over seconds to minutes, so
    /// the filter cannot average them down as its white-noise model would claim), plus what an
    /// unknown orientation leaves of the lever arm.
    pub sigma_m: f64,
    /// Body to ENU, when known.
    pub orientation: Option<UnitQuaternion<f64>>,
    /// Unit gaze (body x axis in ENU), when the heading is known.
    pub gaze: Option<Vec3>,
    /// The fix is below RTK float, or the last position fix is older than the stale limit.
    pub stale: bool,
    /// Seconds since the last epoch with a position fix (0 when this one had one).
    pub fix_age_s: f64,
}

/// Counts of what the tracker used or dropped.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TrackerCounts {
    /// Epochs with a position message (each one a published state once the filter runs).
    pub epochs: u64,
    /// Epochs no later than the last one published, dropped.
    pub out_of_order: u64,
    pub position_fixes: u64,
    pub imu_samples: u64,
    /// Messages from another sender than the tracker's.
    pub other_sender: u64,
}

/// A tracker's estimator.
#[derive(Debug)]
pub struct Tracker {
    pub settings: TrackerSettings,
    pub counts: TrackerCounts,
    origin: Option<GeodeticOrigin>,
    sender_id: Option<u16>,
    /// Navigation messages that came before the sender was known.
    held: Vec<Sbp>,
    base_enu_m: Option<Vec3>,
    epochs: EpochAssembler,
    filter: Option<KinematicFilter>,
    attitude: AttitudeFilter,
    orientation_from_receiver: Option<UnitQuaternion<f64>>,
    imu_scale: Option<ImuScale>,
    last_imu_s: Option<f64>,
    week: Option<u16>,
    last_epoch_s: Option<f64>,
    last_fix_s: Option<f64>,
    /// The largest per-axis sigma of the latest position fix, metres.
    last_fix_sigma_m: f64,
    notes: Vec<String>,
}

impl Tracker {
    pub fn new(settings: TrackerSettings) -> Self {
        Self {
            origin: settings.origin,
            sender_id: settings.sender_id,
            held: Vec::new(),
            counts: TrackerCounts::default(),
            base_enu_m: None,
            epochs: EpochAssembler::default(),
            filter: None,
            attitude: AttitudeFilter::new(AttitudeGains::default()),
            orientation_from_receiver: None,
            imu_scale: None,
            last_imu_s: None,
            week: None,
            last_epoch_s: None,
            last_fix_s: None,
            last_fix_sigma_m: 0.0,
            notes: Vec::new(),
            settings,
        }
    }

    /// The ENU origin in use (configured, or the first valid fix).
    pub fn origin(&self) -> Option<GeodeticOrigin> {
        self.origin
    }

    /// Warnings raised since the last call (a base-station mismatch, ...).
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    /// What the epoch assembler counted (messages without a solution, late ones).
    pub fn epoch_counts(&self) -> &EpochCounts {
        &self.epochs.counts
    }

    /// Whether an epoch is being gathered (see [`Tracker::finish`]).
    pub fn has_open_epoch(&self) -> bool {
        self.epochs.is_open()
    }

    /// Take one message; returns the states of the epochs it completed.
    pub fn ingest(&mut self, msg: &Sbp) -> Vec<TrackedState> {
        let sender = sender_of(msg);
        match (self.sender_id, sender) {
            (Some(mine), Some(theirs)) if mine != theirs => {
                self.counts.other_sender += 1;
                return Vec::new();
            }
            (None, Some(theirs)) if matches!(msg, Sbp::MsgPosLlh(_)) => {
                self.sender_id = Some(theirs);
                // The epoch's messages that came first (its MSG_GPS_TIME, say) belong to it.
                let held = std::mem::take(&mut self.held);
                let mut states: Vec<TrackedState> = held
                    .iter()
                    .filter(|m| sender_of(m) == Some(theirs))
                    .flat_map(|m| self.take(m))
                    .collect();
                states.extend(self.take(msg));
                return states;
            }
            // Until the receiver is known, only its position messages are taken.
            (None, _) => {
                if is_navigation(msg) {
                    if self.held.len() == HELD_BEFORE_LOCK {
                        self.held.remove(0);
                    }
                    self.held.push(msg.clone());
                }
                return Vec::new();
            }
            _ => {}
        }
        self.take(msg)
    }

    /// A message of this tracker's receiver.
    fn take(&mut self, msg: &Sbp) -> Vec<TrackedState> {
        match msg {
            Sbp::MsgImuAux(aux) => self.imu_scale = ImuScale::of_aux(aux),
            Sbp::MsgImuRaw(raw) => self.imu(raw),
            Sbp::MsgOrientQuat(q) => self.orientation_from_receiver = attitude_of_orient_quat(q),
            _ => {}
        }
        self.epochs
            .push(msg)
            .into_iter()
            .filter_map(|e| self.epoch(e))
            .collect()
    }

    /// Close the epoch still open: at the end of a stream, or when a live source has been
    /// silent long enough that the rest of the epoch is not coming.
    pub fn finish(&mut self) -> Option<TrackedState> {
        let epoch = self.epochs.finish()?;
        self.epoch(epoch)
    }

    fn imu(&mut self, raw: &sbp::messages::imu::MsgImuRaw) {
        let Some(scale) = self.imu_scale else {
            return;
        };
        let t = imu_time_s(raw);
        let dt = self.last_imu_s.map_or(0.0, |last| t - last);
        self.last_imu_s = Some(t);
        let (gyro, accel) = scale.sample(raw);
        self.attitude.update(dt, &gyro, &accel);
        self.counts.imu_samples += 1;
        if self.attitude.is_initialised()
            && !self.attitude.heading_known
            && let Some(yaw) = self.settings.initial_yaw_rad
        {
            self.attitude.set_heading(yaw);
        }
    }

    /// Continuous stream time: GPS week and time of week, with week roll-overs unwrapped.
    fn stream_time_s(&mut self, epoch: &Epoch) -> f64 {
        if let Some(week) = epoch.week {
            self.week = Some(week);
        }
        let tow_s = f64::from(epoch.tow_ms) / 1000.0;
        let mut t = f64::from(self.week.unwrap_or(0)) * WEEK_S + tow_s;
        if let Some(last) = self.last_epoch_s
            && last - t > WEEK_S / 2.0
        {
            t += WEEK_S;
        }
        t
    }

    /// The position fix of an epoch: ENU antenna position, per-axis sigma, mode.
    fn position_fix(&mut self, epoch: &Epoch) -> Option<(Vec3, Vec3, FixMode)> {
        let llh = epoch.pos_llh.as_ref().and_then(|m| {
            let mode = FixMode::of_pos_llh(m.flags);
            (mode != FixMode::Invalid).then_some((m, mode))
        });
        if let Some((m, _)) = llh
            && self.origin.is_none()
        {
            self.origin = Some(GeodeticOrigin {
                lat_deg: m.lat,
                lon_deg: m.lon,
                height_m: m.height,
            });
        }
        let origin = self.origin?;
        let llh_fix = llh.map(|(m, mode)| {
            let p = origin.enu_m(m.lat, m.lon, m.height);
            (p, sigma_of(m.h_accuracy, m.v_accuracy, mode), mode)
        });
        let baseline = epoch.baseline_ned.as_ref().and_then(|b| {
            let mode = FixMode::of_baseline(b.flags);
            matches!(mode, FixMode::Fixed | FixMode::Float).then(|| {
                let v = ned_to_enu(f64::from(b.n), f64::from(b.e), f64::from(b.d)) / 1000.0;
                (v, sigma_of(b.h_accuracy, b.v_accuracy, mode), mode)
            })
        });
        if let Some((v, sigma, mode)) = baseline {
            if self.base_enu_m.is_none()
                && let Some((p, _, llh_mode)) = llh_fix
                && matches!(llh_mode, FixMode::Fixed | FixMode::Float)
            {
                let base = p - v;
                if self.settings.origin.is_some() && base.norm() > BASE_MISMATCH_M {
                    self.notes.push(format!(
                        "{}: the receiver's base station is {:.1} m from the configured origin",
                        self.settings.name,
                        base.norm()
                    ));
                }
                self.base_enu_m = Some(base);
            }
            if let Some(base) = self.base_enu_m {
                return Some((base + v, sigma, mode));
            }
        }
        llh_fix
    }

    fn epoch(&mut self, epoch: Epoch) -> Option<TrackedState> {
        let t = self.stream_time_s(&epoch);
        if !epoch.has_position() {
            // MSG_GPS_TIME alone (its week is kept), or messages without a solution.
            return None;
        }
        if self.last_epoch_s.is_some_and(|last| t <= last) {
            self.counts.out_of_order += 1;
            return None;
        }
        self.counts.epochs += 1;
        let dt = self.last_epoch_s.map_or(0.0, |last| t - last);
        self.last_epoch_s = Some(t);
        let fix = self.position_fix(&epoch);
        let mode = fix.as_ref().map_or(FixMode::Invalid, |f| f.2);
        match (&mut self.filter, &fix) {
            (None, Some((p, sigma, _))) => {
                let q = self.settings.process_noise;
                self.filter = Some(KinematicFilter::new(t, *p, *sigma, 2.0, q));
            }
            (Some(filter), Some((p, sigma, _))) => {
                filter.predict(t);
                filter.update_position(p, sigma);
            }
            (Some(filter), None) => filter.predict(t),
            (None, None) => return None,
        }
        if let Some((_, sigma, _)) = &fix {
            self.counts.position_fixes += 1;
            self.last_fix_s = Some(t);
            self.last_fix_sigma_m = sigma.max();
        }
        let filter = self.filter.as_mut().expect("initialised above");
        if let Some(vel) = &epoch.vel_ned
            && vel.flags & 0b111 != 0
        {
            let v = ned_to_enu(f64::from(vel.n), f64::from(vel.e), f64::from(vel.d)) / 1000.0;
            let sigma = velocity_sigma_of(vel.h_accuracy, vel.v_accuracy);
            filter.update_velocity(&v, &sigma);
        }
        let velocity = filter.velocity_m_s();
        let antenna = filter.position_m();
        let filter_sigma = filter.position_sigma_m().max(self.last_fix_sigma_m);
        self.heading_from_motion(&velocity, dt);
        let orientation = self.orientation();
        let (offset, lever_sigma) = self.lever_offset(orientation.as_ref());
        let fix_age_s = self.last_fix_s.map_or(f64::INFINITY, |last| t - last);
        let degraded = mode > FixMode::Float;
        Some(TrackedState {
            tracker: self.settings.name.clone(),
            t_s: f64::from(epoch.tow_ms) / 1000.0,
            position_m: antenna + offset,
            velocity_m_s: velocity,
            fix: mode,
            sigma_m: filter_sigma + lever_sigma,
            orientation,
            gaze: self.gaze(orientation.as_ref()),
            stale: degraded || fix_age_s > self.settings.stale_after_s,
            fix_age_s,
        })
    }

    fn heading_from_motion(&mut self, velocity: &Vec3, dt_s: f64) {
        if !self.settings.heading_from_motion {
            return;
        }
        let speed = velocity.xy().norm();
        if speed < self.settings.motion_heading_speed_m_s {
            return;
        }
        let yaw = velocity.y.atan2(velocity.x);
        if !self.attitude.is_initialised() {
            // No IMU: a level attitude whose heading is the course over ground.
            self.attitude.assume_level();
        }
        self.attitude.reference_heading(yaw, dt_s);
    }

    fn orientation(&mut self) -> Option<UnitQuaternion<f64>> {
        if let Some(q) = self.orientation_from_receiver {
            return Some(q);
        }
        if !self.attitude.is_initialised()
            && let Some(yaw) = self.settings.initial_yaw_rad
        {
            self.attitude.assume_level();
            self.attitude.set_heading(yaw);
        }
        self.attitude
            .is_initialised()
            .then_some(self.attitude.attitude)
    }

    fn gaze(&self, orientation: Option<&UnitQuaternion<f64>>) -> Option<Vec3> {
        if self.orientation_from_receiver.is_some() {
            return orientation.map(|q| q * Vector3::x());
        }
        self.attitude.gaze()
    }

    /// The lever arm in ENU and the uncertainty an unknown heading or attitude leaves of it.
    fn lever_offset(&self, orientation: Option<&UnitQuaternion<f64>>) -> (Vec3, f64) {
        let arm = self.settings.lever_arm_m;
        let known_heading = self.orientation_from_receiver.is_some() || self.attitude.heading_known;
        match orientation {
            Some(q) if known_heading => (q * arm, 0.0),
            Some(q) => {
                // Tilt known, heading not: the vertical part is exact, the horizontal part could
                // point anywhere.
                let v = q * arm;
                (Vec3::new(0.0, 0.0, v.z), v.xy().norm())
            }
            // Assumed level (body z down): only the vertical part is applied.
            None => (Vec3::new(0.0, 0.0, -arm.z), arm.xy().norm()),
        }
    }
}

/// Per-axis position sigma from a message's accuracy figures (mm), or the mode's nominal one.
fn sigma_of(h_accuracy_mm: u16, v_accuracy_mm: u16, mode: FixMode) -> Vec3 {
    let (h_nominal, v_nominal) = mode.nominal_sigma_m().unwrap_or((10.0, 15.0));
    let h = if h_accuracy_mm > 0 {
        f64::from(h_accuracy_mm) / 1000.0
    } else {
        h_nominal
    };
    let v = if v_accuracy_mm > 0 {
        f64::from(v_accuracy_mm) / 1000.0
    } else {
        v_nominal
    };
    Vec3::new(h, h, v)
}

/// Per-axis velocity sigma from MSG_VEL_NED's accuracy figures (mm/s), or 0.1 m/s.
fn velocity_sigma_of(h_accuracy_mm_s: u16, v_accuracy_mm_s: u16) -> Vec3 {
    let of = |mm: u16, nominal: f64| {
        if mm > 0 {
            f64::from(mm) / 1000.0
        } else {
            nominal
        }
    };
    let h = of(h_accuracy_mm_s, 0.1);
    Vec3::new(h, h, of(v_accuracy_mm_s, 0.15))
}
