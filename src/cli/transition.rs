//! `cinepilot transition --problem FILE`: solve one blend problem and print one JSON object
//! (DESIGN section 7); exit 0 solved, 3 infeasible, 2 bad input.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args as ClapArgs;
use serde_json::json;

use crate::cli::CliError;
use crate::core::transition::solver::{BlendOutcome, solve};
use crate::files::load_problem;

#[derive(Debug, ClapArgs)]
pub struct TransitionArgs {
    /// Blend problem file (.json or .toml): subjects, start, end, samples, lambda, v_max, side.
    #[arg(long, value_name = "FILE")]
    pub problem: PathBuf,
}

pub(super) fn run(args: &TransitionArgs, out: &mut impl Write) -> Result<(), CliError> {
    let problem = load_problem(&args.problem)?;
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
                "blocked": blocked.iter().map(|(k, i)| json!({"sample": k, "subject": i})).collect::<Vec<_>>(),
                "solve_ms": solve_ms,
            });
            writeln!(out, "{value}")?;
            Err(CliError::NoSafeResult(format!(
                "{}: infeasible: {reason}",
                args.problem.display()
            )))
        }
    }
}
