//! Blend problem files (DESIGN section 7, JSON; TOML with the same fields is accepted).

use std::path::Path;

use serde::Deserialize;

use crate::core::geometry::{Side, Vec3};
use crate::core::transition::blend::{
    BlendProblem, BlendSubject, DEFAULT_LAMBDA, DEFAULT_SAMPLES, DEFAULT_V_MAX,
};
use crate::files::FileError;
use crate::files::document::{Format, deserialize, read_text};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemDoc {
    subjects: [SubjectDoc; 2],
    start: [f64; 3],
    end: [f64; 3],
    #[serde(default = "default_samples")]
    samples: usize,
    #[serde(default = "default_lambda")]
    lambda: f64,
    #[serde(default = "default_v_max")]
    v_max: f64,
    #[serde(default)]
    side: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SubjectDoc {
    position: [f64; 3],
    d_min: f64,
}

fn default_samples() -> usize {
    DEFAULT_SAMPLES
}
fn default_lambda() -> f64 {
    DEFAULT_LAMBDA
}
fn default_v_max() -> f64 {
    DEFAULT_V_MAX
}

/// Parse and validate the text of a blend problem file.
pub fn parse_problem(path: &Path, text: &str) -> Result<BlendProblem, FileError> {
    let format = Format::of(path)?;
    let doc: ProblemDoc = deserialize(path, text, format)?;
    let side = match doc.side {
        None | Some(1) => Side::Positive,
        Some(-1) => Side::Negative,
        Some(other) => {
            return Err(FileError {
                path: path.to_owned(),
                field: Some("side".into()),
                line: None,
                problem: format!("must be 1 or -1, got {other}"),
            });
        }
    };
    let problem = BlendProblem {
        subjects: doc.subjects.map(|s| BlendSubject {
            position_m: Vec3::from(s.position),
            d_min_m: s.d_min,
        }),
        start_m: Vec3::from(doc.start),
        end_m: Vec3::from(doc.end),
        samples: doc.samples,
        lambda: doc.lambda,
        v_max: doc.v_max,
        side,
    };
    problem.validate().map_err(|e| FileError {
        path: path.to_owned(),
        field: Some(e.field.into()),
        line: None,
        problem: e.problem,
    })?;
    Ok(problem)
}

/// Read, parse and validate a blend problem file.
pub fn load_problem(path: &Path) -> Result<BlendProblem, FileError> {
    Format::of(path)?;
    parse_problem(path, &read_text(path)?)
}
