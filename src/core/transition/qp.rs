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

/// Margin kept from each box bound in `w`, so the rolled-out states keep the bounds; a box
/// narrower than four margins keeps a quarter of its width from each bound instead.
const BOX_MARGIN: f64 = 1e-7;

/// The QP's bounds for the box `[lo, hi]`: [`BOX_MARGIN`] inside each bound, or a quarter of
/// the width where the box is narrower than four margins. A fixed margin would empty the boxes
/// of a camera that rides a sphere a micrometre out (both ends on it, the other basis path
/// inside it), and the QP would call that move impossible.
fn inner(lo: f64, hi: f64) -> (f64, f64) {
    let margin = BOX_MARGIN.min(0.25 * (hi - lo));
    (lo + margin, hi - margin)
}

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

/// A constraint between samples: `lo <= w(u_k + s) <= hi` on interval `k`, offset `s` in
/// `[0, h]` (where the continuous path dipped into a sphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtraPoint {
    pub interval: usize,
    pub offset: f64,
    pub lo: f64,
    pub hi: f64,
}

/// A QP's answer: the chain's first state and controls, and the objective the QP itself reached.
#[derive(Clone, Debug, PartialEq)]
pub struct QpAnswer {
    pub x0: State,
    pub v: Vec<f64>,
    pub objective: f64,
}

/// Why a QP gave no answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpFailure {
    /// clarabel proved the boxes leave no room (another formulation would agree).
    Infeasible,
    /// It stopped without an answer or a proof (another formulation may do better).
    Stalled,
}

/// Largest `N` solved in B-spline coefficients first (its conditioning degrades beyond).
pub const SPLINE_MAX_SAMPLES: usize = 80;

/// Which exact formulation a set-up solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// B-spline coefficients, light solver settings: the fastest while `N` is moderate.
    Spline,
    /// The chain in scaled states, light regularisation with iterative refinement: the fastest
    /// for large `N`.
    ScaledChain,
    /// The chain in plain states with clarabel's default settings (iterative refinement on):
    /// slower, and the one that has never stalled, but its default tolerances, measured on
    /// states as large as `h^-4`, can stop a few percent short of the optimum; the last resort.
    Chain,
}

impl Formulation {
    /// The formulations to try for `problem`, in order, until one answers: the fastest first,
    /// the one that has never stalled last.
    pub fn in_order(problem: &BlendProblem) -> &'static [Formulation] {
        if problem.samples <= SPLINE_MAX_SAMPLES {
            &[
                Formulation::Spline,
                Formulation::ScaledChain,
                Formulation::Chain,
            ]
        } else {
            &[Formulation::ScaledChain, Formulation::Chain]
        }
    }
}

/// A clarabel solver set up for one `(N, lambda)` and formulation: the Hessian, the linear term
/// and the constraint matrix depend on nothing else, so every choice of sides, every repair and
/// every later problem with the same `N` and `lambda` only replaces the right-hand side `b`.
pub struct BoxQp {
    samples: usize,
    lambda: f64,
    formulation: Formulation,
    /// `(interval, offset)` of each constraint between samples (their bounds come with `solve`).
    sites: Vec<(usize, f64)>,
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

/// clarabel's duality-gap tolerance, absolute and relative (it stops at whichever is met). The
/// QP's objective is `J - h (N + 1) / 4` (the constant of `(w - 1/2)^2` is left out), about
/// `-1/4`, so either way the gap is absolute in `J`: at clarabel's defaults (1e-8) a plan that
/// barely bends next to an end on a sphere (`J = 1.6e-7`) came out 3% over the optimum. At
/// 1e-12 the gap is under a thousandth of a percent of such a plan.
const GAP_TOL: f64 = 1e-12;

fn settings(formulation: Formulation) -> Option<DefaultSettings<f64>> {
    // Presolve and zero-dropping off so `b` can be updated in place. For the spline, little
    // static regularisation and no iterative refinement: clarabel's default regularisation
    // (1e-8) perturbs its KKT systems enough to stall without refinement, and refinement
    // doubles the cost of each iteration. The caller rolls every answer out exactly and checks
    // its boxes and its objective, so an inexact answer is caught and passed on.
    let mut builder = DefaultSettingsBuilder::default();
    builder
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .tol_gap_abs(GAP_TOL)
        .tol_gap_rel(GAP_TOL);
    match formulation {
        Formulation::Spline => {
            builder
                .iterative_refinement_enable(false)
                .static_regularization_constant(1e-10);
        }
        // At large N the roll-out amplifies control errors by up to h^-5: keep refinement.
        Formulation::ScaledChain => {
            builder.static_regularization_constant(1e-10);
        }
        Formulation::Chain => {}
    }
    builder.build().ok()
}

/// The spline QP: the variables are the `N + 5` B-spline coefficients.
fn spline_data(
    problem: &BlendProblem,
    cardinal: &Cardinal,
    extras: &[ExtraPoint],
) -> (CscMatrix<f64>, Vec<f64>, Rows) {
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
    for e in extras {
        let between = Cardinal::between_knots(e.offset / h);
        rows.push(weights(e.interval, &between, 1.0));
        rows.push(weights(e.interval, &between, -1.0));
    }
    for k in 0..n {
        rows.push(weights(k, &cardinal.fifth, 1.0));
        rows.push(weights(k, &cardinal.fifth, -1.0));
    }
    (hessian.into_csc(), q, rows)
}

/// Scale of state `j` (and of the control, `j = 5`) in the chain's variables: `h^j / j!` when
/// scaled, 1 when plain.
fn chain_scale(h: f64, j: usize, scaled: bool) -> f64 {
    const FACTORIAL: [f64; 6] = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];
    if scaled {
        h.powi(j as i32) / FACTORIAL[j]
    } else {
        1.0
    }
}

/// The chain QP: the variables are the states (5 per sample) then the controls, the exact
/// discretisation first as `5 N` equality rows, a diagonal Hessian. Scaled, the variables are
/// `y_j = x_j h^j / j!` and `c = v h^5 / 120`, and the discretisation reads
/// `y_{k+1,m} = sum_{j>=m} C(j, m) y_{k,j} + C(5, m) c_k`: binomial entries however small `h`
/// is. Plain, the entries are `h^(j-m) / (j-m)!`.
fn chain_data(
    problem: &BlendProblem,
    scaled: bool,
    extras: &[ExtraPoint],
) -> (CscMatrix<f64>, Vec<f64>, Rows) {
    let n = problem.samples;
    let h = problem.h();
    let nx = 5 * (n + 1);
    let xi = |k: usize, j: usize| 5 * k + j;
    let vi = |k: usize| nx + k;
    let scale = |j: usize| chain_scale(h, j, scaled);
    let fourth_weight = 2.0 * h * problem.lambda / scale(4).powi(2);
    let (mut pr, mut pc, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nx + n];
    for k in 0..=n {
        pr.extend([xi(k, 0), xi(k, 4)]);
        pc.extend([xi(k, 0), xi(k, 4)]);
        pv.extend([2.0 * h, fourth_weight]);
        q[xi(k, 0)] = -h;
    }
    let p = CscMatrix::new_from_triplets(nx + n, nx + n, pr, pc, pv);
    // x_{k+1,m} = sum_j h^(j-m)/(j-m)! x_{k,j}: in scaled variables each coefficient is
    // multiplied by scale(j) / scale(m).
    let coefficient = |j: usize, m: usize| chain_scale(h, j - m, true) * scale(m) / scale(j);
    let mut rows = Rows::default();
    for k in 0..n {
        for m in 0..5 {
            let mut entries = vec![(xi(k + 1, m), 1.0)];
            entries.extend((m..5).map(|j| (xi(k, j), -coefficient(j, m))));
            entries.push((vi(k), -coefficient(5, m)));
            rows.push(entries);
        }
    }
    for k in 0..=n {
        rows.push([(xi(k, 0), 1.0)]);
        rows.push([(xi(k, 0), -1.0)]);
    }
    for e in extras {
        // w(u_k + s) = sum_j s^j / j! x_{k,j} + s^5 / 120 v_k, in the chain's variables.
        let weight = |j: usize| chain_scale(e.offset, j, true) / scale(j);
        let entries = |sign: f64| -> Vec<(usize, f64)> {
            (0..5)
                .map(|j| (xi(e.interval, j), sign * weight(j)))
                .chain([(vi(e.interval), sign * weight(5))])
                .collect()
        };
        rows.push(entries(1.0));
        rows.push(entries(-1.0));
    }
    for k in 0..n {
        rows.push([(vi(k), 1.0)]);
        rows.push([(vi(k), -1.0)]);
    }
    (p, q, rows)
}

/// The right-hand side for `boxes` and `extras`, in the formulation's row order.
fn rhs(
    problem: &BlendProblem,
    formulation: Formulation,
    boxes: &[(f64, f64)],
    extras: &[ExtraPoint],
) -> Vec<f64> {
    let (equalities, v_bound) = match formulation {
        Formulation::Spline => (0, problem.v_max * problem.h().powi(5)),
        Formulation::ScaledChain | Formulation::Chain => (
            5 * problem.samples,
            problem.v_max * chain_scale(problem.h(), 5, formulation == Formulation::ScaledChain),
        ),
    };
    std::iter::repeat_n(0.0, equalities)
        .chain(
            boxes
                .iter()
                .chain(
                    extras
                        .iter()
                        .map(|e| (e.lo, e.hi))
                        .collect::<Vec<_>>()
                        .iter(),
                )
                .flat_map(|&(lo, hi)| {
                    let (lo, hi) = inner(lo, hi);
                    [hi, -lo]
                }),
        )
        .chain(std::iter::repeat_n(v_bound, 2 * problem.samples))
        .collect()
}

impl BoxQp {
    /// Set up the QP for `problem`'s `N` and `lambda` and the constraints `extras` between
    /// samples (the boxes on the samples are given to `solve`).
    pub fn new(
        problem: &BlendProblem,
        formulation: Formulation,
        extras: &[ExtraPoint],
    ) -> Option<Self> {
        let cardinal = Cardinal::new();
        let (p, q, rows) = match formulation {
            Formulation::Spline => spline_data(problem, &cardinal, extras),
            Formulation::ScaledChain => chain_data(problem, true, extras),
            Formulation::Chain => chain_data(problem, false, extras),
        };
        let count = rows.count;
        let a = rows.into_csc(q.len());
        let b = rhs(
            problem,
            formulation,
            &vec![(0.0, 1.0); problem.samples + 1],
            extras,
        );
        let cones = match formulation {
            Formulation::Spline => vec![SupportedConeT::NonnegativeConeT(count)],
            Formulation::ScaledChain | Formulation::Chain => vec![
                SupportedConeT::ZeroConeT(5 * problem.samples),
                SupportedConeT::NonnegativeConeT(count - 5 * problem.samples),
            ],
        };
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings(formulation)?).ok()?;
        Some(Self {
            samples: problem.samples,
            lambda: problem.lambda,
            formulation,
            sites: extras.iter().map(|e| (e.interval, e.offset)).collect(),
            cardinal,
            solver,
        })
    }

    /// Whether this set-up serves `problem` with `extras` (same `N`, `lambda` and places of the
    /// constraints between samples; their bounds may differ).
    pub fn serves(&self, problem: &BlendProblem, extras: &[ExtraPoint]) -> bool {
        self.samples == problem.samples
            && self.lambda.to_bits() == problem.lambda.to_bits()
            && self.sites.len() == extras.len()
            && self
                .sites
                .iter()
                .zip(extras)
                .all(|(&(k, s), e)| k == e.interval && s.to_bits() == e.offset.to_bits())
    }

    /// Solve with a box `[lo_k, hi_k]` on every `w_k` and the bounds of `extras`. Returns the
    /// first state and the controls, or why there are none (the boxes and `v_max` leave no
    /// room, or the solve stalled). `problem` and `extras` must
    /// be ones this set-up `serves`.
    pub fn solve(
        &mut self,
        problem: &BlendProblem,
        boxes: &[(f64, f64)],
        extras: &[ExtraPoint],
    ) -> Result<QpAnswer, QpFailure> {
        debug_assert!(self.serves(problem, extras));
        self.solver
            .update_b(&rhs(problem, self.formulation, boxes, extras))
            .map_err(|_| QpFailure::Stalled)?;
        self.solver.solve();
        match self.solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(QpFailure::Infeasible);
            }
            _ => return Err(QpFailure::Stalled),
        }
        let n = problem.samples;
        let h = problem.h();
        let z = &self.solver.solution.x;
        // J = 1/2 z'Pz + q'z + h (N + 1) / 4: the constant of (w - 1/2)^2 was left out of q.
        let objective = self.solver.solution.obj_val + h * (n + 1) as f64 / 4.0;
        let clamp = |v: f64| v.clamp(-problem.v_max, problem.v_max);
        let (x0, v) = match self.formulation {
            Formulation::Spline => (
                self.cardinal.state(z, 0, h),
                (0..n)
                    .map(|k| clamp(self.cardinal.control(z, k, h)))
                    .collect(),
            ),
            Formulation::ScaledChain | Formulation::Chain => {
                let scale = |j| chain_scale(h, j, self.formulation == Formulation::ScaledChain);
                let x0 = std::array::from_fn(|j| z[j] / scale(j));
                let v = (0..n)
                    .map(|k| clamp(z[5 * (n + 1) + k] / scale(5)))
                    .collect();
                (x0, v)
            }
        };
        Ok(QpAnswer { x0, v, objective })
    }
}
