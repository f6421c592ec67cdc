//! Field configuration files (TOML, or JSON with the same fields): the RTK base station, which is
//! the ENU origin, and every tracker with its role, source, SBP sender and lever arm.
//!
//! ```toml
//! [base]
//! lat_deg = 37.427_5
//! lon_deg = -122.169_7
//! alt_m = 30.0              # WGS84 ellipsoidal height of the base antenna
//!
//! [[trackers]]
//! role = "Ana"              # a subject's name in the scene, or "drone"
//! source = "tcp://192.168.0.222:55555"
//! sender_id = 31183         # optional: only this Piksi's messages
//! lever_arm_m = [0.0, 0.0, 0.22]   # antenna to head centre at eye level; x forward, y right, z down
//! heading_deg = 90.0        # optional: compass bearing the subject faces when tracking starts
//! heading_from_motion = true       # optional (default true): walking sets the heading
//! ```
//!
//! Owns the document layout and its conversion to tracker specs (degrees to radians, bearings
//! to ENU yaw); errors name the file, field and line.

use std::path::Path;

use serde::Deserialize;

use crate::core::geometry::Vec3;
use crate::core::model::{FieldPath, InvalidField};
use crate::files::FileError;
use crate::files::document::{Format, deserialize, locate, read_text};
use crate::tracking::{GeodeticOrigin, Source, TrackerSettings, TrackerSpec};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FieldDoc {
    base: BaseDoc,
    #[serde(default)]
    trackers: Vec<TrackerDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseDoc {
    lat_deg: f64,
    lon_deg: f64,
    alt_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackerDoc {
    role: String,
    source: String,
    sender_id: Option<u16>,
    #[serde(default)]
    lever_arm_m: [f64; 3],
    heading_deg: Option<f64>,
    heading_from_motion: Option<bool>,
}

/// A field configuration: the base station and the trackers.
#[derive(Clone, Debug)]
pub struct FieldConfig {
    pub base: GeodeticOrigin,
    pub trackers: Vec<TrackerSpec>,
}

fn invalid(field: FieldPath, problem: impl Into<String>) -> InvalidField {
    InvalidField {
        field,
        problem: problem.into(),
    }
}

fn convert(doc: FieldDoc) -> Result<FieldConfig, InvalidField> {
    let base_path = FieldPath::default().key("base");
    let b = &doc.base;
    if !(b.lat_deg.is_finite() && b.lat_deg.abs() <= 90.0) {
        return Err(invalid(
            base_path.key("lat_deg"),
            format!("latitude {} is not within -90..90 degrees", b.lat_deg),
        ));
    }
    if !(b.lon_deg.is_finite() && b.lon_deg.abs() <= 180.0) {
        return Err(invalid(
            base_path.key("lon_deg"),
            format!("longitude {} is not within -180..180 degrees", b.lon_deg),
        ));
    }
    if !(b.alt_m.is_finite() && b.alt_m.abs() < 10_000.0) {
        return Err(invalid(
            base_path.key("alt_m"),
            format!(
                "height {} m is not a plausible base station height",
                b.alt_m
            ),
        ));
    }
    let base = GeodeticOrigin {
        lat_deg: b.lat_deg,
        lon_deg: b.lon_deg,
        height_m: b.alt_m,
    };
    let mut trackers: Vec<TrackerSpec> = Vec::new();
    for (i, t) in doc.trackers.into_iter().enumerate() {
        let path = FieldPath::default().key("trackers").index(i);
        if t.role.trim().is_empty() {
            return Err(invalid(path.clone().key("role"), "the role is empty"));
        }
        if trackers.iter().any(|other| other.settings.name == t.role) {
            return Err(invalid(
                path.key("role"),
                format!("a second tracker has the role `{}`", t.role),
            ));
        }
        let source =
            Source::parse(&t.source).map_err(|e| invalid(path.clone().key("source"), e))?;
        let arm = Vec3::from(t.lever_arm_m);
        if !arm.iter().all(|v| v.is_finite()) || arm.norm() > 2.0 {
            return Err(invalid(
                path.key("lever_arm_m"),
                "the lever arm must be finite and under 2 m",
            ));
        }
        if let Some(h) = t.heading_deg
            && !h.is_finite()
        {
            return Err(invalid(
                path.clone().key("heading_deg"),
                "the heading is not finite",
            ));
        }
        let mut settings = TrackerSettings::named(&t.role);
        settings.sender_id = t.sender_id;
        settings.lever_arm_m = arm;
        settings.origin = Some(base);
        // A compass bearing (clockwise from north) as ENU yaw (counter-clockwise from east).
        settings.initial_yaw_rad = t.heading_deg.map(|b| (90.0 - b).to_radians());
        settings.heading_from_motion = t.heading_from_motion.unwrap_or(true);
        trackers.push(TrackerSpec { settings, source });
    }
    Ok(FieldConfig { base, trackers })
}

/// Parse and validate the text of a field configuration; `path` names it in errors.
pub fn parse_field_config(path: &Path, text: &str) -> Result<FieldConfig, FileError> {
    let format = Format::of(path)?;
    let doc: FieldDoc = deserialize(path, text, format)?;
    convert(doc).map_err(|e| locate(path, text, format, e))
}

/// Read, parse and validate a field configuration file.
pub fn load_field_config(path: &Path) -> Result<FieldConfig, FileError> {
    Format::of(path)?;
    parse_field_config(path, &read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[base]
lat_deg = 37.4275
lon_deg = -122.1697
alt_m = 30.0

[[trackers]]
role = "Ana"
source = "udp://127.0.0.1:55601"
sender_id = 7
lever_arm_m = [0.0, 0.0, 0.22]
heading_deg = 0.0

[[trackers]]
role = "drone"
source = "tcp://127.0.0.1:55555"
"#;

    fn parse(text: &str) -> Result<FieldConfig, FileError> {
        parse_field_config(Path::new("field.toml"), text)
    }

    #[test]
    fn a_field_configuration_gives_one_spec_per_tracker() {
        let config = parse(GOOD).expect("valid");
        assert_eq!(config.trackers.len(), 2);
        let ana = &config.trackers[0].settings;
        assert_eq!(ana.name, "Ana");
        assert_eq!(ana.sender_id, Some(7));
        assert_eq!(ana.origin, Some(config.base));
        // Facing north is ENU yaw pi/2.
        let yaw = ana.initial_yaw_rad.expect("given");
        assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(config.trackers[1].settings.lever_arm_m, Vec3::zeros());
    }

    #[test]
    fn a_bad_source_names_the_tracker_field_and_line() {
        let bad = GOOD.replace("tcp://127.0.0.1:55555", "tcp://127.0.0.1");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("trackers[1].source"), "{e}");
        let line = bad
            .lines()
            .position(|l| l.contains("tcp://127.0.0.1\""))
            .map(|i| i + 1);
        assert_eq!(e.line, line, "{e}");
        assert!(e.problem.contains("HOST:PORT"), "{e}");
    }

    #[test]
    fn a_latitude_out_of_range_and_a_repeated_role_are_refused() {
        let e = parse(&GOOD.replace("37.4275", "97.4275")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("base.lat_deg"), "{e}");
        let e = parse(&GOOD.replace("\"drone\"", "\"Ana\"")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("trackers[1].role"), "{e}");
        let e = parse(&GOOD.replace("sender_id = 7", "sender = 7")).unwrap_err();
        assert!(e.problem.contains("unknown field"), "{e}");
    }
}
