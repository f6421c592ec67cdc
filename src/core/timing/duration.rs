//! The duration of a move: the shortest `T` at which every sample keeps every time-dependent
//! vehicle and cinematic limit and the link-loss rule (exactly where a limit with a power law in
//! `T`, or the link-loss rule, binds; else to 0.5% by bisection), then stretched by the
//! director's pace factor; and the move sampled at a fixed rate.
//!
//! Every time-dependent limit (speeds, acceleration, tilt, thrust, body, yaw and gimbal rates)
//! only grows as `T` shrinks, since the derivatives scale as `T^-1`, `T^-2` and `T^-3`, so
//! feasibility is monotone in `T` and bisection finds the boundary. The link-loss rule
//! (`core::flight::link_loss`) slows a move too: each sample's drift-and-brake excursion walks
//! less of one fixed parabola, and a shorter stop, as `T` grows, so a plan that cannot keep its
//! excursions out of the spheres at the shortest flyable duration is slowed until it can. Each
//! sample's own shortest safe duration is found exactly (a closed form, or a fine bisection), so
//! where the rule binds it is found exactly at the search points, and the output samples between
//! them stretch it further by their own bounds where they need more. A move no duration up to an
//! //! hour makes keep every limit at every output sample is refused as too slow. The limits that
//! depend only on the path (gimbal pitch range, geofence) hold at every `T` or at none: they are
//! checked first and reported with where they fail.

use crate::core::flight::link_loss::{Setpoint, link_loss_usage, shortest_safe_duration_s};
use crate::core::flight::{LIMIT_COUNT, Limit, VehicleProfile, limit_usage};
use crate::core::timing::trajectory::{CameraMove, MoveGeometry, TrajectorySample};
use crate::core::transition::blend::BlendSubject;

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
/// The most the output samples stretch the duration in one step.
const MAX_STRETCH: f64 = 2.0;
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
pub fn commanded(mut s: TrajectorySample, profile: &VehicleProfile) -> TrajectorySample {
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

/// What every sample is checked against: the vehicle profile, and the safety spheres its
/// link-loss rest points must keep out of.
#[derive(Clone, Copy)]
struct Checks<'a> {
    profile: &'a VehicleProfile,
    subjects: &'a [BlendSubject],
}

impl Checks<'_> {
    fn usage(&self, s: &TrajectorySample) -> [(Limit, f64); LIMIT_COUNT] {
        limit_usage(&s.flight(), self.profile, self.subjects)
    }
}

/// The largest time-dependent usage over `points` at duration `t_s`, and its limit.
fn worst_scaled(points: &[MoveGeometry], t_s: f64, checks: Checks) -> (Limit, f64) {
    let mut worst = (Limit::HorizontalSpeed, 0.0);
    for g in points {
        let s = commanded(g.at_duration(t_s), checks.profile);
        for (limit, usage) in checks.usage(&s) {
            if limit.scales_with_time() && exceeds(usage, worst.1) {
                worst = (limit, usage);
            }
        }
    }
    worst
}

/// Each limit's largest use over `samples`, in `Limit::ALL` order.
fn peaks(samples: &[TrajectorySample], checks: Checks) -> Vec<(Limit, f64)> {
    let mut peak: Vec<(Limit, f64)> = Limit::ALL.iter().map(|l| (*l, 0.0)).collect();
    for s in samples {
        for (slot, (_, usage)) in peak.iter_mut().zip(checks.usage(s)) {
            if exceeds(usage, slot.1) {
                slot.1 = usage;
            }
        }
    }
    peak
}

/// [`path_limits`] and then [`peaks`] over the same samples, each sample's usage computed once.
fn checked_peaks(
    samples: &[TrajectorySample],
    duration_s: f64,
    checks: Checks,
) -> Result<Vec<(Limit, f64)>, TimingError> {
    let mut peak: Vec<(Limit, f64)> = Limit::ALL.iter().map(|l| (*l, 0.0)).collect();
    for s in samples {
        for (slot, (limit, usage)) in peak.iter_mut().zip(checks.usage(s)) {
            if !limit.scales_with_time() && exceeds(usage, 1.0 + PATH_LIMIT_TOLERANCE) {
                return Err(TimingError::PathLimit {
                    limit,
                    percent: 100.0 * s.t_s / duration_s,
                    usage,
                });
            }
            if exceeds(usage, slot.1) {
                slot.1 = usage;
            }
        }
    }
    Ok(peak)
}

/// The first sample (of a move lasting `duration_s`) that breaks a limit no duration changes.
fn path_limits(
    samples: &[TrajectorySample],
    duration_s: f64,
    checks: Checks,
) -> Result<(), TimingError> {
    // The link-loss rule scales with time: these checks need no spheres.
    let checks = Checks {
        subjects: &[],
        ..checks
    };
    for s in samples {
        for (limit, usage) in checks.usage(s) {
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

/// The time-dependent limit used most in `peak_usage`.
fn worst_of(peak_usage: &[(Limit, f64)]) -> Limit {
    let scaled = peak_usage.iter().filter(|(l, _)| l.scales_with_time());
    let worst = scaled.fold((Limit::HorizontalSpeed, f64::NEG_INFINITY), |a, b| {
        if exceeds(b.1, a.1) { *b } else { a }
    });
    worst.0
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

/// A sample's setpoint as it would be at `T = 1`, from the sample at `duration_s`.
fn setpoint_at_one_second(s: &TrajectorySample, duration_s: f64) -> Setpoint {
    Setpoint {
        position_m: s.look_from_m,
        velocity_m_s: s.velocity_m_s * duration_s,
        acceleration_m_s2: s.acceleration_m_s2 * (duration_s * duration_s),
    }
}

/// The longest of the link-loss rule's shortest safe durations over `samples` of a move timed at
/// `duration_s`, and at least `duration_s`.
fn link_loss_needs(samples: &[TrajectorySample], duration_s: f64, checks: Checks) -> f64 {
    samples.iter().fold(duration_s, |needed, s| {
        shortest_safe_duration_s(
            &setpoint_at_one_second(s, duration_s),
            &checks.profile.link,
            checks.subjects,
            needed,
        )
    })
}

/// The shortest duration (to `DURATION_PRECISION`) at which `points` keep every time-dependent
/// limit, and the limit that binds there; `None` when the move does not move at all.
///
/// The limits with exact power laws, and the link-loss rule, give a lower bound at once: at
/// `T = 1` a limit used `x` times over with power `p` needs `T >= x^(1/p)`, and each sample's
/// drift-and-brake excursion clears the spheres from `link_loss::shortest_safe_duration_s` on. Where
/// that bound is itself feasible it is the answer; otherwise tilt, thrust or body rate bind, and
/// bisection runs from it.
fn shortest(
    points: &[MoveGeometry],
    at_one_second: &[TrajectorySample],
    checks: Checks,
) -> Result<Option<(f64, Limit)>, TimingError> {
    let feasible = |t: f64| worst_scaled(points, t, checks).1 <= 1.0;
    if feasible(SHORTEST_DURATION_S) {
        return Ok(None);
    }
    let mut bound = (SHORTEST_DURATION_S, None);
    for s in at_one_second {
        for (limit, usage) in checks.usage(s) {
            if let Some(power) = exact_power(limit) {
                let needed = usage.powf(1.0 / power as f64);
                if needed > bound.0 {
                    bound = (needed, Some(limit));
                }
            }
        }
    }
    // The link-loss rule: while some sample's excursion breaks it at the bound so far, the worst
    // of them (most over at the bound) searches for its own shortest safe duration, which
    // becomes the bound. Usually one or two searches, not one per sample.
    let setpoints: Vec<Setpoint> = at_one_second
        .iter()
        .map(|s| setpoint_at_one_second(s, 1.0))
        .collect();
    loop {
        let worst = setpoints
            .iter()
            .map(|s| {
                let usage =
                    link_loss_usage(&s.slowed(bound.0), &checks.profile.link, checks.subjects);
                (s, if usage.is_nan() { f64::INFINITY } else { usage })
            })
            .filter(|(_, usage)| *usage > 1.0)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((s, _)) = worst else { break };
        let needed = shortest_safe_duration_s(s, &checks.profile.link, checks.subjects, bound.0);
        if needed.is_nan() || needed <= bound.0 {
            // No progress (rounding at the boundary): the bisection below takes it from here.
            break;
        }
        bound = (needed, Some(Limit::LinkLossRestPoint));
        if needed > LONGEST_DURATION_S {
            break;
        }
    }
    if let (t, Some(limit)) = bound {
        if t.is_nan() || t > LONGEST_DURATION_S {
            return Err(TimingError::TooSlow { limit });
        }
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
            let (limit, _) = worst_scaled(points, LONGEST_DURATION_S, checks);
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
    Ok(Some((hi, worst_scaled(points, hi, checks).0)))
}

/// Time `mv` for `profile`: the shortest flyable duration times the pace factor, sampled at
/// `rate_hz`. Every output sample keeps every limit, the link-loss rule around the move's own
/// subjects included.
pub fn time_move(
    mv: &CameraMove,
    profile: &VehicleProfile,
    rate_hz: f64,
) -> Result<TimedTrajectory, TimingError> {
    time_move_around(mv, profile, rate_hz, &mv.problem.subjects)
}

/// [`time_move`] with the link-loss rule kept around `subjects` instead of the move's own
/// subjects; with none, the rule never binds (the timing the vehicle limits alone give).
pub fn time_move_around(
    mv: &CameraMove,
    profile: &VehicleProfile,
    rate_hz: f64,
    subjects: &[BlendSubject],
) -> Result<TimedTrajectory, TimingError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(TimingError::BadRate(rate_hz));
    }
    let checks = Checks { profile, subjects };
    let points: Vec<MoveGeometry> = (0..=SEARCH_POINTS)
        .map(|i| mv.geometry(i as f64 / SEARCH_POINTS as f64))
        .collect();
    let at_one_second: Vec<TrajectorySample> = points
        .iter()
        .map(|g| commanded(g.at_duration(1.0), profile))
        .collect();
    path_limits(&at_one_second, 1.0, checks)?;
    let Some((mut shortest_s, binding)) = shortest(&points, &at_one_second, checks)? else {
        let samples = sample(mv, 0.0, rate_hz, profile);
        return Ok(TimedTrajectory {
            timing: Timing {
                shortest_duration_s: 0.0,
                duration_s: 0.0,
                pace_factor: profile.pace_factor,
                binding_limit: None,
                peak_usage: peaks(&samples, checks),
                gimbal_saturation_rad: saturation(&samples),
            },
            rate_hz,
            samples,
        });
    };
    // The output samples fall between the search points: stretch until they keep every limit,
    // both at the shortest duration itself (so it does not depend on the pace) and at the
    // paced one. Where a path passes close by a sphere the link-loss rule can peak sharply
    // between search points, so the stretch goes straight to what the output samples' own
    // closed forms ask, at most doubling at a time: stretched, the samples fall elsewhere, and a
    // sample that happened to land on a sharp peak need not set the duration.
    loop {
        let fastest = sample(mv, shortest_s, rate_hz, profile);
        let fastest_usage = checked_peaks(&fastest, shortest_s, checks)?;
        if !keeps_scaled(&fastest_usage) {
            if shortest_s >= LONGEST_DURATION_S {
                return Err(TimingError::TooSlow {
                    limit: worst_of(&fastest_usage),
                });
            }
            let needed_s = link_loss_needs(&fastest, shortest_s, checks) * (1.0 + 1e-12);
            shortest_s = needed_s.clamp(
                shortest_s * (1.0 + DURATION_PRECISION),
                shortest_s * MAX_STRETCH,
            );
            continue;
        }
        let duration_s = shortest_s * profile.pace_factor;
        let (samples, peak_usage) = if profile.pace_factor == 1.0 {
            (fastest, fastest_usage)
        } else {
            let samples = sample(mv, duration_s, rate_hz, profile);
            let usage = checked_peaks(&samples, duration_s, checks)?;
            (samples, usage)
        };
        if !keeps_scaled(&peak_usage) && duration_s > LONGEST_DURATION_S {
            return Err(TimingError::TooSlow {
                limit: worst_of(&peak_usage),
            });
        }
        if keeps_scaled(&peak_usage) {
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
