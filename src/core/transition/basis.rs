//! Basis paths: `sigma_i(u) = P_i + d_i(u) v_i(u)` for `u in [0, 1]` (DESIGN section 5).
//!
//! `d_i` interpolates the camera-to-subject distance linearly from `|C_0 - P_i|` to
//! `|C_1 - P_i|`; `v_i` is the slerp of the unit vantage vectors, written as
//! `v(u) = cos(u Omega) a + sin(u Omega) t` with `t` the unit vector orthogonal to `a` in the
//! plane of `a` and `b` (stable right up to antipodal vectors). Exactly antipodal vantage vectors
//! have no such plane: `t` is then the horizontal `z x a`, turned so that it points into the
//! requested side of the line of action (counter-clockwise for side +1 when it points along the
//! line), which rotates the camera about +z around the subject on that side.

use crate::core::geometry::{LineOfAction, Side, Vec3, up};

/// The slerp of two unit vectors as a great-circle arc from `a` through angle `omega` toward `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub a: Vec3,
    pub t: Vec3,
    pub omega_rad: f64,
}

impl Arc {
    /// The arc from unit `a` to unit `b`; `side_hint` chooses the way round antipodal vectors.
    pub fn between(a: &Vec3, b: &Vec3, side_hint: &Vec3, side: Side) -> Self {
        let cos = a.dot(b).clamp(-1.0, 1.0);
        let perp = b - a * cos;
        let norm = perp.norm();
        if norm > 1e-12 {
            return Self {
                a: *a,
                t: perp / norm,
                omega_rad: norm.atan2(cos),
            };
        }
        if cos > 0.0 {
            // Identical directions: no motion.
            return Self {
                a: *a,
                t: Vec3::zeros(),
                omega_rad: 0.0,
            };
        }
        let ccw = up().cross(a);
        let t = if ccw.norm() < 1e-12 {
            *side_hint
        } else {
            let t = ccw.normalize();
            let toward = t.dot(side_hint);
            if toward.abs() > 1e-12 {
                t * toward.signum()
            } else {
                t * side.sign()
            }
        };
        Self {
            a: *a,
            t,
            omega_rad: std::f64::consts::PI,
        }
    }

    pub fn at(&self, u: f64) -> Vec3 {
        let (s, c) = (u * self.omega_rad).sin_cos();
        self.a * c + self.t * s
    }

    /// The arc and its first five derivatives in `u`: `v^(n) = Omega^n (a cos^(n) + t sin^(n))`.
    pub fn derivatives(&self, u: f64) -> [Vec3; 6] {
        let (s, c) = (u * self.omega_rad).sin_cos();
        let mut out = [Vec3::zeros(); 6];
        let mut scale = 1.0;
        for (n, d) in out.iter_mut().enumerate() {
            // The n-th derivatives of (cos, sin) cycle through (c, s), (-s, c), (-c, -s), (s, -c).
            let (dc, ds) = match n % 4 {
                0 => (c, s),
                1 => (-s, c),
                2 => (-c, -s),
                _ => (s, -c),
            };
            *d = (self.a * dc + self.t * ds) * scale;
            scale *= self.omega_rad;
        }
        out
    }
}

/// The basis path around one subject.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasisPath {
    pub centre_m: Vec3,
    pub d0_m: f64,
    pub d1_m: f64,
    pub arc: Arc,
    /// The cameras at `u = 0` and `u = 1`, returned there exactly.
    pub ends_m: [Vec3; 2],
}

impl BasisPath {
    /// `sigma_i(u)`; at `u <= 0` and `u >= 1` exactly the start and end cameras. Rebuilt from
    /// the centre, distance and arc, an end would be off by rounding, and a camera standing
    /// exactly on a sphere (a valid end) would read a hair inside it.
    pub fn at(&self, u: f64) -> Vec3 {
        if u <= 0.0 {
            self.ends_m[0]
        } else if u >= 1.0 {
            self.ends_m[1]
        } else {
            self.centre_m + self.arc.at(u) * ((1.0 - u) * self.d0_m + u * self.d1_m)
        }
    }

    /// `sigma_i` and its first five derivatives in `u` (metres per unit `u`^n): with `d` linear,
    /// `sigma^(n) = d v^(n) + n d' v^(n-1)`.
    pub fn derivatives(&self, u: f64) -> [Vec3; 6] {
        let v = self.arc.derivatives(u);
        let d = (1.0 - u) * self.d0_m + u * self.d1_m;
        let d1 = self.d1_m - self.d0_m;
        let mut out = [Vec3::zeros(); 6];
        out[0] = self.centre_m + v[0] * d;
        for n in 1..6 {
            out[n] = v[n] * d + v[n - 1] * (n as f64 * d1);
        }
        out
    }
}

/// Both basis paths of a transition from `start` to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasisPaths {
    pub a: BasisPath,
    pub b: BasisPath,
}

impl BasisPaths {
    /// The basis paths around `p_a` and `p_b`. Neither end may coincide with a subject (a safe
    /// camera never does); `side` breaks antipodal ties.
    pub fn new(p_a: &Vec3, p_b: &Vec3, start: &Vec3, end: &Vec3, side: Side) -> Self {
        let hint = LineOfAction::through(p_a, p_b)
            .map(|l| l.normal_into(side))
            .unwrap_or_else(|| Vec3::y() * side.sign());
        let path = |p: &Vec3| {
            let (c0, c1) = (start - p, end - p);
            BasisPath {
                centre_m: *p,
                d0_m: c0.norm(),
                d1_m: c1.norm(),
                arc: Arc::between(&c0.normalize(), &c1.normalize(), &hint, side),
                ends_m: [*start, *end],
            }
        };
        Self {
            a: path(p_a),
            b: path(p_b),
        }
    }

    /// A bound on either basis path's speed `|sigma_i'(u)| <= |d1 - d0| + max(d0, d1) Omega`.
    pub fn speed_bound(&self) -> f64 {
        [self.a, self.b]
            .iter()
            .map(|p| (p.d1_m - p.d0_m).abs() + p.d0_m.max(p.d1_m) * p.arc.omega_rad)
            .fold(0.0, f64::max)
    }

    /// The blended point `w sigma_A(u) + (1 - w) sigma_B(u)`, written `sigma_B + w (sigma_A -
    /// sigma_B)` so that where the basis paths meet (the ends) it is that point exactly.
    pub fn blend(&self, u: f64, w: f64) -> Vec3 {
        let b = self.b.at(u);
        b + (self.a.at(u) - b) * w
    }

    /// The blended path and its first five derivatives in `u`, given `w` and its first five
    /// derivatives at `u`. By Leibniz,
    /// `sigma^(n) = sigma_B^(n) + sum_j C(n, j) w^(j) (sigma_A^(n-j) - sigma_B^(n-j))`.
    pub fn blend_derivatives(&self, u: f64, w: &[f64; 6]) -> [Vec3; 6] {
        let (a, b) = (self.a.derivatives(u), self.b.derivatives(u));
        let mut out = [Vec3::zeros(); 6];
        for (n, o) in out.iter_mut().enumerate() {
            let mut acc = b[n];
            let mut binomial = 1.0;
            for j in 0..=n {
                acc += (a[n - j] - b[n - j]) * (binomial * w[j]);
                binomial = binomial * (n - j) as f64 / (j + 1) as f64;
            }
            *o = acc;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_start_and_end_at_the_cameras_and_keep_distance_linear() {
        let (pa, pb) = (Vec3::new(0.0, 0.0, 1.6), Vec3::new(3.0, 0.0, 1.6));
        let (c0, c1) = (Vec3::new(-1.0, 4.0, 2.0), Vec3::new(5.0, 3.0, 1.0));
        let paths = BasisPaths::new(&pa, &pb, &c0, &c1, Side::Positive);
        for p in [paths.a, paths.b] {
            assert!((p.at(0.0) - c0).norm() < 1e-12 && (p.at(1.0) - c1).norm() < 1e-12);
            let mid = (p.at(0.5) - p.centre_m).norm();
            assert!((mid - 0.5 * (p.d0_m + p.d1_m)).abs() < 1e-12);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (pa, pb) = (Vec3::new(0.0, 0.0, 1.6), Vec3::new(3.0, 1.0, 1.6));
        let (c0, c1) = (Vec3::new(-1.0, 4.0, 2.0), Vec3::new(5.0, -3.0, 1.0));
        let paths = BasisPaths::new(&pa, &pb, &c0, &c1, Side::Positive);
        // A smooth made-up blend w(u) = 0.3 + 0.2 sin(2u) and its derivatives.
        let w = |u: f64| {
            let mut out = [0.0; 6];
            for (n, o) in out.iter_mut().enumerate() {
                let phase = (2.0 * u + n as f64 * std::f64::consts::FRAC_PI_2).sin();
                *o = 0.2 * 2f64.powi(n as i32) * phase + if n == 0 { 0.3 } else { 0.0 };
            }
            out
        };
        let eps = 1e-5;
        for u in [0.1, 0.45, 0.8] {
            let here = paths.blend_derivatives(u, &w(u));
            assert!((here[0] - paths.blend(u, w(u)[0])).norm() < 1e-12);
            let (up, down) = (
                paths.blend_derivatives(u + eps, &w(u + eps)),
                paths.blend_derivatives(u - eps, &w(u - eps)),
            );
            for n in 0..5 {
                let numeric = (up[n] - down[n]) / (2.0 * eps);
                let scale = 1.0 + here[n + 1].norm();
                assert!(
                    (numeric - here[n + 1]).norm() < 1e-5 * scale,
                    "u {u} n {n}: {numeric:?} vs {:?}",
                    here[n + 1]
                );
            }
        }
    }

    #[test]
    fn antipodal_vantage_turns_toward_the_requested_side() {
        let (pa, pb) = (Vec3::zeros(), Vec3::new(4.0, 0.0, 0.0));
        // Behind A on the line, then in front of A on the line: antipodal around A.
        let (c0, c1) = (Vec3::new(-3.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0));
        for side in [Side::Positive, Side::Negative] {
            let paths = BasisPaths::new(&pa, &pb, &c0, &c1, side);
            let mid = paths.a.at(0.5);
            assert!((mid.norm() - 3.0).abs() < 1e-12);
            assert!(mid.y * side.sign() > 2.99, "{mid:?}");
            assert!((paths.a.at(1.0) - c1).norm() < 1e-12);
        }
    }
}
