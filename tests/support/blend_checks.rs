//! The normative checks of a blend solution (DESIGN section 5), shared by the fixture tests and
//! the property tests (`#[path = "support/blend_checks.rs"] mod blend_checks;`).
//!
//! Everything here recomputes what it asserts from the problem and the returned numbers: the
//! exact discretisation, the bounds, the sample constraints, the objective and the continuous path
//! walked at least every 2 mm (finer than the solver's own check). Besides the checker it holds
//! independent geometry for judging outcomes: the clearance of any blend `w(u)` along the path,
//! the forbidden interval of `w` at one `u`, and simple comparison plans (`w = 1/2 + a phi(u)`
//! with `phi` a polynomial of degree at most 4, so the plan follows the discretisation exactly).

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use cinepilot::core::geometry::Vec3;
use cinepilot::core::transition::blend::{BlendProblem, BlendSolution, State, step};
use cinepilot::core::transition::solver::{BlendOutcome, solve};

/// Spacing of the continuous-path checks here, metres (the product checks every 5 mm and the
/// requirement is 1 cm).
pub const CHECK_SPACING_M: f64 = 0.002;
/// Largest step in `u` of the continuous-path walk, whatever the spacing.
const MAX_DU: f64 = 1e-4;
/// A point of the continuous path nearer a sphere's centre than `d_min` by less than this, in
/// metres, counts as on the sphere: the rounding of a position tens of metres from the origin
/// and of its distance is about 1e-14 m, and a path that leaves (or reaches) a camera standing
/// exactly on a sphere, as it may, is within that of the sphere for a stretch of about 1e-9 of
/// `u` next to the camera, where the walk may land.
pub const ROUNDING_M: f64 = 1e-12;

pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/transition")
        .join(name)
}

pub fn solved(problem: &BlendProblem) -> BlendSolution {
    match solve(problem) {
        BlendOutcome::Solved(s) => s,
        other => panic!("expected a solution, got {other:?}"),
    }
}

/// Every normative constraint, checked on the returned numbers; panics with the first failure.
pub fn check_solution(problem: &BlendProblem, s: &BlendSolution) {
    if let Err(e) = verify_solution(problem, s) {
        panic!("{e}");
    }
}

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Result<(), String> {
    if ok { Ok(()) } else { Err(what()) }
}

/// Every normative constraint, checked on the returned numbers: the first failure, if any.
/// [`verify_samples`], then the continuous path, walked in steps of at most 2 mm and `1e-4` in
/// `u`, must stay outside every sphere (`|p - P_i| >= d_min,i`, to the rounding
/// [`ROUNDING_M`]; the samples themselves with no tolerance).
pub fn verify_solution(problem: &BlendProblem, s: &BlendSolution) -> Result<(), String> {
    verify_samples(problem, s)?;
    let (clearance, u, i) = continuous_clearance(problem, s);
    ensure(clearance >= -ROUNDING_M, || {
        format!(
            "continuous path {:.3e} m inside subject {i}'s sphere at u = {u}",
            -clearance
        )
    })
}

/// The smallest clearance of a solution's continuous path (`w` between samples from the exact
/// step), walked every 2 mm at most, with the `u` and subject where it occurs.
pub fn continuous_clearance(problem: &BlendProblem, s: &BlendSolution) -> (f64, f64, usize) {
    let (n, h) = (problem.samples, problem.h());
    let w = |u: f64| {
        let k = ((u * n as f64).floor() as usize).min(n - 1);
        step(&s.w[k], s.v[k], u - k as f64 * h)[0]
    };
    path_clearance(problem, w, CHECK_SPACING_M)
}

/// The normative constraints at the samples: the first failure, if any.
///
/// - `N + 1` states, `N` controls, `N + 1` path points;
/// - each state is the exact Taylor step of the one before (relative 1e-12);
/// - `0 <= w_k <= 1` and `|v_k| <= v_max`;
/// - each path point is the blend of the basis paths at `u_k` and lies outside every sphere;
/// - the objective recomputes (relative 1e-12).
pub fn verify_samples(problem: &BlendProblem, s: &BlendSolution) -> Result<(), String> {
    let n = problem.samples;
    let h = problem.h();
    ensure(s.w.len() == n + 1, || {
        format!("{} states for N = {n}", s.w.len())
    })?;
    ensure(s.v.len() == n, || {
        format!("{} controls for N = {n}", s.v.len())
    })?;
    ensure(s.path_m.len() == n + 1, || {
        format!("{} path points for N = {n}", s.path_m.len())
    })?;
    for k in 0..n {
        let next = step(&s.w[k], s.v[k], h);
        for (m, (got, want)) in next.iter().zip(&s.w[k + 1]).enumerate() {
            let scale = 1.0 + want.abs();
            ensure((got - want).abs() <= 1e-12 * scale, || {
                format!("discretisation at k = {k}, m = {m}: step gives {got}, state has {want}")
            })?;
        }
        ensure(s.v[k].abs() <= problem.v_max, || {
            format!("|v_{k}| = {} > v_max = {}", s.v[k].abs(), problem.v_max)
        })?;
    }
    let paths = problem.basis();
    let mut j = 0.0;
    for (k, x) in s.w.iter().enumerate() {
        ensure((0.0..=1.0).contains(&x[0]), || format!("w_{k} = {}", x[0]))?;
        let p = paths.blend(problem.u(k), x[0]);
        ensure((p - s.path_m[k]).norm() < 1e-12, || {
            format!("path point {k} is not the blend at w_{k}")
        })?;
        for (i, subject) in problem.subjects.iter().enumerate() {
            let d = (p - subject.position_m).norm();
            ensure(d >= subject.d_min_m, || {
                format!(
                    "sample {k} is {d} m from subject {i}, inside d_min {}",
                    subject.d_min_m
                )
            })?;
        }
        j += h * ((x[0] - 0.5).powi(2) + problem.lambda * x[4] * x[4]);
    }
    ensure((j - s.objective).abs() <= 1e-12 * (1.0 + j), || {
        format!("objective {} recomputes to {j}", s.objective)
    })
}

/// Signed clearance of `p` to the nearest sphere grown by `margin_m`, and which sphere.
pub fn clearance_at(problem: &BlendProblem, p: &Vec3, margin_m: f64) -> (f64, usize) {
    let c = problem
        .subjects
        .map(|s| (p - s.position_m).norm() - s.d_min_m - margin_m);
    if c[0] <= c[1] { (c[0], 0) } else { (c[1], 1) }
}

/// The smallest clearance of the continuous path `blend(u, w(u))` to any sphere, with the `u` and
/// subject where it occurs. The walk starts at `u = 0` and ends at `u = 1`; consecutive points
/// are at most `spacing_m` apart and at most `1e-4` apart in `u`.
pub fn path_clearance(
    problem: &BlendProblem,
    w: impl Fn(f64) -> f64,
    spacing_m: f64,
) -> (f64, f64, usize) {
    let paths = problem.basis();
    let at = |u: f64| paths.blend(u, w(u));
    let mut u = 0.0_f64;
    let mut last = at(0.0);
    let (c, i) = clearance_at(problem, &last, 0.0);
    let mut worst = (c, 0.0, i);
    let mut du = MAX_DU;
    while u < 1.0 {
        loop {
            let un = (u + du).min(1.0);
            let p = at(un);
            if (p - last).norm() <= spacing_m || du < 1e-9 {
                (u, last) = (un, p);
                break;
            }
            du *= 0.5;
        }
        let (c, i) = clearance_at(problem, &last, 0.0);
        if c < worst.0 {
            worst = (c, u, i);
        }
        du = (2.0 * du).min(MAX_DU);
    }
    worst
}

/// The clearance of the plain average `w = 1/2` along the continuous path (walked as in
/// [`path_clearance`], every 2 mm at most).
pub fn average_clearance(problem: &BlendProblem) -> f64 {
    path_clearance(problem, |_| 0.5, CHECK_SPACING_M).0
}

/// The open interval of `w` (over all reals) that puts `w a + (1 - w) b` strictly inside the
/// sphere of `radius` around `p`, from the quadratic `|b - p + w (a - b)|^2 < radius^2`.
pub fn inside_interval(a: &Vec3, b: &Vec3, p: &Vec3, radius: f64) -> Option<(f64, f64)> {
    let e = a - b;
    let g = b - p;
    let (ee, eg, c) = (e.dot(&e), e.dot(&g), g.dot(&g) - radius * radius);
    if ee == 0.0 {
        return (c < 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = eg * eg - ee * c;
    (disc > 0.0).then(|| {
        let r = disc.sqrt();
        ((-eg - r) / ee, (-eg + r) / ee)
    })
}

/// A comparison plan `w(u) = 1/2 + a phi(u)` with `phi` of degree at most 4 and `max phi = 1` on
/// `[0, 1]`, so `|a| <= 1/2` keeps `0 <= w <= 1`, `v = 0` and the states follow the exact
/// discretisation to rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// `phi = 1`: a constant blend.
    Constant,
    /// `phi = 4 u (1 - u)`.
    Parabola,
    /// `phi = 16 u^2 (1 - u)^2`.
    Bump,
}

impl Shape {
    pub const ALL: [Shape; 3] = [Shape::Constant, Shape::Parabola, Shape::Bump];

    /// `[phi, phi', phi'', phi''', phi'''']` at `u`.
    pub fn derivatives(self, u: f64) -> State {
        match self {
            Shape::Constant => [1.0, 0.0, 0.0, 0.0, 0.0],
            Shape::Parabola => [4.0 * u * (1.0 - u), 4.0 - 8.0 * u, -8.0, 0.0, 0.0],
            Shape::Bump => {
                // 16 (u^2 - 2 u^3 + u^4).
                let (u2, u3, u4) = (u * u, u * u * u, u * u * u * u);
                [
                    16.0 * (u2 - 2.0 * u3 + u4),
                    16.0 * (2.0 * u - 6.0 * u2 + 4.0 * u3),
                    16.0 * (2.0 - 12.0 * u + 12.0 * u2),
                    16.0 * (-12.0 + 24.0 * u),
                    16.0 * 24.0,
                ]
            }
        }
    }

    /// Largest `|phi'|` on `[0, 1]`.
    fn max_slope(self) -> f64 {
        match self {
            Shape::Constant => 0.0,
            Shape::Parabola => 4.0,
            // At u = 1/2 - sqrt(3)/6: 16 * 2 u (1 - u) (1 - 2 u) = 16 sqrt(3) / 9 < 3.08.
            Shape::Bump => 3.08,
        }
    }

    /// The plan at amplitude `a` as a solution: states, controls, objective and path.
    pub fn plan(self, problem: &BlendProblem, a: f64) -> BlendSolution {
        let n = problem.samples;
        let paths = problem.basis();
        let w: Vec<State> = (0..=n)
            .map(|k| {
                let mut x = self.derivatives(problem.u(k)).map(|d| a * d);
                x[0] += 0.5;
                x
            })
            .collect();
        let h = problem.h();
        let objective = h * w
            .iter()
            .map(|x| (x[0] - 0.5).powi(2) + problem.lambda * x[4] * x[4])
            .sum::<f64>();
        let path_m = w
            .iter()
            .enumerate()
            .map(|(k, x)| paths.blend(problem.u(k), x[0]))
            .collect();
        BlendSolution {
            w,
            v: vec![0.0; n],
            objective,
            path_m,
            min_clearance_m: 0.0,
        }
    }
}

/// The amplitude `a` of smallest `|a| <= 1/2` whose plan `1/2 + a phi(u)` keeps the continuous
/// path at least `margin_m` outside every sphere, or `None`.
///
/// The path is walked in steps of `u` short enough that no plan with `|a| <= 1/2` moves more
/// than 2 mm per step; at each step each grown sphere forbids one open interval of `w`, hence of
/// `a` (where `phi > 0`; where `phi = 0` the point does not depend on `a`). The allowed set is
/// `[-1/2, 1/2]` minus the union of those intervals.
pub fn smallest_safe_amplitude(problem: &BlendProblem, shape: Shape, margin_m: f64) -> Option<f64> {
    let paths = problem.basis();
    let speed = [paths.a, paths.b]
        .iter()
        .map(|p| (p.d1_m - p.d0_m).abs() + p.d0_m.max(p.d1_m) * p.arc.omega_rad)
        .fold(0.0, f64::max);
    let gap = (problem.subjects[0].position_m - problem.subjects[1].position_m).norm()
        + [paths.a, paths.b]
            .iter()
            .map(|p| p.d0_m.max(p.d1_m))
            .sum::<f64>();
    let bound = speed + 0.5 * shape.max_slope() * gap;
    let steps = ((bound / CHECK_SPACING_M).ceil() as usize).max(10_000);
    let mut forbidden: Vec<(f64, f64)> = Vec::new();
    for j in 0..=steps {
        let u = j as f64 / steps as f64;
        let (a, b) = (paths.a.at(u), paths.b.at(u));
        let phi = shape.derivatives(u)[0];
        for s in &problem.subjects {
            let Some((lo, hi)) = inside_interval(&a, &b, &s.position_m, s.d_min_m + margin_m)
            else {
                continue;
            };
            if phi > 0.0 {
                forbidden.push(((lo - 0.5) / phi, (hi - 0.5) / phi));
            } else if lo < 0.5 && 0.5 < hi {
                return None;
            }
        }
    }
    forbidden.sort_by(|x, y| x.0.total_cmp(&y.0));
    // Merge the open intervals, then take the allowed point nearest 0 in [-1/2, 1/2].
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (lo, hi) in forbidden {
        match merged.last_mut() {
            Some(last) if lo < last.1 => last.1 = last.1.max(hi),
            _ => merged.push((lo, hi)),
        }
    }
    let allowed = |a: f64| merged.iter().all(|&(lo, hi)| !(lo < a && a < hi));
    let mut best: Option<f64> = None;
    for a in merged
        .iter()
        .flat_map(|&(lo, hi)| [lo, hi])
        .chain([0.0, -0.5, 0.5])
    {
        if (-0.5..=0.5).contains(&a) && allowed(a) && best.is_none_or(|b: f64| a.abs() < b.abs()) {
            best = Some(a);
        }
    }
    best
}

/// The best comparison plan of any [`Shape`] that keeps the continuous path `margin_m` outside
/// every sphere: its shape, amplitude and objective.
pub fn best_comparison(problem: &BlendProblem, margin_m: f64) -> Option<(Shape, f64, f64)> {
    Shape::ALL
        .iter()
        .filter_map(|&shape| {
            let a = smallest_safe_amplitude(problem, shape, margin_m)?;
            Some((shape, a, shape.plan(problem, a).objective))
        })
        .min_by(|x, y| x.2.total_cmp(&y.2))
}

/// The problem as a problem file (DESIGN section 7), numbers at full precision: a failing case
/// can be saved and rerun through the binary.
pub fn problem_json(problem: &BlendProblem) -> String {
    let v = |p: &Vec3| [p.x, p.y, p.z];
    serde_json::json!({
        "subjects": problem.subjects.map(|s| serde_json::json!({
            "position": v(&s.position_m),
            "d_min": s.d_min_m,
        })),
        "start": v(&problem.start_m),
        "end": v(&problem.end_m),
        "samples": problem.samples,
        "lambda": problem.lambda,
        "v_max": problem.v_max,
        "side": problem.side.as_i8(),
    })
    .to_string()
}
