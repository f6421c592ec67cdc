//! What a composed shot reports: where each subject lands on screen, how far the camera is from
//! every sphere, the crop, the shot size actually achieved, and the warnings a director needs.
//!
//! Everything here is measured on the final pose with the normative projection, never taken from
//! the composition's intermediate values, so the diagnostics double as a check of the composer.

use std::fmt;

use crate::core::framing::FramingTarget;
use crate::core::geometry::{Side, Vec3};
use crate::core::model::{CameraIntrinsics, CameraPose, Scene};
use crate::core::projection::{Projector, ScreenPoint};
use crate::core::shots::{FramingRules, ShotType};

/// How one subject appears in the shot.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectView {
    pub name: String,
    /// Projected eye point, `None` when the subject is behind the camera.
    pub eye_screen: Option<ScreenPoint>,
    /// Camera to head centre, metres.
    pub distance_m: f64,
    /// `distance - d_min`, metres; never negative in a returned shot.
    pub clearance_m: f64,
    /// The camera is in front of the subject's face (`gaze . (L_f - P) > 0`).
    pub face_visible: bool,
}

impl SubjectView {
    pub fn in_frame(&self) -> bool {
        self.eye_screen.is_some_and(|s| s.in_frame())
    }
}

/// The field of view actually used against the sensor's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crop {
    pub fov_rad: f64,
    pub fov_max_rad: f64,
}

impl Crop {
    /// `alpha / alpha_max`.
    pub fn factor(&self) -> f64 {
        self.fov_rad / self.fov_max_rad
    }

    /// Linear fraction of the sensor's resolution kept: `tan(alpha/2) / tan(alpha_max/2)`.
    pub fn resolution(&self) -> f64 {
        (0.5 * self.fov_rad).tan() / (0.5 * self.fov_max_rad).tan()
    }
}

/// Something the director should know about a shot that was composed.
#[derive(Clone, Debug, PartialEq)]
pub enum ShotWarning {
    /// The crop keeps less than `below` of the resolution (linear).
    LowResolution { resolution: f64, below: f64 },
    /// The primary's face is not visible from the camera.
    FaceNotVisible { subject: String },
    /// Neither face is visible (two-subject shots).
    NoFaceVisible,
    /// A framed subject's eye point is outside the frame or behind the camera.
    OutOfFrame { subject: String },
    /// The camera is low above the ground (estimated from the subjects' heights).
    CameraLow { height_above_ground_m: f64 },
    /// The shot moved back to fit both subjects: more heads than the shot size are visible.
    Widened { heads: f64, nominal_heads: f64 },
}

impl fmt::Display for ShotWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShotWarning::LowResolution { resolution, below } => write!(
                f,
                "the crop keeps {:.0}% of the resolution (below {:.0}%)",
                100.0 * resolution,
                100.0 * below
            ),
            ShotWarning::FaceNotVisible { subject } => {
                write!(
                    f,
                    "{subject}'s face is not visible from this side of the line"
                )
            }
            ShotWarning::NoFaceVisible => {
                write!(f, "neither face is visible from this side of the line")
            }
            ShotWarning::OutOfFrame { subject } => write!(f, "{subject}'s eyes are out of frame"),
            ShotWarning::CameraLow {
                height_above_ground_m,
            } => write!(
                f,
                "the camera is only {height_above_ground_m:.2} m above the ground"
            ),
            ShotWarning::Widened {
                heads,
                nominal_heads,
            } => write!(
                f,
                "widened to fit both subjects: {heads:.1} heads below the eye line instead of {nominal_heads:.1}"
            ),
        }
    }
}

/// A composed, safe shot and its diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot {
    pub shot: ShotType,
    pub primary: Option<usize>,
    pub side: Side,
    pub pose: CameraPose,
    pub crop: Crop,
    /// The pose was pushed back (or moved behind the other subject) and cropped.
    pub cropped: bool,
    /// Two-subject shots moved back uncropped to fit both subjects.
    pub widened: bool,
    /// Heads visible below the framed point's eye line at its depth.
    pub heads_below_eye_line: f64,
    /// The framed point (primary eye point, or the mean eye point) on screen.
    pub framed_screen: ScreenPoint,
    /// Where the composition puts the framed point on the frame (DESIGN section 4's target, on
    /// the side the shot chose): what the framing error is measured against.
    pub framed_target: (f64, f64),
    pub subjects: [SubjectView; 2],
    pub warnings: Vec<ShotWarning>,
}

impl Shot {
    /// The framed point in `scene` (the scene it was composed in, or the subjects where they
    /// are now): the primary's eye point, or the mean eye point of a two-subject shot (DESIGN
    /// section 10).
    pub fn framed_point_m(&self, scene: &Scene) -> Vec3 {
        match self.primary {
            Some(p) => scene.subjects[p].position_m,
            None => 0.5 * (scene.subjects[0].position_m + scene.subjects[1].position_m),
        }
    }

    /// The shot's target on the frame, with its field of view, for `camera`'s frame.
    pub fn framing_target(&self, camera: &CameraIntrinsics) -> FramingTarget {
        FramingTarget {
            target_x: self.framed_target.0,
            target_y: self.framed_target.1,
            fov_rad: self.pose.fov_rad,
            aspect: camera.aspect,
        }
    }

    /// Smallest clearance to any safety sphere, metres.
    pub fn min_clearance_m(&self) -> f64 {
        self.subjects
            .iter()
            .map(|s| s.clearance_m)
            .fold(f64::INFINITY, f64::min)
    }
}

/// The inputs of [`describe`].
pub(super) struct Described<'a> {
    pub scene: &'a Scene,
    pub rules: &'a FramingRules,
    pub shot: ShotType,
    pub primary: Option<usize>,
    pub side: Side,
    pub pose: CameraPose,
    pub cropped: bool,
    pub widened: bool,
    pub framed_m: crate::core::geometry::Vec3,
    pub framed_target: (f64, f64),
    pub head_height_m: f64,
    /// Heads below the eye line the shot size asks for.
    pub nominal_heads: f64,
    pub framed_subjects: &'a [usize],
}

/// Measure the final pose.
pub(super) fn describe(d: Described<'_>) -> Shot {
    let scene = d.scene;
    let projector =
        Projector::new(&d.pose, scene.camera.aspect).expect("composed poses have a defined basis");
    let subjects = scene.subjects.each_ref().map(|s| {
        let distance_m = (d.pose.look_from_m - s.position_m).norm();
        SubjectView {
            name: s.name.clone(),
            eye_screen: projector.project(&s.position_m),
            distance_m,
            clearance_m: distance_m - s.d_min_m,
            face_visible: s.gaze.dot(&(d.pose.look_from_m - s.position_m)) > 0.0,
        }
    });
    let framed_screen = projector
        .project(&d.framed_m)
        .expect("the framed point is composed in front of the camera");
    let heads = (1.0 - framed_screen.y) * 2.0 * projector.tan_half_v * framed_screen.depth_m
        / d.head_height_m;
    let crop = Crop {
        fov_rad: d.pose.fov_rad,
        fov_max_rad: scene.camera.fov_max_rad,
    };
    let mut warnings = Vec::new();
    if d.widened {
        warnings.push(ShotWarning::Widened {
            heads,
            nominal_heads: d.nominal_heads,
        });
    }
    if crop.resolution() < d.rules.warn_resolution_below {
        warnings.push(ShotWarning::LowResolution {
            resolution: crop.resolution(),
            below: d.rules.warn_resolution_below,
        });
    }
    match d.primary {
        Some(p) if !subjects[p].face_visible => warnings.push(ShotWarning::FaceNotVisible {
            subject: subjects[p].name.clone(),
        }),
        None if !subjects.iter().any(|s| s.face_visible) => {
            warnings.push(ShotWarning::NoFaceVisible)
        }
        _ => {}
    }
    for &i in d.framed_subjects {
        if !subjects[i].in_frame() {
            warnings.push(ShotWarning::OutOfFrame {
                subject: subjects[i].name.clone(),
            });
        }
    }
    let ground_z = scene
        .subjects
        .iter()
        .map(|s| s.ground_z_m())
        .fold(f64::INFINITY, f64::min);
    let height_above_ground_m = d.pose.look_from_m.z - ground_z;
    if height_above_ground_m < d.rules.warn_camera_height_below_m {
        warnings.push(ShotWarning::CameraLow {
            height_above_ground_m,
        });
    }
    Shot {
        shot: d.shot,
        primary: d.primary,
        side: d.side,
        pose: d.pose,
        crop,
        cropped: d.cropped,
        widened: d.widened,
        heads_below_eye_line: heads,
        framed_screen,
        framed_target: d.framed_target,
        subjects,
        warnings,
    }
}
