//! The vehicle profile (DESIGN section 6): the limits a camera trajectory must keep, their names,
//! and how much of each limit one trajectory sample uses.
//!
//! Owns: [`VehicleProfile`] and its invariants ([`VehicleProfile::validate`]), including those of
//! its [`LinkProfile`] (`link_profile`: how the console streams to the vehicle and what the vehicle does when the
//! stream stops), the closed list of limits ([`Limit`]), and [`limit_usage`], the per-sample
//! check. A trajectory is flyable only if every sample keeps every limit, i.e. every usage is at
//! most 1.
//!
//! Usage is a ratio, value / limit, for every limit with a maximum. The limits that bound a range
//! from below or form a two-sided band are defined so that "at most 1 keeps it" still holds:
//!
//! - thrust-to-weight minimum: `min / value` (infinite at zero thrust);
//! - gimbal pitch and altitude bands `[lo, hi]`: the upper side uses `1 + (value - hi) / span` and
//!   the lower side `1 + (lo - value) / span`, with `span = hi - lo`. Each reads 0 at the far end
//!   of the band and 1 at its own end, and stays well-behaved when a bound is 0 (the Solo gimbal's
//!   level limit) or negative. A side reads below 0 only when the opposite side is broken.
//!
//! - link-loss rest point: the drift-and-brake excursion's reach over its reach plus its
//!   clearance to the spheres (see [`super::link_loss`]); the one limit that also needs the
//!   subjects' safety spheres.
//!
//! A sample with a NaN anywhere reads as infinitely over the limits it touches, never as within.
//!
//! Pure: the profile is plain data in SI units and radians; the file that holds it, in degrees,
//! is `files::vehicle_file`'s.

use std::fmt;

use crate::core::flight::flatness::{Effort, FlatOutput, effort};
use crate::core::flight::link_loss::{Excursion, Setpoint, abort_stop_m, link_loss_usage};
use crate::core::flight::link_profile::{ARDUCOPTER_MIN_GUID_TIMEOUT_S, LinkProfile};
use crate::core::flight::live_params::LiveParams;
use crate::core::geometry::{Vec3, horizontal};
use crate::core::transition::blend::BlendSubject;

/// The share of its room to the fence that the plan lets a stop run (see
/// [`Geofence::stop_usage`]): a third is left for what the vehicle lags its plan, in position
/// and in speed, since the guard judges the vehicle's own stop.
pub const STOP_ROOM_SHARE: f64 = 2.0 / 3.0;

/// Where the vehicle may be: altitudes above, and horizontal distance from, the ENU origin (the
/// RTK base station).
#[derive(Clone, Debug, PartialEq)]
pub struct Geofence {
    pub min_altitude_m: f64,
    pub max_altitude_m: f64,
    /// Horizontal distance from the base station.
    pub max_distance_m: f64,
}

impl Geofence {
    /// What `position_m` (ENU around the base station) breaks, if anything: the altitude band
    /// or the distance.
    pub fn breach(&self, position_m: &Vec3) -> Option<String> {
        let z = position_m.z;
        if z.is_nan() || z < self.min_altitude_m {
            return Some(format!(
                "{z:.2} m up, below the {} m floor",
                self.min_altitude_m
            ));
        }
        if z > self.max_altitude_m {
            return Some(format!(
                "{z:.1} m up, above the {} m ceiling",
                self.max_altitude_m
            ));
        }
        let out_m = horizontal(position_m).norm();
        if out_m.is_nan() || out_m > self.max_distance_m {
            return Some(format!(
                "{out_m:.1} m from the base station, beyond {} m",
                self.max_distance_m
            ));
        }
        None
    }

    /// How much of its room to the fence a stop from `position_m` to `stop_m` uses, as
    /// [`limit_usage`] counts it (at most 1 keeps it): its run towards the floor, the ceiling
    /// or the distance limit over [`STOP_ROOM_SHARE`] of the room the position has there. The
    /// geofence guard trips where the vehicle's own BRAKE stop would leave the fence, so the
    /// plan's stops keep the rest of the room for what the vehicle lags its plan. Infinite for
    /// a position on or outside the fence that a stop runs further out, or NaN input.
    pub fn stop_usage(&self, position_m: &Vec3, stop_m: &Vec3) -> f64 {
        let down = (position_m.z - stop_m.z, position_m.z - self.min_altitude_m);
        let up = (stop_m.z - position_m.z, self.max_altitude_m - position_m.z);
        let out_m = horizontal(position_m).norm();
        let outward = (
            horizontal(stop_m).norm() - out_m,
            self.max_distance_m - out_m,
        );
        [down, up, outward]
            .into_iter()
            .map(|(run_m, room_m)| {
                if run_m.is_nan() || room_m.is_nan() {
                    f64::INFINITY
                } else if run_m <= 0.0 {
                    0.0
                } else if room_m <= 0.0 {
                    f64::INFINITY
                } else {
                    run_m / (STOP_ROOM_SHARE * room_m)
                }
            })
            .fold(0.0, f64::max)
    }
}

/// Limits for comfortable footage: tighter than what the hardware can do.
#[derive(Clone, Debug, PartialEq)]
pub struct CinematicLimits {
    pub max_camera_yaw_rate_rad_s: f64,
    pub max_gimbal_rate_rad_s: f64,
}

/// Whether a move is filmed, and so which limits time it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MovePace {
    /// Footage: the cinematic limits bind as well as the vehicle's.
    #[default]
    Filmed,
    /// A move that is not filmed (getting into position, the first move after take-off): the
    /// camera's pan and tilt may go as fast as the vehicle and the gimbal can turn. Every other
    /// limit, the link-loss rule and the geofence stay as they are.
    Repositioning,
}

impl MovePace {
    pub fn as_str(self) -> &'static str {
        match self {
            MovePace::Filmed => "filmed",
            MovePace::Repositioning => "repositioning",
        }
    }
}

/// Everything the planner must know about the vehicle it plans for.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleProfile {
    pub name: String,
    pub max_horizontal_speed_m_s: f64,
    pub max_climb_rate_m_s: f64,
    /// A positive number: the fastest the vehicle may sink.
    pub max_descent_rate_m_s: f64,
    /// On `|p''|`, the commanded acceleration (tilt is limited separately).
    pub max_acceleration_m_s2: f64,
    pub max_tilt_rad: f64,
    pub thrust_to_weight_min: f64,
    pub thrust_to_weight_max: f64,
    /// Roll/pitch rate, from the flatness map.
    pub max_body_rate_rad_s: f64,
    pub max_yaw_rate_rad_s: f64,
    /// The camera's world pitch; negative looks down.
    pub gimbal_pitch_min_rad: f64,
    pub gimbal_pitch_max_rad: f64,
    pub max_gimbal_rate_rad_s: f64,
    /// Linear drag per second, `k` in `a_T = p'' + g z + k p'`; 0 allowed.
    pub drag_per_s: f64,
    pub geofence: Geofence,
    pub cinematic: CinematicLimits,
    /// At least 1: the director's multiplier on the shortest flyable duration.
    pub pace_factor: f64,
    pub link: LinkProfile,
    /// How live shots follow moving subjects.
    pub live: LiveParams,
}

/// One limit of a [`VehicleProfile`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Limit {
    HorizontalSpeed,
    ClimbRate,
    DescentRate,
    Acceleration,
    Tilt,
    ThrustToWeightMax,
    ThrustToWeightMin,
    BodyRate,
    YawRate,
    GimbalPitchMin,
    GimbalPitchMax,
    GimbalRate,
    CinematicYawRate,
    CinematicGimbalRate,
    MinAltitude,
    MaxAltitude,
    MaxDistance,
    /// Where the vehicle would come to rest if the setpoint stream died at this sample (drifting
    /// for the timeout, then braking) must stay outside every subject's safety sphere, all the
    /// way there.
    LinkLossRestPoint,
    /// Where the vehicle would stop if the director aborted at this sample (BRAKE's run along
    /// the velocity) or the stream died (the link-loss rest point) must be inside the geofence:
    /// the geofence guard stops the stream where BRAKE would stop outside it.
    StopInsideFence,
}

/// How many limits there are.
pub const LIMIT_COUNT: usize = 19;

impl Limit {
    pub const ALL: [Limit; LIMIT_COUNT] = [
        Limit::HorizontalSpeed,
        Limit::ClimbRate,
        Limit::DescentRate,
        Limit::Acceleration,
        Limit::Tilt,
        Limit::ThrustToWeightMax,
        Limit::ThrustToWeightMin,
        Limit::BodyRate,
        Limit::YawRate,
        Limit::GimbalPitchMin,
        Limit::GimbalPitchMax,
        Limit::GimbalRate,
        Limit::CinematicYawRate,
        Limit::CinematicGimbalRate,
        Limit::MinAltitude,
        Limit::MaxAltitude,
        Limit::MaxDistance,
        Limit::LinkLossRestPoint,
        Limit::StopInsideFence,
    ];

    /// The snake_case name used in reports and output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Limit::HorizontalSpeed => "horizontal_speed",
            Limit::ClimbRate => "climb_rate",
            Limit::DescentRate => "descent_rate",
            Limit::Acceleration => "acceleration",
            Limit::Tilt => "tilt",
            Limit::ThrustToWeightMax => "thrust_to_weight_max",
            Limit::ThrustToWeightMin => "thrust_to_weight_min",
            Limit::BodyRate => "body_rate",
            Limit::YawRate => "yaw_rate",
            Limit::GimbalPitchMin => "gimbal_pitch_min",
            Limit::GimbalPitchMax => "gimbal_pitch_max",
            Limit::GimbalRate => "gimbal_rate",
            Limit::CinematicYawRate => "cinematic_yaw_rate",
            Limit::CinematicGimbalRate => "cinematic_gimbal_rate",
            Limit::MinAltitude => "min_altitude",
            Limit::MaxAltitude => "max_altitude",
            Limit::MaxDistance => "max_distance",
            Limit::LinkLossRestPoint => "link_loss_rest_point",
            Limit::StopInsideFence => "stop_inside_fence",
        }
    }

    /// Whether flying the same path more slowly changes this limit's usage. False for the gimbal
    /// pitch range and the geofence: they depend only on where the path goes. (The link-loss
    /// rest point scales: slower, it comes nearer the path.)
    pub fn scales_with_time(self) -> bool {
        !matches!(
            self,
            Limit::GimbalPitchMin
                | Limit::GimbalPitchMax
                | Limit::MinAltitude
                | Limit::MaxAltitude
                | Limit::MaxDistance
        )
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One instant of a timed camera trajectory, as the limit check sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightSample {
    pub position_m: Vec3,
    pub flat: FlatOutput,
    pub yaw_rate_rad_s: f64,
    /// The camera's world pitch; negative looks down.
    pub gimbal_pitch_rad: f64,
    pub gimbal_rate_rad_s: f64,
}

/// `value / limit`; NaN reads as infinitely over the limit.
fn ratio(value: f64, limit: f64) -> f64 {
    let r = value / limit;
    if r.is_nan() { f64::INFINITY } else { r }
}

/// `min / value` for a lower bound on a non-negative value: above 1 exactly when `value < min`,
/// infinite at zero.
fn inverse_ratio(value: f64, min: f64) -> f64 {
    if value > 0.0 {
        min / value
    } else {
        f64::INFINITY
    }
}

/// Usage of each side of the band `[lo, hi]` by `value`, as `(lower side, upper side)`; see the
/// module documentation.
fn band_usage(value: f64, lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    (
        ratio(span + lo - value, span),
        ratio(span + value - hi, span),
    )
}

/// Each limit's use at one sample: at most 1 keeps it. In [`Limit::ALL`] order. `subjects` are
/// the safety spheres the link-loss rest point must keep out of (none: that limit reads 0).
pub fn limit_usage(
    sample: &FlightSample,
    profile: &VehicleProfile,
    subjects: &[BlendSubject],
) -> [(Limit, f64); LIMIT_COUNT] {
    let Effort {
        tilt_rad,
        thrust_to_weight,
        body_rate_rad_s,
        ..
    } = effort(&sample.flat, profile.drag_per_s);
    let velocity = &sample.flat.velocity_m_s;
    let position = &sample.position_m;
    let fence = &profile.geofence;
    let setpoint = Setpoint {
        position_m: *position,
        velocity_m_s: *velocity,
        acceleration_m_s2: sample.flat.acceleration_m_s2,
    };
    let (pitch_low, pitch_high) = band_usage(
        sample.gimbal_pitch_rad,
        profile.gimbal_pitch_min_rad,
        profile.gimbal_pitch_max_rad,
    );
    let (altitude_low, altitude_high) =
        band_usage(position.z, fence.min_altitude_m, fence.max_altitude_m);
    // Where abort-and-hold's BRAKE and the link-loss excursion would stop the vehicle.
    let stop_inside_fence = f64::max(
        fence.stop_usage(position, &abort_stop_m(&setpoint, &profile.link).1),
        fence.stop_usage(
            position,
            &Excursion::new(&setpoint, &profile.link).rest_point_m(),
        ),
    );
    let yaw_rate = sample.yaw_rate_rad_s.abs();
    let gimbal_rate = sample.gimbal_rate_rad_s.abs();
    [
        (
            Limit::HorizontalSpeed,
            ratio(
                horizontal(velocity).norm(),
                profile.max_horizontal_speed_m_s,
            ),
        ),
        (
            Limit::ClimbRate,
            ratio(velocity.z.max(0.0), profile.max_climb_rate_m_s),
        ),
        (
            Limit::DescentRate,
            ratio((-velocity.z).max(0.0), profile.max_descent_rate_m_s),
        ),
        (
            Limit::Acceleration,
            ratio(
                sample.flat.acceleration_m_s2.norm(),
                profile.max_acceleration_m_s2,
            ),
        ),
        (Limit::Tilt, ratio(tilt_rad, profile.max_tilt_rad)),
        (
            Limit::ThrustToWeightMax,
            ratio(thrust_to_weight, profile.thrust_to_weight_max),
        ),
        (
            Limit::ThrustToWeightMin,
            inverse_ratio(thrust_to_weight, profile.thrust_to_weight_min),
        ),
        (
            Limit::BodyRate,
            ratio(body_rate_rad_s, profile.max_body_rate_rad_s),
        ),
        (Limit::YawRate, ratio(yaw_rate, profile.max_yaw_rate_rad_s)),
        (Limit::GimbalPitchMin, pitch_low),
        (Limit::GimbalPitchMax, pitch_high),
        (
            Limit::GimbalRate,
            ratio(gimbal_rate, profile.max_gimbal_rate_rad_s),
        ),
        (
            Limit::CinematicYawRate,
            ratio(yaw_rate, profile.cinematic.max_camera_yaw_rate_rad_s),
        ),
        (
            Limit::CinematicGimbalRate,
            ratio(gimbal_rate, profile.cinematic.max_gimbal_rate_rad_s),
        ),
        (Limit::MinAltitude, altitude_low),
        (Limit::MaxAltitude, altitude_high),
        (
            Limit::MaxDistance,
            ratio(horizontal(position).norm(), fence.max_distance_m),
        ),
        (
            Limit::LinkLossRestPoint,
            link_loss_usage(&setpoint, &profile.link, subjects),
        ),
        (Limit::StopInsideFence, stop_inside_fence),
    ]
}

/// A profile that breaks an invariant: the field as the vehicle file names it, and the problem.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct InvalidVehicle {
    /// The vehicle file's name for the field, dotted into tables: `geofence.max_altitude_m`.
    pub field: &'static str,
    pub problem: String,
}

fn invalid(field: &'static str, problem: impl Into<String>) -> InvalidVehicle {
    InvalidVehicle {
        field,
        problem: problem.into(),
    }
}

/// How a field is written in the vehicle file: angles in degrees, everything else as stored.
#[derive(Clone, Copy)]
enum FileUnit {
    Stored,
    Degrees,
}

/// One numeric field, in the profile's units, with its file name and unit for messages.
#[derive(Clone, Copy)]
struct Field {
    name: &'static str,
    value: f64,
    unit: FileUnit,
}

impl Field {
    fn stored(name: &'static str, value: f64) -> Self {
        Self {
            name,
            value,
            unit: FileUnit::Stored,
        }
    }

    fn degrees(name: &'static str, value_rad: f64) -> Self {
        Self {
            name,
            value: value_rad,
            unit: FileUnit::Degrees,
        }
    }

    /// The value as the file writes it.
    fn in_file_units(self) -> f64 {
        match self.unit {
            FileUnit::Stored => self.value,
            FileUnit::Degrees => self.value.to_degrees(),
        }
    }

    fn require(self, ok: bool, what: &str) -> Result<(), InvalidVehicle> {
        if ok {
            Ok(())
        } else {
            Err(invalid(
                self.name,
                format!("must be {what}, got {}", self.in_file_units()),
            ))
        }
    }

    fn finite(self) -> Result<(), InvalidVehicle> {
        self.require(self.value.is_finite(), "a finite number")
    }

    fn positive(self) -> Result<(), InvalidVehicle> {
        self.finite()?;
        self.require(self.value > 0.0, "positive")
    }
}

impl VehicleProfile {
    /// The profile that times a move at `pace`: this one for a filmed move; for repositioning,
    /// this one with its cinematic limits (which exist for the footage) relaxed to the vehicle's
    /// yaw rate and the gimbal's slew rate. The speeds, tilt, thrust and body rate, the
    /// physical yaw and gimbal rates, the pace factor, the geofence and the link are unchanged.
    pub fn paced(&self, pace: MovePace) -> VehicleProfile {
        let mut profile = self.clone();
        if pace == MovePace::Repositioning {
            profile.cinematic = CinematicLimits {
                max_camera_yaw_rate_rad_s: self.max_yaw_rate_rad_s,
                max_gimbal_rate_rad_s: self.max_gimbal_rate_rad_s,
            };
        }
        profile
    }
}

/// The largest gimbal pitch magnitude that names a direction: straight down or straight up.
const GIMBAL_PITCH_BOUND_RAD: f64 = std::f64::consts::FRAC_PI_2;

impl VehicleProfile {
    /// Every limit finite and positive; `thrust_to_weight_min < 1 < thrust_to_weight_max`;
    /// gimbal pitch `min < max` within +-90 degrees; `min_altitude < max_altitude` (the minimum
    /// may be zero or negative: the base station can stand above the ground flown over); drag
    /// at least 0; pace factor at least 1; the link's timeout at least 0, its braking deceleration
    /// positive, and its setpoint rate positive with at least two setpoints per timeout (ArduCopter's
    /// 0.1 s floor where the timeout is shorter), so that one lost setpoint does not stop the
    /// vehicle.
    pub fn validate(&self) -> Result<(), InvalidVehicle> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", "must not be empty"));
        }
        for field in self.positive_limits() {
            field.positive()?;
        }
        self.validate_thrust_range()?;
        self.validate_gimbal_range()?;
        self.validate_altitude_band()?;
        let drag = Field::stored("drag_per_s", self.drag_per_s);
        drag.finite()?;
        drag.require(self.drag_per_s >= 0.0, "at least 0")?;
        let pace = Field::stored("pace_factor", self.pace_factor);
        pace.finite()?;
        pace.require(self.pace_factor >= 1.0, "at least 1")?;
        self.live
            .check()
            .map_err(|(field, problem)| invalid(field, problem))?;
        self.validate_link()
    }

    fn validate_link(&self) -> Result<(), InvalidVehicle> {
        let link = &self.link;
        let timeout = Field::stored("link.guid_timeout_s", link.guid_timeout_s);
        timeout.finite()?;
        timeout.require(link.guid_timeout_s >= 0.0, "at least 0")?;
        Field::stored("link.brake_deceleration_m_s2", link.brake_deceleration_m_s2).positive()?;
        Field::stored(
            "link.brake_mode_time_constant_s",
            link.brake_mode_time_constant_s,
        )
        .positive()?;
        Field::stored(
            "link.brake_mode_lean_decel_m_s2",
            link.brake_mode_lean_decel_m_s2,
        )
        .positive()?;
        let rate = Field::stored("link.setpoint_rate_hz", link.setpoint_rate_hz);
        rate.positive()?;
        let timeout_s = link.guid_timeout_s.max(ARDUCOPTER_MIN_GUID_TIMEOUT_S);
        rate.require(
            link.setpoint_rate_hz * timeout_s >= 2.0,
            &format!(
                "at least 2 per timeout of {timeout_s} s ({} Hz), so one lost setpoint does not \
                 stop the vehicle",
                2.0 / timeout_s
            ),
        )
    }

    fn positive_limits(&self) -> [Field; 13] {
        [
            Field::stored("max_horizontal_speed_m_s", self.max_horizontal_speed_m_s),
            Field::stored("max_climb_rate_m_s", self.max_climb_rate_m_s),
            Field::stored("max_descent_rate_m_s", self.max_descent_rate_m_s),
            Field::stored("max_acceleration_m_s2", self.max_acceleration_m_s2),
            Field::degrees("max_tilt_deg", self.max_tilt_rad),
            Field::stored("thrust_to_weight_min", self.thrust_to_weight_min),
            Field::stored("thrust_to_weight_max", self.thrust_to_weight_max),
            Field::degrees("max_body_rate_deg_s", self.max_body_rate_rad_s),
            Field::degrees("max_yaw_rate_deg_s", self.max_yaw_rate_rad_s),
            Field::degrees("max_gimbal_rate_deg_s", self.max_gimbal_rate_rad_s),
            Field::stored("geofence.max_distance_m", self.geofence.max_distance_m),
            Field::degrees(
                "cinematic.max_camera_yaw_rate_deg_s",
                self.cinematic.max_camera_yaw_rate_rad_s,
            ),
            Field::degrees(
                "cinematic.max_gimbal_rate_deg_s",
                self.cinematic.max_gimbal_rate_rad_s,
            ),
        ]
    }

    fn validate_thrust_range(&self) -> Result<(), InvalidVehicle> {
        Field::stored("thrust_to_weight_min", self.thrust_to_weight_min).require(
            self.thrust_to_weight_min < 1.0,
            "below 1 (the vehicle must be able to hover)",
        )?;
        Field::stored("thrust_to_weight_max", self.thrust_to_weight_max).require(
            self.thrust_to_weight_max > 1.0,
            "above 1 (the vehicle must be able to hover)",
        )
    }

    fn validate_gimbal_range(&self) -> Result<(), InvalidVehicle> {
        let min = Field::degrees("gimbal_pitch_min_deg", self.gimbal_pitch_min_rad);
        let max = Field::degrees("gimbal_pitch_max_deg", self.gimbal_pitch_max_rad);
        for field in [min, max] {
            field.finite()?;
            field.require(
                field.value.abs() <= GIMBAL_PITCH_BOUND_RAD,
                "within -90..90 degrees",
            )?;
        }
        max.require(
            self.gimbal_pitch_max_rad > self.gimbal_pitch_min_rad,
            "above gimbal_pitch_min_deg",
        )
    }

    fn validate_altitude_band(&self) -> Result<(), InvalidVehicle> {
        let min = Field::stored("geofence.min_altitude_m", self.geofence.min_altitude_m);
        let max = Field::stored("geofence.max_altitude_m", self.geofence.max_altitude_m);
        min.finite()?;
        max.positive()?;
        max.require(
            self.geofence.max_altitude_m > self.geofence.min_altitude_m,
            "above geofence.min_altitude_m",
        )
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_geofence_names_what_a_position_breaks() {
        let fence = Geofence {
            min_altitude_m: 0.5,
            max_altitude_m: 120.0,
            max_distance_m: 300.0,
        };
        assert_eq!(fence.breach(&Vec3::new(10.0, -20.0, 3.0)), None);
        let low = fence.breach(&Vec3::new(0.0, 0.0, 0.2)).unwrap();
        assert!(low.contains("below the 0.5 m floor"), "{low}");
        let high = fence.breach(&Vec3::new(0.0, 0.0, 121.0)).unwrap();
        assert!(high.contains("above the 120 m ceiling"), "{high}");
        let far = fence.breach(&Vec3::new(240.0, 190.0, 3.0)).unwrap();
        assert!(far.contains("beyond 300 m"), "{far}");
        assert!(fence.breach(&Vec3::new(f64::NAN, 0.0, 3.0)).is_some());
    }

    use super::*;

    #[test]
    fn names_are_unique_snake_case() {
        let names: std::collections::HashSet<_> = Limit::ALL.iter().map(|l| l.as_str()).collect();
        assert_eq!(names.len(), Limit::ALL.len());
        for name in names {
            assert!(name.chars().all(|c| c.is_ascii_lowercase() || c == '_'));
        }
    }

    #[test]
    fn band_sides_read_zero_to_one_across_the_band() {
        let lo = -std::f64::consts::FRAC_PI_2;
        assert_eq!(band_usage(lo, lo, 0.0), (1.0, 0.0));
        assert_eq!(band_usage(0.0, lo, 0.0), (0.0, 1.0));
        let (low, high) = band_usage(0.1, lo, 0.0);
        assert!(high > 1.0 && low < 0.0);
        let (low, high) = band_usage(f64::NAN, lo, 0.0);
        assert!(low.is_infinite() && high.is_infinite());
    }

    #[test]
    fn repositioning_relaxes_only_the_cinematic_limits_to_the_physical_ones() {
        let filmed = VehicleProfile {
            name: "test".into(),
            max_horizontal_speed_m_s: 10.0,
            max_climb_rate_m_s: 2.5,
            max_descent_rate_m_s: 2.0,
            max_acceleration_m_s2: 2.5,
            max_tilt_rad: 20f64.to_radians(),
            thrust_to_weight_min: 0.5,
            thrust_to_weight_max: 2.0,
            max_body_rate_rad_s: 90f64.to_radians(),
            max_yaw_rate_rad_s: 90f64.to_radians(),
            gimbal_pitch_min_rad: -90f64.to_radians(),
            gimbal_pitch_max_rad: 0.0,
            max_gimbal_rate_rad_s: 80f64.to_radians(),
            drag_per_s: 0.13,
            geofence: Geofence {
                min_altitude_m: 0.5,
                max_altitude_m: 120.0,
                max_distance_m: 300.0,
            },
            cinematic: CinematicLimits {
                max_camera_yaw_rate_rad_s: 17f64.to_radians(),
                max_gimbal_rate_rad_s: 11f64.to_radians(),
            },
            pace_factor: 1.25,
            link: LinkProfile::default(),
            live: LiveParams::default(),
        };
        filmed.validate().expect("a valid profile");
        assert_eq!(filmed.paced(MovePace::Filmed), filmed);
        let moved = filmed.paced(MovePace::Repositioning);
        assert_eq!(
            moved.cinematic.max_camera_yaw_rate_rad_s,
            filmed.max_yaw_rate_rad_s
        );
        assert_eq!(
            moved.cinematic.max_gimbal_rate_rad_s,
            filmed.max_gimbal_rate_rad_s
        );
        assert!(
            moved.cinematic.max_camera_yaw_rate_rad_s > filmed.cinematic.max_camera_yaw_rate_rad_s
        );
        // Everything else is as it was.
        let restored = VehicleProfile {
            cinematic: filmed.cinematic.clone(),
            ..moved.clone()
        };
        assert_eq!(restored, filmed);
        moved.validate().expect("still a valid profile");
    }

    #[test]
    fn zero_thrust_breaks_the_minimum() {
        assert_eq!(inverse_ratio(0.0, 0.5), f64::INFINITY);
        assert_eq!(inverse_ratio(f64::NAN, 0.5), f64::INFINITY);
        assert_eq!(inverse_ratio(1.0, 0.5), 0.5);
    }
}
