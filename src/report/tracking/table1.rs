//! Table 1 of the paper in simulation: the stationary noise trials and the loop-closure test,
//! for each receiver profile, through the real tracking path.
//!
//! Owns the protocols and their statistics:
//! - stationary: the wearer stands still; every filtered head-centre estimate after the start
//!   transient is compared with the true head centre. North-east CEP95 is the radius holding
//!   95% of the pooled horizontal errors; the altitude standard deviation is the sample one of
//!   the pooled vertical errors (pooled over trials, so slow error processes count at their
//!   full variance rather than at the spread within one trial);
//! - loop closure: the wearer stands [`SETTLE_S`], walks a seeded random pattern (interactive
//!   targets within [`LOOP_RADIUS_M`] of the start, short pauses) for about `loop_walk_s`,
//!   walks back to the start point and heading, stands [`SETTLE_S`] again; the error is
//!   `|estimate at return - estimate at start|` (the true head centre is the same point at
//!   both, which the trial records). Table 1's figure is the mean over the trials.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

use super::pipeline::{Estimate, REPORT_ORIGIN, SimulatedTracker, run_pipeline};
use super::stats::{cep95_m, mean, std_dev};
use super::{Profile, derived_seed};
use crate::core::geometry::Vec3;
use crate::sim::piksi::{Motion, MotionScript, MotionTarget, NoiseProfile, PiksiConfig};

/// Seed streams (see [`derived_seed`]).
const STATIONARY_STREAM: u64 = 1;
const LOOP_STREAM: u64 = 2;
const LOOP_PATTERN_STREAM: u64 = 3;
/// Simulated receivers' SBP sender.
const SENDER: u16 = 0x1001;

/// Standing still before the walk and after the return, seconds.
pub const SETTLE_S: f64 = 5.0;
/// The random pattern's targets lie within this distance of the start, metres.
pub const LOOP_RADIUS_M: f64 = 6.0;
/// The shortest leg of the pattern, metres.
const MIN_LEG_M: f64 = 1.0;
/// Pauses at each target, seconds.
const PAUSE_S: (f64, f64) = (0.5, 2.0);
/// Epoch period of the receivers, seconds.
const EPOCH_S: f64 = 0.1;

/// How Table 1 is measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1Config {
    /// Trials per profile and experiment.
    pub trials: usize,
    /// Length of each stationary trial, seconds.
    pub trial_s: f64,
    /// Estimates before this time of each stationary trial are left out, seconds. The paper's
    /// protocol leaves out none: the filter starts at the first fix with its own sigma, so its
    /// first estimates are already samples of the stationary error (leaving out the first
    /// epochs changes the pooled figures by under 0.2%).
    pub skip_s: f64,
    /// How long the loop-closure pattern walks before turning home, seconds.
    pub loop_walk_s: f64,
    pub seed: u64,
}

impl Table1Config {
    /// Five 5-minute trials, a minute of walking.
    pub fn paper(seed: u64) -> Self {
        Self {
            trials: 5,
            trial_s: 300.0,
            skip_s: 0.0,
            loop_walk_s: 60.0,
            seed,
        }
    }
}

/// A stationary wearer: standing at the origin, facing north-east.
fn standing() -> Motion {
    Motion::new(MotionScript::Standing, Vec3::zeros(), 45f64.to_radians())
}

/// The head-centre errors (estimate minus truth, ENU metres) of one stationary trial of
/// `duration_s` with receiver `seed`, leaving out the estimates before `skip_s`.
pub fn stationary_trial(
    profile: &NoiseProfile,
    seed: u64,
    duration_s: f64,
    skip_s: f64,
) -> Vec<Vec3> {
    let config = PiksiConfig::new(SENDER, profile.clone(), standing(), REPORT_ORIGIN, seed);
    run_pipeline(config, profile.name, duration_s)
        .iter()
        .filter(|e| e.sim_t_s >= skip_s - 1e-9)
        .map(Estimate::error_m)
        .collect()
}

/// `(north-east CEP95, altitude standard deviation)` of pooled errors, metres.
pub fn stationary_stats(errors_m: &[Vec3]) -> (f64, f64) {
    let radii: Vec<f64> = errors_m.iter().map(|e| e.x.hypot(e.y)).collect();
    let up: Vec<f64> = errors_m.iter().map(|e| e.z).collect();
    (cep95_m(&radii), std_dev(&up))
}

/// One loop-closure trial.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopClosure {
    /// When the start and return estimates were taken, seconds since the start.
    pub start_s: f64,
    pub return_s: f64,
    /// Targets walked to, the return included.
    pub legs: usize,
    /// Horizontal length of the walk, metres.
    pub path_length_m: f64,
    /// Distance between the true head centres at start and return (zero up to rounding).
    pub truth_gap_m: f64,
    /// Estimate at return minus estimate at start, ENU metres.
    pub error_m: Vec3,
}

impl LoopClosure {
    /// Distance error after loop closure, metres.
    pub fn distance_m(&self) -> f64 {
        self.error_m.norm()
    }

    /// Its north-east part, metres.
    pub fn horizontal_m(&self) -> f64 {
        self.error_m.x.hypot(self.error_m.y)
    }
}

/// A random point of the disc of `LOOP_RADIUS_M` about the start, at least `MIN_LEG_M` from
/// `from`.
fn next_target(rng: &mut Xoshiro256PlusPlus, start: &Vec3, from: &Vec3) -> MotionTarget {
    loop {
        let r = LOOP_RADIUS_M * rng.random::<f64>().sqrt();
        let bearing = std::f64::consts::TAU * rng.random::<f64>();
        let ground = start + Vec3::new(r * bearing.cos(), r * bearing.sin(), 0.0);
        if (ground - from).norm() >= MIN_LEG_M {
            let heading_rad = std::f64::consts::TAU * rng.random::<f64>();
            return MotionTarget {
                ground_m: ground,
                heading_rad,
            };
        }
    }
}

/// Advances a tracker in epoch steps, remembering the latest estimate.
struct Walker {
    tracker: SimulatedTracker,
    epoch: u64,
    latest: Option<Estimate>,
}

impl Walker {
    fn now_s(&self) -> f64 {
        self.epoch as f64 * EPOCH_S
    }

    fn step(&mut self) {
        self.epoch += 1;
        let t = self.now_s();
        if let Some(e) = self.tracker.advance_to(t).pop() {
            self.latest = Some(e);
        }
    }

    fn wait_s(&mut self, duration_s: f64) {
        let end = self.epoch + (duration_s / EPOCH_S).round() as u64;
        while self.epoch < end {
            self.step();
        }
    }

    /// Walk to `target`; returns when the wearer stands still there.
    fn walk_to(&mut self, target: MotionTarget) {
        self.tracker
            .set_target(target)
            .expect("the loop-closure wearer is interactive");
        let set_s = self.now_s();
        loop {
            self.step();
            let truth = self.tracker.truth(self.now_s());
            let still = truth.head_velocity_m_s.norm() < 1e-9
                && truth.angular_rate_body_rad_s.norm() < 1e-9;
            if still && self.now_s() > set_s + 0.5 {
                return;
            }
        }
    }

    fn latest(&self) -> Estimate {
        self.latest
            .clone()
            .expect("the receiver has produced epochs")
    }
}

/// One loop-closure trial of receiver `seed` whose pattern comes from `pattern_seed`.
pub fn loop_closure_trial(
    profile: &NoiseProfile,
    seed: u64,
    pattern_seed: u64,
    walk_s: f64,
) -> LoopClosure {
    let start_ground = Vec3::zeros();
    let start_heading = 45f64.to_radians();
    let motion = Motion::new(MotionScript::interactive(), start_ground, start_heading);
    let config = PiksiConfig::new(SENDER, profile.clone(), motion, REPORT_ORIGIN, seed);
    let mut walker = Walker {
        tracker: SimulatedTracker::new(config, profile.name),
        epoch: 0,
        latest: None,
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(pattern_seed);
    walker.tracker.advance_to(0.0);
    walker.wait_s(SETTLE_S);
    let start = walker.latest();
    let mut here = start_ground;
    let mut legs = 0;
    let mut path_length_m = 0.0;
    while walker.now_s() - start.sim_t_s < walk_s {
        let target = next_target(&mut rng, &start_ground, &here);
        walker.walk_to(target);
        path_length_m += (target.ground_m - here).norm();
        here = target.ground_m;
        legs += 1;
        let pause = PAUSE_S.0 + (PAUSE_S.1 - PAUSE_S.0) * rng.random::<f64>();
        walker.wait_s(pause);
    }
    walker.walk_to(MotionTarget {
        ground_m: start_ground,
        heading_rad: start_heading,
    });
    path_length_m += (start_ground - here).norm();
    legs += 1;
    walker.wait_s(SETTLE_S);
    let back = walker.latest();
    LoopClosure {
        start_s: start.sim_t_s,
        return_s: back.sim_t_s,
        legs,
        path_length_m,
        truth_gap_m: (back.truth.head_m - start.truth.head_m).norm(),
        error_m: back.state.position_m - start.state.position_m,
    }
}

/// Table 1 for one profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1Row {
    pub profile: Profile,
    /// The pooled stationary errors of every trial (ENU metres), trial by trial.
    pub stationary_errors_m: Vec<Vec3>,
    /// `(CEP95, altitude std)` of each stationary trial alone, metres.
    pub per_trial: Vec<(f64, f64)>,
    pub cep95_m: f64,
    pub altitude_std_m: f64,
    pub loops: Vec<LoopClosure>,
}

impl Table1Row {
    /// Mean distance error after loop closure, metres.
    pub fn loop_closure_m(&self) -> f64 {
        mean(
            &self
                .loops
                .iter()
                .map(LoopClosure::distance_m)
                .collect::<Vec<_>>(),
        )
    }

    /// Mean north-east part of it, metres.
    pub fn loop_closure_horizontal_m(&self) -> f64 {
        mean(
            &self
                .loops
                .iter()
                .map(LoopClosure::horizontal_m)
                .collect::<Vec<_>>(),
        )
    }
}

/// Both profiles' rows.
pub fn table1(config: &Table1Config) -> Vec<Table1Row> {
    Profile::BOTH
        .iter()
        .map(|&profile| table1_row(config, profile))
        .collect()
}

fn table1_row(config: &Table1Config, profile: Profile) -> Table1Row {
    let noise = profile.noise();
    let mut stationary_errors_m = Vec::new();
    let mut per_trial = Vec::new();
    let mut loops = Vec::new();
    for trial in 0..config.trials as u64 {
        let index = 2 * trial + profile.index();
        let seed = derived_seed(config.seed, STATIONARY_STREAM, index);
        let errors = stationary_trial(&noise, seed, config.trial_s, config.skip_s);
        per_trial.push(stationary_stats(&errors));
        stationary_errors_m.extend(errors);
        loops.push(loop_closure_trial(
            &noise,
            derived_seed(config.seed, LOOP_STREAM, index),
            // The same patterns for both profiles.
            derived_seed(config.seed, LOOP_PATTERN_STREAM, trial),
            config.loop_walk_s,
        ));
    }
    let (cep95_m, altitude_std_m) = stationary_stats(&stationary_errors_m);
    Table1Row {
        profile,
        stationary_errors_m,
        per_trial,
        cep95_m,
        altitude_std_m,
        loops,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_loop_comes_back_to_the_same_true_point() {
        let l = loop_closure_trial(&NoiseProfile::rtk(), 3, 4, 10.0);
        assert!(l.truth_gap_m < 1e-9, "{}", l.truth_gap_m);
        assert!(l.legs >= 2 && l.path_length_m > 2.0, "{l:?}");
        assert!(l.return_s - l.start_s >= 10.0 + SETTLE_S);
        assert!(l.distance_m() < 0.2, "{l:?}");
    }
}
