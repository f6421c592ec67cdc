//! Vehicle profile files, `assets/vehicles/solo.toml` by default: TOML, or JSON with the same
//! fields.
//!
//! Owns the document layout of a profile (angles in degrees, as in every file) and its conversion
//! to the core's radians, including the optional `[link]` table (each of its fields defaults to
//! `LinkProfile::default()`'s); the core's `VehicleProfile::validate` owns the invariants, and
//! this module only points its errors at the field and line.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::core::flight::link_profile::{GimbalProtocol, LinkProfile};
use crate::core::flight::live_params::{LiveParams, YieldOrder};
use crate::core::flight::profile::{CinematicLimits, Geofence, InvalidVehicle, VehicleProfile};
use crate::core::model::{FieldPath, InvalidField};
use crate::files::FileError;
use crate::files::document::{Format, deserialize, locate, read_text};

/// The profile read when none is named, relative to the assets folder.
const DEFAULT_VEHICLE: &str = "vehicles/solo.toml";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleDoc {
    name: String,
    max_horizontal_speed_m_s: f64,
    max_climb_rate_m_s: f64,
    max_descent_rate_m_s: f64,
    max_acceleration_m_s2: f64,
    max_tilt_deg: f64,
    thrust_to_weight_min: f64,
    thrust_to_weight_max: f64,
    max_body_rate_deg_s: f64,
    max_yaw_rate_deg_s: f64,
    gimbal_pitch_min_deg: f64,
    gimbal_pitch_max_deg: f64,
    max_gimbal_rate_deg_s: f64,
    drag_per_s: f64,
    pace_factor: f64,
    geofence: GeofenceDoc,
    cinematic: CinematicDoc,
    #[serde(default)]
    link: LinkDoc,
    #[serde(default)]
    live: LiveDoc,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GeofenceDoc {
    min_altitude_m: f64,
    max_altitude_m: f64,
    max_distance_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CinematicDoc {
    max_camera_yaw_rate_deg_s: f64,
    max_gimbal_rate_deg_s: f64,
}

/// The `[live]` table (how live shots follow moving subjects); a field left out takes
/// `LiveParams::default()`'s value. Angles in degrees.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, default)]
struct LiveDoc {
    deadband_m: f64,
    gaze_deadband_deg: f64,
    standing_speed_m_s: f64,
    moving_speed_m_s: f64,
    lead_s: f64,
    aim_lead_s: f64,
    follow_bandwidth_rad_s: f64,
    max_speed_m_s: f64,
    max_acceleration_m_s2: f64,
    max_jerk_m_s3: f64,
    escape_jerk_m_s3: f64,
    max_angular_acceleration_deg_s2: f64,
    aim_bandwidth_rad_s: f64,
    max_zoom_rate_deg_s: f64,
    min_resolution: f64,
    subject_speed_uncertainty_m_s: f64,
    after_stop_s: f64,
    escape_margin_m: f64,
    bearing_rate_share: f64,
    yield_order: YieldOrderDoc,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum YieldOrderDoc {
    SizeFirst,
    PlacementFirst,
}

impl Default for LiveDoc {
    fn default() -> Self {
        let p = LiveParams::default();
        Self {
            deadband_m: p.deadband_m,
            gaze_deadband_deg: p.gaze_deadband_rad.to_degrees(),
            standing_speed_m_s: p.standing_speed_m_s,
            moving_speed_m_s: p.moving_speed_m_s,
            lead_s: p.lead_s,
            aim_lead_s: p.aim_lead_s,
            follow_bandwidth_rad_s: p.follow_bandwidth_rad_s,
            max_speed_m_s: p.max_speed_m_s,
            max_acceleration_m_s2: p.max_acceleration_m_s2,
            max_jerk_m_s3: p.max_jerk_m_s3,
            escape_jerk_m_s3: p.escape_jerk_m_s3,
            max_angular_acceleration_deg_s2: p.max_angular_acceleration_rad_s2.to_degrees(),
            aim_bandwidth_rad_s: p.aim_bandwidth_rad_s,
            max_zoom_rate_deg_s: p.max_zoom_rate_rad_s.to_degrees(),
            min_resolution: p.min_resolution,
            subject_speed_uncertainty_m_s: p.subject_speed_uncertainty_m_s,
            after_stop_s: p.after_stop_s,
            escape_margin_m: p.escape_margin_m,
            bearing_rate_share: p.bearing_rate_share,
            yield_order: match p.yield_order {
                YieldOrder::SizeFirst => YieldOrderDoc::SizeFirst,
                YieldOrder::PlacementFirst => YieldOrderDoc::PlacementFirst,
            },
        }
    }
}

impl From<LiveDoc> for LiveParams {
    fn from(doc: LiveDoc) -> Self {
        LiveParams {
            deadband_m: doc.deadband_m,
            gaze_deadband_rad: doc.gaze_deadband_deg.to_radians(),
            standing_speed_m_s: doc.standing_speed_m_s,
            moving_speed_m_s: doc.moving_speed_m_s,
            lead_s: doc.lead_s,
            aim_lead_s: doc.aim_lead_s,
            follow_bandwidth_rad_s: doc.follow_bandwidth_rad_s,
            max_speed_m_s: doc.max_speed_m_s,
            max_acceleration_m_s2: doc.max_acceleration_m_s2,
            max_jerk_m_s3: doc.max_jerk_m_s3,
            escape_jerk_m_s3: doc.escape_jerk_m_s3,
            max_angular_acceleration_rad_s2: doc.max_angular_acceleration_deg_s2.to_radians(),
            aim_bandwidth_rad_s: doc.aim_bandwidth_rad_s,
            max_zoom_rate_rad_s: doc.max_zoom_rate_deg_s.to_radians(),
            min_resolution: doc.min_resolution,
            subject_speed_uncertainty_m_s: doc.subject_speed_uncertainty_m_s,
            after_stop_s: doc.after_stop_s,
            escape_margin_m: doc.escape_margin_m,
            bearing_rate_share: doc.bearing_rate_share,
            yield_order: match doc.yield_order {
                YieldOrderDoc::SizeFirst => YieldOrder::SizeFirst,
                YieldOrderDoc::PlacementFirst => YieldOrder::PlacementFirst,
            },
        }
    }
}

/// The `[link]` table; a field left out takes `LinkProfile::default()`'s value.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, default)]
struct LinkDoc {
    guid_timeout_s: f64,
    brake_deceleration_m_s2: f64,
    brake_mode_time_constant_s: f64,
    brake_mode_lean_decel_m_s2: f64,
    setpoint_rate_hz: f64,
    gimbal_protocol: GimbalProtocolDoc,
    rc_sticks_present: bool,
}

impl Default for LinkDoc {
    fn default() -> Self {
        let link = LinkProfile::default();
        Self {
            guid_timeout_s: link.guid_timeout_s,
            brake_deceleration_m_s2: link.brake_deceleration_m_s2,
            brake_mode_time_constant_s: link.brake_mode_time_constant_s,
            brake_mode_lean_decel_m_s2: link.brake_mode_lean_decel_m_s2,
            setpoint_rate_hz: link.setpoint_rate_hz,
            gimbal_protocol: link.gimbal_protocol.into(),
            rc_sticks_present: link.rc_sticks_present,
        }
    }
}

/// `"gimbal_manager_v2"` or `"mount_control"`, as `GimbalProtocol::as_str` names them.
#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum GimbalProtocolDoc {
    GimbalManagerV2,
    MountControl,
}

impl From<GimbalProtocol> for GimbalProtocolDoc {
    fn from(p: GimbalProtocol) -> Self {
        match p {
            GimbalProtocol::GimbalManagerV2 => GimbalProtocolDoc::GimbalManagerV2,
            GimbalProtocol::MountControl => GimbalProtocolDoc::MountControl,
        }
    }
}

impl From<GimbalProtocolDoc> for GimbalProtocol {
    fn from(p: GimbalProtocolDoc) -> Self {
        match p {
            GimbalProtocolDoc::GimbalManagerV2 => GimbalProtocol::GimbalManagerV2,
            GimbalProtocolDoc::MountControl => GimbalProtocol::MountControl,
        }
    }
}

impl From<LinkDoc> for LinkProfile {
    fn from(doc: LinkDoc) -> Self {
        LinkProfile {
            guid_timeout_s: doc.guid_timeout_s,
            brake_deceleration_m_s2: doc.brake_deceleration_m_s2,
            brake_mode_time_constant_s: doc.brake_mode_time_constant_s,
            brake_mode_lean_decel_m_s2: doc.brake_mode_lean_decel_m_s2,
            setpoint_rate_hz: doc.setpoint_rate_hz,
            gimbal_protocol: doc.gimbal_protocol.into(),
            rc_sticks_present: doc.rc_sticks_present,
        }
    }
}

impl From<VehicleDoc> for VehicleProfile {
    fn from(doc: VehicleDoc) -> Self {
        VehicleProfile {
            name: doc.name,
            max_horizontal_speed_m_s: doc.max_horizontal_speed_m_s,
            max_climb_rate_m_s: doc.max_climb_rate_m_s,
            max_descent_rate_m_s: doc.max_descent_rate_m_s,
            max_acceleration_m_s2: doc.max_acceleration_m_s2,
            max_tilt_rad: doc.max_tilt_deg.to_radians(),
            thrust_to_weight_min: doc.thrust_to_weight_min,
            thrust_to_weight_max: doc.thrust_to_weight_max,
            max_body_rate_rad_s: doc.max_body_rate_deg_s.to_radians(),
            max_yaw_rate_rad_s: doc.max_yaw_rate_deg_s.to_radians(),
            gimbal_pitch_min_rad: doc.gimbal_pitch_min_deg.to_radians(),
            gimbal_pitch_max_rad: doc.gimbal_pitch_max_deg.to_radians(),
            max_gimbal_rate_rad_s: doc.max_gimbal_rate_deg_s.to_radians(),
            drag_per_s: doc.drag_per_s,
            geofence: Geofence {
                min_altitude_m: doc.geofence.min_altitude_m,
                max_altitude_m: doc.geofence.max_altitude_m,
                max_distance_m: doc.geofence.max_distance_m,
            },
            cinematic: CinematicLimits {
                max_camera_yaw_rate_rad_s: doc.cinematic.max_camera_yaw_rate_deg_s.to_radians(),
                max_gimbal_rate_rad_s: doc.cinematic.max_gimbal_rate_deg_s.to_radians(),
            },
            pace_factor: doc.pace_factor,
            link: doc.link.into(),
            live: doc.live.into(),
        }
    }
}

/// The core names a field as the file does, dotted into tables; make it a path `locate` can find.
fn as_invalid_field(e: InvalidVehicle) -> InvalidField {
    let field = e
        .field
        .split('.')
        .fold(FieldPath::default(), |path, key| path.key(key));
    InvalidField {
        field,
        problem: e.problem,
    }
}

/// Where the vehicle profile is read from when none is given:
/// `$CINEPILOT_ASSETS/vehicles/solo.toml` when that variable is set, else the `assets/` folder of
/// the source tree the binary was built from.
pub fn default_vehicle_path() -> PathBuf {
    crate::files::shots_file::assets_dir().join(DEFAULT_VEHICLE)
}

/// Parse and validate the text of a vehicle profile; `path` names it in errors and picks the
/// format.
pub fn parse_vehicle(path: &Path, text: &str) -> Result<VehicleProfile, FileError> {
    let format = Format::of(path)?;
    let doc: VehicleDoc = deserialize(path, text, format)?;
    let profile = VehicleProfile::from(doc);
    profile
        .validate()
        .map_err(|e| locate(path, text, format, as_invalid_field(e)))?;
    Ok(profile)
}

/// Read, parse and validate a vehicle profile file.
pub fn load_vehicle(path: &Path) -> Result<VehicleProfile, FileError> {
    Format::of(path)?;
    parse_vehicle(path, &read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bundled() -> String {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(DEFAULT_VEHICLE);
        read_text(&path).expect("the bundled profile is readable")
    }

    fn parse(text: &str) -> Result<VehicleProfile, FileError> {
        parse_vehicle(Path::new("solo.toml"), text)
    }

    /// The line of `key = ` in `text`, 1-based.
    fn line_of(text: &str, key: &str) -> usize {
        let prefix = format!("{key} =");
        let at = text.lines().position(|l| l.starts_with(&prefix));
        at.expect("the key is in the text") + 1
    }

    /// The bundled profile with `key` set to `value` (written as TOML).
    fn bundled_with(key: &str, value: &str) -> String {
        let good = bundled();
        let prefix = format!("{key} =");
        let line = good.lines().find(|l| l.starts_with(&prefix));
        let line = line.expect("the key is in the bundled file");
        good.replacen(line, &format!("{key} = {value}"), 1)
    }

    #[test]
    fn the_bundled_profile_loads_in_radians() {
        let profile = parse(&bundled()).expect("the bundled profile is valid");
        assert_eq!(profile.name, "3DR Solo");
        assert!((profile.gimbal_pitch_min_rad + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(profile.gimbal_pitch_max_rad, 0.0);
        assert!(profile.max_tilt_rad > 0.0 && profile.max_tilt_rad < 1.0);
        assert!(profile.pace_factor >= 1.0);
    }

    #[test]
    fn a_negative_speed_names_the_field_and_line() {
        let key = "max_horizontal_speed_m_s";
        let bad = bundled_with(key, "-10.0");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some(key), "{e}");
        assert_eq!(e.line, Some(line_of(&bad, key)));
        assert!(e.problem.contains("positive"), "{e}");
    }

    #[test]
    fn the_bundled_live_table_is_the_defaults_and_a_bad_key_is_named() {
        let profile = parse(&bundled()).expect("the bundled profile is valid");
        assert_eq!(profile.live, LiveParams::default());
        let bad = bundled_with("deadband_m", "-0.1");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("live.deadband_m"), "{e}");
        assert_eq!(e.line, Some(line_of(&bad, "deadband_m")));
        let e = parse(&bundled_with("yield_order", "\"sideways\"")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("live.yield_order"), "{e}");
    }

    #[test]
    fn a_pace_factor_below_one_names_the_field() {
        let e = parse(&bundled_with("pace_factor", "0.8")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("pace_factor"), "{e}");
        assert!(e.problem.contains("at least 1"), "{e}");
    }

    #[test]
    fn an_unknown_field_is_named() {
        let bad = bundled().replacen("[geofence]\n", "[geofence]\nceiling_m = 50.0\n", 1);
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("geofence.ceiling_m"), "{e}");
        assert_eq!(e.line, Some(line_of(&bad, "ceiling_m")));
        assert!(e.problem.contains("unknown field"), "{e}");
    }

    #[test]
    fn angles_are_reported_in_the_file_s_degrees() {
        let e = parse(&bundled_with("gimbal_pitch_max_deg", "-95.0")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("gimbal_pitch_max_deg"), "{e}");
        assert!(e.problem.contains("-95"), "{e}");
    }

    #[test]
    fn a_table_field_is_located_inside_its_table() {
        let bad = bundled_with("max_altitude_m", "0.5");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("geofence.max_altitude_m"), "{e}");
        assert_eq!(e.line, Some(line_of(&bad, "max_altitude_m")));
    }

    #[test]
    fn the_bundled_profile_has_the_solo_s_link() {
        let link = parse(&bundled()).expect("valid").link;
        assert_eq!(link.guid_timeout_s, 1.0);
        assert!(link.brake_deceleration_m_s2 > 0.0 && link.brake_deceleration_m_s2 <= 2.5);
        assert_eq!(link.setpoint_rate_hz, 25.0);
        assert_eq!(link.gimbal_protocol, GimbalProtocol::MountControl);
        assert!(!link.rc_sticks_present);
    }

    #[test]
    fn a_missing_link_table_or_field_takes_the_defaults() {
        let text = bundled();
        let at = text
            .find("[link]")
            .expect("the bundled file has a [link] table");
        let without = &text[..at];
        let profile = parse(without).expect("valid without [link]");
        assert_eq!(profile.link, LinkProfile::default());
        let partial = format!("{without}[link]\nguid_timeout_s = 2.0\n");
        let link = parse(&partial).expect("valid with one link field").link;
        assert_eq!(link.guid_timeout_s, 2.0);
        assert_eq!(
            link.setpoint_rate_hz,
            LinkProfile::default().setpoint_rate_hz
        );
    }

    #[test]
    fn link_errors_name_the_field_and_line() {
        for (key, value, words) in [
            ("guid_timeout_s", "-1.0", "at least 0"),
            ("brake_deceleration_m_s2", "0.0", "positive"),
            ("setpoint_rate_hz", "1.0", "at least 2 per timeout"),
        ] {
            let bad = bundled_with(key, value);
            let e = parse(&bad).unwrap_err();
            assert_eq!(
                e.field.as_deref(),
                Some(format!("link.{key}").as_str()),
                "{e}"
            );
            assert_eq!(e.line, Some(line_of(&bad, key)), "{e}");
            assert!(e.problem.contains(words), "{e}");
        }
        let bad = bundled_with("gimbal_protocol", "\"pan_tilt\"");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("link.gimbal_protocol"), "{e}");
        assert_eq!(e.line, Some(line_of(&bad, "gimbal_protocol")), "{e}");
        assert!(e.problem.contains("mount_control"), "{e}");
    }

    #[test]
    fn json_reads_the_same_profile() {
        let toml_text = bundled();
        let document: toml::Value = toml::from_str(&toml_text).expect("the bundled file is TOML");
        let json = serde_json::to_string(&document).expect("TOML values serialise as JSON");
        let from_json = parse_vehicle(Path::new("solo.json"), &json).expect("valid JSON profile");
        assert_eq!(from_json, parse(&toml_text).expect("valid TOML profile"));
        let bad = json.replace(
            "\"gimbal_pitch_max_deg\":0.0",
            "\"gimbal_pitch_max_deg\":-95.0",
        );
        assert_ne!(bad, json);
        let e = parse_vehicle(Path::new("solo.json"), &bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("gimbal_pitch_max_deg"), "{e}");
    }
}
