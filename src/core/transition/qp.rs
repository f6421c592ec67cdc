//! The convex subproblem: for one choice of side around every sphere, the blend problem with a
//! box `[lo_k, hi_k]` on each `w_k`, solved by clarabel.
//!
//! minimise `J = h sum_k [(w_k - 1/2)^2 + lambda (w''''_k)^2]`
//! subject to `lo_k <= w_k <= hi_k` and `|v_k| <= v_max`.
//!
//! Two exact formulations of the same QP. In B-spline coefficients (see `spline`) there are only
//! `N + 5` variables, no equalities and banded rows: the fast one, well conditioned while `N` is
//! moderate. Its Hessian's conditioning grows like `lambda h^-8` and its `v` rows like `h^5`, so
//! for large `N` (or if it ever fails) the integrator chain itself is solved instead: states and
//! controls as variables with the exact discretisation as equalities, and a diagonal Hessian that
//! equilibration scales exactly. Either way the answer is returned as the chain's first state
//! and controls, so the caller's roll-out obeys the exact discretisation to rounding.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::core::transition::blend::{BlendProblem, State};
use crate::core::transition::spline::Cardinal;

/// Margin kept from each box bound in `w`, so the rolled-out states keep the bounds.
const BOX_MARGIN: f64 = 1e-9;

/// Upper-triangle triplets of `P`, accumulated in a band of width 5 (coefficients more than four
/// apart never meet in one sample).
struct BandHessian {
    size: usize,
    band: Vec<[f64; 5]>,
}

impl BandHessian {
    fn new(size: usize) -> Self {
        Self {
            size,
            band: vec![[0.0; 5]; size],
        }
    }

    /// `P += weight * a a'` for `a` on the five coefficients from `first`.
    fn add_outer(&mut self, first: usize, a: &[f64; 5], weight: f64) {
        for i in 0..5 {
            for j in i..5 {
                self.band[first + i][j - i] += weight * a[i] * a[j];
            }
        }
    }

    fn into_csc(self) -> CscMatrix<f64> {
        let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
        for (i, diagonals) in self.band.iter().enumerate() {
            for (d, &value) in diagonals.iter().enumerate() {
                if i + d < self.size && value != 0.0 {
                    rows.push(i);
                    cols.push(i + d);
                    vals.push(value);
                }
            }
        }
        CscMatrix::new_from_triplets(self.size, self.size, rows, cols, vals)
    }
}

/// Largest `N` solved in B-spline coefficients first (its conditioning degrades beyond).
pub const SPLINE_MAX_SAMPLES: usize = 80;

/// Which exact formulation a set-up solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    Spline,
    Chain,
}

/// A clarabel solver set up for one `(N, lambda)` and formulation: the Hessian, the linear term
/// and the constraint matrix depend on nothing else, so every choice of sides, every repair and
/// every later problem with the same `N` and `lambda` only replaces the right-hand side `b`.
pub struct BoxQp {
    samples: usize,
    lambda: f64,
    formulation: Formulation,
    cardinal: Cardinal,
    solver: DefaultSolver<f64>,
}

/// Sparse `A` (rows of `b - A z` in a cone) built row by row.
#[derive(Default)]
struct Rows {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    count: usize,
}

impl Rows {
    fn push(&mut self, entries: impl IntoIterator<Item = (usize, f64)>) {
        for (col, val) in entries {
            self.rows.push(self.count);
            self.cols.push(col);
            self.vals.push(val);
        }
        self.count += 1;
    }

    fn into_csc(self, columns: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(self.count, columns, self.rows, self.cols, self.vals)
    }
}

fn settings(formulation: Formulation) -> Option<DefaultSettings<f64>> {
    // Presolve and zero-dropping off so `b` can be updated in place. For the spline, light
    // static regularisation and no iterative refinement: clarabel's default regularisation
    // (1e-8) perturbs its KKT systems enough to stall without refinement, and refinement would
    // double the cost of each iteration. Nothing rests on the last digits: the caller rolls the
    // answer out exactly and checks every constraint itself. The chain keeps the defaults.
    let mut builder = DefaultSettingsBuilder::default();
    builder
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false);
    if formulation == Formulation::Spline {
        builder
            .iterative_refinement_enable(false)
            .static_regularization_constant(1e-10);
    }
    builder.build().ok()
}

/// The spline QP: the variables are the `N + 5` B-spline coefficients.
fn spline_data(problem: &BlendProblem, cardinal: &Cardinal) -> (CscMatrix<f64>, Vec<f64>, Rows) {
    let n = problem.samples;
    let h = problem.h();
    let size = n + 5;
    let value_row = cardinal.at_knot[0];
    let fourth_row = cardinal.at_knot[4].map(|x| x / h.powi(4));
    let mut hessian = BandHessian::new(size);
    let mut q = vec![0.0; size];
    for k in 0..=n {
        hessian.add_outer(k, &value_row, 2.0 * h);
        if problem.lambda > 0.0 {
            hessian.add_outer(k, &fourth_row, 2.0 * h * problem.lambda);
        }
        for (i, a) in value_row.iter().enumerate() {
            q[k + i] -= h * a;
        }
    }
    // `w_k <= hi_k` and `-w_k <= -lo_k` for every sample, then `|v_k| <= v_max` scaled by `h^5`
    // (so every row has entries of order one).
    let mut rows = Rows::default();
    let weights = |first: usize, w: &[f64], sign: f64| -> Vec<(usize, f64)> {
        w.iter()
            .enumerate()
            .map(|(i, a)| (first + i, sign * a))
            .collect()
    };
    for k in 0..=n {
        rows.push(weights(k, &value_row, 1.0));
        rows.push(weights(k, &value_row, -1.0));
    }
    for k in 0..n {
        rows.push(weights(k, &cardinal.fifth, 1.0));
        rows.push(weights(k, &cardinal.fifth, -1.0));
    }
    (hessian.into_csc(), q, rows)
}

/// The chain QP: the variables are the states `x_k` (5 each) then the controls `v_k`; the exact
/// discretisation comes first as `5 N` equality rows.
fn chain_data(problem: &BlendProblem) -> (CscMatrix<f64>, Vec<f64>, Rows) {
    let n = problem.samples;
    let h = problem.h();
    let nx = 5 * (n + 1);
    let xi = |k: usize, j: usize| 5 * k + j;
    let vi = |k: usize| nx + k;
    let (mut pr, mut pc, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nx + n];
    for k in 0..=n {
        pr.extend([xi(k, 0), xi(k, 4)]);
        pc.extend([xi(k, 0), xi(k, 4)]);
        pv.extend([2.0 * h, 2.0 * h * problem.lambda]);
        q[xi(k, 0)] = -h;
    }
    let p = CscMatrix::new_from_triplets(nx + n, nx + n, pr, pc, pv);
    let factorial = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];
    let taylor = |order: usize| h.powi(order as i32) / factorial[order];
    let mut rows = Rows::default();
    for k in 0..n {
        for m in 0..5 {
            let mut entries = vec![(xi(k + 1, m), 1.0)];
            entries.extend((m..5).map(|j| (xi(k, j), -taylor(j - m))));
            entries.push((vi(k), -taylor(5 - m)));
            rows.push(entries);
        }
    }
    for k in 0..=n {
        rows.push([(xi(k, 0), 1.0)]);
        rows.push([(xi(k, 0), -1.0)]);
    }
    for k in 0..n {
        rows.push([(vi(k), 1.0)]);
        rows.push([(vi(k), -1.0)]);
    }
    (p, q, rows)
}

/// The right-hand side for `boxes`, in the formulation's row order.
fn rhs(problem: &BlendProblem, formulation: Formulation, boxes: &[(f64, f64)]) -> Vec<f64> {
    let (equalities, v_bound) = match formulation {
        Formulation::Spline => (0, problem.v_max * problem.h().powi(5)),
        Formulation::Chain => (5 * problem.samples, problem.v_max),
    };
    std::iter::repeat_n(0.0, equalities)
        .chain(
            boxes
                .iter()
                .flat_map(|&(lo, hi)| [hi - BOX_MARGIN, -(lo + BOX_MARGIN)]),
        )
        .chain(std::iter::repeat_n(v_bound, 2 * problem.samples))
        .collect()
}

impl BoxQp {
    /// Set up the QP for `problem`'s `N` and `lambda` (its boxes are given to `solve`).
    pub fn new(problem: &BlendProblem, formulation: Formulation) -> Option<Self> {
        let cardinal = Cardinal::new();
        let (p, q, rows) = match formulation {
            Formulation::Spline => spline_data(problem, &cardinal),
            Formulation::Chain => chain_data(problem),
        };
        let count = rows.count;
        let a = rows.into_csc(q.len());
        let b = rhs(problem, formulation, &vec![(0.0, 1.0); problem.samples + 1]);
        let cones = match formulation {
            Formulation::Spline => vec![SupportedConeT::NonnegativeConeT(count)],
            Formulation::Chain => vec![
                SupportedConeT::ZeroConeT(5 * problem.samples),
                SupportedConeT::NonnegativeConeT(count - 5 * problem.samples),
            ],
        };
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings(formulation)?).ok()?;
        Some(Self {
            samples: problem.samples,
            lambda: problem.lambda,
            formulation,
            cardinal,
            solver,
        })
    }

    /// The formulation to try first for `problem`.
    pub fn preferred(problem: &BlendProblem) -> Formulation {
        if problem.samples <= SPLINE_MAX_SAMPLES {
            Formulation::Spline
        } else {
            Formulation::Chain
        }
    }

    pub fn formulation(&self) -> Formulation {
        self.formulation
    }

    /// Whether this set-up serves `problem` (same `N` and `lambda`).
    pub fn serves(&self, problem: &BlendProblem) -> bool {
        self.samples == problem.samples && self.lambda.to_bits() == problem.lambda.to_bits()
    }

    /// Solve with a box `[lo_k, hi_k]` on every `w_k`. Returns the first state and the
    /// controls, or `None` when clarabel reports anything but a solution (the boxes and `v_max`
    /// leave no room, or the solve stalled). `problem` must be one this set-up `serves`.
    pub fn solve(
        &mut self,
        problem: &BlendProblem,
        boxes: &[(f64, f64)],
    ) -> Option<(State, Vec<f64>)> {
        debug_assert!(self.serves(problem));
        self.solver
            .update_b(&rhs(problem, self.formulation, boxes))
            .ok()?;
        self.solver.solve();
        if !matches!(
            self.solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return None;
        }
        let n = problem.samples;
        let h = problem.h();
        let z = &self.solver.solution.x;
        let clamp = |v: f64| v.clamp(-problem.v_max, problem.v_max);
        Some(match self.formulation {
            Formulation::Spline => (
                self.cardinal.state(z, 0, h),
                (0..n)
                    .map(|k| clamp(self.cardinal.control(z, k, h)))
                    .collect(),
            ),
            Formulation::Chain => (
                [z[0], z[1], z[2], z[3], z[4]],
                (0..n).map(|k| clamp(z[5 * (n + 1) + k])).collect(),
            ),
        })
    }
}
