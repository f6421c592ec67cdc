//! `cinepilot shot`: one shot as one JSON object (DESIGN section 7), or every shot of a scene as
//! one JSON object per line (`--all`), or a table (`--format table`).

use std::io::Write;
use std::path::PathBuf;

use clap::{Args as ClapArgs, ValueEnum};
use serde_json::{Value, json};

use crate::cli::CliError;
use crate::cli::table;
use crate::core::geometry::{Side, Vec3};
use crate::core::model::Scene;
use crate::core::shots::{Frame, Shot, ShotError, ShotLibrary, ShotRequest, ShotType, compose};
use crate::files::load_scene;

#[derive(Debug, ClapArgs)]
pub struct ShotArgs {
    /// Scene file (.toml or .json).
    #[arg(long, value_name = "FILE")]
    pub scene: PathBuf,
    /// Shot type: apex, close-apex, internal, external, apex-above, external-above.
    #[arg(long, value_name = "TYPE", value_parser = parse_shot_type, required_unless_present = "all", conflicts_with = "all")]
    pub shot: Option<ShotType>,
    /// Every shot type, with internal and external shots for each subject as primary.
    #[arg(long)]
    pub all: bool,
    /// Primary subject of single-subject shots, by name (default: the first subject).
    #[arg(long, value_name = "NAME")]
    pub primary: Option<String>,
    /// Side of the line of action, +1 or -1 (default: the side that sees more faces).
    #[arg(long, value_name = "+1|-1", value_parser = parse_side, allow_hyphen_values = true)]
    pub side: Option<Side>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = OutputFormat::Json)]
    pub format: OutputFormat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OutputFormat {
    Json,
    Table,
}

pub(super) fn parse_shot_type(s: &str) -> Result<ShotType, String> {
    ShotType::parse(s).ok_or_else(|| {
        let names: Vec<&str> = ShotType::ALL.iter().map(|t| t.as_str()).collect();
        format!("unknown shot type; expected one of {}", names.join(", "))
    })
}

pub(super) fn parse_side(s: &str) -> Result<Side, String> {
    match s {
        "+1" | "1" => Ok(Side::Positive),
        "-1" => Ok(Side::Negative),
        _ => Err("the side must be +1 or -1".into()),
    }
}

/// One composition request with its result.
pub(super) struct Outcome {
    pub request: ShotRequest,
    pub result: Result<Shot, ShotError>,
}

/// Every request `--all` makes: each shot type once, single-subject types once per primary.
pub(super) fn all_requests(library: &ShotLibrary, side: Option<Side>) -> Vec<ShotRequest> {
    let mut requests = Vec::new();
    for shot in ShotType::ALL {
        let both = library.spec(shot).is_some_and(|s| s.frame == Frame::Both);
        let primaries: &[Option<usize>] = if both { &[None] } else { &[Some(0), Some(1)] };
        for &primary in primaries {
            requests.push(ShotRequest {
                shot,
                primary,
                side,
            });
        }
    }
    requests
}

pub(super) fn compose_all(
    scene: &Scene,
    library: &ShotLibrary,
    side: Option<Side>,
) -> Vec<Outcome> {
    all_requests(library, side)
        .into_iter()
        .map(|request| Outcome {
            request,
            result: compose(scene, library, &request),
        })
        .collect()
}

pub(super) fn run(
    args: &ShotArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    let scene = load_scene(&args.scene)?;
    let primary = match &args.primary {
        None => None,
        Some(name) => Some(scene.subject_index(name).ok_or_else(|| {
            CliError::BadInput(format!(
                "unknown primary {name:?}: the subjects of {} are {:?} and {:?}",
                args.scene.display(),
                scene.subjects[0].name,
                scene.subjects[1].name
            ))
        })?),
    };
    let outcomes = match args.shot {
        Some(shot) => {
            let request = ShotRequest {
                shot,
                primary,
                side: args.side,
            };
            vec![Outcome {
                request,
                result: compose(&scene, library, &request),
            }]
        }
        None => compose_all(&scene, library, args.side),
    };
    match args.format {
        OutputFormat::Table => table::write(&scene, &outcomes, out)?,
        OutputFormat::Json => {
            for o in &outcomes {
                writeln!(out, "{}", outcome_json(&scene, library, o))?;
            }
        }
    }
    if let (Some(_), [Outcome { result: Err(e), .. }]) = (args.shot, outcomes.as_slice()) {
        return Err(CliError::NoSafeResult(e.to_string()));
    }
    Ok(())
}

pub(super) fn vec_json(v: &Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// The JSON object of one outcome: DESIGN section 7's fields first, then diagnostics.
pub(super) fn outcome_json(scene: &Scene, library: &ShotLibrary, o: &Outcome) -> Value {
    let shot_type = o.request.shot;
    let single = library
        .spec(shot_type)
        .is_some_and(|s| s.frame != Frame::Both);
    let primary_name = single.then(|| {
        scene.subjects[o.request.primary.unwrap_or(0).min(1)]
            .name
            .clone()
    });
    match &o.result {
        Err(e) => json!({
            "shot": shot_type.as_str(),
            "primary": primary_name,
            "error": e.to_string(),
        }),
        Ok(shot) => {
            let basis = crate::core::projection::CameraBasis::looking_along(
                &(shot.pose.look_at_m - shot.pose.look_from_m),
            )
            .expect("composed poses have a basis");
            let subjects: Vec<Value> = shot
                .subjects
                .iter()
                .map(|s| {
                    json!({
                        "name": s.name,
                        "eye_screen": s.eye_screen.map(|p| json!([p.x, p.y])),
                        "depth_m": s.eye_screen.map(|p| p.depth_m),
                        "distance_m": s.distance_m,
                        "clearance_m": s.clearance_m,
                        "face_visible": s.face_visible,
                        "in_frame": s.in_frame(),
                    })
                })
                .collect();
            json!({
                "shot": shot_type.as_str(),
                "primary": primary_name,
                "look_from": vec_json(&shot.pose.look_from_m),
                "look_at": vec_json(&shot.pose.look_at_m),
                "fov_deg": shot.pose.fov_rad.to_degrees(),
                "side": shot.side.as_i8(),
                "cropped": shot.cropped,
                "fov_max_deg": shot.crop.fov_max_rad.to_degrees(),
                "crop_factor": shot.crop.factor(),
                "resolution": shot.crop.resolution(),
                "yaw_deg": basis.yaw_rad().to_degrees(),
                "pitch_deg": basis.pitch_rad().to_degrees(),
                "framed_screen": [shot.framed_screen.x, shot.framed_screen.y],
                "heads_below_eye_line": shot.heads_below_eye_line,
                "widened": shot.widened,
                "min_clearance_m": shot.min_clearance_m(),
                "subjects": subjects,
                "warnings": shot.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            })
        }
    }
}
