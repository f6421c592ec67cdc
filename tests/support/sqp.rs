//! A general nonlinear reference solver for the blend problem (DESIGN section 5): a plain,
//! textbook SQP of the kind a general NLP solver runs, started from the paper's `w = 1/2`
//! initialisation. It is a test reference, not product code (included with
//! `#[path = "support/sqp.rs"]`), and knows nothing of the product's side enumeration: it picks
//! the side of each sphere locally, by the gradient of the constraint where it starts.
//!
//! The variables are `z = (x_0, v_0..v_{N-1})`; the states follow by the exact discretisation
//! (`blend::roll_out`), so every iterate obeys it to rounding. The problem is
//!
//! ```text
//! minimise   J(z) = h sum_{k=0..N} [(w_k - 1/2)^2 + lambda (w''''_k)^2]
//! subject to 0 <= w_k <= 1,  |v_k| <= v_max,
//!            c_ki(w_k) = |sigma(u_k, w_k) - P_i|^2 - r_i^2 >= 0,
//!            sigma(u, w) = w sigma_A(u) + (1 - w) sigma_B(u).
//! ```
//!
//! Each iteration solves one QP (clarabel) in the step `d`, written with the step of every state
//! as a variable and the (linear) dynamics as equalities, each derivative scaled by its natural
//! size `v_max^(m/5)` so that the QP is well conditioned. It holds the quadratic model of `J`
//! (exact: `J` is quadratic), the linearised spheres `c_ki + c_ki'(w_k) dw_k >= margin`, and the
//! box and control bounds, which are linear and kept exactly. A linearised sphere that the
//! current point violates gets an elastic slack `t_ki >= 0` priced at `rho` in the objective
//! (Sl1QP), so the subproblem is always feasible. The Hessian is the objective's: the
//! constraints' curvature is left out, which keeps the QP convex and, because `c_ki` is convex in
//! `w_k`, makes each tangent an inner approximation of the true constraint, so once feasible the
//! iterates stay feasible. The step is accepted by backtracking on the l1 merit function
//! `phi = J + rho * sum max(0, -c_ki)` (plus any box violation) with an Armijo test against the
//! reduction the QP's model predicts. Where the linearisation at `w = 1/2` has a sphere's gradient
//! pointing one way at one sample and the other way at the next, the iterates can end up
//! trapped with a sample inside a sphere: `rho` then grows tenfold each time the iteration stalls
//! while infeasible, and past [`RHO_MAX`] the solver gives up, as a local solver does.
//!
//! It stops once the samples are feasible (largest violation at most [`VIOLATION_TOL_M2`]) and
//! the objective no longer changes (relative change at most [`OBJECTIVE_RTOL`]), or gives up
//! after [`MAX_ITERATIONS`]. Only the samples are constrained, as in the normative problem: the
//! continuous path may dip between them.

#![allow(dead_code)]

use cinepilot::core::geometry::Vec3;
use cinepilot::core::transition::blend::{BlendProblem, State, objective, roll_out, step};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Iterations before giving up.
pub const MAX_ITERATIONS: usize = 200;
/// Largest sample violation of a converged point, `max(0, -c_ki)` in m^2 (and of the box in w).
pub const VIOLATION_TOL_M2: f64 = 1e-9;
/// Relative change of the objective between iterates at which the iteration has converged.
pub const OBJECTIVE_RTOL: f64 = 1e-10;
/// Absolute floor of that test, for objectives at or near zero.
const OBJECTIVE_ATOL: f64 = 1e-15;
/// The linearised spheres ask for `c >= MARGIN_M2`, so the QP's tolerance never leaves a sample
/// inside (1e-8 m^2 is about 3e-9 m of distance at a 2 m radius).
const MARGIN_M2: f64 = 1e-8;
/// Margin kept from the box bounds on w, for the same reason.
const BOX_MARGIN: f64 = 1e-10;
/// Armijo constant of the line search.
const ARMIJO: f64 = 1e-4;
/// Smallest step fraction the line search tries.
const MIN_ALPHA: f64 = 1e-10;
/// Relative change of the merit function at which an infeasible iteration has stalled.
const INFEASIBLE_STALL: f64 = 1e-8;
/// An infeasible iteration has also stalled when the summed violation shrank by less than
/// `PROGRESS_FRACTION` over the last `PROGRESS_WINDOW` iterations.
const PROGRESS_WINDOW: usize = 3;
const PROGRESS_FRACTION: f64 = 0.01;
/// First and largest penalty on the linearised violation.
const RHO_START: f64 = 1.0;
pub const RHO_MAX: f64 = 1e6;

/// A converged, sample-feasible point of the SQP.
#[derive(Clone, Debug)]
pub struct SqpResult {
    pub objective: f64,
    pub w: Vec<State>,
    pub v: Vec<f64>,
    pub iterations: usize,
    /// Largest `max(0, -c_ki)` (m^2) or box violation over the samples.
    pub max_violation: f64,
}

/// The basis points at every sample.
struct Samples {
    a: Vec<Vec3>,
    b: Vec<Vec3>,
}

impl Samples {
    fn new(problem: &BlendProblem) -> Self {
        let paths = problem.basis();
        let us: Vec<f64> = (0..=problem.samples).map(|k| problem.u(k)).collect();
        Self {
            a: us.iter().map(|&u| paths.a.at(u)).collect(),
            b: us.iter().map(|&u| paths.b.at(u)).collect(),
        }
    }

    /// Whether sample `k` constrains the blend: at `u = 0` and `u = 1` both basis paths stand at
    /// the camera's end, so `c_ki` does not depend on `w` there. The ends are outside the true
    /// spheres (a valid problem), and where the spheres are grown for the reference (DESIGN
    /// section 5's 1 cm) an end that stands closer than that to a sphere stays where it is: the
    /// reference then constrains the samples between the ends only.
    fn constrains(&self, k: usize) -> bool {
        k > 0 && k + 1 < self.a.len()
    }

    /// `c_ki(w)` and `dc_ki/dw`.
    fn constraint(&self, problem: &BlendProblem, k: usize, i: usize, w: f64) -> (f64, f64) {
        let subject = &problem.subjects[i];
        let e = self.a[k] - self.b[k];
        let rel = self.a[k] * w + self.b[k] * (1.0 - w) - subject.position_m;
        (
            rel.norm_squared() - subject.d_min_m * subject.d_min_m,
            2.0 * e.dot(&rel),
        )
    }

    /// The sum (for the merit) and the largest (for the stopping test) sample violation.
    fn violation(&self, problem: &BlendProblem, states: &[State]) -> (f64, f64) {
        let (mut sum, mut max) = (0.0_f64, 0.0_f64);
        for (k, x) in states.iter().enumerate() {
            let mut terms = [(-x[0]).max(0.0), (x[0] - 1.0).max(0.0), 0.0, 0.0];
            for i in (0..2).filter(|_| self.constrains(k)) {
                terms[2 + i] = (-self.constraint(problem, k, i, x[0]).0).max(0.0);
            }
            for t in terms {
                sum += t;
                max = max.max(t);
            }
        }
        (sum, max)
    }
}

/// The current iterate and what is known of it.
struct Iterate {
    x0: State,
    v: Vec<f64>,
    states: Vec<State>,
    objective: f64,
    violation_sum: f64,
    violation_max: f64,
}

impl Iterate {
    fn new(problem: &BlendProblem, samples: &Samples, x0: State, v: Vec<f64>) -> Self {
        let h = problem.h();
        let states = roll_out(&x0, &v, h);
        let (violation_sum, violation_max) = samples.violation(problem, &states);
        Self {
            objective: objective(&states, h, problem.lambda),
            x0,
            v,
            states,
            violation_sum,
            violation_max,
        }
    }

    fn merit(&self, rho: f64) -> f64 {
        self.objective + rho * self.violation_sum
    }

    fn feasible(&self) -> bool {
        self.violation_max <= VIOLATION_TOL_M2
    }
}

/// One QP step: the step of the first state and of the controls, and the reduction of the
/// merit function that the QP's model predicts.
struct Step {
    dx0: State,
    dv: Vec<f64>,
    predicted: f64,
}

/// The QP subproblem at `it` with penalty `rho` (see the module documentation).
fn qp_step(problem: &BlendProblem, samples: &Samples, it: &Iterate, rho: f64) -> Option<Step> {
    let n = problem.samples;
    let h = problem.h();
    let lambda = problem.lambda;
    let nx = 5 * (n + 1);
    let ix = |k: usize, m: usize| 5 * k + m;
    let iv = |k: usize| nx + k;
    // The linearised spheres at every sample; only those not already met at the current point
    // need an elastic slack (the others hold at d = 0).
    let linear: Vec<(usize, f64, f64)> = it
        .states
        .iter()
        .enumerate()
        .filter(|(k, _)| samples.constrains(*k))
        .flat_map(|(k, x)| {
            (0..2).map(move |i| {
                let (c, dc) = samples.constraint(problem, k, i, x[0]);
                (k, c, dc)
            })
        })
        .collect();
    let elastic: Vec<usize> = (0..linear.len())
        .filter(|&j| linear[j].1 < MARGIN_M2)
        .collect();
    let slack_of = |j: usize| elastic.binary_search(&j).ok().map(|s| nx + n + s);
    let nvar = nx + n + elastic.len();
    // Each derivative is scaled by its natural size: w^(m) = scale[m] y, scale[m] = v_max^(m/5)
    // (v = v_max y for the control), which makes the one-step map (h v_max^(1/5))^j / j! and
    // keeps the QP well conditioned; unscaled, its step in the controls is imprecise.
    let scale: [f64; 6] = std::array::from_fn(|m| problem.v_max.powf(m as f64 / 5.0));

    // Quadratic model of J (exact) and the slack prices.
    let (mut pr, mut pc, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nvar];
    for (k, x) in it.states.iter().enumerate() {
        pr.push(ix(k, 0));
        pc.push(ix(k, 0));
        pv.push(2.0 * h * scale[0] * scale[0]);
        q[ix(k, 0)] = 2.0 * h * (x[0] - 0.5) * scale[0];
        if lambda > 0.0 {
            pr.push(ix(k, 4));
            pc.push(ix(k, 4));
            pv.push(2.0 * h * lambda * scale[4] * scale[4]);
            q[ix(k, 4)] = 2.0 * h * lambda * x[4] * scale[4];
        }
    }
    for s in 0..elastic.len() {
        q[nx + n + s] = rho;
    }
    let p = CscMatrix::new_from_triplets(nvar, nvar, pr, pc, pv);

    // The exact one-step map, column by column: x_{k+1} = A x_k + B v_k.
    let a_cols: Vec<State> = (0..5)
        .map(|j| {
            let mut e = [0.0; 5];
            e[j] = 1.0;
            step(&e, 0.0, h)
        })
        .collect();
    let b_col = step(&[0.0; 5], 1.0, h);

    // Constraints b - A y in K: the dynamics of the step, then the inequalities.
    let (mut ar, mut ac, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut row = 0;
    let mut entry = |r: usize, c: usize, v: f64| {
        if v != 0.0 {
            ar.push(r);
            ac.push(c);
            av.push(v);
        }
    };
    for k in 0..n {
        for m in 0..5 {
            entry(row, ix(k + 1, m), 1.0);
            for (j, col) in a_cols.iter().enumerate() {
                entry(row, ix(k, j), -col[m] * scale[j] / scale[m]);
            }
            entry(row, iv(k), -b_col[m] * scale[5] / scale[m]);
            b.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    // Linearised spheres with elastic slacks: c + c' dw + t >= margin, and t >= 0.
    for (j, &(k, c, dc)) in linear.iter().enumerate() {
        entry(row, ix(k, 0), -dc * scale[0]);
        if let Some(slack) = slack_of(j) {
            entry(row, slack, -1.0);
        }
        b.push(c - MARGIN_M2);
        row += 1;
    }
    for s in 0..elastic.len() {
        entry(row, nx + n + s, -1.0);
        b.push(0.0);
        row += 1;
    }
    // The box on w (linear: kept exactly).
    for (k, x) in it.states.iter().enumerate() {
        entry(row, ix(k, 0), scale[0]);
        b.push(1.0 - BOX_MARGIN - x[0]);
        row += 1;
        entry(row, ix(k, 0), -scale[0]);
        b.push(x[0] - BOX_MARGIN);
        row += 1;
    }
    // |v + dv| <= v_max.
    for (k, vk) in it.v.iter().enumerate() {
        entry(row, iv(k), scale[5]);
        b.push(problem.v_max - vk);
        row += 1;
        entry(row, iv(k), -scale[5]);
        b.push(problem.v_max + vk);
        row += 1;
    }
    let a = CscMatrix::new_from_triplets(row, nvar, ar, ac, av);
    let cones = [
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(row - n_eq),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let y: Vec<f64> = solver
        .solution
        .x
        .iter()
        .enumerate()
        .map(|(j, y)| match j {
            j if j < nx => y * scale[j % 5],
            j if j < nx + n => y * scale[5],
            _ => *y,
        })
        .collect();
    // Predicted reduction of phi: phi(z) - [J + g'd + d'Hd/2 + rho sum max(0, -(c + c' dw))].
    let mut model = 0.0;
    let mut linear_violation: f64 = linear
        .iter()
        .map(|&(k, c, dc)| (-(c + dc * y[ix(k, 0)])).max(0.0))
        .sum();
    for (k, x) in it.states.iter().enumerate() {
        let (dw, dw4) = (y[ix(k, 0)], y[ix(k, 4)]);
        model += 2.0 * h * (x[0] - 0.5) * dw + h * dw * dw;
        model += lambda * (2.0 * h * x[4] * dw4 + h * dw4 * dw4);
        linear_violation += (-(x[0] + dw)).max(0.0) + (x[0] + dw - 1.0).max(0.0);
    }
    let predicted = rho * it.violation_sum - (model + rho * linear_violation);
    Some(Step {
        dx0: [y[0], y[1], y[2], y[3], y[4]],
        dv: (0..n).map(|k| y[iv(k)]).collect(),
        predicted,
    })
}

/// Solve `problem` (which must be valid) from `w = 1/2`: a converged, sample-feasible point, or
/// `None` when the iteration does not reach one.
pub fn solve(problem: &BlendProblem) -> Option<SqpResult> {
    solve_explained(problem).ok()
}

/// As [`solve`], saying why when it fails.
pub fn solve_explained(problem: &BlendProblem) -> Result<SqpResult, String> {
    solve_from(
        problem,
        [0.5, 0.0, 0.0, 0.0, 0.0],
        vec![0.0; problem.samples],
    )
}

/// As [`solve_explained`], started from the first state `x0` and the controls `v` instead of
/// `w = 1/2` (to polish another solver's answer within its choice of sides).
pub fn solve_from(problem: &BlendProblem, x0: State, v: Vec<f64>) -> Result<SqpResult, String> {
    let samples = Samples::new(problem);
    let mut it = Iterate::new(problem, &samples, x0, v);
    let mut rho = RHO_START;
    // The violation after each infeasible iteration since `rho` last changed.
    let mut violations: Vec<f64> = Vec::new();
    for iteration in 1..=MAX_ITERATIONS {
        let step = qp_step(problem, &samples, &it, rho)
            .ok_or_else(|| format!("the QP subproblem failed at iteration {iteration}"))?;
        // Backtracking on the l1 merit function.
        let merit = it.merit(rho);
        let mut alpha = 1.0;
        let accepted = loop {
            let x0: State = std::array::from_fn(|m| it.x0[m] + alpha * step.dx0[m]);
            let v: Vec<f64> =
                it.v.iter()
                    .zip(&step.dv)
                    .map(|(v, dv)| (v + alpha * dv).clamp(-problem.v_max, problem.v_max))
                    .collect();
            let trial = Iterate::new(problem, &samples, x0, v);
            if trial.merit(rho) <= merit - ARMIJO * alpha * step.predicted.max(0.0) {
                break Some(trial);
            }
            alpha *= 0.5;
            if alpha < MIN_ALPHA {
                break None;
            }
        };
        let previous_objective = it.objective;
        let moved = accepted.is_some();
        if let Some(trial) = accepted {
            it = trial;
        }
        if it.feasible() {
            let change = (previous_objective - it.objective).abs();
            if !moved || change <= OBJECTIVE_RTOL * it.objective + OBJECTIVE_ATOL {
                return Ok(SqpResult {
                    objective: it.objective,
                    w: it.states,
                    v: it.v,
                    iterations: iteration,
                    max_violation: it.violation_max,
                });
            }
            continue;
        }
        // Still infeasible: price violation higher once the merit function stops falling or the
        // violation stops shrinking at this price.
        violations.push(it.violation_sum);
        let stalled = !moved
            || (merit - it.merit(rho)).abs() <= INFEASIBLE_STALL * merit
            || violations.len() > PROGRESS_WINDOW && {
                let before = violations[violations.len() - 1 - PROGRESS_WINDOW];
                before - it.violation_sum < PROGRESS_FRACTION * before
            };
        if stalled {
            rho *= 10.0;
            violations.clear();
            if rho > RHO_MAX {
                return Err(format!(
                    "stalled infeasible (largest violation {:.3e} m^2) at iteration {iteration}",
                    it.violation_max
                ));
            }
        }
    }
    Err(format!(
        "no convergence in {MAX_ITERATIONS} iterations (objective {}, largest violation {:.3e} \
         m^2)",
        it.objective, it.violation_max
    ))
}
