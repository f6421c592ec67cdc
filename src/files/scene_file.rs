//! Scene files (DESIGN section 7): TOML, or JSON with the same fields.
//!
//! Owns the document layout of a scene; the core's `SceneInput::validate` owns its invariants.

use std::path::Path;

use serde::Deserialize;

use crate::core::model::{DEFAULT_ASPECT, Scene, SceneInput, SubjectInput};
use crate::files::FileError;
use crate::files::document::{Format, deserialize, locate, read_text};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneDoc {
    camera: CameraDoc,
    subjects: Vec<SubjectDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDoc {
    fov_max_deg: f64,
    #[serde(default = "default_aspect")]
    aspect: f64,
}

fn default_aspect() -> f64 {
    DEFAULT_ASPECT
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SubjectDoc {
    name: String,
    position: [f64; 3],
    gaze: [f64; 3],
    height: f64,
    d_min: f64,
}

/// Parse and validate the text of a scene file; `path` names it in errors and picks the format.
pub fn parse_scene(path: &Path, text: &str) -> Result<Scene, FileError> {
    let format = Format::of(path)?;
    let doc: SceneDoc = deserialize(path, text, format)?;
    let input = SceneInput {
        fov_max_deg: doc.camera.fov_max_deg,
        aspect: doc.camera.aspect,
        subjects: doc
            .subjects
            .into_iter()
            .map(|s| SubjectInput {
                name: s.name,
                position_m: s.position,
                gaze: s.gaze,
                height_m: s.height,
                d_min_m: s.d_min,
            })
            .collect(),
    };
    input.validate().map_err(|e| locate(path, text, format, e))
}

/// Read, parse and validate a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, FileError> {
    Format::of(path)?;
    parse_scene(path, &read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[camera]
fov_max_deg = 50.0

[[subjects]]
name = "A"
position = [0, 0, 1.65]
gaze = [1.0, 0.0, 0.0]
height = 1.75
d_min = 2.0

[[subjects]]
name = "B"
position = [3.0, 0.0, 1.6]
gaze = [-1.0, 0.0, 0.0]
height = 1.7
d_min = 2.0
"#;

    #[test]
    fn toml_and_json_agree() {
        let toml_scene = parse_scene(Path::new("s.toml"), GOOD).unwrap();
        let json = r#"{"camera": {"fov_max_deg": 50.0},
            "subjects": [
              {"name": "A", "position": [0, 0, 1.65], "gaze": [1, 0, 0], "height": 1.75, "d_min": 2.0},
              {"name": "B", "position": [3, 0, 1.6], "gaze": [-1, 0, 0], "height": 1.7, "d_min": 2.0}]}"#;
        let json_scene = parse_scene(Path::new("s.json"), json).unwrap();
        assert_eq!(toml_scene, json_scene);
        assert!((toml_scene.camera.aspect - 16.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn semantic_errors_carry_the_toml_line() {
        let bad = GOOD.replace("gaze = [-1.0, 0.0, 0.0]", "gaze = [-1.0, 0.5, 0.0]");
        let e = parse_scene(Path::new("s.toml"), &bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("subjects[1].gaze"));
        assert_eq!(e.line, Some(15));
        assert!(e.problem.contains("unit vector"), "{e}");
    }

    #[test]
    fn type_and_missing_field_errors_name_the_field() {
        let bad = GOOD.replace("height = 1.7\n", "height = \"tall\"\n");
        let e = parse_scene(Path::new("s.toml"), &bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("subjects[1].height"), "{e}");
        assert_eq!(e.line, Some(16));
        let bad = GOOD.replace("d_min = 2.0\n\n[[subjects]]", "\n[[subjects]]");
        let e = parse_scene(Path::new("s.toml"), &bad).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("subjects[0].d_min"), "{e}");
        let e = parse_scene(
            Path::new("s.json"),
            r#"{"camera": {"fov_max_deg": "wide"}, "subjects": []}"#,
        )
        .unwrap_err();
        assert_eq!(e.field.as_deref(), Some("camera.fov_max_deg"), "{e}");
        assert_eq!(e.line, Some(1));
    }

    #[test]
    fn unknown_extension_is_rejected() {
        let e = parse_scene(Path::new("scene.yaml"), GOOD).unwrap_err();
        assert!(e.problem.contains(".toml or .json"));
    }
}
