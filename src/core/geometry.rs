//! Small geometric helpers on the ENU world frame (x east, y north, z up) and the line of action.
//!
//! Owns: horizontal projections, rotations about +z, the line of action between two subjects and
//! the side of it a camera is on (DESIGN section 4). Pure; used by `shots` and, later, the
//! transition planner.

use nalgebra::Vector3;

/// A vector in the ENU world frame, metres where it is a position.
pub type Vec3 = Vector3<f64>;

/// World up, +z.
pub fn up() -> Vec3 {
    Vec3::z()
}

/// `v` with its vertical component removed.
pub fn horizontal(v: &Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, 0.0)
}

/// Unit horizontal direction of `v`, or `None` when `v` is (nearly) vertical.
pub fn horizontal_unit(v: &Vec3) -> Option<Vec3> {
    let h = horizontal(v);
    let n = h.norm();
    (n > 1e-9).then(|| h / n)
}

/// `v` rotated by `angle_rad` about +z (counter-clockwise seen from above).
pub fn rotate_about_up(v: &Vec3, angle_rad: f64) -> Vec3 {
    let (s, c) = angle_rad.sin_cos();
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

/// Signed angle in radians from horizontal `from` to horizontal `to`, counter-clockwise about +z.
pub fn signed_angle_about_up(from: &Vec3, to: &Vec3) -> f64 {
    let cross = from.x * to.y - from.y * to.x;
    let dot = from.x * to.x + from.y * to.y;
    cross.atan2(dot)
}

/// Which half-plane of the line of action the camera is on: +1 is where `n` points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    Positive,
    Negative,
}

impl Side {
    /// +1.0 or -1.0.
    pub fn sign(self) -> f64 {
        match self {
            Side::Positive => 1.0,
            Side::Negative => -1.0,
        }
    }

    /// +1 or -1, as the interchange formats write it.
    pub fn as_i8(self) -> i8 {
        match self {
            Side::Positive => 1,
            Side::Negative => -1,
        }
    }

    /// The other side: crossing the line on purpose.
    pub fn crossed(self) -> Side {
        match self {
            Side::Positive => Side::Negative,
            Side::Negative => Side::Positive,
        }
    }
}

/// The horizontal line through two subjects (DESIGN section 4).
///
/// `direction` is the unit horizontal vector from A to B; `normal` is
/// `n = normalize(z x (P_B - P_A))`, which is horizontal and points into side +1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineOfAction {
    /// A point on the line (subject A's position).
    pub origin_m: Vec3,
    /// Unit horizontal direction from A to B.
    pub direction: Vec3,
    /// Unit horizontal normal `z x direction`, pointing into side +1.
    pub normal: Vec3,
}

impl LineOfAction {
    /// The line through `a` and `b`, or `None` when they are vertically aligned (no line).
    pub fn through(a_m: &Vec3, b_m: &Vec3) -> Option<Self> {
        let direction = horizontal_unit(&(b_m - a_m))?;
        let normal = up().cross(&direction).normalize();
        Some(Self {
            origin_m: *a_m,
            direction,
            normal,
        })
    }

    /// Signed horizontal distance of `p` from the line, positive on side +1.
    pub fn signed_offset_m(&self, p_m: &Vec3) -> f64 {
        (p_m - self.origin_m).dot(&self.normal)
    }

    /// The side with more faces looking into it: sign of the sum of `gaze_i . n`.
    /// A tie (sum exactly zero) takes side +1.
    pub fn side_seeing_more_faces<'a>(&self, gazes: impl IntoIterator<Item = &'a Vec3>) -> Side {
        let sum: f64 = gazes.into_iter().map(|g| g.dot(&self.normal)).sum();
        if sum < 0.0 {
            Side::Negative
        } else {
            Side::Positive
        }
    }

    /// Unit horizontal normal pointing into `side`.
    pub fn normal_into(&self, side: Side) -> Vec3 {
        self.normal * side.sign()
    }
}

/// Distance from `c` to the closest point of the segment `a..b`, metres.
pub fn segment_distance_m(a: &Vec3, b: &Vec3, c: &Vec3) -> f64 {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    let t = if len_sq > 0.0 {
        ((c - a).dot(&ab) / len_sq).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - c).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_normal_points_left_of_a_to_b() {
        let line = LineOfAction::through(&Vec3::zeros(), &Vec3::new(2.0, 0.0, 0.5)).unwrap();
        assert!((line.direction - Vec3::x()).norm() < 1e-12);
        assert!((line.normal - Vec3::y()).norm() < 1e-12);
        assert!(line.signed_offset_m(&Vec3::new(5.0, 3.0, 9.0)) > 2.99);
    }

    #[test]
    fn vertical_pair_has_no_line() {
        assert!(LineOfAction::through(&Vec3::zeros(), &Vec3::new(0.0, 0.0, 1.0)).is_none());
    }

    #[test]
    fn rotation_and_signed_angle_agree() {
        let v = Vec3::new(1.0, 0.0, 0.0);
        let r = rotate_about_up(&v, 0.7);
        assert!((signed_angle_about_up(&v, &r) - 0.7).abs() < 1e-12);
        assert!((signed_angle_about_up(&r, &v) + 0.7).abs() < 1e-12);
    }

    #[test]
    fn session_side_follows_faces_and_ties_go_positive() {
        let line = LineOfAction::through(&Vec3::zeros(), &Vec3::x()).unwrap();
        let g = [Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.3, -0.1, 0.0)];
        assert_eq!(line.side_seeing_more_faces(&g), Side::Negative);
        let tie = [Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, -1.0, 0.0)];
        assert_eq!(line.side_seeing_more_faces(&tie), Side::Positive);
    }
}
