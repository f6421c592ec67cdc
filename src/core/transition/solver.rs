//! The blend solver: the global optimum over choices of side, one convex QP (clarabel) each,
//! then a certified continuous-path check with repair.
//!
//! For fixed `u_k` the feasible `w_k` is `[0, 1]` minus one open interval per sphere. Around each
//! run of consecutive samples where a sphere bites, the blend passes either below the interval
//! (`w_k <= lo`, nearer `sigma_B`) or above it (`w_k >= hi`). Each choice of sides (`sides`)
//! turns the problem into a convex QP with box bounds on `w_k` (`qp`); the choices are explored
//! best-first with the bound `h sum dist(1/2, [lo_k, hi_k])^2` (no QP can beat it), so usually
//! one or two QPs are solved. A QP's answer counts only if its exact roll-out keeps every box and
//! reaches the QP's objective. At an end that touches a sphere, `w` there is bounded so the path
//! leaves (or reaches) the camera from outside (`ends`). The spheres are grown by
//! [`PLAN_MARGIN_M`] for the plan; where the continuous path still dips into a sphere between
//! samples, the blend at the deepest point of the dip is held in one of the gaps both spheres
//! leave there (a choice explored like a side), and the problem is solved again. Where no QP
//! answers at all, riding one basis path all along is tried before calling the problem
//! infeasible.

use crate::core::transition::basis::BasisPaths;
use crate::core::transition::blend::{
    BlendProblem, BlendSolution, State, objective, roll_out, step,
};
use crate::core::transition::ends::end_boxes;
use crate::core::transition::qp::{BoxQp, ExtraPoint, Formulation, QpAnswer, QpFailure};
use crate::core::transition::sides::{
    ExtraSite, boxes_for, describe_blocked, extra_site, gap_choices, lower_bound, room_m, runs,
};

/// Spacing of the dense continuous-path check, metres: nearer than this to a sphere the path is
/// sampled at least this often (the requirement is 1 cm), and five times as often where it
/// grazes one (`blend::GRAZING_M`).
pub const DENSE_SPACING_M: f64 = 0.005;
/// Growth of every sphere for the plan, metres (less where a camera end stands closer to a
/// sphere than twice this). The exact sample-constrained optimum dips a few millimetres into a
/// sphere between samples (2.7 mm seen at the defaults); planning 5 mm out usually keeps the
/// continuous path outside with no repair, and stays inside the 1 cm by which DESIGN's reference
/// optimum grows every sphere, so the plan is never worse than that reference.
pub const PLAN_MARGIN_M: f64 = 0.005;
/// How far outside a sphere a repair holds the deepest point of a dip between samples, metres
/// (less where the basis paths leave less room, see `sides::extra_site`): enough for rounding,
/// small enough not to cost objective. Kept when the plan margin is dropped: a repair held at
/// the sphere itself leaves the repaired stretch touching it, with dips too shallow for the
/// continuous-path check to find (2e-11 m seen).
const REPAIR_HOLD_M: f64 = 1e-4;
/// Repairs of the continuous path before giving up.
const MAX_REPAIRS: usize = 20;
/// Most runs of biting samples whose sides are enumerated (2^12 = 4096 combinations).
const MAX_RUNS: usize = 12;

/// How a blend problem ended.
#[derive(Clone, Debug, PartialEq)]
pub enum BlendOutcome {
    Solved(BlendSolution),
    /// No safe blend exists; `blocked` lists `(sample, subject)` pairs that make it so.
    Infeasible {
        reason: String,
        blocked: Vec<(usize, usize)>,
    },
}

/// One choice of sides: its lower bound, the box of every sample and the repair constraints.
type Candidate = (f64, Vec<(f64, f64)>, Vec<ExtraPoint>);

/// Most choices of sides over runs and repair sites together before each site keeps only its
/// nearest gap, on the first pass: every alternative gap multiplies the QPs to solve.
const MAX_CHOICES: usize = 16;
/// The same when the first pass found nothing.
const MAX_CHOICES_WIDE: usize = 4096;

/// The best blend for the given radii, or why none exists.
fn best_blend(
    qp: &mut QpCache,
    problem: &BlendProblem,
    paths: &BasisPaths,
    radii: &[Vec<f64>; 2],
    base: &[(f64, f64)],
    sites: &[ExtraSite],
) -> Result<(State, Vec<f64>, f64), BlendOutcome> {
    let runs = runs(problem, paths, radii)?;
    let h = problem.h();
    if runs.len() > MAX_RUNS {
        return Err(BlendOutcome::Infeasible {
            reason: format!(
                "{} separate approaches to the spheres: too many sides to choose",
                runs.len()
            ),
            blocked: runs.iter().map(|r| (r.first, r.subject)).collect(),
        });
    }
    let candidates = |max_choices: usize| -> Vec<Candidate> {
        let sides = 1usize << runs.len();
        let mut out: Vec<Candidate> = Vec::new();
        for c in 0..sides as u64 {
            if let Some(boxes) = boxes_for(&runs, c, base) {
                let bound = lower_bound(&boxes, h);
                for extras in gap_choices(sites, &runs, c, (max_choices / sides).max(1)) {
                    out.push((bound, boxes.clone(), extras));
                }
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    };
    let few = candidates(MAX_CHOICES);
    if few.is_empty() {
        // Every choice of sides conflicts: report where the spheres' intervals meet.
        let blocked: Vec<(usize, usize)> = runs.iter().map(|r| (r.first, r.subject)).collect();
        return Err(BlendOutcome::Infeasible {
            reason: describe_blocked(
                "no side of the spheres is free all along the path; the spheres meet from",
                &blocked,
            ),
            blocked,
        });
    }
    let mut best: Option<(State, Vec<f64>, f64)> = None;
    // First the few likeliest choices, trusting the fast formulations' proofs of
    // infeasibility; if none is left, every gap of every repair site; then every formulation
    // asked before a choice is given up.
    let all = candidates(MAX_CHOICES_WIDE);
    for (pass, trust_infeasibility) in [(&few, true), (&all, true), (&all, false)] {
        for (bound, boxes, extras) in pass {
            if best.as_ref().is_some_and(|(_, _, j)| *bound >= *j) {
                break;
            }
            if let Some((x0, v)) = qp.solve(problem, boxes, extras, trust_infeasibility) {
                let j = objective(&roll_out(&x0, &v, h), h, problem.lambda);
                if best.as_ref().is_none_or(|(_, _, bj)| j < *bj) {
                    best = Some((x0, v, j));
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    best.ok_or_else(|| BlendOutcome::Infeasible {
        reason: format!(
            "no blend with |v| <= {} can move between the sides the spheres leave free",
            problem.v_max
        ),
        blocked: runs.iter().map(|r| (r.first, r.subject)).collect(),
    })
}

fn finish(
    problem: &BlendProblem,
    paths: &BasisPaths,
    w: Vec<State>,
    v: Vec<f64>,
    min_clearance_m: f64,
) -> BlendSolution {
    let path_m = w
        .iter()
        .enumerate()
        .map(|(k, x)| paths.blend(problem.u(k), x[0]))
        .collect();
    BlendSolution {
        objective: objective(&w, problem.h(), problem.lambda),
        w,
        v,
        path_m,
        min_clearance_m,
    }
}

/// Solve `problem` (which must be valid): the optimal blend whose continuous path stays outside
/// every sphere, or why none exists. Returns `w = 1/2` exactly when the average is safe.
pub fn solve(problem: &BlendProblem) -> BlendOutcome {
    BlendWorkspace::default().solve(problem)
}

/// A blend solver that keeps its clarabel set-ups between problems with the same `N` and
/// `lambda` (the console plans many transitions; only the right-hand side changes between them).
#[derive(Default)]
pub struct BlendWorkspace {
    qps: QpCache,
}

impl BlendWorkspace {
    /// As [`solve`], reusing this workspace's set-up where it fits.
    pub fn solve(&mut self, problem: &BlendProblem) -> BlendOutcome {
        let paths = problem.basis();
        let n = problem.samples;
        let average = vec![[0.5, 0.0, 0.0, 0.0, 0.0]; n + 1];
        let zero = vec![0.0; n];
        let dense = problem.dense_clearance(&paths, &average, &zero, DENSE_SPACING_M);
        if dense.clearance_m >= 0.0 {
            return BlendOutcome::Solved(finish(problem, &paths, average, zero, dense.clearance_m));
        }
        repair_loop(&mut self.qps, problem, &paths)
    }
}

/// The QP set-ups, one per formulation, each for the last `(N, lambda)` it served.
#[derive(Default)]
struct QpCache {
    spline: Option<BoxQp>,
    scaled_chain: Option<BoxQp>,
    chain: Option<BoxQp>,
}

impl QpCache {
    fn get(
        &mut self,
        problem: &BlendProblem,
        formulation: Formulation,
        extras: &[ExtraPoint],
    ) -> Option<&mut BoxQp> {
        let slot = match formulation {
            Formulation::Spline => &mut self.spline,
            Formulation::ScaledChain => &mut self.scaled_chain,
            Formulation::Chain => &mut self.chain,
        };
        if !slot.as_ref().is_some_and(|qp| qp.serves(problem, extras)) {
            *slot = BoxQp::new(problem, formulation, extras);
        }
        slot.as_mut()
    }

    /// Solve one box QP in the first formulation that answers with a roll-out that keeps every
    /// box (a stall, or an answer that misses a box, passes on to the next; a proof of
    /// infeasibility ends the search).
    fn solve(
        &mut self,
        problem: &BlendProblem,
        boxes: &[(f64, f64)],
        extras: &[ExtraPoint],
        trust_infeasibility: bool,
    ) -> Option<(State, Vec<f64>)> {
        for &formulation in Formulation::in_order(problem) {
            let Some(qp) = self.get(problem, formulation, extras) else {
                continue;
            };
            match qp.solve(problem, boxes, extras) {
                Ok(answer) if faithful(problem, &answer, boxes, extras) => {
                    return Some((answer.x0, answer.v));
                }
                // A proof that the boxes leave no room holds in every formulation (when the
                // caller trusts the fast formulations' proofs).
                Err(QpFailure::Infeasible) if trust_infeasibility => return None,
                _ => {}
            }
        }
        None
    }
}

/// Whether the roll-out of a QP's answer is the answer: it keeps every box, on the samples and
/// between them, and reaches the QP's objective (within 1e-4 of it and of the QP's accuracy). The QP's answer is only as exact
/// as its tolerances, and the roll-out amplifies an error in the controls by up to `h^-5`.
fn faithful(
    problem: &BlendProblem,
    answer: &QpAnswer,
    boxes: &[(f64, f64)],
    extras: &[ExtraPoint],
) -> bool {
    let h = problem.h();
    let rolled = objective(&roll_out(&answer.x0, &answer.v, h), h, problem.lambda);
    // The QP's objective is its value plus the constant `h (N + 1) / 4`, which it only knows to
    // about 1e-8 of that constant.
    let slack = 1e-8 * h * (problem.samples + 1) as f64 / 4.0;
    keeps_boxes(problem, &answer.x0, &answer.v, boxes, extras)
        && rolled <= answer.objective * (1.0 + 1e-4) + slack
}

/// Whether the states rolled out from `x0` under `v` keep every box, on the samples and between
/// them.
fn keeps_boxes(
    problem: &BlendProblem,
    x0: &State,
    v: &[f64],
    boxes: &[(f64, f64)],
    extras: &[ExtraPoint],
) -> bool {
    let states = roll_out(x0, v, problem.h());
    let on_samples = states
        .iter()
        .zip(boxes)
        .all(|(x, &(lo, hi))| lo <= x[0] && x[0] <= hi);
    on_samples
        && extras.iter().all(|e| {
            let w = step(&states[e.interval], v[e.interval], e.offset)[0];
            e.lo <= w && w <= e.hi
        })
}

/// Solve for the best blend and check the continuous path; where it dips into a sphere between
/// samples, constrain the blend at the deepest point of the dip and solve again.
fn repair_loop(qp: &mut QpCache, problem: &BlendProblem, paths: &BasisPaths) -> BlendOutcome {
    let n = problem.samples;
    let h = problem.h();
    let room: [Vec<f64>; 2] = problem.subjects.each_ref().map(|subject| {
        (0..=n)
            .map(|k| {
                let u = problem.u(k);
                room_m(&paths.a.at(u), &paths.b.at(u), subject)
            })
            .collect()
    });
    let base = end_boxes(problem, paths);
    let mut margin_m = PLAN_MARGIN_M;
    let mut sites: Vec<ExtraSite> = Vec::new();
    let mut retried = false;
    for _ in 0..MAX_REPAIRS {
        let radii = [0, 1].map(|i| {
            (0..=n)
                .map(|k| problem.subjects[i].d_min_m + margin_m.min(room[i][k]))
                .collect()
        });
        let (x0, v, _) = match best_blend(qp, problem, paths, &radii, &base, &sites) {
            Ok(b) => b,
            // The margin, or a side chosen for a repair, may be what blocks, not the spheres
            // themselves: try without them before saying so.
            Err(_) if !retried => {
                retried = true;
                margin_m = 0.0;
                sites.clear();
                continue;
            }
            Err(outcome) => return ride_a_basis_path(problem, paths).unwrap_or(outcome),
        };
        let w = roll_out(&x0, &v, h);
        let minima = problem.dense_minima_at(paths, &w, &v, DENSE_SPACING_M);
        let clearance = minima
            .iter()
            .flatten()
            .map(|(c, _)| *c)
            .fold(f64::INFINITY, f64::min);
        if clearance >= 0.0 {
            return BlendOutcome::Solved(finish(problem, paths, w, v, clearance));
        }
        let mut added = false;
        for (k, m) in minima.iter().enumerate() {
            // One constraint per interval, at the deeper dip, covering both spheres.
            let deepest = m.iter().min_by(|x, y| x.0.total_cmp(&y.0));
            if let Some(&(c, s)) = deepest.filter(|(c, _)| *c < 0.0) {
                debug_assert!(c < 0.0);
                let w_dip = step(&w[k], v[k], s)[0];
                if let Some(site) = extra_site(problem, paths, (k, s), w_dip, REPAIR_HOLD_M) {
                    sites.push(site);
                    added = true;
                }
            }
        }
        if !added {
            break;
        }
    }
    ride_a_basis_path(problem, paths).unwrap_or_else(|| BlendOutcome::Infeasible {
        reason:
            "the continuous path kept dipping into a sphere between samples after repeated repair"
                .into(),
        blocked: Vec::new(),
    })
}

/// The last resort where no QP answers: riding one basis path all along, `w = 1` or `w = 0`
/// exactly (the states and controls are exact zeros, so nothing is lost to the QP's
/// tolerances), if its continuous path is safe; of the two, the one farther from the spheres.
/// Where both ends stand within a micrometre of one sphere and the other basis path passes
/// inside it, the only free way rides that sphere in a corridor of `w` narrower than the QP
/// resolves, and riding the basis path is within a part in a million of the optimum.
fn ride_a_basis_path(problem: &BlendProblem, paths: &BasisPaths) -> Option<BlendOutcome> {
    let n = problem.samples;
    let zero = vec![0.0; n];
    [1.0, 0.0]
        .into_iter()
        .map(|w| {
            let states = vec![[w, 0.0, 0.0, 0.0, 0.0]; n + 1];
            let clearance = problem
                .dense_clearance(paths, &states, &zero, DENSE_SPACING_M)
                .clearance_m;
            (states, clearance)
        })
        .filter(|(_, clearance)| *clearance >= 0.0)
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(states, clearance)| {
            BlendOutcome::Solved(finish(problem, paths, states, zero.clone(), clearance))
        })
}
