//! The duration of a move: the shortest `T` at which every sample keeps every time-dependent
//! vehicle and cinematic limit (exactly where a limit with a power law in `T` binds, else to
//! 0.5% by bisection), then stretched by the director's pace factor; and the move sampled at a
//! fixed rate.
//!
//! Every time-dependent limit (speeds, acceleration, tilt, thrust, body, yaw and gimbal rates)
//! only grows as `T` shrinks, since the derivatives scale as `T^-1`, `T^-2` and `T^-3`, so
//! feasibility is monotone in `T` and bisection finds the boundary. The limits that depend only
//! on the path (gimbal pitch range, geofence) hold at every `T` or at none: they are checked
//! first and reported with where they fail.

use crate::core::flight::{Limit, VehicleProfile, limit_usage};
use crate::core::timing::trajectory::{CameraMove, MoveGeometry, TrajectorySample};

/// Instants of the move checked during the search (the output samples are checked again).
pub const SEARCH_POINTS: usize = 256;
/// Relative precision of the shortest duration.
pub const DURATION_PRECISION: f64 = 0.005;
/// Default output rate, Hz.
pub const DEFAULT_RATE_HZ: f64 = 50.0;
/// The longest duration tried before a move is called unflyable, seconds.
const LONGEST_DURATION_S: f64 = 3600.0;
/// Slack on the path-only limits for rounding: a level camera's pitch computes as +-1e-17 rad,
/// right at the Solo gimbal's 0 deg stop.
const PATH_LIMIT_TOLERANCE: f64 = 1e-9;
/// How far past the gimbal's pitch range the view may ask for while the gimbal holds at its stop
/// (the frame then tilts by that much): 2 degrees. Moving the camera between two level shots
/// bows its height below the look-at line by up to about that, and the Solo gimbal stops at
/// exactly level. Farther than this, the move is not flyable.
pub const GIMBAL_SATURATION_MAX_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// Below this a move is treated as no move at all, seconds.
const SHORTEST_DURATION_S: f64 = 1e-3;

/// How long a move takes and what sets it.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    /// The shortest duration that keeps every limit, seconds.
    pub shortest_duration_s: f64,
    /// `shortest_duration_s` times the pace factor.
    pub duration_s: f64,
    pub pace_factor: f64,
    /// The limit closest to its bound at the shortest duration (`None` for a move that does not
    /// move at all).
    pub binding_limit: Option<Limit>,
    /// Each limit's largest use over the output samples at `duration_s`, in `Limit::ALL` order.
    pub peak_usage: Vec<(Limit, f64)>,
    /// The largest angle by which the view's pitch passed the gimbal's stop (held there), rad.
    pub gimbal_saturation_rad: f64,
}

/// A move in time, sampled at `rate_hz` from `t = 0` to `t = duration_s` (the last interval may
/// be shorter).
#[derive(Clone, Debug, PartialEq)]
pub struct TimedTrajectory {
    pub timing: Timing,
    pub rate_hz: f64,
    pub samples: Vec<TrajectorySample>,
}

/// Why a move cannot be flown.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TimingError {
    #[error(
        "the path breaks the {limit} limit at {percent:.0}% of the move (use {usage:.2}); no duration fixes that"
    )]
    PathLimit {
        limit: Limit,
        percent: f64,
        usage: f64,
    },
    #[error("the move breaks the {limit} limit even over {LONGEST_DURATION_S} s")]
    TooSlow { limit: Limit },
    #[error("rate must be a positive number of samples per second, got {0}")]
    BadRate(f64),
}

/// The sample as commanded: a view pitch past the gimbal's range by at most
/// [`GIMBAL_SATURATION_MAX_RAD`] is held at the stop (with zero rate).
fn commanded(mut s: TrajectorySample, profile: &VehicleProfile) -> TrajectorySample {
    let (lo, hi) = (profile.gimbal_pitch_min_rad, profile.gimbal_pitch_max_rad);
    let held = s.view_pitch_rad.clamp(lo, hi);
    if held != s.view_pitch_rad && (held - s.view_pitch_rad).abs() <= GIMBAL_SATURATION_MAX_RAD {
        s.gimbal_pitch_rad = held;
        s.gimbal_rate_rad_s = 0.0;
    }
    s
}

/// `usage > bound`, with NaN (a sample that cannot be evaluated) counting as over.
fn exceeds(usage: f64, bound: f64) -> bool {
    usage.is_nan() || usage > bound
}

/// The largest time-dependent usage over `points` at duration `t_s`, and its limit.
fn worst_scaled(points: &[MoveGeometry], t_s: f64, profile: &VehicleProfile) -> (Limit, f64) {
    let mut worst = (Limit::HorizontalSpeed, 0.0);
    for g in points {
        let s = commanded(g.at_duration(t_s), profile);
        for (limit, usage) in limit_usage(&s.flight(), profile) {
            if limit.scales_with_time() && exceeds(usage, worst.1) {
                worst = (limit, usage);
            }
        }
    }
    worst
}

/// Each limit's largest use over `samples`, in `Limit::ALL` order.
fn peaks(samples: &[TrajectorySample], profile: &VehicleProfile) -> Vec<(Limit, f64)> {
    let mut peak: Vec<(Limit, f64)> = Limit::ALL.iter().map(|l| (*l, 0.0)).collect();
    for s in samples {
        for (slot, (_, usage)) in peak.iter_mut().zip(limit_usage(&s.flight(), profile)) {
            if exceeds(usage, slot.1) {
                slot.1 = usage;
            }
        }
    }
    peak
}

/// The first sample (of a move lasting `duration_s`) that breaks a limit no duration changes.
fn path_limits(
    samples: &[TrajectorySample],
    duration_s: f64,
    profile: &VehicleProfile,
) -> Result<(), TimingError> {
    for s in samples {
        for (limit, usage) in limit_usage(&s.flight(), profile) {
            if !limit.scales_with_time() && exceeds(usage, 1.0 + PATH_LIMIT_TOLERANCE) {
                return Err(TimingError::PathLimit {
                    limit,
                    percent: 100.0 * s.t_s / duration_s,
                    usage,
                });
            }
        }
    }
    Ok(())
}

/// Whether every time-dependent limit is kept (the others are checked by `path_limits`).
fn keeps_scaled(peak_usage: &[(Limit, f64)]) -> bool {
    peak_usage
        .iter()
        .all(|(l, u)| *u <= 1.0 || !l.scales_with_time())
}

/// The move's samples, as commanded for `profile`, at `rate_hz` over `duration_s`.
pub fn sample(
    mv: &CameraMove,
    duration_s: f64,
    rate_hz: f64,
    profile: &VehicleProfile,
) -> Vec<TrajectorySample> {
    let intervals = (duration_s * rate_hz).ceil().max(0.0) as usize;
    if intervals == 0 {
        return vec![commanded(mv.geometry(1.0).at_duration(0.0), profile)];
    }
    (0..=intervals)
        .map(|i| {
            let t = (i as f64 / rate_hz).min(duration_s);
            commanded(mv.geometry(t / duration_s).at_duration(duration_s), profile)
        })
        .collect()
}

fn saturation(samples: &[TrajectorySample]) -> f64 {
    samples
        .iter()
        .map(|s| (s.view_pitch_rad - s.gimbal_pitch_rad).abs())
        .fold(0.0, f64::max)
}

/// The power of `1 / T` a limit's usage scales with exactly, where it does: speeds and the yaw
/// and gimbal rates are first derivatives, the acceleration a second. (Tilt, thrust and body
/// rate mix in gravity and drag, so they only grow monotonically.)
fn exact_power(limit: Limit) -> Option<i32> {
    match limit {
        Limit::HorizontalSpeed
        | Limit::ClimbRate
        | Limit::DescentRate
        | Limit::YawRate
        | Limit::GimbalRate
        | Limit::CinematicYawRate
        | Limit::CinematicGimbalRate => Some(1),
        Limit::Acceleration => Some(2),
        _ => None,
    }
}

/// The shortest duration (to `DURATION_PRECISION`) at which `points` keep every time-dependent
/// limit, and the limit that binds there; `None` when the move does not move at all.
///
/// The limits with exact power laws give a lower bound at once: at `T = 1` a limit used `x`
/// times over with power `p` needs `T >= x^(1/p)`. Where that bound is itself feasible it is the
/// answer; otherwise tilt, thrust or body rate bind, and bisection runs from it.
fn shortest(
    points: &[MoveGeometry],
    at_one_second: &[TrajectorySample],
    profile: &VehicleProfile,
) -> Result<Option<(f64, Limit)>, TimingError> {
    let feasible = |t: f64| worst_scaled(points, t, profile).1 <= 1.0;
    if feasible(SHORTEST_DURATION_S) {
        return Ok(None);
    }
    let mut bound = (SHORTEST_DURATION_S, None);
    for s in at_one_second {
        for (limit, usage) in limit_usage(&s.flight(), profile) {
            if let Some(power) = exact_power(limit) {
                let needed = usage.powf(1.0 / power as f64);
                if needed > bound.0 {
                    bound = (needed, Some(limit));
                }
            }
        }
    }
    if let (t, Some(limit)) = bound {
        // A hair over, so rounding cannot read the binding limit's exact 1 as above it.
        let t = t * (1.0 + 1e-12);
        if feasible(t) {
            return Ok(Some((t, limit)));
        }
    }
    let mut lo = bound.0;
    let mut hi = 2.0 * lo;
    while !feasible(hi) {
        lo = hi;
        hi *= 2.0;
        if hi > LONGEST_DURATION_S {
            let (limit, _) = worst_scaled(points, LONGEST_DURATION_S, profile);
            return Err(TimingError::TooSlow { limit });
        }
    }
    while hi / lo > 1.0 + DURATION_PRECISION {
        let mid = (lo * hi).sqrt();
        if feasible(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some((hi, worst_scaled(points, hi, profile).0)))
}

/// Time `mv` for `profile`: the shortest flyable duration times the pace factor, sampled at
/// `rate_hz`. Every output sample keeps every limit.
pub fn time_move(
    mv: &CameraMove,
    profile: &VehicleProfile,
    rate_hz: f64,
) -> Result<TimedTrajectory, TimingError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(TimingError::BadRate(rate_hz));
    }
    let points: Vec<MoveGeometry> = (0..=SEARCH_POINTS)
        .map(|i| mv.geometry(i as f64 / SEARCH_POINTS as f64))
        .collect();
    let at_one_second: Vec<TrajectorySample> = points
        .iter()
        .map(|g| commanded(g.at_duration(1.0), profile))
        .collect();
    path_limits(&at_one_second, 1.0, profile)?;
    let Some((mut shortest_s, binding)) = shortest(&points, &at_one_second, profile)? else {
        let samples = sample(mv, 0.0, rate_hz, profile);
        return Ok(TimedTrajectory {
            timing: Timing {
                shortest_duration_s: 0.0,
                duration_s: 0.0,
                pace_factor: profile.pace_factor,
                binding_limit: None,
                peak_usage: peaks(&samples, profile),
                gimbal_saturation_rad: saturation(&samples),
            },
            rate_hz,
            samples,
        });
    };
    // The output samples fall between the search points: stretch until they keep every limit,
    // both at the shortest duration itself (so it does not depend on the pace) and at the
    // paced one.
    loop {
        let fastest = sample(mv, shortest_s, rate_hz, profile);
        path_limits(&fastest, shortest_s, profile)?;
        if !keeps_scaled(&peaks(&fastest, profile)) && shortest_s < LONGEST_DURATION_S {
            shortest_s *= 1.0 + DURATION_PRECISION;
            continue;
        }
        let duration_s = shortest_s * profile.pace_factor;
        let samples = if profile.pace_factor == 1.0 {
            fastest
        } else {
            sample(mv, duration_s, rate_hz, profile)
        };
        path_limits(&samples, duration_s, profile)?;
        let peak_usage = peaks(&samples, profile);
        if keeps_scaled(&peak_usage) || duration_s > LONGEST_DURATION_S {
            return Ok(TimedTrajectory {
                timing: Timing {
                    shortest_duration_s: shortest_s,
                    duration_s,
                    pace_factor: profile.pace_factor,
                    binding_limit: Some(binding),
                    peak_usage,
                    gimbal_saturation_rad: saturation(&samples),
                },
                rate_hz,
                samples,
            });
        }
        shortest_s *= 1.0 + DURATION_PRECISION;
    }
}
