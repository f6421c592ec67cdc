//! Differential flatness and the vehicle limits (DESIGN section 6) on cases with closed-form
//! answers: hover, constant acceleration, a level circle, drag at constant velocity; and the
//! per-sample limit check on the bundled 3DR Solo profile; its link settings and their file
//! table.

use std::f64::consts::FRAC_PI_2;

use cinepilot::core::flight::flatness::{
    Effort, FlatOutput, GRAVITY_M_S2, effort, thrust_acceleration,
};
use cinepilot::core::flight::profile::{FlightSample, Limit, VehicleProfile, limit_usage};
use cinepilot::core::geometry::Vec3;
use cinepilot::files::{default_vehicle_path, load_vehicle};

const G: f64 = GRAVITY_M_S2;

fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: got {actual}, expected {expected} (tolerance {tolerance})"
    );
}

fn solo() -> VehicleProfile {
    load_vehicle(&default_vehicle_path()).expect("the bundled Solo profile loads")
}

// ---- flatness -------------------------------------------------------------------------------

#[test]
fn hover_needs_level_thrust_equal_to_weight() {
    let e = effort(&FlatOutput::at_rest(), 0.0);
    assert_eq!(e.thrust_acceleration_m_s2, Vec3::new(0.0, 0.0, G));
    assert_eq!(e.tilt_rad, 0.0);
    assert_eq!(e.thrust_to_weight, 1.0);
    assert_eq!(e.body_rate_rad_s, 0.0);
}

#[test]
fn constant_horizontal_acceleration_tilts_by_atan_a_over_g() {
    for (a, direction) in [
        (0.5, Vec3::x()),
        (2.5, Vec3::y()),
        (9.0, Vec3::new(0.6, -0.8, 0.0)),
    ] {
        let flat = FlatOutput {
            velocity_m_s: 3.0 * direction,
            acceleration_m_s2: a * direction,
            jerk_m_s3: Vec3::zeros(),
        };
        let e = effort(&flat, 0.0);
        assert_close(e.tilt_rad, (a / G).atan(), 1e-14, "tilt");
        assert_close(
            e.thrust_to_weight,
            (a * a + G * G).sqrt() / G,
            1e-14,
            "thrust-to-weight",
        );
        assert_eq!(e.body_rate_rad_s, 0.0);
    }
}

/// Derivatives of `p(t) = R (cos wt, sin wt, h)` with `w = V / R`: speed V on a level circle.
fn circle(radius_m: f64, speed_m_s: f64, t_s: f64) -> FlatOutput {
    let w = speed_m_s / radius_m;
    let (s, c) = (w * t_s).sin_cos();
    FlatOutput {
        velocity_m_s: radius_m * w * Vec3::new(-s, c, 0.0),
        acceleration_m_s2: -radius_m * w * w * Vec3::new(c, s, 0.0),
        jerk_m_s3: radius_m * w.powi(3) * Vec3::new(s, -c, 0.0),
    }
}

/// Rate of turn of the unit thrust direction, by central differences of `flat_at`.
fn thrust_turn_rate_by_differences(
    flat_at: impl Fn(f64) -> FlatOutput,
    drag_per_s: f64,
    t_s: f64,
) -> f64 {
    let h = 1e-4;
    let unit = |t: f64| thrust_acceleration(&flat_at(t), drag_per_s).normalize();
    ((unit(t_s + h) - unit(t_s - h)) / (2.0 * h)).norm()
}

/// On a level circle of radius R at speed V (w = V / R) the acceleration is the centripetal
/// V^2 / R pointing at the centre, so a_T = (-V^2/R) r_hat + g z has a constant tilt
/// atan(V^2 / (R g)) and rotates about +z at w. The jerk, -w^2 p', is horizontal and tangential:
/// orthogonal to both r_hat and z, hence to a_T, so j_perp = j and |j_perp| = w V^2 / R. The body
/// rate is |j_perp| / |a_T| = w (V^2/R) / sqrt((V^2/R)^2 + g^2) = w sin(tilt): the thrust axis
/// precesses about z at w on a cone of half-angle tilt.
#[test]
fn a_level_circle_precesses_the_thrust_at_w_sin_tilt() {
    for (radius_m, speed_m_s) in [(5.0, 4.0), (20.0, 10.0), (2.0, 1.0)] {
        let w = speed_m_s / radius_m;
        let tilt = (speed_m_s * speed_m_s / (radius_m * G)).atan();
        for t_s in [0.0, 0.37, 1.0, 2.5, 7.9] {
            let e = effort(&circle(radius_m, speed_m_s, t_s), 0.0);
            assert_close(e.tilt_rad, tilt, 1e-14, "tilt");
            assert_close(e.body_rate_rad_s, w * tilt.sin(), 1e-14, "body rate");
            let by_differences =
                thrust_turn_rate_by_differences(|t| circle(radius_m, speed_m_s, t), 0.0, t_s);
            assert_close(
                by_differences,
                e.body_rate_rad_s,
                1e-8 * w,
                "body rate by differences",
            );
        }
    }
}

/// `p(t) = (t^3/3 - t, 0.4 t^4, sin t)`: nothing special, to check the body rate (with drag's
/// `k p''` term in the thrust jerk) against differences of the thrust direction in general.
fn wobble(t: f64) -> FlatOutput {
    FlatOutput {
        velocity_m_s: Vec3::new(t * t - 1.0, 1.6 * t.powi(3), t.cos()),
        acceleration_m_s2: Vec3::new(2.0 * t, 4.8 * t * t, -t.sin()),
        jerk_m_s3: Vec3::new(2.0, 9.6 * t, -t.cos()),
    }
}

#[test]
fn body_rate_is_the_turn_rate_of_the_thrust_axis() {
    for drag_per_s in [0.0, 0.13, 0.8] {
        for t_s in [-1.2, -0.3, 0.0, 0.5, 1.1] {
            let e = effort(&wobble(t_s), drag_per_s);
            let by_differences = thrust_turn_rate_by_differences(wobble, drag_per_s, t_s);
            assert_close(
                by_differences,
                e.body_rate_rad_s,
                1e-7 * e.body_rate_rad_s.max(1.0),
                "body rate by differences",
            );
        }
    }
}

#[test]
fn drag_at_constant_velocity_tilts_by_atan_k_v_over_g() {
    for (drag_per_s, speed_m_s) in [(0.13, 10.0), (0.5, 3.0), (0.0, 8.0)] {
        let flat = FlatOutput {
            velocity_m_s: Vec3::new(0.0, -speed_m_s, 0.0),
            ..FlatOutput::at_rest()
        };
        let Effort {
            tilt_rad,
            thrust_to_weight,
            body_rate_rad_s,
            ..
        } = effort(&flat, drag_per_s);
        let kv = drag_per_s * speed_m_s;
        assert_close(tilt_rad, (kv / G).atan(), 1e-14, "tilt");
        assert_close(
            thrust_to_weight,
            (kv * kv + G * G).sqrt() / G,
            1e-14,
            "thrust-to-weight",
        );
        assert_eq!(body_rate_rad_s, 0.0);
    }
}

// ---- the limit check on the Solo profile ----------------------------------------------------

fn hover_at(position_m: Vec3) -> FlightSample {
    FlightSample {
        position_m,
        flat: FlatOutput::at_rest(),
        yaw_rate_rad_s: 0.0,
        gimbal_pitch_rad: -0.3,
        gimbal_rate_rad_s: 0.0,
    }
}

fn usage_of(sample: &FlightSample, profile: &VehicleProfile, limit: Limit) -> f64 {
    let all = limit_usage(sample, profile, &[]);
    let found = all.iter().find(|(l, _)| *l == limit);
    found.map(|(_, u)| *u).expect("every limit is reported")
}

fn kept(sample: &FlightSample, profile: &VehicleProfile, limit: Limit) -> bool {
    usage_of(sample, profile, limit) <= 1.0
}

#[test]
fn usage_is_reported_for_every_limit_in_order() {
    let sample = hover_at(Vec3::new(10.0, -5.0, 8.0));
    let limits: Vec<Limit> = limit_usage(&sample, &solo(), &[])
        .iter()
        .map(|(l, _)| *l)
        .collect();
    assert_eq!(limits, Limit::ALL);
    let path_only: Vec<Limit> = Limit::ALL
        .into_iter()
        .filter(|l| !l.scales_with_time())
        .collect();
    assert_eq!(
        path_only,
        [
            Limit::GimbalPitchMin,
            Limit::GimbalPitchMax,
            Limit::MinAltitude,
            Limit::MaxAltitude,
            Limit::MaxDistance
        ]
    );
}

#[test]
fn hover_uses_no_rate_and_keeps_every_limit() {
    let profile = solo();
    let sample = hover_at(Vec3::new(10.0, -5.0, 8.0));
    for (limit, usage) in limit_usage(&sample, &profile, &[]) {
        assert!(usage <= 1.0, "{limit} used {usage} in hover");
    }
    for limit in [
        Limit::HorizontalSpeed,
        Limit::ClimbRate,
        Limit::DescentRate,
        Limit::Acceleration,
        Limit::Tilt,
        Limit::BodyRate,
        Limit::YawRate,
        Limit::GimbalRate,
        Limit::CinematicYawRate,
        Limit::CinematicGimbalRate,
    ] {
        assert_eq!(usage_of(&sample, &profile, limit), 0.0, "{limit}");
    }
    let hover_thrust = 1.0 / profile.thrust_to_weight_max;
    assert_close(
        usage_of(&sample, &profile, Limit::ThrustToWeightMax),
        hover_thrust,
        1e-15,
        "thrust-to-weight max",
    );
    assert_close(
        usage_of(&sample, &profile, Limit::ThrustToWeightMin),
        profile.thrust_to_weight_min,
        1e-15,
        "thrust-to-weight min",
    );
}

#[test]
fn flying_at_the_speed_limit_uses_all_of_it() {
    let profile = solo();
    let speed = profile.max_horizontal_speed_m_s;
    let mut sample = hover_at(Vec3::new(0.0, 0.0, 5.0));
    sample.flat.velocity_m_s = Vec3::new(0.6 * speed, 0.8 * speed, 0.0);
    assert_close(
        usage_of(&sample, &profile, Limit::HorizontalSpeed),
        1.0,
        1e-15,
        "horizontal speed",
    );
    sample.flat.velocity_m_s *= 1.01;
    assert!(!kept(&sample, &profile, Limit::HorizontalSpeed));
}

#[test]
fn descending_too_fast_breaks_the_descent_rate_only() {
    let profile = solo();
    let mut sample = hover_at(Vec3::new(0.0, 0.0, 30.0));
    sample.flat.velocity_m_s = Vec3::new(0.0, 0.0, -1.2 * profile.max_descent_rate_m_s);
    assert!(!kept(&sample, &profile, Limit::DescentRate));
    assert_close(
        usage_of(&sample, &profile, Limit::DescentRate),
        1.2,
        1e-15,
        "descent",
    );
    assert_eq!(usage_of(&sample, &profile, Limit::ClimbRate), 0.0);
    sample.flat.velocity_m_s = -sample.flat.velocity_m_s;
    assert_eq!(usage_of(&sample, &profile, Limit::DescentRate), 0.0);
}

#[test]
fn a_gimbal_looking_above_level_breaks_the_pitch_maximum() {
    let profile = solo();
    let mut sample = hover_at(Vec3::new(0.0, 0.0, 5.0));
    sample.gimbal_pitch_rad = 5f64.to_radians();
    assert!(!kept(&sample, &profile, Limit::GimbalPitchMax));
    assert!(kept(&sample, &profile, Limit::GimbalPitchMin));
    sample.gimbal_pitch_rad = profile.gimbal_pitch_max_rad;
    assert_close(
        usage_of(&sample, &profile, Limit::GimbalPitchMax),
        1.0,
        1e-15,
        "level",
    );
    sample.gimbal_pitch_rad = -FRAC_PI_2 - 0.01;
    assert!(!kept(&sample, &profile, Limit::GimbalPitchMin));
    assert!(kept(&sample, &profile, Limit::GimbalPitchMax));
}

#[test]
fn the_geofence_is_kept_inside_and_broken_outside() {
    let profile = solo();
    let fence = &profile.geofence;
    let low = hover_at(Vec3::new(0.0, 0.0, fence.min_altitude_m - 0.2));
    assert!(!kept(&low, &profile, Limit::MinAltitude));
    assert!(kept(&low, &profile, Limit::MaxAltitude));
    let high = hover_at(Vec3::new(0.0, 0.0, fence.max_altitude_m + 0.2));
    assert!(!kept(&high, &profile, Limit::MaxAltitude));
    assert!(kept(&high, &profile, Limit::MinAltitude));
    let far = hover_at(Vec3::new(fence.max_distance_m, 1.0, 10.0));
    assert!(!kept(&far, &profile, Limit::MaxDistance));
    let near = hover_at(Vec3::new(0.0, fence.max_distance_m - 1.0, 10.0));
    assert!(kept(&near, &profile, Limit::MaxDistance));
}

#[test]
fn free_fall_breaks_the_thrust_minimum_and_the_attitude_limits() {
    let profile = solo();
    let mut sample = hover_at(Vec3::new(0.0, 0.0, 50.0));
    sample.flat.acceleration_m_s2 = Vec3::new(0.0, 0.0, -G);
    for limit in [Limit::ThrustToWeightMin, Limit::Tilt, Limit::BodyRate] {
        assert!(!kept(&sample, &profile, limit), "{limit}");
    }
    assert_eq!(
        usage_of(&sample, &profile, Limit::ThrustToWeightMin),
        f64::INFINITY
    );
}

#[test]
fn a_nan_sample_never_reads_as_within_the_limits() {
    let profile = solo();
    let mut sample = hover_at(Vec3::new(0.0, 0.0, 5.0));
    sample.flat.velocity_m_s.x = f64::NAN;
    sample.gimbal_pitch_rad = f64::NAN;
    for limit in [
        Limit::HorizontalSpeed,
        Limit::Tilt,
        Limit::GimbalPitchMin,
        Limit::GimbalPitchMax,
    ] {
        assert!(!kept(&sample, &profile, limit), "{limit}");
    }
}

#[test]
fn a_tilt_at_the_limit_uses_all_of_it() {
    let profile = solo();
    let mut sample = hover_at(Vec3::new(0.0, 0.0, 5.0));
    sample.flat.acceleration_m_s2 = Vec3::new(G * profile.max_tilt_rad.tan(), 0.0, 0.0);
    assert_close(usage_of(&sample, &profile, Limit::Tilt), 1.0, 1e-14, "tilt");
}

#[test]
fn the_profile_rejects_impossible_limits() {
    let good = solo();
    assert_eq!(good.validate(), Ok(()));
    let mut p = good.clone();
    p.thrust_to_weight_max = 0.9;
    assert_eq!(p.validate().unwrap_err().field, "thrust_to_weight_max");
    let mut p = good.clone();
    p.max_descent_rate_m_s = -1.0;
    assert_eq!(p.validate().unwrap_err().field, "max_descent_rate_m_s");
    let mut p = good.clone();
    p.geofence.min_altitude_m = p.geofence.max_altitude_m;
    assert_eq!(p.validate().unwrap_err().field, "geofence.max_altitude_m");
    let mut p = good.clone();
    p.drag_per_s = -0.1;
    assert_eq!(p.validate().unwrap_err().field, "drag_per_s");
    let mut p = good;
    p.max_tilt_rad = f64::NAN;
    let e = p.validate().unwrap_err();
    assert_eq!(e.field, "max_tilt_deg");
    assert!(e.problem.contains("finite"), "{e}");
}

// ---- the link settings and their file table -------------------------------------------------

#[test]
fn the_profile_rejects_impossible_link_settings() {
    let good = solo();
    let mut p = good.clone();
    p.link.guid_timeout_s = -0.5;
    assert_eq!(p.validate().unwrap_err().field, "link.guid_timeout_s");
    let mut p = good.clone();
    p.link.guid_timeout_s = f64::INFINITY;
    assert_eq!(p.validate().unwrap_err().field, "link.guid_timeout_s");
    let mut p = good.clone();
    p.link.brake_deceleration_m_s2 = 0.0;
    assert_eq!(
        p.validate().unwrap_err().field,
        "link.brake_deceleration_m_s2"
    );
    let mut p = good.clone();
    p.link.setpoint_rate_hz = f64::NAN;
    assert_eq!(p.validate().unwrap_err().field, "link.setpoint_rate_hz");
    // One setpoint per timeout is not enough: a single lost one would stop the vehicle.
    let mut p = good.clone();
    p.link.setpoint_rate_hz = 1.0 / p.link.guid_timeout_s;
    let e = p.validate().unwrap_err();
    assert_eq!(e.field, "link.setpoint_rate_hz");
    assert!(e.problem.contains("at least 2 per timeout"), "{e}");
    // A zero timeout is allowed (only the braking is modelled); ArduCopter's 0.1 s floor then
    // sets the rate it needs.
    let mut p = good;
    p.link.guid_timeout_s = 0.0;
    assert_eq!(p.validate(), Ok(()));
    p.link.setpoint_rate_hz = 19.0;
    assert_eq!(p.validate().unwrap_err().field, "link.setpoint_rate_hz");
}

#[test]
fn vehicle_file_link_errors_name_the_field_and_line() {
    use cinepilot::core::flight::{GimbalProtocol, LinkProfile};
    use cinepilot::files::parse_vehicle;
    let path = default_vehicle_path();
    let text = std::fs::read_to_string(&path).expect("the bundled vehicle file");
    let solo = solo();
    assert_eq!(solo.link.guid_timeout_s, 1.0);
    assert_eq!(solo.link.gimbal_protocol, GimbalProtocol::MountControl);
    let line_of = |t: &str, key: &str| {
        let at = t.lines().position(|l| l.starts_with(&format!("{key} =")));
        at.expect("the key is in the text") + 1
    };
    for (key, value, words) in [
        ("guid_timeout_s", "-1.0", "at least 0"),
        ("brake_deceleration_m_s2", "-2.0", "positive"),
        ("setpoint_rate_hz", "0.0", "positive"),
        ("gimbal_protocol", "\"gimbal_v1\"", "unknown variant"),
        ("rc_sticks_present", "\"yes\"", "bool"),
    ] {
        let line = text.lines().find(|l| l.starts_with(&format!("{key} =")));
        let bad = text.replacen(line.expect("the key"), &format!("{key} = {value}"), 1);
        let e = parse_vehicle(&path, &bad).unwrap_err();
        assert_eq!(
            e.field.as_deref(),
            Some(format!("link.{key}").as_str()),
            "{e}"
        );
        assert_eq!(e.line, Some(line_of(&bad, key)), "{e}");
        assert!(e.problem.contains(words), "{e}");
    }
    let bad = text.replacen("[link]\n", "[link]\nheartbeat_hz = 1.0\n", 1);
    let e = parse_vehicle(&path, &bad).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("link.heartbeat_hz"), "{e}");
    assert!(e.problem.contains("unknown field"), "{e}");
    // Without the table, the defaults.
    let without = &text[..text.find("[link]").expect("a [link] table")];
    let p = parse_vehicle(&path, without).expect("valid without [link]");
    assert_eq!(p.link, LinkProfile::default());
}
