//! Transitions whose ends touch a sphere (issue 14, point 4), judged against an exhaustive
//! reference (DESIGN section 5).
//!
//! The director grows every `d_min` by a 0.3 m flight margin and composes its shots in that
//! scene, so a shot pushed back out of a sphere stands on it (1 mm out), and a move between two
//! such shots starts or ends there. The problems here are posed that way
//! (`support/shot_problems.rs`: random two-person scenes, any two of the nine shots, each end as
//! composed, exactly on the sphere it is nearest or 0-5 mm outside it), and each is judged
//! against `support/side_search.rs`: every choice of side of every sphere at high resolution,
//! one convex QP each, with the samples out of the spheres grown by 1 cm (less next to an end
//! that stands closer) and the path out of the true spheres between them. Its plan counts as a
//! certificate only where the test's own walk (`support/blend_checks.rs`, every 2 mm) finds its
//! continuous path outside every sphere, with no tolerance (the product's plans are allowed the
//! rounding of a picometre next to a camera that stands exactly on a sphere; a certificate is
//! not). Riding either basis path all along (`w = 0` or `w = 1`) is a second certificate,
//! walked the same way.
//!
//! For every problem whose average is blocked:
//! - a solved plan passes every normative check, the continuous path walked every 2 mm;
//! - the product never calls a problem infeasible that a certificate shows is not;
//! - its objective is no worse than the reference's certified plan by more than 0.1% (plus
//!   1e-12 for objectives at zero).
//!
//! The fixtures are the failing shapes found this way, kept with what the solver once said:
//! ends on a sphere called inside it by rounding, a camera riding a sphere a micrometre out
//! (both ends on it, the other basis path inside it) called impossible, plans bent out of all
//! proportion by repairs next to an end on a sphere (2 to 28 times the reference), and a
//! repaired path left grazing a sphere from inside.

#[path = "support/blend_checks.rs"]
mod blend_checks;
#[path = "support/problems.rs"]
mod problems;
#[path = "support/shot_problems.rs"]
mod shot_problems;
#[path = "support/side_search.rs"]
mod side_search;

use std::cell::RefCell;

use cinepilot::core::transition::blend::{BlendProblem, State, step};
use cinepilot::core::transition::solver::{BlendOutcome, solve};
use cinepilot::files::load_problem;

use blend_checks::{CHECK_SPACING_M, fixture, path_clearance, problem_json, verify_solution};

/// The product may be this much worse than the reference, relatively (0.1%) ...
const RELATIVE_TOLERANCE: f64 = 1e-3;
/// ... and absolutely, for objectives at zero.
const ABSOLUTE_TOLERANCE: f64 = 1e-12;
/// DESIGN section 5's growth of every `d_min` for the reference, metres.
const GROWTH_M: f64 = 0.01;
/// Constraint points of the reference inside every interval, besides those closing in on the
/// ends.
const SUB_POINTS: usize = 4;

/// The smallest clearance of the continuous path of states `w` and controls `v`, walked every
/// 2 mm.
fn clearance_of(problem: &BlendProblem, w: &[State], v: &[f64]) -> f64 {
    let (n, h) = (problem.samples, problem.h());
    let at = |u: f64| {
        let k = ((u * n as f64).floor() as usize).min(n - 1);
        step(&w[k], v[k], u - k as f64 * h)[0]
    };
    path_clearance(problem, at, CHECK_SPACING_M).0
}

/// What is known to be possible: the reference's plan if its path is certified, else riding a
/// basis path if that is (objective `h (N + 1) / 4`).
struct Certificate {
    objective: f64,
    what: String,
}

fn certificate(
    problem: &BlendProblem,
    reference: &Result<side_search::Reference, String>,
) -> Option<Certificate> {
    if let Ok(r) = reference {
        let clearance = clearance_of(problem, &r.w, &r.v);
        if clearance >= 0.0 {
            return Some(Certificate {
                objective: r.objective,
                what: format!(
                    "the exhaustive reference's plan (clearance {clearance:e} m, J = {})",
                    r.objective
                ),
            });
        }
    }
    [0.0, 1.0].into_iter().find_map(|w| {
        let clearance = path_clearance(problem, |_| w, CHECK_SPACING_M).0;
        (clearance >= 0.0).then(|| Certificate {
            objective: problem.h() * (problem.samples + 1) as f64 / 4.0,
            what: format!("riding the basis path w = {w} (clearance {clearance:e} m)"),
        })
    })
}

#[derive(Default)]
struct Tally {
    cases: usize,
    solved: usize,
    infeasible: usize,
    certified: usize,
    /// Certified by riding a basis path only.
    riding_only: usize,
    no_reference: usize,
    worst_ratio: f64,
}

impl Tally {
    fn print(&self, label: &str) {
        eprintln!(
            "{label}: {} problems: solved {}, infeasible {}; a certified plan in {} ({} of them \
             only riding a basis path); no reference in {}; worst J / J_certified {:.6}",
            self.cases,
            self.solved,
            self.infeasible,
            self.certified,
            self.riding_only,
            self.no_reference,
            self.worst_ratio
        );
    }
}

/// Solve `problem` and judge the outcome against the reference (see the module docs).
fn judge(problem: &BlendProblem, tally: &mut Tally) -> Result<(), String> {
    tally.cases += 1;
    let product = solve(problem);
    if let BlendOutcome::Solved(s) = &product {
        tally.solved += 1;
        verify_solution(problem, s)?;
    } else {
        tally.infeasible += 1;
    }
    let reference = side_search::solve(problem, GROWTH_M, SUB_POINTS);
    tally.no_reference += usize::from(reference.is_err());
    let Some(best) = certificate(problem, &reference) else {
        return Ok(());
    };
    tally.certified += 1;
    tally.riding_only += usize::from(best.what.starts_with("riding"));
    match product {
        BlendOutcome::Infeasible { reason, .. } => Err(format!(
            "the product says infeasible ({reason}), but {} is safe",
            best.what
        )),
        BlendOutcome::Solved(s) => {
            if best.objective > ABSOLUTE_TOLERANCE {
                tally.worst_ratio = tally.worst_ratio.max(s.objective / best.objective);
            }
            let limit = best.objective * (1.0 + RELATIVE_TOLERANCE) + ABSOLUTE_TOLERANCE;
            if s.objective > limit {
                return Err(format!(
                    "the product's J = {} is {} times that of {}",
                    s.objective,
                    s.objective / best.objective,
                    best.what
                ));
            }
            Ok(())
        }
    }
}

/// Seed of the normal run, so that it is reproducible (`PROPTEST_RNG_SEED` overrides it); the
/// long, ignored run draws a fresh seed each time.
const SEED: u64 = 20261215;

fn judge_director_problems(cases: u32, seed: Option<u64>) {
    let tally = RefCell::new(Tally::default());
    shot_problems::check_blocked_shot_problems(
        cases,
        seed,
        |sp| {
            judge(&sp.problem, &mut tally.borrow_mut())
                .map_err(|e| format!("{e}; problem: {}", problem_json(&sp.problem)))
        },
        |label| tally.borrow().print(label),
    );
}

#[test]
fn directors_problems_touching_a_sphere_are_solved_and_no_worse_than_the_reference() {
    judge_director_problems(400, Some(SEED));
}

#[test]
#[ignore = "about 2 minutes: cargo test --test transition_touching_ends -- --ignored"]
fn many_directors_problems_touching_a_sphere() {
    judge_director_problems(10_000, None);
}

/// The fixtures of this issue, each with what the solver said of it before the fix (main's,
/// as at dcb0930) and, where the shape was found with only part of the fix in, what that part
/// alone left wrong.
const FIXTURES: [(&str, &str); 11] = [
    (
        "end-on-a-sphere.json",
        "infeasible: every blend inside a sphere at sample 50 (the end itself, read a hair \
         inside by rounding)",
    ),
    (
        "end-on-a-sphere-average-safe.json",
        "infeasible: the continuous path kept dipping (the end itself)",
    ),
    (
        "close-apex-to-internal-riding-a-sphere.json",
        "infeasible: no blend with |v| <= 100000 can move between the sides (blocked at \
         sample 1)",
    ),
    (
        "riding-a-sphere-a-micrometre-out.json",
        "infeasible: no blend with |v| <= 100000 can move between the sides (blocked at \
         sample 1)",
    ),
    (
        "riding-a-sphere-a-nanometre-out.json",
        "infeasible: no blend with |v| <= 100000 can move between the sides (blocked at \
         sample 1)",
    ),
    (
        "external-to-external-ends-on-spheres.json",
        "infeasible: every blend inside a sphere at sample 50 (the end, by rounding); with \
         the ends exact but no bound on w_N, 5.5 times the reference",
    ),
    (
        "external-to-external-start-on-a-sphere.json",
        "infeasible: every blend inside a sphere at sample 0 (the start, by rounding); with \
         clarabel's default gap tolerance, 1.03 times the reference",
    ),
    (
        "start-on-a-sphere-end-a-millimetre-out.json",
        "solved, 2.0 times the reference (a repair held 0.1 mm out next to the start)",
    ),
    (
        "apex-to-external-end-on-the-sphere.json",
        "infeasible: every blend inside a sphere at sample 50 (the end, by rounding)",
    ),
    (
        "external-to-internal-start-on-a-sphere.json",
        "solved within 0.1%; with the ends exact but no bound on w_0, 28 times the reference",
    ),
    (
        "internal-to-external-above-repaired-without-the-margin.json",
        "solved within 0.1%; with the ends exact and the repairs held at the sphere once the \
         plan margin was dropped, the path 2.2e-11 m inside subject 1's sphere at u = 0.877",
    ),
];

#[test]
fn the_fixtures_are_solved_safely_and_no_worse_than_the_reference() {
    let mut tally = Tally::default();
    for (name, before) in FIXTURES {
        let problem = load_problem(&fixture(name)).unwrap();
        judge(&problem, &mut tally)
            .unwrap_or_else(|e| panic!("{name} (before the fix: {before}): {e}"));
        assert!(
            matches!(solve(&problem), BlendOutcome::Solved(_)),
            "{name} (before the fix: {before}): not solved"
        );
    }
    tally.print("fixtures");
    assert_eq!(
        tally.certified,
        FIXTURES.len(),
        "every fixture has a certified plan"
    );
}

#[test]
fn a_camera_riding_a_sphere_stays_on_the_basis_path_around_it() {
    // Both ends a micrometre (a nanometre) outside subject 1's sphere and the basis path around
    // subject 0 inside it from sample 1 to 49: the only way rides the sphere, every sample within
    // a few micrometres of its surface (w = 0 rides it), and J within 0.1% of riding it exactly.
    for name in [
        "riding-a-sphere-a-micrometre-out.json",
        "riding-a-sphere-a-nanometre-out.json",
    ] {
        let problem = load_problem(&fixture(name)).unwrap();
        let s = blend_checks::solved(&problem);
        let sphere = &problem.subjects[1];
        for (k, p) in s.path_m.iter().enumerate() {
            let clearance = (p - sphere.position_m).norm() - sphere.d_min_m;
            assert!(
                (0.0..1e-5).contains(&clearance),
                "{name}: sample {k} is {clearance} m from the sphere (w = {})",
                s.w[k][0]
            );
        }
        let riding = problem.h() * (problem.samples + 1) as f64 / 4.0;
        assert!(
            (s.objective - riding).abs() <= 1e-3 * riding,
            "{name}: J = {} vs {riding}",
            s.objective
        );
    }
}

#[test]
fn a_repair_next_to_an_end_on_a_sphere_costs_almost_nothing() {
    // The average dips a few micrometres into the sphere the start stands on, 0.3 mm of arc
    // after the start, where the basis paths are 3 mm apart. Before the fix a repair held that
    // point 0.1 mm out and bent the blend to J = 6.4e-5; leaving the start outward (the bound
    // on w_0) costs under 1e-7.
    let problem = load_problem(&fixture("start-on-a-sphere-end-a-millimetre-out.json")).unwrap();
    let s = blend_checks::solved(&problem);
    assert!(s.objective < 1e-7, "J = {}", s.objective);
    verify_solution(&problem, &s).unwrap();
}
