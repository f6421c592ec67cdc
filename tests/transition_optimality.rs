//! Optimality of the blend solver against a general nonlinear solver (DESIGN section 5): on the
//! same problem the product's objective is no worse than that of an SQP started from the paper's
//! `w = 1/2` initialisation (tests/support/sqp.rs), within 0.1%.
//!
//! The exact sample-constrained optimum may dip a few millimetres into a sphere between samples
//! and the product's plan may not, so the SQP solves the problem with every `d_min` grown by
//! 1 cm while the product solves the problem as posed. Wherever the SQP converges to a
//! sample-feasible point:
//! - the product must not call the problem infeasible;
//! - the product's objective must be at most the SQP's times 1.001 (plus 1e-12), provided the
//!   SQP's plan is itself a plan the product could have returned: continuously safe for the
//!   spheres as posed. Where 1 cm does not cover the SQP's own dip between samples (long
//!   intervals grazing a sphere), its objective is no bound on a safe plan; those cases are
//!   counted and printed, not compared.
//!
//! The two ends are the given cameras, the same whatever `w`: the SQP constrains the samples
//! between them (an end that stands less than 1 cm from a sphere, as a shot pushed back onto
//! one does, is inside the grown sphere, and no blend can change that).
//!
//! Every product solution is also checked: the discretisation, the bounds, the samples, the
//! objective and the continuous path (every 5 mm). The random problems come from
//! tests/support/problems.rs; most of them have a safe average (`J = 0` for both), so a second
//! property draws only problems whose average is blocked, and a third draws the director's
//! problems (tests/support/shot_problems.rs: two composed shots, ends on or just outside a
//! sphere) whose average is blocked; `transition_touching_ends` judges those against an
//! exhaustive reference too. The normal runs use a fixed seed, so a failure reproduces; the
//! long `#[ignore]`d runs draw a new seed each time.

#[path = "support/problems.rs"]
mod problems;
#[path = "support/shot_problems.rs"]
mod shot_problems;
#[path = "support/sqp.rs"]
mod sqp;

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use cinepilot::core::transition::blend::{BlendProblem, BlendSolution, objective, roll_out};
use cinepilot::core::transition::solver::{BlendOutcome, solve};
use cinepilot::files::load_problem;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// The product may be this much worse than the SQP, relatively (0.1%) ...
const RELATIVE_TOLERANCE: f64 = 1e-3;
/// ... and absolutely, for objectives at zero.
const ABSOLUTE_TOLERANCE: f64 = 1e-12;
/// How much every `d_min` grows for the SQP's problem, metres.
const GROWTH_M: f64 = 0.01;
/// Spacing of the continuous-path checks, metres.
const DENSE_SPACING_M: f64 = 0.005;

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/transition")
}

/// `problem` with every `d_min` grown by [`GROWTH_M`].
fn grown(problem: &BlendProblem) -> BlendProblem {
    let mut grown = *problem;
    for subject in &mut grown.subjects {
        subject.d_min_m += GROWTH_M;
    }
    grown
}

/// The problem in the problem-file format (DESIGN section 7), numbers at full precision, so a
/// failure can be kept as a fixture.
fn problem_json(problem: &BlendProblem) -> String {
    let subjects: Vec<serde_json::Value> = problem
        .subjects
        .iter()
        .map(|s| {
            serde_json::json!({
                "position": [s.position_m.x, s.position_m.y, s.position_m.z],
                "d_min": s.d_min_m,
            })
        })
        .collect();
    serde_json::json!({
        "subjects": subjects,
        "start": [problem.start_m.x, problem.start_m.y, problem.start_m.z],
        "end": [problem.end_m.x, problem.end_m.y, problem.end_m.z],
        "samples": problem.samples,
        "lambda": problem.lambda,
        "v_max": problem.v_max,
        "side": problem.side.as_i8(),
    })
    .to_string()
}

/// The product's solution keeps every normative constraint and the continuous path is safe.
fn check_product(problem: &BlendProblem, s: &BlendSolution) -> Result<(), String> {
    let (n, h) = (problem.samples, problem.h());
    if s.w.len() != n + 1 || s.v.len() != n {
        return Err(format!("{} states and {} controls", s.w.len(), s.v.len()));
    }
    for (k, (got, want)) in roll_out(&s.w[0], &s.v, h).iter().zip(&s.w).enumerate() {
        if (0..5).any(|m| (got[m] - want[m]).abs() > 1e-12 * (1.0 + want[m].abs())) {
            return Err(format!("state {k} does not follow the discretisation"));
        }
    }
    if let Some(k) = s.v.iter().position(|v| v.abs() > problem.v_max) {
        return Err(format!("|v_{k}| = {} > v_max", s.v[k].abs()));
    }
    let paths = problem.basis();
    for (k, x) in s.w.iter().enumerate() {
        if !(0.0..=1.0).contains(&x[0]) {
            return Err(format!("w_{k} = {} outside [0, 1]", x[0]));
        }
        let p = paths.blend(problem.u(k), x[0]);
        for (i, subject) in problem.subjects.iter().enumerate() {
            if (p - subject.position_m).norm() < subject.d_min_m {
                return Err(format!("sample {k} inside sphere {i}"));
            }
        }
    }
    let j = objective(&s.w, h, problem.lambda);
    if (j - s.objective).abs() > 1e-12 * (1.0 + j) {
        return Err(format!("objective {} but the states give {j}", s.objective));
    }
    let dense = problem.dense_clearance(&paths, &s.w, &s.v, DENSE_SPACING_M);
    if dense.clearance_m < 0.0 {
        return Err(format!(
            "the continuous path is {:.4} m inside sphere {} on interval {}",
            -dense.clearance_m, dense.subject, dense.interval
        ));
    }
    Ok(())
}

/// The SQP's point is what it claims, checked without its own code: the discretisation, the
/// objective and every sample outside every (grown) sphere.
fn check_sqp(problem: &BlendProblem, r: &sqp::SqpResult) -> Result<(), String> {
    let h = problem.h();
    let states = roll_out(&r.w[0], &r.v, h);
    let paths = problem.basis();
    for (k, (x, claimed)) in states.iter().zip(&r.w).enumerate() {
        let p = paths.blend(problem.u(k), x[0]);
        // The ends do not depend on w (see sqp.rs): they may stand inside a grown sphere.
        let end = k == 0 || k == problem.samples;
        let inside = !end
            && problem.subjects.iter().any(|s| {
                (p - s.position_m).norm_squared() < s.d_min_m * s.d_min_m - sqp::VIOLATION_TOL_M2
            });
        if x != claimed || inside || !(-1e-9..=1.0 + 1e-9).contains(&x[0]) {
            return Err(format!("the SQP's sample {k} is not feasible"));
        }
    }
    if (objective(&states, h, problem.lambda) - r.objective).abs() > 1e-12 * (1.0 + r.objective) {
        return Err("the SQP's objective does not match its states".into());
    }
    Ok(())
}

/// Counts over one run of comparisons (after a failure, the shrinking runs count too).
#[derive(Default)]
struct Tally {
    cases: usize,
    sqp_failed: usize,
    sqp_converged: usize,
    /// The SQP's plan dips into a sphere as posed: not compared.
    sqp_plan_unsafe: usize,
    /// ... and of those, where the product's objective is above the SQP's by more than 0.1%.
    sqp_plan_unsafe_product_higher: usize,
    product_better: usize,
    ties: usize,
    /// Largest product / SQP objective where both are above the absolute tolerance.
    worst_ratio: f64,
}

impl Tally {
    fn print(&self, label: &str) {
        eprintln!(
            "{label}: {} cases; SQP converged {} (failed {}); compared {}: product better by \
             more than 0.1% in {}, within 0.1% in {}; worst product/SQP ratio {:.6}; SQP plan \
             dips into a sphere as posed in {} (not compared; product above it by more than \
             0.1% in {})",
            self.cases,
            self.sqp_converged,
            self.sqp_failed,
            self.product_better + self.ties,
            self.product_better,
            self.ties,
            self.worst_ratio,
            self.sqp_plan_unsafe,
            self.sqp_plan_unsafe_product_higher,
        );
    }
}

/// Solve `problem` with the product and its grown version with the SQP, check both, compare.
fn compare(problem: &BlendProblem, tally: &mut Tally) -> Result<(), String> {
    tally.cases += 1;
    let product = solve(problem);
    if let BlendOutcome::Solved(s) = &product {
        check_product(problem, s)
            .map_err(|e| format!("product: {e}; problem: {}", problem_json(problem)))?;
    }
    let reference_problem = grown(problem);
    let Some(reference) = sqp::solve(&reference_problem) else {
        tally.sqp_failed += 1;
        return Ok(());
    };
    tally.sqp_converged += 1;
    check_sqp(&reference_problem, &reference)
        .map_err(|e| format!("{e}; problem: {}", problem_json(problem)))?;
    let paths = problem.basis();
    let reference_clearance = problem
        .dense_clearance(&paths, &reference.w, &reference.v, DENSE_SPACING_M)
        .clearance_m;
    let s = match product {
        BlendOutcome::Solved(s) => s,
        // The product claims no continuously safe blend exists; a sample-feasible point whose
        // path cuts a sphere between samples does not refute that.
        BlendOutcome::Infeasible { .. } if reference_clearance < 0.0 => {
            tally.sqp_plan_unsafe += 1;
            return Ok(());
        }
        BlendOutcome::Infeasible { reason, .. } => {
            return Err(format!(
                "the product says infeasible ({reason}), but the SQP found a continuously safe \
                 plan (clearance {reference_clearance:.4} m) with d_min grown by {GROWTH_M} m, \
                 J = {}; problem: {}",
                reference.objective,
                problem_json(problem)
            ));
        }
    };
    let higher =
        s.objective > reference.objective * (1.0 + RELATIVE_TOLERANCE) + ABSOLUTE_TOLERANCE;
    if reference_clearance < 0.0 {
        tally.sqp_plan_unsafe += 1;
        tally.sqp_plan_unsafe_product_higher += usize::from(higher);
        return Ok(());
    }
    if higher {
        return Err(format!(
            "the product's objective {} is above the SQP's {} (ratio {}) with d_min grown by \
             {GROWTH_M} m; the SQP's plan keeps {reference_clearance:.4} m from the spheres as \
             posed; problem: {}",
            s.objective,
            reference.objective,
            s.objective / reference.objective,
            problem_json(problem)
        ));
    }
    if s.objective * (1.0 + RELATIVE_TOLERANCE) < reference.objective {
        tally.product_better += 1;
    } else {
        tally.ties += 1;
    }
    if reference.objective > ABSOLUTE_TOLERANCE {
        tally.worst_ratio = tally.worst_ratio.max(s.objective / reference.objective);
    }
    Ok(())
}

/// Seed of the normal runs, so that they are reproducible (`PROPTEST_RNG_SEED` overrides it);
/// the long, ignored runs draw a fresh seed each time.
const SEED: u64 = 20261214;

/// Compare on `cases` random problems, only those with a blocked average if `blocked_only`.
fn compare_on_random_problems(cases: u32, blocked_only: bool, seed: Option<u64>) {
    let (mut runner, rng_seed) = problems::seeded_runner(cases, seed);
    let tally = RefCell::new(Tally::default());
    let check = |p: BlendProblem| compare(&p, &mut tally.borrow_mut()).map_err(TestCaseError::fail);
    let strategy = problems::problem_strategy(problems::SAMPLES);
    let result = if blocked_only {
        runner.run(
            &strategy.prop_filter("the average dips into a sphere", problems::average_blocked),
            check,
        )
    } else {
        runner.run(&strategy, check)
    };
    let label = if blocked_only {
        "random problems with a blocked average"
    } else {
        "random problems"
    };
    tally.borrow().print(&format!("{label} (seed {rng_seed})"));
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn random_problems_are_no_worse_than_the_sqp() {
    compare_on_random_problems(300, false, Some(SEED));
}

#[test]
fn random_problems_with_a_blocked_average_are_no_worse_than_the_sqp() {
    compare_on_random_problems(200, true, Some(SEED));
}

#[test]
#[ignore = "about 30 s: cargo test --test transition_optimality -- --ignored"]
fn many_random_problems_are_no_worse_than_the_sqp() {
    compare_on_random_problems(3000, false, None);
}

#[test]
#[ignore = "about 4 minutes: cargo test --test transition_optimality -- --ignored"]
fn many_random_problems_with_a_blocked_average_are_no_worse_than_the_sqp() {
    compare_on_random_problems(3000, true, None);
}

/// Compare on `cases` of the director's problems whose average is blocked
/// (`support/shot_problems.rs`: shots pushed back onto a sphere, ends on or just outside it).
fn compare_on_directors_problems(cases: u32, seed: Option<u64>) {
    let tally = RefCell::new(Tally::default());
    shot_problems::check_blocked_shot_problems(
        cases,
        seed,
        |sp| compare(&sp.problem, &mut tally.borrow_mut()),
        |label| tally.borrow().print(label),
    );
}

#[test]
fn directors_problems_touching_a_sphere_are_no_worse_than_the_sqp() {
    compare_on_directors_problems(150, Some(SEED));
}

#[test]
#[ignore = "a few minutes: cargo test --test transition_optimality -- --ignored"]
fn many_directors_problems_touching_a_sphere_are_no_worse_than_the_sqp() {
    compare_on_directors_problems(3000, None);
}

#[test]
fn fixtures_are_no_worse_than_the_sqp() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(fixture_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    let mut tally = Tally::default();
    for path in &paths {
        let problem = load_problem(path).unwrap();
        compare(&problem, &mut tally).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    tally.print("fixtures");
}

#[test]
fn the_sqp_returns_a_safe_average_exactly() {
    let problem = load_problem(&fixture_dir().join("average-safe.json")).unwrap();
    let r = sqp::solve(&grown(&problem)).expect("the SQP converges at w = 1/2");
    assert_eq!(r.objective, 0.0);
    assert_eq!(r.iterations, 1);
    assert!(r.w.iter().all(|x| x[0] == 0.5));
}

#[test]
fn a_trapped_camera_defeats_the_sqp_too() {
    let problem = load_problem(&fixture_dir().join("trapped-between-spheres.json")).unwrap();
    assert!(matches!(solve(&problem), BlendOutcome::Infeasible { .. }));
    for p in [problem, grown(&problem)] {
        if let Ok(r) = sqp::solve_explained(&p) {
            panic!(
                "the SQP found a sample-feasible point, J = {}, largest violation {:e}",
                r.objective, r.max_violation
            );
        }
    }
}
