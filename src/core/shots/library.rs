//! The shot library: every canonical shot type's parameters, as data (`assets/shots.toml`).
//!
//! Owns: the parameter types and their validation. A cinematographer tunes distances, angles and
//! screen targets in the file; the composition code in this module's siblings only interprets
//! them. Deserialisation is derived here (no I/O); reading the file is the `files` adapter's job.

use serde::Deserialize;

use crate::core::model::{FieldPath, InvalidField};

/// The canonical shot types (He et al. 1996 camera modules, as in the paper, section 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShotType {
    Apex,
    CloseApex,
    Internal,
    External,
    ApexAbove,
    ExternalAbove,
}

impl ShotType {
    pub const ALL: [ShotType; 6] = [
        ShotType::Apex,
        ShotType::CloseApex,
        ShotType::Internal,
        ShotType::External,
        ShotType::ApexAbove,
        ShotType::ExternalAbove,
    ];

    /// The name used on the command line and in every file.
    pub fn as_str(self) -> &'static str {
        match self {
            ShotType::Apex => "apex",
            ShotType::CloseApex => "close-apex",
            ShotType::Internal => "internal",
            ShotType::External => "external",
            ShotType::ApexAbove => "apex-above",
            ShotType::ExternalAbove => "external-above",
        }
    }

    /// Parse a command-line or file name.
    pub fn parse(name: &str) -> Option<ShotType> {
        Self::ALL.into_iter().find(|t| t.as_str() == name)
    }
}

impl std::fmt::Display for ShotType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Who a shot frames and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Frame {
    /// Both subjects: their mean eye point goes to `target`.
    Both,
    /// The primary alone: its eye point goes to `target`, mirrored for lead room.
    Primary,
    /// The primary at `target` and the other subject, nearer the camera, at `other_target_x`:
    /// an exact two-point composition (over the shoulder).
    OverShoulder,
}

/// Shot size, by the number of heads visible below the eye line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShotDistance {
    Close,
    Medium,
    Long,
}

/// What the yaw angle `theta` is measured from; the camera always stays on the session side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThetaFrom {
    /// From the line-of-action normal on the session side (0 = perpendicular), turned toward
    /// the other subject (toward B for two-subject shots).
    LineNormal,
    /// From the line of action, primary toward the other subject (0 = behind the other subject
    /// on the line), turned toward the session side.
    Line,
    /// From the primary's gaze (0 = straight into the face), turned toward the session side.
    Gaze,
}

/// One shot type's parameters.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShotSpec {
    #[serde(rename = "type")]
    pub shot: ShotType,
    pub frame: Frame,
    pub distance: ShotDistance,
    pub theta_from: ThetaFrom,
    /// Yaw of the camera's bearing from the framed point, relative to `theta_from`, degrees.
    pub theta_deg: f64,
    /// Pitch of the camera, degrees; negative looks down.
    pub phi_deg: f64,
    /// Over-the-shoulder shots: the pitches `[lowest, highest]` (degrees, holding `phi_deg`) the
    /// composition may turn to when no camera at `phi_deg` frames both subjects. Absent: the
    /// pitch is `phi_deg` alone.
    #[serde(default)]
    pub phi_range_deg: Option<[f64; 2]>,
    /// Screen point of the framed eye point, for a subject facing screen right (x is mirrored
    /// to `1 - x` when lead room or the other subject's side asks for it).
    pub target: [f64; 2],
    /// Over-the-shoulder shots: the other subject's screen x, on the far side of the frame.
    #[serde(default)]
    pub other_target_x: Option<f64>,
    /// Over-the-shoulder shots: the screen y range `[top, bottom]` the other subject's eye point
    /// must fall in. Absent: anywhere `framing.frame_margin` inside the top and bottom edges.
    #[serde(default)]
    pub other_y_range: Option<[f64; 2]>,
}

impl ShotSpec {
    /// The pitches the composition may use, `[lowest, highest]`, degrees.
    pub fn phi_bounds_deg(&self) -> [f64; 2] {
        self.phi_range_deg.unwrap_or([self.phi_deg; 2])
    }

    /// Over-the-shoulder shots: where the other subject's eye point may be, `([left, right],
    /// [top, bottom])` in screen coordinates: its x (which the composition puts exactly on
    /// `other_target_x`) and its y, each `frame_margin` inside the edges unless `other_y_range`
    /// says otherwise.
    pub fn other_window(&self, rules: &FramingRules) -> ([f64; 2], [f64; 2]) {
        let m = rules.frame_margin;
        ([m, 1.0 - m], self.other_y_range.unwrap_or([m, 1.0 - m]))
    }
}

/// Heads visible below the eye line for each shot size.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distances {
    pub close: f64,
    pub medium: f64,
    pub long: f64,
}

impl Distances {
    pub fn heads(&self, d: ShotDistance) -> f64 {
        match d {
            ShotDistance::Close => self.close,
            ShotDistance::Medium => self.medium,
            ShotDistance::Long => self.long,
        }
    }
}

/// Rules that apply to every shot.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FramingRules {
    /// Two-subject shots move back (uncropped) until each eye point is at least this fraction of
    /// the frame width inside the side edges; over-the-shoulder shots keep the other subject's
    /// eye point at least this fraction of the frame inside every edge.
    pub frame_margin: f64,
    /// Warn when the crop keeps less than this linear fraction of the sensor's resolution.
    pub warn_resolution_below: f64,
    /// A safe pose that needs a tighter crop than this cannot be made.
    pub min_resolution: f64,
    /// Gaze-relative shots keep the camera's bearing at least this far from the line of action
    /// on the session side, degrees.
    pub side_margin_deg: f64,
    /// Warn when the camera is lower than this above the ground (estimated from the subjects'
    /// heights), metres.
    pub warn_camera_height_below_m: f64,
}

/// Every shot type's parameters plus the shared rules.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShotLibrary {
    pub distances: Distances,
    pub framing: FramingRules,
    pub shots: Vec<ShotSpec>,
}

fn bad(field: FieldPath, problem: impl Into<String>) -> InvalidField {
    InvalidField {
        field,
        problem: problem.into(),
    }
}

fn check(field: FieldPath, value: f64, ok: bool, expected: &str) -> Result<(), InvalidField> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(bad(field, format!("must be {expected}, got {value}")))
    }
}

/// Both ends of a `[a, b]` field pass `ok`.
fn check_pair(
    field: &FieldPath,
    pair: [f64; 2],
    ok: impl Fn(f64) -> bool,
    expected: &str,
) -> Result<(), InvalidField> {
    for (i, v) in pair.into_iter().enumerate() {
        check(field.clone().index(i), v, ok(v), expected)?;
    }
    Ok(())
}

impl ShotLibrary {
    /// Check that every shot type appears exactly once and every number makes sense.
    pub fn validate(self) -> Result<Self, InvalidField> {
        let d = FieldPath::default().key("distances");
        for (k, v) in [
            ("close", self.distances.close),
            ("medium", self.distances.medium),
            ("long", self.distances.long),
        ] {
            check(d.clone().key(k), v, v > 0.0, "a positive number of heads")?;
        }
        let f = FieldPath::default().key("framing");
        let r = &self.framing;
        check(
            f.clone().key("frame_margin"),
            r.frame_margin,
            (0.0..0.5).contains(&r.frame_margin),
            "in [0, 0.5)",
        )?;
        check(
            f.clone().key("warn_resolution_below"),
            r.warn_resolution_below,
            r.warn_resolution_below > 0.0 && r.warn_resolution_below <= 1.0,
            "in (0, 1]",
        )?;
        check(
            f.clone().key("min_resolution"),
            r.min_resolution,
            r.min_resolution > 0.0 && r.min_resolution <= 1.0,
            "in (0, 1]",
        )?;
        check(
            f.clone().key("side_margin_deg"),
            r.side_margin_deg,
            (0.0..90.0).contains(&r.side_margin_deg),
            "in [0, 90) degrees",
        )?;
        check(
            f.key("warn_camera_height_below_m"),
            r.warn_camera_height_below_m,
            true,
            "a finite number of metres",
        )?;
        for (i, spec) in self.shots.iter().enumerate() {
            spec.validate(FieldPath::default().key("shots").index(i), &self.framing)?;
            if let Some(j) = self.shots[..i].iter().position(|s| s.shot == spec.shot) {
                return Err(bad(
                    FieldPath::default().key("shots").index(i).key("type"),
                    format!("{} is already defined by shots[{j}]", spec.shot),
                ));
            }
        }
        if let Some(missing) = ShotType::ALL.into_iter().find(|t| self.spec(*t).is_none()) {
            return Err(bad(
                FieldPath::default().key("shots"),
                format!("no entry for shot type {missing}"),
            ));
        }
        Ok(self)
    }

    /// The parameters of `shot`.
    pub fn spec(&self, shot: ShotType) -> Option<&ShotSpec> {
        self.shots.iter().find(|s| s.shot == shot)
    }
}

impl ShotSpec {
    fn validate(&self, at: FieldPath, rules: &FramingRules) -> Result<(), InvalidField> {
        check(
            at.clone().key("theta_deg"),
            self.theta_deg,
            self.theta_deg.abs() <= 180.0,
            "in [-180, 180] degrees",
        )?;
        check(
            at.clone().key("phi_deg"),
            self.phi_deg,
            self.phi_deg.abs() < 89.0,
            "in (-89, 89) degrees",
        )?;
        for (i, v) in self.target.iter().enumerate() {
            check(
                at.clone().key("target").index(i),
                *v,
                *v > 0.0 && *v < 1.0,
                "inside the frame, in (0, 1)",
            )?;
        }
        check(
            at.clone().key("target").index(1),
            self.target[1],
            self.target[1] < 1.0,
            "above the bottom edge",
        )?;
        if self.frame == Frame::OverShoulder {
            self.validate_over_shoulder(&at, rules)?;
        } else {
            for (key, given) in [
                ("other_target_x", self.other_target_x.is_some()),
                ("phi_range_deg", self.phi_range_deg.is_some()),
                ("other_y_range", self.other_y_range.is_some()),
            ] {
                if given {
                    return Err(bad(at.key(key), "only applies to over-shoulder shots"));
                }
            }
        }
        if self.frame == Frame::Both && self.theta_from != ThetaFrom::LineNormal {
            return Err(bad(
                at.key("theta_from"),
                "two-subject shots measure theta from the line-normal",
            ));
        }
        Ok(())
    }

    /// The fields only over-the-shoulder shots have.
    fn validate_over_shoulder(
        &self,
        at: &FieldPath,
        rules: &FramingRules,
    ) -> Result<(), InvalidField> {
        let Some(x) = self.other_target_x else {
            return Err(bad(
                at.clone().key("other_target_x"),
                "is required for over-shoulder shots",
            ));
        };
        // The other subject's eye point keeps the frame margin: a target outside it could never
        // be composed.
        let m = rules.frame_margin;
        check(
            at.clone().key("other_target_x"),
            x,
            x >= m && x <= 1.0 - m && (x - 0.5) * (self.target[0] - 0.5) < 0.0,
            &format!(
                "inside the frame margin [{m}, {}] (framing.frame_margin), on the other side of \
                 the centre from target[0]",
                1.0 - m
            ),
        )?;
        if let Some(range) = self.phi_range_deg {
            let field = at.clone().key("phi_range_deg");
            check_pair(&field, range, |v| v.abs() < 89.0, "in (-89, 89) degrees")?;
            let [low, high] = range;
            if !(low <= self.phi_deg && self.phi_deg <= high) {
                return Err(bad(
                    field,
                    format!(
                        "must be [lowest, highest] holding phi_deg = {}, got [{low}, {high}]",
                        self.phi_deg
                    ),
                ));
            }
        }
        if let Some(range) = self.other_y_range {
            let field = at.clone().key("other_y_range");
            check_pair(
                &field,
                range,
                |v| (0.0..=1.0).contains(&v),
                "inside the frame, in [0, 1]",
            )?;
            let [top, bottom] = range;
            if top >= bottom {
                return Err(bad(
                    field,
                    format!("must be [top, bottom] with top < bottom, got [{top}, {bottom}]"),
                ));
            }
        }
        Ok(())
    }
}
