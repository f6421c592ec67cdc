//! The blend problem of DESIGN section 5 on fixtures and through the real binary: exact
//! discretisation, sample constraints, the continuous path, `w = 1/2` when the average is safe,
//! infeasibility with its reason, C4 continuity at the sample joints, the geometric corner cases
//! (opposite sides of one subject, near and exactly antipodal vantage vectors, cameras 1 mm
//! outside a sphere), the output schema and exit statuses, and bad problem files.

#[path = "support/blend_checks.rs"]
mod blend_checks;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

use cinepilot::core::geometry::{Side, Vec3};
use cinepilot::core::transition::blend::{BlendProblem, BlendSolution, State, step};
use cinepilot::core::transition::solver::{BlendOutcome, solve};
use cinepilot::files::load_problem;
use serde_json::Value;

use blend_checks::{Shape, best_comparison, check_solution, continuous_clearance, fixture, solved};

#[test]
fn a_safe_average_is_returned_exactly() {
    let problem = load_problem(&fixture("average-safe.json")).unwrap();
    let s = solved(&problem);
    assert!(s.w.iter().all(|x| *x == [0.5, 0.0, 0.0, 0.0, 0.0]));
    assert!(s.v.iter().all(|v| *v == 0.0));
    assert_eq!(s.objective, 0.0);
    check_solution(&problem, &s);
}

#[test]
fn a_blocked_average_bends_between_the_subjects_and_stays_safe() {
    let problem = load_problem(&fixture("between-the-subjects.json")).unwrap();
    // The plain average cuts through subject A's sphere at the middle sample.
    let paths = problem.basis();
    let mid = paths.blend(0.5, 0.5);
    assert!((mid - problem.subjects[0].position_m).norm() < problem.subjects[0].d_min_m);
    let s = solved(&problem);
    check_solution(&problem, &s);
    assert!(s.objective > 0.0);
}

#[test]
fn overlapping_spheres_with_a_way_around_are_solved_safely() {
    let problem = load_problem(&fixture("overlapping-spheres.json")).unwrap();
    let s = solved(&problem);
    check_solution(&problem, &s);
}

#[test]
fn a_camera_trapped_between_overlapping_spheres_is_infeasible_with_the_samples_named() {
    let problem = load_problem(&fixture("trapped-between-spheres.json")).unwrap();
    match solve(&problem) {
        BlendOutcome::Infeasible { reason, blocked } => {
            assert!(!blocked.is_empty());
            assert!(reason.contains("sample"), "{reason}");
            // Check the claim: at a named sample, every blend is inside some sphere.
            let paths = problem.basis();
            let (k, _) = blocked[0];
            let u = problem.u(k);
            for i in 0..=1000 {
                let p = paths.blend(u, i as f64 / 1000.0);
                assert!(
                    problem
                        .subjects
                        .iter()
                        .any(|s| (p - s.position_m).norm() < s.d_min_m),
                    "w = {} is safe at sample {k}",
                    i as f64 / 1000.0
                );
            }
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cinepilot"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn the_binary_prints_the_normative_json_and_exit_statuses() {
    let path = fixture("between-the-subjects.json");
    let (code, stdout, _) = run(&["transition", "--problem", path.to_str().unwrap()]);
    assert_eq!(code, Some(0));
    let v: Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["status"], "solved");
    assert_eq!(v["w"].as_array().unwrap().len(), 51);
    assert!(
        v["w"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r.as_array().unwrap().len() == 5)
    );
    assert_eq!(v["v"].as_array().unwrap().len(), 50);
    assert_eq!(v["path"].as_array().unwrap().len(), 51);
    assert!(v["objective"].as_f64().unwrap() > 0.0);
    assert!(v["solve_ms"].as_f64().unwrap() >= 0.0);
    // Full precision: the printed states still follow the discretisation.
    let problem = load_problem(&path).unwrap();
    let w: Vec<[f64; 5]> = serde_json::from_value(v["w"].clone()).unwrap();
    let vs: Vec<f64> = serde_json::from_value(v["v"].clone()).unwrap();
    for k in 0..50 {
        let next = step(&w[k], vs[k], problem.h());
        assert!((0..5).all(|m| (next[m] - w[k + 1][m]).abs() <= 1e-12 * (1.0 + w[k + 1][m].abs())));
    }

    let trapped = fixture("trapped-between-spheres.json");
    let (code, stdout, stderr) = run(&["transition", "--problem", trapped.to_str().unwrap()]);
    assert_eq!(code, Some(3));
    let v: Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["reason"].as_str().unwrap().contains("sample"));
    assert!(stderr.contains("infeasible"));
}

#[test]
fn malformed_problems_exit_2_naming_the_file_and_field() {
    let dir = std::env::temp_dir().join(format!("cinepilot-transition-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(fixture("between-the-subjects.json")).unwrap();
    let cases = [
        (
            "missing.json",
            good.replace("\"end\": [1.0, -3.0, 1.6], ", ""),
            "end",
        ),
        (
            "type.json",
            good.replace("\"samples\": 50", "\"samples\": \"many\""),
            "samples",
        ),
        (
            "inside.json",
            good.replace("\"start\": [1.0, 3.0, 1.6]", "\"start\": [1.0, 0.5, 1.6]"),
            "start",
        ),
        (
            "side.json",
            good.replace("\"side\": 1", "\"side\": 2"),
            "side",
        ),
        (
            "vmax.json",
            good.replace("\"v_max\": 1e5", "\"v_max\": -1"),
            "v_max",
        ),
    ];
    for (name, text, field) in cases {
        assert_ne!(text, good, "{name}: the edit did not apply");
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let (code, stdout, stderr) = run(&["transition", "--problem", path.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {stderr}");
        assert!(stdout.is_empty());
        assert!(
            stderr.contains(name) && stderr.contains(field),
            "{name}: {stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- C4 continuity at the sample joints ---------------------------------------------------------

/// `sum_{j >= m+1} s^(j-m-1)/(j-m-1)! |x^(j)| + s^(4-m)/(4-m)! v_max`: a bound on
/// `|x^(m+1)|` within `s` of a sample with state `x` and controls at most `v_max` around it.
fn next_derivative_bound(x: &State, v_max: f64, m: usize, s: f64) -> f64 {
    let fact = |n: usize| (1..=n).map(|i| i as f64).product::<f64>();
    let mut bound = s.powi((4 - m) as i32) / fact(4 - m) * v_max;
    for (j, xj) in x.iter().enumerate().skip(m + 1) {
        bound += s.powi((j - m - 1) as i32) / fact(j - m - 1) * xj.abs();
    }
    bound
}

/// Just left (`u_k - eps`, on the piece from sample `k - 1`) and just right (`u_k + eps`, on the
/// piece from sample `k`) of the joint `u_k`: for each derivative `m = 0..4`, `|left - right|`
/// and what a C4 blend allows, `2 eps` times a bound on the next derivative near the joint plus
/// rounding.
fn joint_jumps(w: &[State], v: &[f64], h: f64, k: usize, eps: f64) -> [(f64, f64); 5] {
    let left = step(&w[k - 1], v[k - 1], h - eps);
    let right = step(&w[k], v[k], eps);
    let v_near = v[k - 1].abs().max(v[k].abs());
    std::array::from_fn(|m| {
        let allowed = 2.0 * eps * next_derivative_bound(&w[k], v_near, m, eps) * (1.0 + 1e-9)
            + 1e-12 * (1.0 + w[k][m].abs());
        ((left[m] - right[m]).abs(), allowed)
    })
}

/// Central differences, second order, for the derivatives 1 to 5: (offset in steps, weight).
const STENCILS: [&[(f64, f64)]; 5] = [
    &[(-1.0, -0.5), (1.0, 0.5)],
    &[(-1.0, 1.0), (0.0, -2.0), (1.0, 1.0)],
    &[(-2.0, -0.5), (-1.0, 1.0), (1.0, -1.0), (2.0, 0.5)],
    &[
        (-2.0, 1.0),
        (-1.0, -4.0),
        (0.0, 6.0),
        (1.0, -4.0),
        (2.0, 1.0),
    ],
    &[
        (-3.0, -0.5),
        (-2.0, 2.0),
        (-1.0, -2.5),
        (1.0, 2.5),
        (2.0, -2.0),
        (3.0, 0.5),
    ],
];

/// The `m`-th derivative (1..=5) of `f` at 0 by central differences with step `delta`.
fn central_difference(f: &impl Fn(f64) -> Vec3, m: usize, delta: f64) -> Vec3 {
    STENCILS[m - 1]
        .iter()
        .map(|&(j, c)| f(j * delta) * c)
        .sum::<Vec3>()
        / delta.powi(m as i32)
}

#[test]
fn the_bent_blend_and_its_path_are_c4_across_every_sample_joint() {
    let problem = load_problem(&fixture("between-the-subjects.json")).unwrap();
    let s = solved(&problem);
    let (n, h) = (problem.samples, problem.h());
    let paths = problem.basis();
    // A bent plan whose fifth derivative changes at the joints, or the test shows nothing.
    assert!(s.v.windows(2).filter(|p| p[0] != p[1]).count() > n / 2);
    for k in 1..n {
        // The left piece ends exactly on the state at the joint, in every derivative.
        let end = step(&s.w[k - 1], s.v[k - 1], h);
        for (m, (got, want)) in end.iter().zip(&s.w[k]).enumerate() {
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "joint {k}, derivative {m}: {got} vs {want}"
            );
        }
        // Just either side of the joint, each derivative differs by no more than its slope
        // allows over 2 eps: nothing jumps in derivatives 0-4.
        for eps in [1e-2 * h, 1e-4 * h, 1e-7 * h] {
            for (m, (jump, allowed)) in joint_jumps(&s.w, &s.v, h, k, eps).iter().enumerate() {
                assert!(
                    jump <= allowed,
                    "joint {k}, eps {eps:e}, derivative {m}: jump {jump:e} > {allowed:e}"
                );
            }
        }
    }
    // The check has teeth: a state off by 1e-6 in the third derivative at one joint fails it.
    let mut broken = s.w.clone();
    broken[25][3] += 1e-6;
    let jumps = joint_jumps(&broken, &s.v, h, 25, 1e-7 * h);
    assert!(jumps[3].0 > jumps[3].1, "{jumps:?}");

    // The path sigma(u) = w sigma_A + (1 - w) sigma_B, with analytic basis paths: derivatives
    // 1-4 of the two pieces meeting at a joint (each piece's polynomial w carried a little past
    // the joint) agree up to what the fifth derivative's jump can leave in a central difference;
    // the fifth derivatives differ by (v_k - v_(k-1)) (sigma_A - sigma_B), which the same
    // differences see.
    let delta = h / 20.0;
    let gap = |u: f64| paths.a.at(u) - paths.b.at(u);
    for k in 1..n {
        let u = problem.u(k);
        let left = |t: f64| paths.blend(u + t, step(&s.w[k - 1], s.v[k - 1], h + t)[0]);
        let right = |t: f64| paths.blend(u + t, step(&s.w[k], s.v[k], t)[0]);
        let dv = s.v[k] - s.v[k - 1];
        let reach =
            |f: &dyn Fn(f64) -> f64| (-3..=3).map(|j| f(j as f64 * delta)).fold(0.0, f64::max);
        let gap_max = reach(&|t| gap(u + t).norm());
        let size = reach(&|t| left(t).norm().max(right(t).norm()));
        for m in 1..=5 {
            let (dl, dr) = (
                central_difference(&left, m, delta),
                central_difference(&right, m, delta),
            );
            let weights = STENCILS[m - 1];
            let rounding =
                weights.iter().map(|(_, c)| c.abs()).sum::<f64>() * 8.0 * f64::EPSILON * size
                    / delta.powi(m as i32);
            if m <= 4 {
                // When w is C4 the pieces differ by dv s^5 / 120 (sigma_A - sigma_B)(u + s):
                // bound its central difference.
                let quintic = dv.abs() / 120.0
                    * gap_max
                    * weights
                        .iter()
                        .map(|&(j, c)| c.abs() * (j * delta).abs().powi(5))
                        .sum::<f64>()
                    / delta.powi(m as i32);
                assert!(
                    (dl - dr).norm() <= quintic + rounding,
                    "joint {k}, derivative {m} of the path: {:e} > {:e} (size {:e})",
                    (dl - dr).norm(),
                    quintic + rounding,
                    dl.norm()
                );
            } else {
                let expected = gap(u) * dv;
                assert!(
                    (dr - dl - expected).norm() <= 1e-3 * expected.norm() + rounding,
                    "joint {k}: fifth-derivative jump {:?}, want {expected:?}",
                    dr - dl
                );
            }
        }
    }
}

// ---- geometric corner cases ---------------------------------------------------------------------

fn subject(problem: &BlendProblem, i: usize) -> (Vec3, f64) {
    let s = &problem.subjects[i];
    (s.position_m, s.d_min_m)
}

#[test]
fn start_and_end_on_opposite_sides_of_one_subject_go_round_it() {
    // A (2 m sphere) at the origin, B (1.5 m) 6 m west; the camera starts north of A at
    // (-1, 4) and ends south of it at (-1, -4), 4.12 m from A. sigma_A swings round A's west
    // side at 4.12 m; sigma_B swings round B's east side at 6.40 m from B, through 0.40 m from
    // A's centre. Their average passes 1.86 m from A, inside its sphere: the planner must lean
    // toward sigma_A (w > 1/2) in the middle.
    let problem = load_problem(&fixture("opposite-sides-of-one-subject.json")).unwrap();
    let (a, d_a) = subject(&problem, 0);
    let paths = problem.basis();
    assert!(((paths.a.at(0.5) - a).norm() - 17f64.sqrt()).abs() < 1e-12);
    assert!((paths.b.at(0.5) - a).norm() < 0.41);
    let average = (paths.blend(0.5, 0.5) - a).norm();
    assert!(average < d_a - 0.1, "the average passes {average} m from A");

    let s = solved(&problem);
    check_solution(&problem, &s);
    assert!(s.min_clearance_m >= 0.0);
    assert!(continuous_clearance(&problem, &s).0 >= 0.0);
    assert!(
        s.w.iter().any(|x| (x[0] - 0.5).abs() > 1e-2),
        "w stays at 1/2"
    );
    let middle = s.w[problem.samples / 2][0];
    assert!(middle > 0.5, "w = {middle} in the middle");
    assert!(s.objective > 0.0);
}

/// A at the origin (2 m), B 8 m along +x (1.5 m), the start 3 m behind A on the line of action.
/// `exactly-antipodal.json` ends 3 m in front of A, so the vantage vectors about A are exactly
/// antipodal; `near-antipodal.json` ends 1e-4 rad short of that, turned toward +y.
#[test]
fn exactly_antipodal_vantage_vectors_turn_to_the_side_given_and_mirror_each_other() {
    // The problem is symmetric in the line of action (y -> -y): side +1 turns sigma_A through +y
    // (the side the normal z x (B - A) = +y points into), side -1 through -y, and sigma_B (which
    // runs along the line, through A's centre) is the same for both. So the plans must be mirror
    // images with the same w.
    let plus = load_problem(&fixture("exactly-antipodal.json")).unwrap();
    assert_eq!(plus.side, Side::Positive);
    let minus = BlendProblem {
        side: Side::Negative,
        ..plus
    };
    let (a, _) = subject(&plus, 0);
    for (problem, sign) in [(&plus, 1.0), (&minus, -1.0)] {
        let paths = problem.basis();
        assert!((paths.a.arc.omega_rad - PI).abs() < 1e-15);
        let mid = paths.a.at(0.5) - a;
        assert!(
            (mid.norm() - 3.0).abs() < 1e-12 && mid.y * sign > 3.0 - 1e-12,
            "{mid:?}"
        );
    }
    let (sp, sm) = (solved(&plus), solved(&minus));
    check_solution(&plus, &sp);
    check_solution(&minus, &sm);
    assert!(sp.objective > 0.0);
    for k in 0..=plus.samples {
        for m in 0..5 {
            assert!((sp.w[k][m] - sm.w[k][m]).abs() <= 1e-9 * (1.0 + sp.w[k][m].abs()));
        }
        let (p, q) = (sp.path_m[k], sm.path_m[k]);
        assert!(
            (p - Vec3::new(q.x, -q.y, q.z)).norm() < 1e-9,
            "sample {k}: {p:?} is not the mirror of {q:?}"
        );
    }
    assert!(sp.path_m[25].y > 1.0 && sm.path_m[25].y < -1.0);
    assert!((sp.objective - sm.objective).abs() <= 1e-9 * sp.objective);
}

#[test]
fn near_antipodal_vantage_vectors_take_the_short_way_round() {
    // 1e-4 rad short of antipodal: the slerp is well defined and goes the short way, through
    // +y, although the file asks for side -1 (the side only breaks exact ties). Nothing may be
    // lost in precision so close to antipodal, and the plan is within a centimetre of the exactly
    // antipodal plan on side +1, metres from the one on side -1.
    let problem = load_problem(&fixture("near-antipodal.json")).unwrap();
    assert_eq!(problem.side, Side::Negative);
    let (a, _) = subject(&problem, 0);
    let paths = problem.basis();
    assert!((paths.a.arc.omega_rad - (PI - 1e-4)).abs() < 1e-9);
    let mid = paths.a.at(0.5) - a;
    assert!(
        (mid.norm() - 3.0).abs() < 1e-12 && mid.y > 3.0 - 1e-8,
        "{mid:?}"
    );
    assert!((paths.a.at(1.0) - problem.end_m).norm() < 1e-12);

    let s = solved(&problem);
    check_solution(&problem, &s);
    assert!(s.min_clearance_m >= 0.0);
    let exact = load_problem(&fixture("exactly-antipodal.json")).unwrap();
    let plus = solved(&exact);
    let minus = solved(&BlendProblem {
        side: Side::Negative,
        ..exact
    });
    let distance = |p: &BlendSolution, q: &BlendSolution| {
        p.path_m
            .iter()
            .zip(&q.path_m)
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max)
    };
    assert!(distance(&s, &plus) < 0.01, "{}", distance(&s, &plus));
    assert!(distance(&s, &minus) > 3.0, "{}", distance(&s, &minus));
}

/// A (2 m) at the origin, B (1.5 m) 5 m east; start and end 2.001 m from A, 140 degrees apart
/// round its west side (bearings 110 and 250 degrees). sigma_A keeps exactly 2.001 m from A all
/// the way (its distance interpolates 2.001 to 2.001), so `w = 1` is a safe plan with 1 mm to
/// spare everywhere; sigma_B runs inside A's sphere, and so does the average.
fn just_outside() -> BlendProblem {
    let problem = load_problem(&fixture("just-outside-a-sphere.json")).unwrap();
    let (a, d_a) = subject(&problem, 0);
    for c in [problem.start_m, problem.end_m] {
        assert!(((c - a).norm() - d_a - 1e-3).abs() < 1e-12);
    }
    problem
}

#[test]
fn cameras_1mm_outside_a_sphere_are_accepted_and_a_safe_plan_exists() {
    let problem = just_outside();
    let (a, d_a) = subject(&problem, 0);
    let paths = problem.basis();
    assert!((paths.blend(0.5, 0.5) - a).norm() < d_a - 0.5);
    assert!((paths.b.at(0.5) - a).norm() < d_a);
    // w = 1 (the constant plan of amplitude 1/2) passes every normative check, 1 mm clear.
    let along_a = Shape::Constant.plan(&problem, 0.5);
    check_solution(&problem, &along_a);
    let clearance = continuous_clearance(&problem, &along_a).0;
    assert!((clearance - 1e-3).abs() < 1e-9, "{clearance}");
}

#[test]
fn cameras_1mm_outside_a_sphere_get_a_safe_plan() {
    // The solver must not give up because of its own margins (at 536dbbc its repairs, at 936e5dc
    // its 5 mm plan margin, made this "infeasible: every blend ... inside a safety sphere").
    let problem = just_outside();
    let s = solved(&problem);
    check_solution(&problem, &s);
    assert!(s.min_clearance_m >= 0.0);
}

#[test]
fn a_blocked_average_with_a_cheap_bump_is_not_solved_worse_than_the_bump() {
    // Found by the random property test (transition_properties.rs): the solver returned
    // J = 0.00110 where the comparison plan `w = 1/2 - 0.0277 phi_Bump`, which keeps 1 cm clear
    // of both spheres all along, has J = 0.00031.
    let problem = load_problem(&fixture("blocked-average-bump.json")).unwrap();
    let s = solved(&problem);
    check_solution(&problem, &s);
    let (shape, a, j_plan) = best_comparison(&problem, 0.01).expect("a comparison plan");
    assert!(
        s.objective <= j_plan * 1.001,
        "J = {} but the plan {shape:?} at a = {a} has J = {j_plan}",
        s.objective
    );
}

// ---- the binary: output schema, exit statuses, bad files ----------------------------------------

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinepilot-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn transition(path: &Path) -> (Option<i32>, String, String) {
    run(&["transition", "--problem", path.to_str().unwrap()])
}

/// `v[key]` as `count` rows of `width` numbers.
fn rows(v: &Value, key: &str, count: usize, width: usize) -> Vec<Vec<f64>> {
    let rows = v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not an array"));
    assert_eq!(rows.len(), count, "{key}");
    rows.iter()
        .map(|r| {
            let r = r
                .as_array()
                .unwrap_or_else(|| panic!("a row of {key} is not an array"));
            assert_eq!(r.len(), width, "a row of {key}");
            r.iter().map(|x| x.as_f64().unwrap()).collect()
        })
        .collect()
}

#[test]
fn the_binary_prints_solutions_that_pass_the_full_checker_and_match_the_library() {
    for name in [
        "average-safe.json",
        "between-the-subjects.json",
        "overlapping-spheres.json",
        "opposite-sides-of-one-subject.json",
        "near-antipodal.json",
        "exactly-antipodal.json",
    ] {
        let path = fixture(name);
        let (code, stdout, stderr) = transition(&path);
        assert_eq!(code, Some(0), "{name}: {stderr}");
        assert_eq!(
            stdout.lines().count(),
            1,
            "{name}: one JSON object on one line"
        );
        let v: Value = serde_json::from_str(stdout.trim()).unwrap();
        assert_eq!(v["status"], "solved", "{name}");
        assert!(
            v.get("reason").is_none(),
            "{name}: a solution has no reason"
        );
        let problem = load_problem(&path).unwrap();
        let n = problem.samples;
        let w = rows(&v, "w", n + 1, 5);
        let path_m = rows(&v, "path", n + 1, 3);
        let controls: Vec<f64> = serde_json::from_value(v["v"].clone()).unwrap();
        assert_eq!(controls.len(), n, "{name}: v");
        let solve_ms = v["solve_ms"].as_f64().unwrap();
        assert!(
            solve_ms.is_finite() && solve_ms >= 0.0,
            "{name}: solve_ms {solve_ms}"
        );
        let printed = BlendSolution {
            w: w.iter().map(|r| [r[0], r[1], r[2], r[3], r[4]]).collect(),
            v: controls,
            objective: v["objective"].as_f64().unwrap(),
            path_m: path_m.iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect(),
            min_clearance_m: v["min_clearance_m"].as_f64().unwrap_or(0.0),
        };
        // The printed numbers, at full precision, are a valid plan on their own ...
        check_solution(&problem, &printed);
        // ... and the very plan the library finds.
        let s = solved(&problem);
        assert_eq!(printed.w, s.w, "{name}");
        assert_eq!(printed.v, s.v, "{name}");
        assert_eq!(printed.objective, s.objective, "{name}");
    }
}

#[test]
fn the_binary_reports_infeasible_with_a_reason_and_well_formed_samples() {
    let path = fixture("trapped-between-spheres.json");
    let problem = load_problem(&path).unwrap();
    let (code, stdout, stderr) = transition(&path);
    assert_eq!(code, Some(3));
    assert_eq!(stdout.lines().count(), 1);
    let v: Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(!v["reason"].as_str().unwrap().trim().is_empty());
    assert!(v["solve_ms"].as_f64().unwrap() >= 0.0);
    for key in ["w", "v", "path"] {
        assert!(v.get(key).is_none(), "an infeasible result prints no {key}");
    }
    let blocked = v["blocked"].as_array().unwrap();
    assert!(!blocked.is_empty());
    for b in blocked {
        let (k, i) = (
            b["sample"].as_u64().unwrap(),
            b["subject"].as_u64().unwrap(),
        );
        assert!(k as usize <= problem.samples && i <= 1, "{b}");
    }
    assert!(stderr.contains("trapped-between-spheres.json"), "{stderr}");
}

#[test]
fn a_toml_problem_file_gives_the_same_plan_as_json() {
    let dir = scratch("transition-toml");
    let path = dir.join("between.toml");
    std::fs::write(
        &path,
        "start = [1.0, 3.0, 1.6]\nend = [1.0, -3.0, 1.6]\nsamples = 50\nlambda = 1e-9\n\
         v_max = 1e5\nside = 1\n\n[[subjects]]\nposition = [0.0, 0.0, 1.6]\nd_min = 1.8\n\n\
         [[subjects]]\nposition = [4.0, 0.0, 1.6]\nd_min = 1.8\n",
    )
    .unwrap();
    let (code, toml_out, stderr) = transition(&path);
    assert_eq!(code, Some(0), "{stderr}");
    let (_, json_out, _) = transition(&fixture("between-the-subjects.json"));
    let (t, j): (Value, Value) = (
        serde_json::from_str(&toml_out).unwrap(),
        serde_json::from_str(&json_out).unwrap(),
    );
    for key in ["status", "objective", "w", "v", "path"] {
        assert_eq!(t[key], j[key], "{key}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn more_bad_problem_files_exit_2_naming_the_file_and_the_problem() {
    let dir = scratch("transition-bad");
    let good = std::fs::read_to_string(fixture("between-the-subjects.json")).unwrap();
    // (file name, contents or None for no file, words stderr must hold besides the file name)
    let cases: [(&str, Option<String>, &[&str]); 8] = [
        (
            "zero-samples.json",
            Some(good.replace("\"samples\": 50", "\"samples\": 0")),
            &["samples", "at least 1"],
        ),
        (
            "negative-d-min.json",
            Some(good.replace("\"d_min\": 1.8}]", "\"d_min\": -1.8}]")),
            &["subjects", "d_min"],
        ),
        (
            "unknown-field.json",
            Some(good.replace("\"side\": 1}", "\"side\": 1, \"speed\": 3}")),
            &["speed", "unknown field"],
        ),
        (
            "unknown-subject-field.json",
            Some(good.replace("\"d_min\": 1.8}]", "\"d_min\": 1.8, \"name\": \"B\"}]")),
            &["subjects[1].name", "unknown field"],
        ),
        (
            "syntax.json",
            Some(good.replace(
                "\"start\": [1.0, 3.0, 1.6],",
                "\"start\": [1.0, 3.0, 1.6],,",
            )),
            &["line 2"],
        ),
        (
            "end-inside.json",
            Some(good.replace("\"end\": [1.0, -3.0, 1.6]", "\"end\": [4.0, -1.0, 1.6]")),
            &["end", "inside"],
        ),
        ("missing-file.json", None, &["cannot read"]),
        (
            "problem.yaml",
            Some(good.clone()),
            &["unknown file type", ".json"],
        ),
    ];
    for (name, text, words) in cases {
        let path = dir.join(name);
        if let Some(text) = text {
            if name != "problem.yaml" {
                assert_ne!(text, good, "{name}: the edit did not apply");
            }
            std::fs::write(&path, text).unwrap();
        }
        let (code, stdout, stderr) = transition(&path);
        assert_eq!(code, Some(2), "{name}: {stderr}");
        assert!(stdout.is_empty(), "{name}: {stdout}");
        assert_eq!(stderr.lines().count(), 1, "{name}: one message: {stderr}");
        assert!(stderr.contains(name), "{name}: {stderr}");
        for word in words {
            assert!(stderr.contains(word), "{name}: no '{word}' in {stderr}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
