//! `cinepilot transition`: with `--problem FILE`, solve one blend problem and print one JSON
//! object (DESIGN section 7); with `--scene FILE --from SHOT --to SHOT`, plan the full timed
//! trajectory from one composed shot to another. Exit 0 solved, 3 no safe or flyable result,
//! 2 bad input.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args as ClapArgs;
use serde_json::{Map, Value, json};

use crate::cli::CliError;
use crate::cli::shot::{parse_shot_type, vec_json};
use crate::core::geometry::Side;
use crate::core::model::Scene;
use crate::core::plan::{PlanError, PlanSettings, plan_move};
use crate::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use crate::core::timing::TrajectorySample;
use crate::core::transition::solver::{BlendOutcome, BlendWorkspace, solve};
use crate::files::{default_vehicle_path, load_problem, load_scene, load_vehicle};

#[derive(Debug, ClapArgs)]
pub struct TransitionArgs {
    /// Blend problem file (.json or .toml): subjects, start, end, samples, lambda, v_max, side.
    #[arg(long, value_name = "FILE", required_unless_present = "scene", conflicts_with_all = ["scene", "from", "to"])]
    pub problem: Option<PathBuf>,
    /// Scene file (.toml or .json) to plan a shot-to-shot transition in.
    #[arg(long, value_name = "FILE", requires_all = ["from", "to"])]
    pub scene: Option<PathBuf>,
    /// The shot the camera starts in.
    #[arg(long, value_name = "SHOT", value_parser = parse_shot_type, requires = "scene")]
    pub from: Option<ShotType>,
    /// The shot the camera ends in.
    #[arg(long, value_name = "SHOT", value_parser = parse_shot_type, requires = "scene")]
    pub to: Option<ShotType>,
    /// Primary subject of single-subject shots, by name (default: the first subject).
    #[arg(long, value_name = "NAME")]
    pub primary: Option<String>,
    /// Primary of the end shot, if it differs (e.g. internal A to internal B).
    #[arg(long, value_name = "NAME")]
    pub to_primary: Option<String>,
    /// Side of the line of action, +1 or -1 (default: the side that sees more faces).
    #[arg(long, value_name = "+1|-1", value_parser = crate::cli::shot::parse_side, allow_hyphen_values = true)]
    pub side: Option<Side>,
    /// Vehicle profile (default: assets/vehicles/solo.toml).
    #[arg(long, value_name = "FILE")]
    pub vehicle: Option<PathBuf>,
    /// Director's pace factor (>= 1), instead of the vehicle profile's.
    #[arg(long, value_name = "X")]
    pub pace: Option<f64>,
    /// Blend intervals N for --scene (DESIGN section 5; default 50).
    #[arg(long, value_name = "N", default_value_t = crate::core::transition::blend::DEFAULT_SAMPLES, conflicts_with = "problem")]
    pub samples: usize,
    /// Smoothness weight lambda for --scene (default 1e-9).
    #[arg(long, value_name = "L", default_value_t = crate::core::transition::blend::DEFAULT_LAMBDA, conflicts_with = "problem")]
    pub lambda: f64,
    /// Bound on the blend's fifth derivative for --scene (default 1e5).
    #[arg(long, value_name = "V", default_value_t = crate::core::transition::blend::DEFAULT_V_MAX, conflicts_with = "problem")]
    pub v_max: f64,
    /// Trajectory sample rate, Hz.
    #[arg(long, value_name = "HZ", default_value_t = crate::core::timing::DEFAULT_RATE_HZ)]
    pub rate: f64,
}

pub(super) fn run(
    args: &TransitionArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    match &args.problem {
        Some(path) => run_problem(path, out),
        None => run_scene(args, library, out),
    }
}

fn run_problem(path: &std::path::Path, out: &mut impl Write) -> Result<(), CliError> {
    let problem = load_problem(path)?;
    let started = Instant::now();
    let outcome = solve(&problem);
    let solve_ms = started.elapsed().as_secs_f64() * 1e3;
    match outcome {
        BlendOutcome::Solved(s) => {
            let value = json!({
                "status": "solved",
                "objective": s.objective,
                "w": s.w,
                "v": s.v,
                "path": s.path_m.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
                "solve_ms": solve_ms,
                "min_clearance_m": s.min_clearance_m,
            });
            writeln!(out, "{value}")?;
            Ok(())
        }
        BlendOutcome::Infeasible { reason, blocked } => {
            let value = json!({
                "status": "infeasible",
                "reason": reason,
                "blocked": blocked_json(&blocked),
                "solve_ms": solve_ms,
            });
            writeln!(out, "{value}")?;
            Err(CliError::NoSafeResult(format!(
                "{}: infeasible: {reason}",
                path.display()
            )))
        }
    }
}

fn blocked_json(blocked: &[(usize, usize)]) -> Vec<Value> {
    blocked
        .iter()
        .map(|(k, i)| json!({"sample": k, "subject": i}))
        .collect()
}

fn subject_index(scene: &Scene, path: &std::path::Path, name: &str) -> Result<usize, CliError> {
    scene.subject_index(name).ok_or_else(|| {
        CliError::BadInput(format!(
            "unknown primary {name:?}: the subjects of {} are {:?} and {:?}",
            path.display(),
            scene.subjects[0].name,
            scene.subjects[1].name
        ))
    })
}

fn run_scene(
    args: &TransitionArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    let (Some(scene_path), Some(from), Some(to)) = (&args.scene, args.from, args.to) else {
        return Err(CliError::BadInput(
            "give --problem FILE, or --scene FILE --from SHOT --to SHOT".into(),
        ));
    };
    let scene = load_scene(scene_path)?;
    let vehicle_path = args.vehicle.clone().unwrap_or_else(default_vehicle_path);
    let mut profile = load_vehicle(&vehicle_path)?;
    if let Some(pace) = args.pace {
        if !(pace.is_finite() && pace >= 1.0) {
            return Err(CliError::BadInput(format!(
                "--pace must be a number >= 1, got {pace}"
            )));
        }
        profile.pace_factor = pace;
    }
    if !(args.rate.is_finite() && args.rate > 0.0) {
        return Err(CliError::BadInput(format!(
            "--rate must be a positive number of samples per second, got {}",
            args.rate
        )));
    }
    let primary = match &args.primary {
        Some(name) => Some(subject_index(&scene, scene_path, name)?),
        None => None,
    };
    let to_primary = match &args.to_primary {
        Some(name) => Some(subject_index(&scene, scene_path, name)?),
        None => primary,
    };
    let side = match args.side {
        Some(side) => side,
        None => session_side(&scene).map_err(|e| CliError::NoSafeResult(e.to_string()))?,
    };
    let compose_end = |shot, primary| {
        let request = ShotRequest {
            shot,
            primary,
            side: Some(side),
        };
        compose(&scene, library, &request).map_err(|e| {
            CliError::NoSafeResult(format!(
                "{}: no {} shot: {e}",
                scene_path.display(),
                shot.as_str()
            ))
        })
    };
    let start_shot = compose_end(from, primary)?;
    let end_shot = compose_end(to, to_primary)?;
    let settings = PlanSettings {
        samples: args.samples,
        lambda: args.lambda,
        v_max: args.v_max,
        rate_hz: args.rate,
        rest_point_allowance_m: 0.0,
    };
    let started = Instant::now();
    let planned = plan_move(
        &scene,
        &start_shot.pose,
        &end_shot.pose,
        side,
        &profile,
        &settings,
        &mut BlendWorkspace::default(),
    );
    let plan_ms = started.elapsed().as_secs_f64() * 1e3;
    let ends = json!({
        "from": {"shot": from.as_str(), "look_from": vec_json(&start_shot.pose.look_from_m),
                 "look_at": vec_json(&start_shot.pose.look_at_m), "fov_deg": start_shot.pose.fov_rad.to_degrees()},
        "to": {"shot": to.as_str(), "look_from": vec_json(&end_shot.pose.look_from_m),
               "look_at": vec_json(&end_shot.pose.look_at_m), "fov_deg": end_shot.pose.fov_rad.to_degrees()},
    });
    let plan = match planned {
        Ok(plan) => plan,
        Err(e @ PlanError::Invalid(_)) => {
            return Err(CliError::BadInput(format!("{}: {e}", scene_path.display())));
        }
        Err(e) => {
            let (status, blocked) = match &e {
                PlanError::NoSafeBlend { blocked, .. } => ("infeasible", blocked_json(blocked)),
                _ => ("not_flyable", Vec::new()),
            };
            let mut value = json!({"status": status, "reason": e.to_string(), "blocked": blocked,
                                   "side": side.as_i8(), "plan_ms": plan_ms});
            merge(&mut value, ends);
            writeln!(out, "{value}")?;
            return Err(CliError::NoSafeResult(format!(
                "{}: {e}",
                scene_path.display()
            )));
        }
    };
    let timing = &plan.trajectory.timing;
    let peak: Map<String, Value> = timing
        .peak_usage
        .iter()
        .map(|(l, u)| (l.as_str().to_string(), json!(u)))
        .collect();
    let mut value = json!({
        "status": "planned",
        "vehicle": profile.name,
        "side": side.as_i8(),
        "duration_s": timing.duration_s,
        "shortest_duration_s": timing.shortest_duration_s,
        "pace_factor": timing.pace_factor,
        "binding_limit": timing.binding_limit.map(|l| l.as_str()),
        "min_clearance_m": plan.blend.min_clearance_m,
        "gimbal_saturation_deg": timing.gimbal_saturation_rad.to_degrees(),
        "objective": plan.blend.objective,
        "plan_ms": plan_ms,
        "rate_hz": plan.trajectory.rate_hz,
        "peak_usage": peak,
        "samples": plan.trajectory.samples.iter().map(sample_json).collect::<Vec<_>>(),
    });
    merge(&mut value, ends);
    writeln!(out, "{value}")?;
    Ok(())
}

fn merge(into: &mut Value, from: Value) {
    if let (Value::Object(a), Value::Object(b)) = (into, from) {
        a.extend(b);
    }
}

fn sample_json(s: &TrajectorySample) -> Value {
    json!({
        "t": s.t_s,
        "look_from": vec_json(&s.look_from_m),
        "velocity": vec_json(&s.velocity_m_s),
        "acceleration": vec_json(&s.acceleration_m_s2),
        "jerk": vec_json(&s.jerk_m_s3),
        "look_at": vec_json(&s.look_at_m),
        "yaw_deg": s.yaw_rad.to_degrees(),
        "yaw_rate_deg_s": s.yaw_rate_rad_s.to_degrees(),
        "gimbal_pitch_deg": s.gimbal_pitch_rad.to_degrees(),
        "gimbal_rate_deg_s": s.gimbal_rate_rad_s.to_degrees(),
        "view_pitch_deg": s.view_pitch_rad.to_degrees(),
        "fov_deg": s.fov_rad.to_degrees(),
    })
}
