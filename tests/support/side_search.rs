//! An exhaustive reference for the blend problem (DESIGN section 5), independent of the
//! product's solver (included with `#[path = "support/side_search.rs"]`): every choice of side
//! of every sphere, at high resolution, each a convex QP solved by clarabel, and the best kept.
//!
//! The blend is constrained at constraint points: every sample `u_k` (against the spheres grown
//! by `growth_m`), `sub_points` more evenly inside every interval and 20 more in the first and
//! last intervals, closing in on the ends geometrically (against the true spheres, so the
//! reference's own path stays out of them between samples, and leaves or reaches a camera that
//! stands on a sphere from outside). At each point a sphere forbids one
//! open interval of `w` (in closed form: the blended point is affine in `w`); a continuous blend
//! cannot cross that interval while the sphere bites without entering the sphere, so along each
//! run of consecutive points where a sphere bites the blend keeps below or above it all along.
//! Each choice of one side per run is a box on `w` at every point, and `w` at any point is linear
//! in the chain's states and controls (`w(u_k + s) = sum_j s^j/j! w_k^(j) + s^5/120 v_k`): the
//! problem for one choice is a convex QP. The choices are tried best-first by the lower bound
//! `h sum_k dist(1/2, box_k)^2` (no blend in the boxes does better) and the best answer kept.
//!
//! At an end that stands on a sphere the path must leave it (or reach it) from outside: a bound
//! on `w` at that sample, from the velocity there (the exact condition, with no rate).
//!
//! The growth of a sphere at a sample is `growth_m`, less where both basis paths stand closer to
//! that sphere: at most half the clearance of the farther of them. At the ends both basis paths
//! stand at the camera, so an end 1 mm from a sphere keeps that sphere grown by at most 0.5 mm
//! next to it, and an end on it keeps the true sphere (DESIGN's ends are the given cameras, and
//! no blend moves them).
//!
//! The QP has the states and controls as variables with the exact discretisation as equalities
//! (`blend::step`, the normative Taylor step), each derivative scaled by `v_max^(m/5)`, and no
//! margin on any bound: its answer is rolled out again and checked by the caller.

#![allow(dead_code)]

use cinepilot::core::geometry::Vec3;
use cinepilot::core::transition::blend::{BlendProblem, State, objective, roll_out, step};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Most choices of sides tried before giving up.
pub const MAX_CHOICES: usize = 1 << 12;

/// The best blend over every choice of sides.
#[derive(Clone, Debug)]
pub struct Reference {
    pub objective: f64,
    pub w: Vec<State>,
    pub v: Vec<f64>,
    /// Choices of sides whose QP was solved.
    pub solved_choices: usize,
}

/// Where the blend is constrained: `(interval, offset)` with `u = u_k + offset`, and the radius
/// of each sphere there (none at the ends: both basis paths stand at the camera, whatever `w`).
#[derive(Clone, Copy, Debug)]
struct Point {
    interval: usize,
    offset: f64,
    sample: Option<usize>,
    radii_m: Option<[f64; 2]>,
}

fn points(problem: &BlendProblem, growth_m: f64, sub_points: usize) -> Vec<Point> {
    let (n, h) = (problem.samples, problem.h());
    let paths = problem.basis();
    let clearance = |p: &Vec3, i: usize| {
        let s = &problem.subjects[i];
        ((p - s.position_m).norm() - s.d_min_m).max(0.0)
    };
    let mut out = Vec::new();
    for k in 0..=n {
        let u = problem.u(k);
        let (a, b) = (paths.a.at(u), paths.b.at(u));
        let radii_m = (k > 0 && k < n).then(|| {
            [0, 1].map(|i| {
                let room = 0.5 * clearance(&a, i).max(clearance(&b, i));
                problem.subjects[i].d_min_m + growth_m.min(room)
            })
        });
        out.push(Point {
            interval: k.min(n - 1),
            offset: if k == n { h } else { 0.0 },
            sample: Some(k),
            radii_m,
        });
        if k < n {
            let mut offsets: Vec<f64> = (1..=sub_points)
                .map(|j| h * j as f64 / (sub_points + 1) as f64)
                .collect();
            // Next to an end the path may leave a camera that stands on a sphere: points
            // closing in on the end geometrically, down to 1e-6 of the interval.
            let toward_end = (1..=20).map(|j| h * 0.5f64.powi(j));
            if k == 0 {
                offsets.extend(toward_end.clone());
            }
            if k == n - 1 {
                offsets.extend(toward_end.map(|d| h - d));
            }
            offsets.sort_by(f64::total_cmp);
            offsets.dedup();
            for offset in offsets {
                out.push(Point {
                    interval: k,
                    offset,
                    sample: None,
                    radii_m: Some(problem.subjects.map(|s| s.d_min_m)),
                });
            }
        }
    }
    out
}

/// The open interval of `w` that puts `w a + (1 - w) b` inside the sphere of `radius` at `p`.
fn inside(a: &Vec3, b: &Vec3, p: &Vec3, radius: f64) -> Option<(f64, f64)> {
    let (e, g) = (a - b, b - p);
    let (ee, eg, gg) = (
        e.norm_squared(),
        e.dot(&g),
        g.norm_squared() - radius * radius,
    );
    if ee == 0.0 {
        return (gg < 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = eg * eg - ee * gg;
    (disc > 0.0).then(|| {
        let r = disc.sqrt();
        ((-eg - r) / ee, (-eg + r) / ee)
    })
}

/// One run of consecutive points where sphere `subject` bites: the first point's index and the
/// forbidden interval at each point.
struct Run {
    first: usize,
    intervals: Vec<(f64, f64)>,
}

fn runs(problem: &BlendProblem, pts: &[Point]) -> Vec<Run> {
    let paths = problem.basis();
    let mut out = Vec::new();
    for i in 0..2 {
        let mut current: Option<Run> = None;
        for (j, pt) in pts.iter().enumerate() {
            let u = problem.u(pt.interval) + pt.offset;
            let (a, b) = (paths.a.at(u), paths.b.at(u));
            let bite = pt.radii_m.and_then(|r| {
                inside(&a, &b, &problem.subjects[i].position_m, r[i])
                    .filter(|&(lo, hi)| lo < 1.0 && hi > 0.0)
            });
            match (bite, current.as_mut()) {
                (Some(iv), Some(run)) => run.intervals.push(iv),
                (Some(iv), None) => {
                    current = Some(Run {
                        first: j,
                        intervals: vec![iv],
                    })
                }
                (None, _) => out.extend(current.take()),
            }
        }
        out.extend(current.take());
    }
    out
}

/// The bounds on `w` at sample `k` (0 or `N`) that make the path leave the start, or reach the
/// end, from outside every sphere the camera stands on (within 1e-9 m): there the blended point
/// is the camera whatever `w`, but its velocity `sigma_B' + w (sigma_A' - sigma_B')` is not, and
/// its component along the sphere's outward normal must be at least 0 leaving (at most 0
/// arriving).
fn departure(problem: &BlendProblem, k: usize) -> (f64, f64) {
    let paths = problem.basis();
    let (u, camera, sense) = if k == 0 {
        (0.0, problem.start_m, 1.0)
    } else {
        (1.0, problem.end_m, -1.0)
    };
    let (da, db) = (paths.a.derivatives(u)[1], paths.b.derivatives(u)[1]);
    let mut bounds = (0.0_f64, 1.0_f64);
    for s in &problem.subjects {
        let offset = camera - s.position_m;
        if offset.norm() - s.d_min_m > 1e-9 {
            continue;
        }
        let n = offset.normalize();
        // sense (n . db + w n . (da - db)) >= 0
        let (alpha, beta) = (sense * n.dot(&db), sense * n.dot(&(da - db)));
        if beta > 0.0 {
            bounds.0 = bounds.0.max(-alpha / beta);
        } else if beta < 0.0 {
            bounds.1 = bounds.1.min(-alpha / beta);
        }
    }
    bounds
}

/// The box at every point for one choice of sides (bit `r` set: above run `r`), or `None` when
/// two sides conflict. Samples keep `0 <= w <= 1` (and the end samples their departures);
/// between samples `w` is not bounded.
fn boxes(
    problem: &BlendProblem,
    pts: &[Point],
    runs: &[Run],
    choice: usize,
) -> Option<Vec<(f64, f64)>> {
    let mut out: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| match p.sample {
            Some(k) if k == 0 || k == problem.samples => departure(problem, k),
            Some(_) => (0.0, 1.0),
            None => (f64::NEG_INFINITY, f64::INFINITY),
        })
        .collect();
    for (r, run) in runs.iter().enumerate() {
        let above = choice >> r & 1 == 1;
        for (j, &(lo, hi)) in run.intervals.iter().enumerate() {
            let b = &mut out[run.first + j];
            if above {
                b.0 = b.0.max(hi);
            } else {
                b.1 = b.1.min(lo);
            }
        }
    }
    out.iter().all(|(lo, hi)| lo <= hi).then_some(out)
}

fn lower_bound(pts: &[Point], boxes: &[(f64, f64)], h: f64) -> f64 {
    h * pts
        .iter()
        .zip(boxes)
        .filter(|(p, _)| p.sample.is_some())
        .map(|(_, &(lo, hi))| (lo - 0.5).max(0.5 - hi).max(0.0).powi(2))
        .sum::<f64>()
}

/// The QP for one choice of boxes: the first state and the controls, or `None`.
fn solve_boxes(
    problem: &BlendProblem,
    pts: &[Point],
    boxes: &[(f64, f64)],
) -> Result<(State, Vec<f64>), String> {
    let (n, h, lambda) = (problem.samples, problem.h(), problem.lambda);
    let nx = 5 * (n + 1);
    let ix = |k: usize, m: usize| 5 * k + m;
    let iv = |k: usize| nx + k;
    let scale: [f64; 6] = std::array::from_fn(|m| problem.v_max.powf(m as f64 / 5.0));
    let (mut pr, mut pc, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nx + n];
    for k in 0..=n {
        pr.push(ix(k, 0));
        pc.push(ix(k, 0));
        pv.push(2.0 * h);
        q[ix(k, 0)] = -h;
        if lambda > 0.0 {
            pr.push(ix(k, 4));
            pc.push(ix(k, 4));
            pv.push(2.0 * h * lambda * scale[4] * scale[4]);
        }
    }
    let p = CscMatrix::new_from_triplets(nx + n, nx + n, pr, pc, pv);
    let (mut ar, mut ac, mut av, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0;
    // The exact step x_{k+1} = step(x_k, v_k, h), column by column, in scaled variables.
    let unit_step = |j: usize| {
        let mut e = [0.0; 5];
        let v = if j == 5 { 1.0 } else { 0.0 };
        if j < 5 {
            e[j] = 1.0;
        }
        step(&e, v, h)
    };
    let columns: Vec<State> = (0..6).map(unit_step).collect();
    for k in 0..n {
        for m in 0..5 {
            let mut push = |c: usize, v: f64| {
                if v != 0.0 {
                    ar.push(row);
                    ac.push(c);
                    av.push(v);
                }
            };
            push(ix(k + 1, m), 1.0);
            for (j, col) in columns.iter().enumerate() {
                let c = if j < 5 { ix(k, j) } else { iv(k) };
                push(c, -col[m] * scale[j] / scale[m]);
            }
            b.push(0.0);
            row += 1;
        }
    }
    let equalities = row;
    for (pt, &(lo, hi)) in pts.iter().zip(boxes) {
        // w at the point as a row over the interval's state and control.
        let weights: Vec<(usize, f64)> = (0..6)
            .map(|j| {
                let mut e = [0.0; 5];
                let v = if j == 5 { 1.0 } else { 0.0 };
                if j < 5 {
                    e[j] = 1.0;
                }
                let c = if j < 5 {
                    ix(pt.interval, j)
                } else {
                    iv(pt.interval)
                };
                (c, step(&e, v, pt.offset)[0] * scale[j])
            })
            .collect();
        for (bound, sign) in [(hi, 1.0), (-lo, -1.0)] {
            if bound.is_finite() {
                for &(c, v) in &weights {
                    if v != 0.0 {
                        ar.push(row);
                        ac.push(c);
                        av.push(sign * v);
                    }
                }
                b.push(bound);
                row += 1;
            }
        }
    }
    for k in 0..n {
        for sign in [1.0, -1.0] {
            ar.push(row);
            ac.push(iv(k));
            av.push(sign);
            b.push(1.0);
            row += 1;
        }
    }
    let a = CscMatrix::new_from_triplets(row, nx + n, ar, ac, av);
    let cones = [
        SupportedConeT::ZeroConeT(equalities),
        SupportedConeT::NonnegativeConeT(row - equalities),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| e.to_string())?;
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| e.to_string())?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return Err(format!("clarabel: {:?}", solver.solution.status));
    }
    let y = &solver.solution.x;
    let x0 = std::array::from_fn(|m| y[m] * scale[m]);
    let v = (0..n)
        .map(|k| (y[iv(k)] * scale[5]).clamp(-problem.v_max, problem.v_max))
        .collect();
    Ok((x0, v))
}

/// Whether the rolled-out states keep every point's spheres (at the samples within `tol_m`)
/// and `0 <= w_k <= 1` (within 1e-9).
fn keeps(problem: &BlendProblem, pts: &[Point], x0: &State, v: &[f64], tol_m: f64) -> bool {
    let states = roll_out(x0, v, problem.h());
    let paths = problem.basis();
    pts.iter().all(|pt| {
        let x = step(&states[pt.interval], v[pt.interval], pt.offset);
        let u = problem.u(pt.interval) + pt.offset;
        let p = paths.blend(u, x[0]);
        let in_box = pt.sample.is_none() || (-1e-7..=1.0 + 1e-7).contains(&x[0]);
        let outside = match (pt.sample, pt.radii_m) {
            (Some(_), Some(radii)) => problem
                .subjects
                .iter()
                .zip(radii)
                .all(|(s, r)| (p - s.position_m).norm() >= r - tol_m),
            _ => true,
        };
        in_box && outside
    })
}

/// The best blend for `problem` with the samples kept out of the spheres grown by `growth_m`
/// (less next to an end, see the module docs) and `sub_points` more points in every interval
/// kept out of the true spheres, or why none was found.
pub fn solve(
    problem: &BlendProblem,
    growth_m: f64,
    sub_points: usize,
) -> Result<Reference, String> {
    let pts = points(problem, growth_m, sub_points);
    let runs = runs(problem, &pts);
    if runs.len() > 12 {
        return Err(format!("{} runs: too many sides to enumerate", runs.len()));
    }
    let h = problem.h();
    let mut candidates: Vec<(f64, Vec<(f64, f64)>)> = (0..1usize << runs.len())
        .filter_map(|c| boxes(problem, &pts, &runs, c))
        .map(|b| (lower_bound(&pts, &b, h), b))
        .collect();
    if candidates.is_empty() {
        return Err("every choice of sides conflicts".into());
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut best: Option<Reference> = None;
    let mut solved_choices = 0;
    let mut failure = String::new();
    for (bound, b) in candidates.iter().take(MAX_CHOICES) {
        if best.as_ref().is_some_and(|r| *bound >= r.objective) {
            break;
        }
        let (x0, v) = match solve_boxes(problem, &pts, b) {
            Ok(answer) => answer,
            Err(e) => {
                failure = e;
                continue;
            }
        };
        solved_choices += 1;
        // Sample points within 1e-9 m of their spheres count as kept (the QP keeps no margin).
        if !keeps(problem, &pts, &x0, &v, 1e-7) {
            failure = "an answer that misses its boxes".into();
            continue;
        }
        let w = roll_out(&x0, &v, h);
        let j = objective(&w, h, problem.lambda);
        if best.as_ref().is_none_or(|r| j < r.objective) {
            best = Some(Reference {
                objective: j,
                w,
                v,
                solved_choices,
            });
        }
    }
    best.map(|mut r| {
        r.solved_choices = solved_choices;
        r
    })
    .ok_or_else(|| {
        format!(
            "no QP of {} choices of sides answered (last: {failure})",
            candidates.len()
        )
    })
}
