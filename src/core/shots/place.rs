//! Placing a camera of fixed orientation so one point lands on a screen target, moving it back
//! out of the safety spheres with crop compensation, and widening to fit two subjects.
//!
//! Owns the closed forms of DESIGN section 4 for a single framed point. With the orientation
//! fixed, the camera that shows eye point `E` at screen `(x, y)` and depth `z` stands at
//! `C = E - ((2x-1) t_h z r + (1-2y) t_v z u + z f)`. Keeping `t_h z` constant (the crop
//! `tan(alpha/2) = tan(alpha_max/2) z_desired / z_safe`) keeps both the screen position and the
//! size of the subject, and moves `C` straight back along `-f`: the safety push-back is a 1-D
//! search on a line, solved exactly sphere by sphere.

use crate::core::geometry::Vec3;
use crate::core::projection::{CameraBasis, offset_from_camera};

/// How far outside a safety sphere a pushed-back (or over-the-shoulder) camera is put, metres:
/// the boundary plus this, so rounding can never leave it a hair inside, and a transition that
/// starts or ends there has room to plan (its continuous-path check is exact to nanometres, and
/// a camera on the surface itself leaves none).
pub const SAFETY_MARGIN_M: f64 = 1e-3;

/// A safety sphere: centre and radius, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub centre_m: Vec3,
    pub radius_m: f64,
}

impl Sphere {
    /// Distance from `p` to the sphere's surface, negative inside.
    pub fn clearance_m(&self, p_m: &Vec3) -> f64 {
        (p_m - self.centre_m).norm() - self.radius_m
    }
}

/// Smallest clearance of `p` over `spheres`.
pub fn min_clearance_m(p_m: &Vec3, spheres: &[Sphere]) -> f64 {
    spheres
        .iter()
        .map(|s| s.clearance_m(p_m))
        .fold(f64::INFINITY, f64::min)
}

/// The camera position that shows `eye_m` at screen `(x, y)` with depth `depth_m`.
pub fn place_camera(
    eye_m: &Vec3,
    basis: &CameraBasis,
    (x, y): (f64, f64),
    tan_half_h: f64,
    aspect: f64,
    depth_m: f64,
) -> Vec3 {
    eye_m - offset_from_camera(basis, x, y, tan_half_h, tan_half_h / aspect, depth_m)
}

/// The smallest `t >= 0` for which `from - t dir` (unit `dir`) is outside every sphere, plus
/// [`SAFETY_MARGIN_M`] when a sphere had to be left. A point on a sphere's surface is outside.
///
/// Along the line, `|w - t dir|^2 < r^2` with `w = from - centre` is the open interval
/// `t in (w.dir - sqrt(D), w.dir + sqrt(D))`, `D = (w.dir)^2 - |w|^2 + r^2`; the answer is the
/// first `t >= 0` in no interval, found by hopping to the far end of any interval holding `t`.
pub fn push_back_distance_m(from_m: &Vec3, dir: &Vec3, spheres: &[Sphere]) -> f64 {
    let intervals: Vec<(f64, f64)> = spheres
        .iter()
        .filter_map(|s| {
            let w = from_m - s.centre_m;
            let b = w.dot(dir);
            let disc = b * b - w.norm_squared() + s.radius_m * s.radius_m;
            (disc > 0.0).then(|| (b - disc.sqrt(), b + disc.sqrt()))
        })
        .collect();
    let mut t = 0.0_f64;
    // Each hop moves t past one interval for good (t only grows), so this ends after at most
    // one hop per sphere.
    while let Some(&(_, hi)) = intervals.iter().find(|(lo, hi)| *lo < t && t < *hi) {
        t = hi + SAFETY_MARGIN_M;
    }
    t
}

/// The smallest depth `z` of framed point `m` at screen `(x, y)` for which every point of `eyes`
/// is at least `margin` of the frame width inside both side edges (uncropped `t_h`).
///
/// With the camera at `C(z) = m - offset(x, y, z)`, an eye `E` has `x_c = (E-m).r + (2x-1) t_h z`
/// and `z_c = (E-m).f + z`; `|x_c| <= k t_h z_c` with `k = 1 - 2 margin` is linear in `z`.
pub fn fit_depth_m(
    m_m: &Vec3,
    eyes_m: &[Vec3],
    basis: &CameraBasis,
    x: f64,
    tan_half_h: f64,
    margin: f64,
) -> f64 {
    let k = 1.0 - 2.0 * margin;
    let a = 2.0 * x - 1.0;
    eyes_m
        .iter()
        .map(|e| {
            let d = e - m_m;
            let (dr, df) = (d.dot(&basis.right), d.dot(&basis.forward));
            let right_edge = (dr - k * tan_half_h * df) / (tan_half_h * (k - a));
            let left_edge = (-dr - k * tan_half_h * df) / (tan_half_h * (k + a));
            right_edge.max(left_edge)
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::projection::Projector;

    #[test]
    fn placed_camera_shows_the_point_on_target() {
        let basis = CameraBasis::from_yaw_pitch(0.4, -0.3).unwrap();
        let eye = Vec3::new(3.0, 1.0, 1.7);
        let c = place_camera(&eye, &basis, (1.0 / 3.0, 1.0 / 3.0), 0.45, 1.6, 5.0);
        let s = Projector::from_basis(c, basis, 0.45, 1.6)
            .project(&eye)
            .unwrap();
        assert!((s.x - 1.0 / 3.0).abs() < 1e-12 && (s.y - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.depth_m - 5.0).abs() < 1e-12);
    }

    #[test]
    fn push_back_leaves_every_sphere_along_the_line() {
        let dir = Vec3::x();
        let spheres = [
            Sphere {
                centre_m: Vec3::new(0.5, 0.0, 0.0),
                radius_m: 1.0,
            },
            // A second sphere overlapping the first's exit: the camera must hop over both.
            Sphere {
                centre_m: Vec3::new(-1.2, 0.3, 0.0),
                radius_m: 1.0,
            },
        ];
        let t = push_back_distance_m(&Vec3::zeros(), &dir, &spheres);
        let p = -dir * t;
        assert!(min_clearance_m(&p, &spheres) >= 0.0);
        // Exactly the far boundary of the second sphere (x = -1.2 - sqrt(1 - 0.09)), plus the margin.
        assert!(
            (t - (1.2 + (0.91f64).sqrt()) - SAFETY_MARGIN_M).abs() < 1e-12,
            "{t}"
        );
        // Already safe: no move.
        assert_eq!(
            push_back_distance_m(&Vec3::new(9.0, 0.0, 0.0), &-dir, &spheres),
            0.0
        );
    }

    #[test]
    fn fit_depth_puts_the_widest_eye_on_the_margin() {
        let basis = CameraBasis::from_yaw_pitch(std::f64::consts::FRAC_PI_2, 0.0).unwrap();
        let m = Vec3::new(0.0, 0.0, 1.6);
        let eyes = [Vec3::new(-4.0, 0.0, 1.6), Vec3::new(4.0, 0.0, 1.6)];
        let z = fit_depth_m(&m, &eyes, &basis, 0.5, 0.5, 0.1);
        let c = place_camera(&m, &basis, (0.5, 1.0 / 3.0), 0.5, 1.0, z);
        let p = Projector::from_basis(c, basis, 0.5, 1.0);
        let xs: Vec<f64> = eyes.iter().map(|e| p.project(e).unwrap().x).collect();
        assert!(
            (xs[0] - 0.1).abs() < 1e-12 && (xs[1] - 0.9).abs() < 1e-12,
            "{xs:?}"
        );
    }
}
