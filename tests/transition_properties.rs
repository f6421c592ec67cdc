//! Property tests of the blend solver (DESIGN section 5) on random problems from
//! `support/problems.rs`: two people 0.3-12 m apart with 0.5-3 m spheres, cameras at any bearing,
//! a third of the ends on the far side of a subject and a tenth nearly antipodal.
//!
//! Each case solves one problem and judges the outcome with checks that recompute everything
//! from the problem (`support/blend_checks.rs`), never from the solver's internals:
//!
//! (a) a solved plan keeps every normative constraint: exact discretisation, `0 <= w <= 1`,
//!     `|v| <= v_max`, every sample outside every sphere, the objective, and the continuous path
//!     outside every sphere walked every 2 mm;
//! (b) when the average `w = 1/2` is continuously safe (its path walked every 2 mm keeps more than
//!     1 um clearance from every sphere), the plan is exactly `w = 1/2`, derivatives 0, `v = 0`,
//!     `J = 0`;
//! (c) the objective is honest and near-optimal: `J >= 0`, `J = 0` exactly when the plan is the
//!     average, and `J` is no worse (within the 0.1% the design allows) than the best of simple
//!     comparison plans `w = 1/2 + a phi(u)` (`phi` = 1, `4u(1-u)` or `16u^2(1-u)^2`, which follow
//!     the discretisation exactly with `v = 0`) that keep 1 cm clear of every sphere all along the
//!     path: such a plan is feasible for the design's reference problem (every `d_min` grown by
//!     1 cm), so the optimum of that problem, and the product's plan, can be no worse;
//! (d) an infeasible outcome has a reason and well-formed `(sample, subject)` pairs, the average
//!     is not safe, and the claim holds up: no comparison plan keeps 1 cm clear all along (so the
//!     reference problem has no plan either, as far as these can tell); where it says every blend
//!     at a sample is inside a sphere, every `w` on a grid of 10,001 in `[0, 1]` at each listed
//!     sample is inside one (grown by 1 cm: asserted; the true sphere: see the findings); where it
//!     says no side of the spheres is free all along, no sequence of the samples' free intervals
//!     keeps to one side of each sphere through each run of samples where it bites (same two
//!     margins).
//!
//! The share of solved / average-safe / infeasible outcomes is printed so a reader sees what the
//! random problems exercised. About 95% of the strategy's problems have a safe average, so two of
//! the runs keep only problems whose average is blocked, where (c) and (d) bite.
//!
//! FINDINGS. Four checks were once counted and printed as findings rather than failed, while
//! the solver had known faults; all four now fail every run ([`STRICT`]), and the `strict_*`
//! runs (`--ignored`) are kept as long runs of the same:
//!
//! - an infeasible claim about the samples that holds only for the spheres grown by the solver's
//!   own plan margin (fixed: a block is retried without the margin before it is reported);
//! - an infeasible outcome although a comparison plan keeps 1 cm clear all along (fixed: QP
//!   answers are checked, stalled formulations fall back, repair gaps are enumerated);
//! - a plan worse than a comparison plan by more than 0.1% (fixed: every QP answer must reach
//!   its own objective when rolled out);
//! - a continuous path that dips less than 1 um into a sphere between the solver's check points
//!   (the check is now certified at every point). Deeper dips always failed the run.
//!
//! At the fix, the long runs (20,000 problems, 5,000 and 1,000 blocked averages, 2,000 and 500
//! strict) found none.

#[path = "support/blend_checks.rs"]
mod blend_checks;
#[path = "support/problems.rs"]
mod problems;

use std::sync::Mutex;
use std::time::Instant;

use cinepilot::core::transition::blend::BlendProblem;
use cinepilot::core::transition::solver::{BlendOutcome, solve};
use proptest::strategy::Strategy;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

use blend_checks::{
    average_clearance, best_comparison, continuous_clearance, inside_interval, problem_json,
    verify_samples, verify_solution,
};
use problems::{average_blocked, problem_strategy};

/// Clearance of the average above which it counts as continuously safe, and below minus which it
/// counts as blocked; in between (never seen in practice) only (a) is asserted.
const AVERAGE_BAND_M: f64 = 1e-6;
/// Margin of the design's reference problem: every `d_min` grown by 1 cm.
const REFERENCE_MARGIN_M: f64 = 0.01;
/// Slack for a claim about the true spheres at the samples: a point closer than this to a sphere
/// counts as inside (the solver has always kept at least 1 um from the spheres at the samples).
const TRUE_SPHERE_SLACK_M: f64 = 1e-6;

#[derive(Default, Debug)]
struct Tally {
    cases: u32,
    average_safe: u32,
    bent: u32,
    borderline: u32,
    compared: u32,
    /// Largest `J / J_comparison` among bent plans with a comparison.
    worst_ratio: f64,
    infeasible_every_blend: u32,
    infeasible_spheres_meet: u32,
    infeasible_other: u32,
    /// Known product findings (see the module docs), counted, and failed only in strict runs.
    sub_micron_dips: u32,
    deepest_dip_m: f64,
    worse_than_plan: u32,
    infeasible_with_plan: u32,
    claims_for_grown_spheres: u32,
    /// The first few findings, each with its problem file.
    examples: Vec<(&'static str, String)>,
}

impl Tally {
    fn report(&self, what: &str, seconds: f64) {
        let share = |c: u32| 100.0 * c as f64 / self.cases.max(1) as f64;
        let infeasible =
            self.infeasible_every_blend + self.infeasible_spheres_meet + self.infeasible_other;
        eprintln!(
            "{what}: {} problems in {seconds:.1} s: solved with the average {:.1}%, solved bent \
             {:.1}% ({} compared with a plan 1 cm clear, worst J/J_plan {:.3}), borderline average \
             {}, infeasible {:.1}% (every blend inside {}, spheres meet {}, other {})",
            self.cases,
            share(self.average_safe),
            share(self.bent),
            self.compared,
            self.worst_ratio,
            self.borderline,
            share(infeasible),
            self.infeasible_every_blend,
            self.infeasible_spheres_meet,
            self.infeasible_other,
        );
        let findings = self.sub_micron_dips
            + self.worse_than_plan
            + self.infeasible_with_plan
            + self.claims_for_grown_spheres;
        if findings > 0 {
            eprintln!(
                "{what}: FINDINGS: {} plans dip (at most {:.2e} m) into a sphere between the \
                 solver's check points; {} plans are worse than a comparison plan; {} problems \
                 are called infeasible although a comparison plan keeps 1 cm clear; {} \
                 infeasible claims hold only for grown spheres",
                self.sub_micron_dips,
                self.deepest_dip_m,
                self.worse_than_plan,
                self.infeasible_with_plan,
                self.claims_for_grown_spheres
            );
            for (_, e) in &self.examples {
                eprintln!("  {e}");
            }
        }
    }

    /// Record a known finding of `kind` (the first two of each kind are printed); in a strict
    /// run it fails the case.
    fn finding(
        &mut self,
        kind: &'static str,
        strict: bool,
        message: String,
        problem: &BlendProblem,
    ) -> Result<(), TestCaseError> {
        if strict {
            return Err(TestCaseError::fail(message));
        }
        if self.examples.iter().filter(|(k, _)| *k == kind).count() < 2 {
            self.examples.push((
                kind,
                format!("{message}; problem: {}", problem_json(problem)),
            ));
        }
        Ok(())
    }
}

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Result<(), TestCaseError> {
    if ok {
        Ok(())
    } else {
        Err(TestCaseError::fail(what()))
    }
}

/// An interval of `w`.
type Interval = (f64, f64);

/// The part of `[0, 1]` at sample `k` that no sphere (grown by `margin_m`) forbids, as closed
/// intervals, with the open forbidden interval of each sphere that bites into `(0, 1)`.
fn free_set(
    problem: &BlendProblem,
    k: usize,
    margin_m: f64,
) -> (Vec<Interval>, [Option<Interval>; 2]) {
    let paths = problem.basis();
    let u = problem.u(k);
    let (a, b) = (paths.a.at(u), paths.b.at(u));
    let bites = problem.subjects.map(|s| {
        inside_interval(&a, &b, &s.position_m, s.d_min_m + margin_m)
            .filter(|&(lo, hi)| lo < 1.0 && hi > 0.0)
    });
    let mut free: Vec<Interval> = vec![(0.0, 1.0)];
    for &(lo, hi) in bites.iter().flatten() {
        free = free
            .into_iter()
            .flat_map(|(x, y)| {
                [(x, y.min(lo)), (x.max(hi), y)]
                    .into_iter()
                    .filter(|(p, q)| p <= q)
            })
            .collect();
    }
    (free, bites)
}

/// Whether some choice of one free interval per sample keeps to one side of each sphere's
/// forbidden interval through every run of consecutive samples where that sphere bites (the
/// blend cannot jump across a sphere between two samples where it bites without entering it).
fn sides_consistent(problem: &BlendProblem, margin_m: f64) -> bool {
    let side =
        |iv: (f64, f64), bite: Option<(f64, f64)>| bite.map(|(lo, _)| iv.0 + iv.1 < 2.0 * lo);
    let (mut free, mut bites) = free_set(problem, 0, margin_m);
    let mut reached = vec![true; free.len()];
    for k in 1..=problem.samples {
        let (next_free, next_bites) = free_set(problem, k, margin_m);
        let next_reached = next_free
            .iter()
            .map(|&c| {
                free.iter().zip(&reached).any(|(&p, &r)| {
                    r && (0..2).all(|i| {
                        bites[i].is_none()
                            || next_bites[i].is_none()
                            || side(p, bites[i]) == side(c, next_bites[i])
                    })
                })
            })
            .collect();
        (free, bites, reached) = (next_free, next_bites, next_reached);
    }
    reached.iter().any(|&r| r)
}

/// Whether the findings fail the normal runs too (see the module docs).
const STRICT: bool = true;

/// Largest dip of a plan's continuous path into a sphere counted as a finding rather than a
/// failure (outside strict runs): far below the 2.7 mm the dense check exists to catch, and below
/// what the design's own dense check (every 1 cm of arc) can resolve.
const DIP_FINDING_M: f64 = 1e-6;

/// Whether every `w` on a grid of 10,001 in `[0, 1]` puts sample `k` inside a sphere grown by
/// `margin_m`; if not, the first `w` that does not.
fn every_blend_inside(problem: &BlendProblem, k: usize, margin_m: f64) -> Result<(), f64> {
    let paths = problem.basis();
    let u = problem.u(k);
    (0..=10_000).map(|j| j as f64 / 10_000.0).try_for_each(|w| {
        let p = paths.blend(u, w);
        let inside = problem
            .subjects
            .iter()
            .any(|s| (p - s.position_m).norm() < s.d_min_m + margin_m);
        if inside { Ok(()) } else { Err(w) }
    })
}

fn check_case(
    problem: &BlendProblem,
    tally: &Mutex<Tally>,
    strict: bool,
) -> Result<(), TestCaseError> {
    let n = problem.samples;
    let h = problem.h();
    let average = average_clearance(problem);
    let outcome = solve(problem);
    let mut t = tally.lock().unwrap();
    t.cases += 1;
    match outcome {
        BlendOutcome::Solved(s) => {
            // (a)
            verify_samples(problem, &s).map_err(TestCaseError::fail)?;
            let (clearance, u, i) = continuous_clearance(problem, &s);
            let dip = || {
                format!(
                    "continuous path {:.3e} m inside subject {i}'s sphere at u = {u}",
                    -clearance
                )
            };
            if clearance < -DIP_FINDING_M {
                return Err(TestCaseError::fail(dip()));
            } else if clearance < 0.0 {
                t.sub_micron_dips += 1;
                t.deepest_dip_m = t.deepest_dip_m.max(-clearance);
                t.finding("dip", strict, dip(), problem)?;
            }
            let is_average = s.w.iter().all(|x| *x == [0.5, 0.0, 0.0, 0.0, 0.0])
                && s.v.iter().all(|v| *v == 0.0);
            // (b)
            if average > AVERAGE_BAND_M {
                t.average_safe += 1;
                ensure(is_average && s.objective == 0.0, || {
                    format!(
                        "the average is {average} m clear all along, but the plan is not exactly \
                         w = 1/2 (J = {})",
                        s.objective
                    )
                })?;
            } else if average < -AVERAGE_BAND_M {
                t.bent += 1;
            } else {
                t.borderline += 1;
            }
            // (c)
            ensure(s.objective >= 0.0, || format!("J = {} < 0", s.objective))?;
            let deviation = h * s.w.iter().map(|x| (x[0] - 0.5).powi(2)).sum::<f64>();
            ensure(deviation <= h * (n + 1) as f64 * 0.25, || {
                format!("h sum (w - 1/2)^2 = {deviation} > h (N + 1) / 4")
            })?;
            let exactly_half = s.w.iter().all(|x| x[0] == 0.5 && x[4] == 0.0);
            ensure((s.objective == 0.0) == exactly_half, || {
                format!(
                    "J = {} but w == 1/2 at every sample is {exactly_half}",
                    s.objective
                )
            })?;
            ensure(s.objective != 0.0 || is_average, || {
                "J = 0 but the plan is not the plain average".into()
            })?;
            if !is_average && let Some((shape, a, j)) = best_comparison(problem, REFERENCE_MARGIN_M)
            {
                t.compared += 1;
                let plan = shape.plan(problem, a);
                verify_solution(problem, &plan)
                    .map_err(|e| TestCaseError::fail(format!("comparison plan: {e}")))?;
                t.worst_ratio = t.worst_ratio.max(s.objective / j);
                if s.objective > j * (1.0 + 1e-3) + 1e-12 {
                    t.worse_than_plan += 1;
                    let message = format!(
                        "J = {} is worse than the plan w = 1/2 + {a} phi_{shape:?}, J = {j}, \
                         which keeps 1 cm clear all along",
                        s.objective
                    );
                    t.finding("worse", strict, message, problem)?;
                }
            }
        }
        BlendOutcome::Infeasible { reason, blocked } => {
            // (d)
            ensure(!reason.trim().is_empty(), || "empty reason".into())?;
            for &(k, i) in &blocked {
                ensure(k <= n && i <= 1, || {
                    format!("blocked ({k}, {i}) out of range: {reason}")
                })?;
            }
            ensure(average < AVERAGE_BAND_M, || {
                format!("infeasible although the average is {average} m clear: {reason}")
            })?;
            if let Some((shape, a, j)) = best_comparison(problem, REFERENCE_MARGIN_M) {
                t.infeasible_with_plan += 1;
                let message = format!(
                    "infeasible ({reason}) although w = 1/2 + {a} phi_{shape:?} (J = {j}) keeps \
                     1 cm clear of every sphere all along"
                );
                t.finding("infeasible-with-plan", strict, message, problem)?;
            }
            // The claims about the samples must hold for the spheres grown by the design's 1 cm;
            // where they hold only for the grown spheres, not the true ones, that is a finding
            // (the reason says "inside a safety sphere").
            if reason.starts_with("every blend of the basis paths is inside a safety sphere") {
                t.infeasible_every_blend += 1;
                ensure(!blocked.is_empty(), || {
                    format!("no samples named: {reason}")
                })?;
                let outside = |margin_m: f64| {
                    blocked.iter().find_map(|&(k, _)| {
                        every_blend_inside(problem, k, margin_m)
                            .err()
                            .map(|w| format!("w = {w} at sample {k}"))
                    })
                };
                if let Some(at) = outside(REFERENCE_MARGIN_M) {
                    return Err(TestCaseError::fail(format!(
                        "{at} is outside both spheres grown by 1 cm: {reason}"
                    )));
                }
                if let Some(at) = outside(TRUE_SPHERE_SLACK_M) {
                    t.claims_for_grown_spheres += 1;
                    let message = format!("{at} is outside both spheres: {reason}");
                    t.finding("grown", strict, message, problem)?;
                }
            } else if reason.starts_with("no side of the spheres is free") {
                t.infeasible_spheres_meet += 1;
                ensure(!sides_consistent(problem, REFERENCE_MARGIN_M), || {
                    format!(
                        "the samples' free intervals, 1 cm from the spheres, keep to one side of \
                         each sphere: {reason}"
                    )
                })?;
                if sides_consistent(problem, TRUE_SPHERE_SLACK_M) {
                    t.claims_for_grown_spheres += 1;
                    let message = format!(
                        "the samples' free intervals keep to one side of each sphere: {reason}"
                    );
                    t.finding("grown", strict, message, problem)?;
                }
            } else {
                t.infeasible_other += 1;
            }
        }
    }
    Ok(())
}

/// Run the properties on `cases` problems at `samples`; `blocked_only` keeps only problems whose
/// average dips into a sphere (about one in twenty of the strategy's), where (c) and (d) bite.
fn run_properties(what: &str, samples: usize, cases: u32, blocked_only: bool, strict: bool) {
    let tally = Mutex::new(Tally::default());
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        max_global_rejects: 100 * cases,
        max_local_rejects: 100 * cases,
        ..Config::default()
    });
    let started = Instant::now();
    let strategy = problem_strategy(samples)
        .prop_filter("the average dips into a sphere", move |p| {
            !blocked_only || average_blocked(p)
        });
    // Every failure names its problem as a problem file, to rerun through the binary.
    let result = runner.run(&strategy, |p| {
        check_case(&p, &tally, strict)
            .map_err(|e| TestCaseError::fail(format!("{e}; problem file: {}", problem_json(&p))))
    });
    tally
        .lock()
        .unwrap()
        .report(what, started.elapsed().as_secs_f64());
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn random_blend_problems_keep_the_constraints_the_average_and_honest_outcomes() {
    run_properties("N = 50", 50, 1_000, false, STRICT);
}

#[test]
fn random_blocked_averages_bend_safely_near_optimally_or_fail_honestly() {
    run_properties("N = 50, average blocked", 50, 400, true, STRICT);
}

#[test]
fn random_blend_problems_at_200_samples() {
    run_properties("N = 200", 200, 200, false, STRICT);
}

#[test]
fn random_blocked_averages_at_200_samples() {
    run_properties("N = 200, average blocked", 200, 50, true, STRICT);
}

#[test]
#[ignore = "20,000 problems: run with --ignored"]
fn twenty_thousand_random_blend_problems() {
    run_properties("N = 50, long run", 50, 20_000, false, STRICT);
}

#[test]
#[ignore = "5,000 problems with a blocked average: run with --ignored"]
fn five_thousand_random_blocked_averages() {
    run_properties("N = 50, average blocked, long run", 50, 5_000, true, STRICT);
}

#[test]
#[ignore = "1,000 problems with a blocked average at N = 200: run with --ignored"]
fn one_thousand_random_blocked_averages_at_200_samples() {
    run_properties(
        "N = 200, average blocked, long run",
        200,
        1_000,
        true,
        STRICT,
    );
}

#[test]
#[ignore = "strict: the known findings fail the run; run with --ignored"]
fn strict_random_blocked_averages() {
    run_properties("N = 50, average blocked, strict", 50, 2_000, true, true);
}

#[test]
#[ignore = "strict: the known findings fail the run; run with --ignored"]
fn strict_random_blocked_averages_at_200_samples() {
    run_properties("N = 200, average blocked, strict", 200, 500, true, true);
}
