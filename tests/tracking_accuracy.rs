//! The simulator and the tracking filter together reproduce the paper's Table 1 (north-east
//! CEP95 and altitude standard deviation of the filtered head centre, both profiles) on a few
//! seconds of data each: many short seeded stationary trials, pooled. Every trial's error
//! processes start from their stationary distribution (the simulator's design), so the pooled
//! errors have the ensemble statistics that five 5-minute field trials estimate.

use cinepilot::report::tracking::{Profile, derived_seed, stationary_stats, stationary_trial};

/// Trials per profile, and each one's length, seconds.
const TRIALS: u64 = 300;
const TRIAL_S: f64 = 3.0;
/// No epoch is left out: the filter's start needs no skip. It starts at the first fix with that
/// fix's own sigma, which is already a sample of the stationary error, and the receiver's
/// velocity fixes pin its velocity within an epoch; leaving out the first two epochs of each
/// trial changed the pooled figures by under 0.2% when tried.
const SKIP_S: f64 = 0.0;

/// `(CEP95, altitude std)` of `profile` pooled over the trials, metres.
fn pooled(profile: Profile) -> (f64, f64, usize) {
    let noise = profile.noise();
    let mut errors = Vec::new();
    for trial in 0..TRIALS {
        let seed = derived_seed(20_260_101, 7 + profile as u64, trial);
        errors.extend(stationary_trial(&noise, seed, TRIAL_S, SKIP_S));
    }
    let (cep95, std) = stationary_stats(&errors);
    (cep95, std, errors.len())
}

fn check(profile: Profile) {
    let (cep95, altitude_std, n) = pooled(profile);
    let paper = profile.paper();
    eprintln!(
        "{}: CEP95 {cep95:.4} m (paper {}), altitude std {altitude_std:.4} m (paper {}), {n} estimates",
        profile.name(),
        paper.cep95_m,
        paper.altitude_std_m
    );
    assert!(n as u64 >= TRIALS * 25, "{n} estimates");
    let within = |ours: f64, theirs: f64| (ours / theirs - 1.0).abs() < 0.20;
    assert!(
        within(cep95, paper.cep95_m),
        "{}: CEP95 {cep95} against the paper's {}",
        profile.name(),
        paper.cep95_m
    );
    assert!(
        within(altitude_std, paper.altitude_std_m),
        "{}: altitude std {altitude_std} against the paper's {}",
        profile.name(),
        paper.altitude_std_m
    );
}

#[test]
fn rtk_reproduces_table_1_within_20_percent() {
    check(Profile::Rtk);
}

#[test]
fn conventional_reproduces_table_1_within_20_percent() {
    check(Profile::Conventional);
}
