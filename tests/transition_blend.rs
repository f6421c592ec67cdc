//! The blend problem of DESIGN section 5 on fixtures and through the real binary: exact
//! discretisation, sample constraints, the continuous path, `w = 1/2` when the average is safe,
//! infeasibility with its reason, exit statuses.

use std::path::{Path, PathBuf};
use std::process::Command;

use cinepilot::core::geometry::Vec3;
use cinepilot::core::transition::blend::{BlendProblem, BlendSolution, step};
use cinepilot::core::transition::solver::{BlendOutcome, solve};
use cinepilot::files::load_problem;
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/transition")
        .join(name)
}

fn solved(problem: &BlendProblem) -> BlendSolution {
    match solve(problem) {
        BlendOutcome::Solved(s) => s,
        other => panic!("expected a solution, got {other:?}"),
    }
}

/// Every normative constraint, checked on the returned numbers.
fn check_solution(problem: &BlendProblem, s: &BlendSolution) {
    let n = problem.samples;
    let h = problem.h();
    assert_eq!(s.w.len(), n + 1);
    assert_eq!(s.v.len(), n);
    for k in 0..n {
        let next = step(&s.w[k], s.v[k], h);
        for (m, (got, want)) in next.iter().zip(&s.w[k + 1]).enumerate() {
            let scale = 1.0 + want.abs();
            assert!(
                (got - want).abs() <= 1e-12 * scale,
                "discretisation at k = {k}, m = {m}"
            );
        }
        assert!(s.v[k].abs() <= problem.v_max, "|v_{k}| > v_max");
    }
    let paths = problem.basis();
    let mut j = 0.0;
    for (k, x) in s.w.iter().enumerate() {
        assert!((0.0..=1.0).contains(&x[0]), "w_{k} = {}", x[0]);
        let p = paths.blend(problem.u(k), x[0]);
        assert!((p - s.path_m[k]).norm() < 1e-12);
        for subject in &problem.subjects {
            assert!(
                (p - subject.position_m).norm() >= subject.d_min_m,
                "sample {k} inside a sphere"
            );
        }
        j += h * ((x[0] - 0.5).powi(2) + problem.lambda * x[4] * x[4]);
    }
    assert!(
        (j - s.objective).abs() <= 1e-12 * (1.0 + j),
        "objective {} vs {j}",
        s.objective
    );
    // The continuous path, every 2 mm of arc at most (a finer grid than the solver's own check).
    let mut u = 0.0_f64;
    let mut last = paths.blend(0.0, s.w[0][0]);
    while u < 1.0 {
        let mut du = 1e-4_f64;
        let next: (f64, Vec3);
        loop {
            let un = (u + du).min(1.0);
            let p = paths.blend(un, problem.w_at(&s.w, &s.v, un));
            if (p - last).norm() <= 0.002 || du < 1e-9 {
                next = (un, p);
                break;
            }
            du *= 0.5;
        }
        for subject in &problem.subjects {
            assert!(
                (next.1 - subject.position_m).norm() >= subject.d_min_m,
                "continuous path inside a sphere at u = {}",
                next.0
            );
        }
        (u, last) = next;
    }
}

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
