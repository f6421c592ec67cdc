//! The blend problem (normative, DESIGN section 5) and what can be said about a blend without
//! solving anything: the exact discretisation, the objective, the per-sample feasible sets and
//! the continuous path between samples.
//!
//! With `N` intervals, `h = 1/N`, state `x_k = [w, w', w'', w''', w'''']` at `u_k = k h` and
//! control `v_k` (the fifth derivative, constant on `[u_k, u_k+1)`), one step over `s in [0, h]`
//! is the exact Taylor step `x^(m)(u_k + s) = sum_{j>=m} s^(j-m)/(j-m)! x_k^(j) + s^(5-m)/(5-m)! v_k`,
//! so `w` is a C4 piecewise quintic. The objective is
//! `J = h sum_{k=0..N} [(w_k - 1/2)^2 + lambda (w''''_k)^2]`, subject to `0 <= w_k <= 1`,
//! `|v_k| <= v_max` and `|sigma(u_k) - P_i| >= d_min,i`. For fixed `u_k`, `sigma` is affine in
//! `w_k`, so each sphere forbids at most one open interval of `w_k`, found in closed form.

use crate::core::geometry::{Side, Vec3};
use crate::core::transition::basis::BasisPaths;

/// Default number of intervals `N`.
pub const DEFAULT_SAMPLES: usize = 50;
/// Default smoothness weight `lambda` (DESIGN section 5): small enough that `w = 1/2` is optimal
/// whenever it is safe.
pub const DEFAULT_LAMBDA: f64 = 1e-9;
/// Default bound on the fifth derivative `v_max` (DESIGN section 5): large enough that a blocked
/// average bends away and back within a few samples.
pub const DEFAULT_V_MAX: f64 = 1e5;

/// `[w, w', w'', w''', w'''']` at one sample.
pub type State = [f64; 5];

/// A subject as the blend sees it: a safety sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendSubject {
    pub position_m: Vec3,
    pub d_min_m: f64,
}

/// One blend problem: two spheres, the start and end camera positions and the parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendProblem {
    pub subjects: [BlendSubject; 2],
    pub start_m: Vec3,
    pub end_m: Vec3,
    /// `N`, the number of intervals.
    pub samples: usize,
    pub lambda: f64,
    pub v_max: f64,
    /// Side of the line of action that antipodal vantage vectors turn toward.
    pub side: Side,
}

/// A blend problem that cannot be posed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct InvalidProblem {
    pub field: &'static str,
    pub problem: String,
}

/// The exact step of the integrator chain over `s` with constant fifth derivative `v`:
/// `x^(m)(u + s) = sum_{j>=m} s^(j-m)/(j-m)! x^(j)(u) + s^(5-m)/(5-m)! v`, in Horner form.
pub fn step(x: &State, v: f64, s: f64) -> State {
    let y = [x[0], x[1], x[2], x[3], x[4], v];
    let mut out = [0.0; 5];
    for (m, o) in out.iter_mut().enumerate() {
        let mut acc = y[5];
        for j in (m..5).rev() {
            acc = y[j] + acc * s / (j + 1 - m) as f64;
        }
        *o = acc;
    }
    out
}

/// The states from `x0` under controls `v` (one more state than controls).
pub fn roll_out(x0: &State, v: &[f64], h: f64) -> Vec<State> {
    let mut states = Vec::with_capacity(v.len() + 1);
    states.push(*x0);
    for vk in v {
        let next = step(states.last().expect("non-empty"), *vk, h);
        states.push(next);
    }
    states
}

/// `J = h sum [(w_k - 1/2)^2 + lambda (w''''_k)^2]`.
pub fn objective(states: &[State], h: f64, lambda: f64) -> f64 {
    h * states
        .iter()
        .map(|x| (x[0] - 0.5).powi(2) + lambda * x[4] * x[4])
        .sum::<f64>()
}

impl BlendProblem {
    pub fn h(&self) -> f64 {
        1.0 / self.samples as f64
    }

    pub fn u(&self, k: usize) -> f64 {
        k as f64 / self.samples as f64
    }

    pub fn basis(&self) -> BasisPaths {
        let [a, b] = &self.subjects;
        BasisPaths::new(
            &a.position_m,
            &b.position_m,
            &self.start_m,
            &self.end_m,
            self.side,
        )
    }

    /// Reject what cannot be posed: non-finite numbers, `N < 1`, non-positive radii or `v_max`,
    /// negative `lambda`, a start or end inside a sphere, a subject at a camera position.
    pub fn validate(&self) -> Result<(), InvalidProblem> {
        let bad = |field, problem: String| Err(InvalidProblem { field, problem });
        let finite = |v: &Vec3| v.iter().all(|c| c.is_finite());
        if self.samples < 1 {
            return bad("samples", "must be at least 1".into());
        }
        if !(self.lambda.is_finite() && self.lambda >= 0.0) {
            return bad(
                "lambda",
                format!("must be a finite number >= 0, got {}", self.lambda),
            );
        }
        if !(self.v_max.is_finite() && self.v_max > 0.0) {
            return bad(
                "v_max",
                format!("must be a finite positive number, got {}", self.v_max),
            );
        }
        if !finite(&self.start_m) || !finite(&self.end_m) {
            return bad("start", "start and end must be finite".into());
        }
        for s in &self.subjects {
            if !(finite(&s.position_m) && s.d_min_m.is_finite() && s.d_min_m > 0.0) {
                return bad(
                    "subjects",
                    "positions must be finite and d_min positive".into(),
                );
            }
            for (field, c) in [("start", &self.start_m), ("end", &self.end_m)] {
                let d = (c - s.position_m).norm();
                if d < s.d_min_m {
                    return bad(
                        field,
                        format!(
                            "is {d:.3} m from a subject, inside its d_min of {} m",
                            s.d_min_m
                        ),
                    );
                }
            }
        }
        Ok(())
    }
}

/// The open interval of `w` that puts `w a + (1 - w) b` strictly inside the sphere of `radius`
/// around `p`, or `None` when no `w` does.
pub fn forbidden_interval(a: &Vec3, b: &Vec3, p: &Vec3, radius: f64) -> Option<(f64, f64)> {
    // |b + w e - p|^2 < r^2 with e = a - b: quadratic e.e w^2 + 2 e.g w + g.g - r^2 < 0.
    let e = a - b;
    let g = b - p;
    let ee = e.norm_squared();
    let eg = e.dot(&g);
    let c = g.norm_squared() - radius * radius;
    if ee <= 1e-24 {
        // The basis points meet (an end of the move): inside or not whatever `w`, judged by the
        // distance itself, as `BlendProblem::validate` judges the ends.
        return (g.norm() < radius).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = eg * eg - ee * c;
    if disc <= 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // Numerically stable roots.
    let q = -(eg + eg.signum() * root);
    let (r1, r2) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        (q / ee, c / q)
    };
    Some((r1.min(r2), r1.max(r2)))
}

/// A bound on `|d sigma / du|` over `[u0, u0 + h]` for the blend that starts at state `x` with
/// control `v`: `sigma' = w' (sigma_A - sigma_B) + w sigma_A' + (1 - w) sigma_B'`, each factor
/// bounded by the Taylor terms' magnitudes at `s = h` (they only grow with `s`).
fn interval_speed_bound(
    paths: &BasisPaths,
    x: &State,
    v: f64,
    u0: f64,
    h: f64,
    basis_speed: f64,
) -> f64 {
    let w_bound = x[0].abs()
        + x[1].abs() * h
        + x[2].abs() * h * h / 2.0
        + x[3].abs() * h.powi(3) / 6.0
        + x[4].abs() * h.powi(4) / 24.0
        + v.abs() * h.powi(5) / 120.0;
    let w1_bound = x[1].abs()
        + x[2].abs() * h
        + x[3].abs() * h * h / 2.0
        + x[4].abs() * h.powi(3) / 6.0
        + v.abs() * h.powi(4) / 24.0;
    let gap_bound = (paths.a.at(u0) - paths.b.at(u0)).norm() + 2.0 * basis_speed * h;
    let weights = w_bound + (1.0 + w_bound);
    (w1_bound * gap_bound + weights * basis_speed).max(1e-9)
}

/// Nearer than this to a sphere's surface (outside or in), metres, the dense walk takes steps
/// of [`GRAZING_STEP`] of its spacing: a path this close to a sphere may dip into it between
/// points a full spacing apart (by up to their sagitta: a micrometre for a 5 mm step at a 3 m
/// sphere, 6 µm at a 0.5 m one, and under this for any sphere wider than 3 cm), and plans that
/// ride a sphere or leave a camera standing on one graze it for long stretches. Deeper inside,
/// the walk only has to find the dip, and a full spacing does (finer steps there took the median
/// solve from 1.5 to 2.3 ms).
pub const GRAZING_M: f64 = 1e-4;
/// The dense walk's step where it grazes a sphere, as a fraction of its spacing.
pub const GRAZING_STEP: f64 = 0.2;

/// A solved blend: the states, controls, objective and sampled path.
#[derive(Clone, Debug, PartialEq)]
pub struct BlendSolution {
    pub w: Vec<State>,
    pub v: Vec<f64>,
    pub objective: f64,
    pub path_m: Vec<Vec3>,
    /// Smallest clearance of the continuous path to any sphere, metres.
    pub min_clearance_m: f64,
}

/// Where the continuous path comes closest to a sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseClearance {
    pub clearance_m: f64,
    /// Interval `[u_k, u_k+1]` holding the closest point, and the subject.
    pub interval: usize,
    pub subject: usize,
}

impl BlendProblem {
    /// `w` and its first five derivatives at `u`: the exact step from the sample below `u` (the
    /// fifth derivative is that interval's control).
    pub fn w_derivatives_at(&self, states: &[State], v: &[f64], u: f64) -> [f64; 6] {
        let h = self.h();
        let k = ((u / h).floor().max(0.0) as usize).min(self.samples - 1);
        let x = step(&states[k], v[k], u - k as f64 * h);
        [x[0], x[1], x[2], x[3], x[4], v[k]]
    }

    /// `w` between samples: the exact step from the sample below `u`.
    pub fn w_at(&self, states: &[State], v: &[f64], u: f64) -> f64 {
        let h = self.h();
        let k = ((u / h).floor() as usize).min(self.samples - 1);
        step(&states[k], v[k], u - k as f64 * h)[0]
    }

    /// The smallest clearance of the continuous path to each sphere on each interval
    /// `[u_k, u_k+1]`.
    ///
    /// Every point of the path is covered, not only a grid: clearance to a sphere is 1-Lipschitz
    /// in position, so a point with clearance `c` certifies every point within arc length `c` of
    /// it. The walk steps by `max(c, spacing_m)` of arc length, converted to `u` with a rigorous
    /// bound on the path's speed over the interval, so where the path is farther than
    /// `spacing_m` from every sphere it is certified outside, and nearer it is sampled at least
    /// every `spacing_m`, and where it grazes a sphere (nearer than [`GRAZING_M`]) every fifth
    /// of that. A dip between two walk points is missed only if both are nearer the sphere than
    /// the step's sagitta, `step^2 / (8 R)` for a sphere of radius `R`: a micrometre for a 5 mm
    /// step at a 3 m sphere, so the grazing stretches are walked in 1 mm steps (40 nm).
    pub fn dense_minima(
        &self,
        paths: &BasisPaths,
        states: &[State],
        v: &[f64],
        spacing_m: f64,
    ) -> Vec<[f64; 2]> {
        self.dense_minima_at(paths, states, v, spacing_m)
            .iter()
            .map(|m| m.map(|(c, _)| c))
            .collect()
    }

    /// As [`Self::dense_minima`], with the offset `s` in `[0, h]` into each interval where each
    /// minimum was found.
    pub fn dense_minima_at(
        &self,
        paths: &BasisPaths,
        states: &[State],
        v: &[f64],
        spacing_m: f64,
    ) -> Vec<[(f64, f64); 2]> {
        let h = self.h();
        let basis_speed = paths.speed_bound();
        (0..self.samples)
            .map(|k| {
                let u0 = self.u(k);
                let speed = interval_speed_bound(paths, &states[k], v[k], u0, h, basis_speed);
                let mut minima = [(f64::INFINITY, 0.0); 2];
                let mut s = 0.0;
                loop {
                    // The interval's end at its sample's own `u` (exactly 1 at the last).
                    let u = if s >= h { self.u(k + 1) } else { u0 + s };
                    let p = paths.blend(u, step(&states[k], v[k], s)[0]);
                    let mut nearest = f64::INFINITY;
                    for (m, subject) in minima.iter_mut().zip(&self.subjects) {
                        let c = (p - subject.position_m).norm() - subject.d_min_m;
                        if c < m.0 {
                            *m = (c, s);
                        }
                        nearest = nearest.min(c);
                    }
                    if s >= h {
                        break;
                    }
                    let step_m = if nearest.abs() < GRAZING_M {
                        nearest.max(spacing_m * GRAZING_STEP)
                    } else {
                        nearest.max(spacing_m)
                    };
                    s = (s + step_m / speed).min(h);
                }
                minima
            })
            .collect()
    }

    /// The smallest clearance of the continuous path to any sphere, and where it is.
    pub fn dense_clearance(
        &self,
        paths: &BasisPaths,
        states: &[State],
        v: &[f64],
        spacing_m: f64,
    ) -> DenseClearance {
        let mut worst = DenseClearance {
            clearance_m: f64::INFINITY,
            interval: 0,
            subject: 0,
        };
        for (k, minima) in self
            .dense_minima(paths, states, v, spacing_m)
            .iter()
            .enumerate()
        {
            for (i, &c) in minima.iter().enumerate() {
                if c < worst.clearance_m {
                    worst = DenseClearance {
                        clearance_m: c,
                        interval: k,
                        subject: i,
                    };
                }
            }
        }
        worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_is_the_taylor_polynomial_of_a_quintic() {
        // w(u) = u^5 / 120 * v + ... : from x = [1, 2, 3, 4, 5] with v = 6 over s.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let s = 0.3;
        let out = step(&x, 6.0, s);
        let w = 1.0
            + 2.0 * s
            + 3.0 * s * s / 2.0
            + 4.0 * s.powi(3) / 6.0
            + 5.0 * s.powi(4) / 24.0
            + 6.0 * s.powi(5) / 120.0;
        assert!((out[0] - w).abs() < 1e-15);
        assert!((out[4] - (5.0 + 6.0 * s)).abs() < 1e-15);
        // Two half steps equal one whole step (the chain is exact, not Euler).
        let half = step(&step(&x, 6.0, s / 2.0), 6.0, s / 2.0);
        for m in 0..5 {
            assert!((half[m] - out[m]).abs() < 1e-13, "{m}");
        }
    }

    #[test]
    fn forbidden_interval_matches_the_sphere() {
        let (a, b, p) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
        );
        let (lo, hi) = forbidden_interval(&a, &b, &p, 1.0).unwrap();
        assert!(
            (lo - 0.25).abs() < 1e-15 && (hi - 0.75).abs() < 1e-15,
            "{lo} {hi}"
        );
        assert!(forbidden_interval(&a, &b, &Vec3::new(2.0, 3.0, 0.0), 1.0).is_none());
    }
}
