//! The blend `w(u)` as a uniform quintic B-spline: a well-conditioned, banded parametrisation of
//! exactly the normative problem's decision space.
//!
//! A C4 piecewise quintic with knots at `u_k = k h` on `[0, 1]` has `N + 5` degrees of freedom:
//! the start state `x_0` (5) and the `N` constant fifth derivatives `v_k`. The uniform quintic
//! B-splines `B_j(u) = M((u - u_j) / h)`, `j = -5..N-1`, span the same space, so
//! `w = sum_j c_j B_j` is a bijective change of variables. In the coefficients `c` every state
//! `x_k` depends on five neighbours and every `v_k` on six, so the QP has no equality
//! constraints, a banded Hessian and banded rows, with entries of order one (the chain form's
//! states range over `h^-4`, and the condensed form's columns over `N^5`).
//!
//! `M` is the cardinal B-spline of order 6 on `[0, 6]`:
//! `M(t) = 1/120 sum_{i=0..6} (-1)^i C(6, i) (t - i)_+^5`.

use crate::core::transition::blend::State;

/// Binomial coefficients `C(6, i)`.
const BINOM6: [f64; 7] = [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0];

/// The cardinal quintic B-spline's derivatives at its interior knots and its fifth derivative on
/// each of its six unit intervals.
#[derive(Clone, Debug, PartialEq)]
pub struct Cardinal {
    /// `at_knot[m][q]` = `M^(m)(5 - q)` for `m = 0..4`, `q = 0..4` (the weight of coefficient
    /// `c_{k+q-5}` in `w^(m)(u_k)`, before the factor `h^-m`).
    pub at_knot: [[f64; 5]; 5],
    /// `fifth[q]` = `M^(5)` on `[5 - q, 6 - q)`, `q = 0..5` (the weight of `c_{k+q-5}` in `v_k`,
    /// before the factor `h^-5`).
    pub fifth: [f64; 6],
}

impl Cardinal {
    pub fn new() -> Self {
        let falling = |m: usize| (0..m).map(|i| (5 - i) as f64).product::<f64>();
        let derivative = |m: usize, t: f64| {
            let sum: f64 = BINOM6
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let x = t - i as f64;
                    let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                    if x > 0.0 {
                        sign * c * x.powi((5 - m) as i32)
                    } else {
                        0.0
                    }
                })
                .sum();
            sum * falling(m) / 120.0
        };
        let mut at_knot = [[0.0; 5]; 5];
        for (m, row) in at_knot.iter_mut().enumerate() {
            for (q, value) in row.iter_mut().enumerate() {
                *value = derivative(m, (5 - q) as f64);
            }
        }
        let mut fifth = [0.0; 6];
        for (q, value) in fifth.iter_mut().enumerate() {
            let interval = 5 - q;
            *value = (0..=interval)
                .map(|i| if i % 2 == 0 { BINOM6[i] } else { -BINOM6[i] })
                .sum();
        }
        Self { at_knot, fifth }
    }

    /// The state at sample `k` from the coefficients `c` (indexed from `j = -5`, so
    /// `c[k..k + 5]` are the ones that reach `u_k`).
    pub fn state(&self, c: &[f64], k: usize, h: f64) -> State {
        let mut x = [0.0; 5];
        for (m, xm) in x.iter_mut().enumerate() {
            let sum: f64 = (0..5).map(|q| self.at_knot[m][q] * c[k + q]).sum();
            *xm = sum / h.powi(m as i32);
        }
        x
    }

    /// The weights of coefficients `c[k..k + 6]` in `w(u_k + sigma h)`, `sigma` in `[0, 1]`:
    /// `M(5 - q + sigma)` for `q = 0..5`.
    pub fn between_knots(sigma: f64) -> [f64; 6] {
        std::array::from_fn(|q| {
            let t = (5 - q) as f64 + sigma;
            BINOM6
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let x = t - i as f64;
                    let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                    if x > 0.0 { sign * c * x.powi(5) } else { 0.0 }
                })
                .sum::<f64>()
                / 120.0
        })
    }

    /// The fifth derivative on `[u_k, u_k+1)` from the coefficients.
    pub fn control(&self, c: &[f64], k: usize, h: f64) -> f64 {
        let sum: f64 = (0..6).map(|q| self.fifth[q] * c[k + q]).sum();
        sum / h.powi(5)
    }
}

impl Default for Cardinal {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::transition::blend::{roll_out, step};

    #[test]
    fn knot_values_are_the_textbook_ones_and_sum_to_one() {
        let m = Cardinal::new();
        let want = [1.0, 26.0, 66.0, 26.0, 1.0].map(|x| x / 120.0);
        for (got, want) in m.at_knot[0].iter().zip(want) {
            assert!((got - want).abs() < 1e-15);
        }
        // Partition of unity: derivatives of a constant vanish.
        assert!((m.at_knot[0].iter().sum::<f64>() - 1.0).abs() < 1e-15);
        for m_row in &m.at_knot[1..] {
            assert!(m_row.iter().sum::<f64>().abs() < 1e-12);
        }
        assert_eq!(m.fifth, [-1.0, 5.0, -10.0, 10.0, -5.0, 1.0]);
    }

    #[test]
    fn coefficients_give_states_that_obey_the_exact_discretisation() {
        let m = Cardinal::new();
        let n = 12;
        let h = 1.0 / n as f64;
        let c: Vec<f64> = (0..n + 5)
            .map(|j| ((j * 7919) % 13) as f64 / 13.0)
            .collect();
        let v: Vec<f64> = (0..n).map(|k| m.control(&c, k, h)).collect();
        let states = roll_out(&m.state(&c, 0, h), &v, h);
        for (k, x) in states.iter().enumerate() {
            let direct = m.state(&c, k, h);
            for j in 0..5 {
                let scale = 1.0 / h.powi(j as i32);
                assert!((x[j] - direct[j]).abs() < 1e-9 * scale, "k {k} m {j}");
            }
        }
        // Between knots the weights give the exact step of the chain.
        for (k, sigma) in [(0, 0.3), (5, 0.77), (11, 0.999)] {
            let direct: f64 = Cardinal::between_knots(sigma)
                .iter()
                .zip(&c[k..k + 6])
                .map(|(a, b)| a * b)
                .sum();
            let stepped = step(&states[k], v[k], sigma * h)[0];
            assert!(
                (direct - stepped).abs() < 1e-12,
                "k {k}: {direct} vs {stepped}"
            );
        }
        // And one step from the last state lands where the spline does.
        let end = step(&states[n - 1], v[n - 1], h);
        assert!((end[0] - states[n][0]).abs() < 1e-12);
    }
}
