//! Subjects, the physical camera and camera poses (DESIGN section 3), validated on construction.
//!
//! Owns: the invariants every other module may rely on — finite numbers, unit gaze, positive
//! sizes, two distinct subjects, a usable field of view. Angles are radians here; files and
//! screens use degrees and convert at their edge. Validation errors name the offending field by
//! its path in the scene file (`subjects[1].gaze`) so the file adapter can add the line.

use std::fmt;

use crate::core::geometry::Vec3;

/// Heads in a body: head height is `height / 7.5` (DESIGN section 3).
pub const HEADS_PER_BODY: f64 = 7.5;
/// A gaze whose norm is within this of 1 is normalised; anything else is rejected.
pub const GAZE_NORM_TOLERANCE: f64 = 1e-3;
/// The two subjects must be at least this far apart, metres.
pub const MIN_SUBJECT_SEPARATION_M: f64 = 0.1;
/// Default aspect ratio of the frame (16:9).
pub const DEFAULT_ASPECT: f64 = 16.0 / 9.0;
/// Open range of accepted horizontal fields of view, degrees.
pub const FOV_RANGE_DEG: (f64, f64) = (1.0, 179.0);

/// A filmed person: head centre at eye level, gaze, height and safety radius.
#[derive(Clone, Debug, PartialEq)]
pub struct Subject {
    pub name: String,
    /// Centre of the head at eye level, ENU metres.
    pub position_m: Vec3,
    /// Unit gaze vector (usually horizontal).
    pub gaze: Vec3,
    pub height_m: f64,
    /// Radius of the safety sphere around `position_m`, metres.
    pub d_min_m: f64,
}

impl Subject {
    /// Head height, `height / 7.5`, metres.
    pub fn head_height_m(&self) -> f64 {
        self.height_m / HEADS_PER_BODY
    }

    /// Estimated ground height under the subject: the eye point is the head centre, half a head
    /// below the top of the head.
    pub fn ground_z_m(&self) -> f64 {
        self.position_m.z - (self.height_m - 0.5 * self.head_height_m())
    }
}

/// The physical camera: its widest horizontal field of view and the frame's aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraIntrinsics {
    /// Horizontal field of view of the uncropped sensor, radians.
    pub fov_max_rad: f64,
    /// Width over height of the frame.
    pub aspect: f64,
}

/// Where the camera is, what it looks at and its (possibly cropped) horizontal field of view.
/// Up is always +z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    pub look_from_m: Vec3,
    pub look_at_m: Vec3,
    /// Horizontal field of view, radians, at most the intrinsics' `fov_max_rad`.
    pub fov_rad: f64,
}

/// A validated scene: the camera and exactly two subjects, A first.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub camera: CameraIntrinsics,
    pub subjects: [Subject; 2],
}

/// One step of a path into a scene document: a key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FieldSeg {
    Key(String),
    Index(usize),
}

/// The path of a field in a document, printed as `subjects[1].gaze`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FieldPath(pub Vec<FieldSeg>);

impl FieldPath {
    pub fn key(mut self, key: &str) -> Self {
        self.0.push(FieldSeg::Key(key.to_owned()));
        self
    }

    pub fn index(mut self, index: usize) -> Self {
        self.0.push(FieldSeg::Index(index));
        self
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, seg) in self.0.iter().enumerate() {
            match seg {
                FieldSeg::Key(k) if i == 0 => write!(f, "{k}")?,
                FieldSeg::Key(k) => write!(f, ".{k}")?,
                FieldSeg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A scene that breaks an invariant: which field, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct InvalidField {
    pub field: FieldPath,
    pub problem: String,
}

fn invalid(field: FieldPath, problem: impl Into<String>) -> InvalidField {
    InvalidField {
        field,
        problem: problem.into(),
    }
}

/// A subject as written in a file, before validation (gaze not yet normalised).
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectInput {
    pub name: String,
    pub position_m: [f64; 3],
    pub gaze: [f64; 3],
    pub height_m: f64,
    pub d_min_m: f64,
}

/// A scene as written in a file, before validation. Angles in degrees, as files write them.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInput {
    pub fov_max_deg: f64,
    pub aspect: f64,
    pub subjects: Vec<SubjectInput>,
}

fn finite(path: FieldPath, v: f64) -> Result<f64, InvalidField> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be a finite number, got {v}")))
    }
}

fn finite3(path: FieldPath, v: [f64; 3]) -> Result<Vec3, InvalidField> {
    for (i, c) in v.iter().enumerate() {
        finite(path.clone().index(i), *c)?;
    }
    Ok(Vec3::from(v))
}

fn positive(path: FieldPath, v: f64) -> Result<f64, InvalidField> {
    let v = finite(path.clone(), v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be positive, got {v}")))
    }
}

impl SubjectInput {
    fn validate(&self, path: FieldPath) -> Result<Subject, InvalidField> {
        if self.name.trim().is_empty() {
            return Err(invalid(path.key("name"), "must not be empty"));
        }
        let position_m = finite3(path.clone().key("position"), self.position_m)?;
        let gaze = finite3(path.clone().key("gaze"), self.gaze)?;
        let norm = gaze.norm();
        if (norm - 1.0).abs() > GAZE_NORM_TOLERANCE {
            return Err(invalid(
                path.key("gaze"),
                format!(
                    "must be a unit vector (norm 1 within {GAZE_NORM_TOLERANCE}), got norm {norm:.6}"
                ),
            ));
        }
        Ok(Subject {
            name: self.name.clone(),
            position_m,
            gaze: gaze / norm,
            height_m: positive(path.clone().key("height"), self.height_m)?,
            d_min_m: positive(path.key("d_min"), self.d_min_m)?,
        })
    }
}

impl SceneInput {
    /// Check every invariant of DESIGN section 3 and build the scene.
    pub fn validate(&self) -> Result<Scene, InvalidField> {
        let camera_path = FieldPath::default().key("camera");
        let fov = finite(camera_path.clone().key("fov_max_deg"), self.fov_max_deg)?;
        let (lo, hi) = FOV_RANGE_DEG;
        if !(fov > lo && fov < hi) {
            return Err(invalid(
                camera_path.key("fov_max_deg"),
                format!("must be in ({lo}, {hi}) degrees, got {fov}"),
            ));
        }
        let aspect = positive(camera_path.key("aspect"), self.aspect)?;
        let subjects_path = FieldPath::default().key("subjects");
        if self.subjects.len() != 2 {
            return Err(invalid(
                subjects_path,
                format!(
                    "must list exactly two subjects, got {}",
                    self.subjects.len()
                ),
            ));
        }
        let a = self.subjects[0].validate(subjects_path.clone().index(0))?;
        let b = self.subjects[1].validate(subjects_path.clone().index(1))?;
        if a.name == b.name {
            return Err(invalid(
                subjects_path.index(1).key("name"),
                format!("duplicates the name of subjects[0] ({:?})", a.name),
            ));
        }
        let separation = (b.position_m - a.position_m).norm();
        if separation < MIN_SUBJECT_SEPARATION_M {
            return Err(invalid(
                subjects_path.index(1).key("position"),
                format!(
                    "is {separation:.3} m from subjects[0]; the subjects must be at least \
                     {MIN_SUBJECT_SEPARATION_M} m apart"
                ),
            ));
        }
        Ok(Scene {
            camera: CameraIntrinsics {
                fov_max_rad: fov.to_radians(),
                aspect,
            },
            subjects: [a, b],
        })
    }
}

impl Scene {
    /// Index of the subject called `name`.
    pub fn subject_index(&self, name: &str) -> Option<usize> {
        self.subjects.iter().position(|s| s.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input() -> SceneInput {
        SceneInput {
            fov_max_deg: 50.0,
            aspect: DEFAULT_ASPECT,
            subjects: vec![
                SubjectInput {
                    name: "A".into(),
                    position_m: [0.0, 0.0, 1.65],
                    gaze: [1.0, 0.0, 0.0],
                    height_m: 1.75,
                    d_min_m: 2.0,
                },
                SubjectInput {
                    name: "B".into(),
                    position_m: [3.0, 0.0, 1.6],
                    gaze: [-1.0, 0.0005, 0.0],
                    height_m: 1.7,
                    d_min_m: 2.0,
                },
            ],
        }
    }

    #[test]
    fn valid_scene_normalises_gaze() {
        let scene = input().validate().unwrap();
        assert!((scene.subjects[1].gaze.norm() - 1.0).abs() < 1e-15);
        assert!((scene.subjects[0].head_height_m() - 1.75 / 7.5).abs() < 1e-15);
    }

    #[test]
    fn each_invariant_names_its_field() {
        type Mutation = Box<dyn Fn(&mut SceneInput)>;
        let cases: Vec<(Mutation, &str)> = vec![
            (
                Box::new(|s| s.subjects[1].gaze = [1.0, 1.0, 0.0]),
                "subjects[1].gaze",
            ),
            (
                Box::new(|s| s.subjects[0].height_m = f64::NAN),
                "subjects[0].height",
            ),
            (
                Box::new(|s| s.subjects[0].d_min_m = 0.0),
                "subjects[0].d_min",
            ),
            (
                Box::new(|s| s.subjects[0].position_m[2] = f64::INFINITY),
                "subjects[0].position[2]",
            ),
            (
                Box::new(|s| s.subjects[1].position_m = [0.05, 0.0, 1.65]),
                "subjects[1].position",
            ),
            (Box::new(|s| s.fov_max_deg = 179.0), "camera.fov_max_deg"),
            (Box::new(|s| s.aspect = -1.0), "camera.aspect"),
            (
                Box::new(|s| s.subjects[1].name = "A".into()),
                "subjects[1].name",
            ),
            (Box::new(|s| s.subjects.truncate(1)), "subjects"),
        ];
        for (mutate, field) in cases {
            let mut s = input();
            mutate(&mut s);
            let err = s.validate().unwrap_err();
            assert_eq!(err.field.to_string(), field, "{err}");
        }
    }
}
