//! One simulated receiver run through the product's tracking path, with the ground truth beside
//! every estimate.
//!
//! Owns: [`SimulatedTracker`] (a [`SimPiksi`] whose messages are encoded with `sbp::to_vec`,
//! framed by [`Framer::push`] and fed to [`Tracker::ingest`], exactly as the tracking service
//! does with a live stream, minus the threads), the tracker settings that match a simulated
//! receiver (sender, origin, lever arm, start heading), and the mapping of a state's GPS time of
//! week back to simulation time, where the truth is looked up. Deterministic: no clock, no
//! threads; the same configuration gives the same estimates.

use sbp::Sbp;

use crate::core::geometry::Vec3;
use crate::sim::piksi::{MotionTarget, PiksiConfig, SimError, SimPiksi, Truth};
use crate::tracking::decode::Framer;
use crate::tracking::{GeodeticOrigin, StreamStats, TrackedState, Tracker, TrackerSettings};

/// Milliseconds in a GPS week (times of week roll over here).
const WEEK_MS: i64 = 604_800_000;

/// The ENU origin (the RTK base station) of every report run: the one of the simulator's tests.
pub const REPORT_ORIGIN: GeodeticOrigin = GeodeticOrigin {
    lat_deg: 37.831_231,
    lon_deg: -122.286_503,
    height_m: -17.4,
};

/// One filtered state and the truth at its epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Seconds since the start of the simulated run (the state's time of week mapped back).
    pub sim_t_s: f64,
    pub state: TrackedState,
    /// The simulator's ground truth at `sim_t_s`.
    pub truth: Truth,
}

impl Estimate {
    /// Estimated minus true head centre, ENU metres.
    pub fn error_m(&self) -> Vec3 {
        self.state.position_m - self.truth.head_m
    }

    /// North-east (horizontal) part of the error, metres.
    pub fn horizontal_error_m(&self) -> f64 {
        let e = self.error_m();
        e.x.hypot(e.y)
    }
}

/// The settings a field configuration would give the tracker of this simulated receiver: its
/// sender, the base station as origin, the same lever arm, and the heading the wearer faces at
/// the start (a known bearing, as a director would configure it).
pub fn tracker_settings(config: &PiksiConfig, name: &str) -> TrackerSettings {
    let start = SimPiksi::new(config.clone()).truth(0.0);
    TrackerSettings {
        sender_id: Some(config.sender_id),
        lever_arm_m: config.lever_arm_m,
        initial_yaw_rad: Some(start.enu_yaw_rad()),
        origin: Some(config.origin),
        ..TrackerSettings::named(name)
    }
}

/// Seconds since the start of a run from a time of week in seconds, given the run's start time
/// of week (ms); week roll-overs wrap.
pub fn sim_time_s(tow_s: f64, start_tow_ms: u32) -> f64 {
    let tow_ms = (tow_s * 1000.0).round() as i64;
    (tow_ms - i64::from(start_tow_ms)).rem_euclid(WEEK_MS) as f64 / 1000.0
}

/// A simulated receiver whose stream goes through the framer and the tracker.
#[derive(Debug)]
pub struct SimulatedTracker {
    sim: SimPiksi,
    framer: Framer,
    tracker: Tracker,
    /// The receiver's IMU messages are not sent (a Piksi without its IMU output).
    without_imu: bool,
}

impl SimulatedTracker {
    /// The receiver of `config`, tracked with [`tracker_settings`].
    pub fn new(config: PiksiConfig, name: &str) -> Self {
        let settings = tracker_settings(&config, name);
        Self::with_settings(config, settings)
    }

    pub fn with_settings(config: PiksiConfig, settings: TrackerSettings) -> Self {
        Self {
            sim: SimPiksi::new(config),
            framer: Framer::new(),
            tracker: Tracker::new(settings),
            without_imu: false,
        }
    }

    /// The same receiver with its IMU output off: MSG_IMU_RAW and MSG_IMU_AUX are not sent.
    pub fn without_imu(mut self) -> Self {
        self.without_imu = true;
        self
    }

    /// Start the wearer's path motion at `t_s` (or now, if later).
    pub fn start_path(&mut self, t_s: f64) -> Result<bool, SimError> {
        self.sim.start_path(t_s)
    }

    pub fn sim(&self) -> &SimPiksi {
        &self.sim
    }

    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// What the framer decoded so far.
    pub fn stream_stats(&self) -> &StreamStats {
        &self.framer.stats
    }

    /// The ground truth at `t_s`.
    pub fn truth(&self, t_s: f64) -> Truth {
        self.sim.truth(t_s)
    }

    /// Walk the (interactive) wearer to `target` from now on.
    pub fn set_target(&mut self, target: MotionTarget) -> Result<(), SimError> {
        self.sim.set_target(target)
    }

    /// Generate every message due up to `t_s`, frame and track them; the estimates of the
    /// epochs completed, with their truth.
    pub fn advance_to(&mut self, t_s: f64) -> Vec<Estimate> {
        let start_tow_ms = self.sim.config().start_tow_ms;
        let mut estimates = Vec::new();
        for (_, msg) in self.sim.advance_to(t_s) {
            if self.without_imu && matches!(msg, Sbp::MsgImuRaw(_) | Sbp::MsgImuAux(_)) {
                continue;
            }
            self.feed(&msg, start_tow_ms, &mut estimates);
        }
        estimates
    }

    fn feed(&mut self, msg: &Sbp, start_tow_ms: u32, estimates: &mut Vec<Estimate>) {
        let frame = sbp::to_vec(msg).expect("the simulator's messages encode");
        self.framer.push(&frame);
        while let Some(decoded) = self.framer.next_message() {
            for state in self.tracker.ingest(&decoded) {
                let sim_t_s = sim_time_s(state.t_s, start_tow_ms);
                let truth = self.sim.truth(sim_t_s);
                estimates.push(Estimate {
                    sim_t_s,
                    state,
                    truth,
                });
            }
        }
    }
}

/// Every estimate of `config`'s receiver over the first `duration_s` seconds.
pub fn run_pipeline(config: PiksiConfig, name: &str, duration_s: f64) -> Vec<Estimate> {
    SimulatedTracker::new(config, name).advance_to(duration_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::piksi::{Motion, MotionScript, NoiseProfile};

    #[test]
    fn times_of_week_map_back_across_a_roll_over() {
        assert!((sim_time_s(178_220.4, 178_220_400) - 0.0).abs() < 1e-9);
        assert!((sim_time_s(178_230.5, 178_220_400) - 10.1).abs() < 1e-9);
        assert!((sim_time_s(0.3, 604_799_900) - 0.4).abs() < 1e-9);
    }

    #[test]
    fn every_epoch_becomes_an_estimate_at_its_own_time() {
        let motion = Motion::new(MotionScript::Standing, Vec3::new(1.0, 2.0, 0.0), 0.3);
        let config = PiksiConfig::new(7, NoiseProfile::rtk(), motion, REPORT_ORIGIN, 4);
        let estimates = run_pipeline(config, "a", 2.0);
        assert_eq!(estimates.len(), 21);
        for (k, e) in estimates.iter().enumerate() {
            assert!((e.sim_t_s - k as f64 * 0.1).abs() < 1e-9);
            assert!(e.error_m().norm() < 0.2, "{:?}", e.error_m());
        }
    }
}
