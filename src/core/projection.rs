//! The normative pinhole projection of DESIGN section 3, in both directions.
//!
//! Owns: the camera basis built from look-from / look-at with up = +z, world -> screen and
//! screen + depth -> world. Screen (0, 0) is the top-left corner of the (cropped) frame and
//! (1, 1) the bottom-right.

use crate::core::geometry::{Vec3, up};
use crate::core::model::CameraPose;

/// Largest pitch magnitude the camera basis accepts, radians (89 degrees): beyond it
/// `f x z` vanishes and the basis is undefined.
pub const MAX_PITCH_RAD: f64 = 89.0 * std::f64::consts::PI / 180.0;

/// Orthonormal camera basis: `forward` f, `right` r, `up` u, with
/// `f = normalize(L_a - L_f)`, `r = normalize(f x z)`, `u = r x f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraBasis {
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
}

impl CameraBasis {
    /// The basis looking along `forward` (any length), or `None` when it is zero or pitched
    /// beyond +-89 degrees.
    pub fn looking_along(forward: &Vec3) -> Option<Self> {
        let norm = forward.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        let f = forward / norm;
        if f.z.abs() > MAX_PITCH_RAD.sin() {
            return None;
        }
        let r = f.cross(&up()).normalize();
        let u = r.cross(&f);
        Some(Self {
            forward: f,
            right: r,
            up: u,
        })
    }

    /// The basis for yaw `yaw_rad` (counter-clockwise from east, about +z) and pitch
    /// `pitch_rad` (positive looks up): `f = (cos p cos y, cos p sin y, sin p)`.
    pub fn from_yaw_pitch(yaw_rad: f64, pitch_rad: f64) -> Option<Self> {
        let (sy, cy) = yaw_rad.sin_cos();
        let (sp, cp) = pitch_rad.sin_cos();
        Self::looking_along(&Vec3::new(cp * cy, cp * sy, sp))
    }

    /// Pitch of `forward`, radians, positive up.
    pub fn pitch_rad(&self) -> f64 {
        self.forward.z.clamp(-1.0, 1.0).asin()
    }

    /// Yaw of `forward`, radians counter-clockwise from east.
    pub fn yaw_rad(&self) -> f64 {
        self.forward.y.atan2(self.forward.x)
    }
}

/// A point on screen with its depth along the optical axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenPoint {
    /// Horizontal, 0 at the left edge and 1 at the right.
    pub x: f64,
    /// Vertical, 0 at the top edge and 1 at the bottom.
    pub y: f64,
    /// `z_c = d . f`, metres, positive in front of the camera.
    pub depth_m: f64,
}

impl ScreenPoint {
    /// Inside the frame, edges included.
    pub fn in_frame(&self) -> bool {
        (0.0..=1.0).contains(&self.x) && (0.0..=1.0).contains(&self.y)
    }
}

/// A camera ready to project: its position, basis and the half-angle tangents of its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projector {
    pub look_from_m: Vec3,
    pub basis: CameraBasis,
    /// `t_h = tan(alpha / 2)`.
    pub tan_half_h: f64,
    /// `t_v = t_h / aspect`.
    pub tan_half_v: f64,
}

impl Projector {
    /// The projector of `pose` for a frame of the given aspect ratio, or `None` when the pose
    /// has no defined basis (look-at equal to look-from, or pitch beyond +-89 degrees).
    pub fn new(pose: &CameraPose, aspect: f64) -> Option<Self> {
        let basis = CameraBasis::looking_along(&(pose.look_at_m - pose.look_from_m))?;
        Some(Self::from_basis(
            pose.look_from_m,
            basis,
            (0.5 * pose.fov_rad).tan(),
            aspect,
        ))
    }

    /// A projector from its parts; `tan_half_h = tan(alpha / 2)`.
    pub fn from_basis(look_from_m: Vec3, basis: CameraBasis, tan_half_h: f64, aspect: f64) -> Self {
        Self {
            look_from_m,
            basis,
            tan_half_h,
            tan_half_v: tan_half_h / aspect,
        }
    }

    /// Camera coordinates `(x_c, y_c, z_c) = (d . r, d . u, d . f)` of world point `x`, with
    /// `d = x - L_f`.
    pub fn camera_coords(&self, x_m: &Vec3) -> Vec3 {
        let d = x_m - self.look_from_m;
        Vec3::new(
            d.dot(&self.basis.right),
            d.dot(&self.basis.up),
            d.dot(&self.basis.forward),
        )
    }

    /// World -> screen (DESIGN section 3):
    ///
    /// `x = 0.5 + 0.5 (x_c / z_c) / t_h`, `y = 0.5 - 0.5 (y_c / z_c) / t_v`,
    ///
    /// or `None` when the point is not in front of the camera (`z_c <= 0`).
    pub fn project(&self, x_m: &Vec3) -> Option<ScreenPoint> {
        let c = self.camera_coords(x_m);
        (c.z > 0.0).then(|| ScreenPoint {
            x: 0.5 + 0.5 * (c.x / c.z) / self.tan_half_h,
            y: 0.5 - 0.5 * (c.y / c.z) / self.tan_half_v,
            depth_m: c.z,
        })
    }

    /// Screen + depth -> world, the exact inverse of [`Projector::project`]:
    ///
    /// `x_c = (2x - 1) t_h z_c`, `y_c = (1 - 2y) t_v z_c`, `X = L_f + x_c r + y_c u + z_c f`.
    pub fn unproject(&self, x: f64, y: f64, depth_m: f64) -> Vec3 {
        self.look_from_m
            + offset_from_camera(&self.basis, x, y, self.tan_half_h, self.tan_half_v, depth_m)
    }

    /// Unit world direction of the viewing ray through screen point `(x, y)`.
    pub fn ray(&self, x: f64, y: f64) -> Vec3 {
        offset_from_camera(&self.basis, x, y, self.tan_half_h, self.tan_half_v, 1.0).normalize()
    }
}

/// The world offset `x_c r + y_c u + z_c f` of the point at screen `(x, y)` and depth `z_c`.
///
/// Composition uses it backwards: the camera that shows world point `E` at `(x, y)` with depth
/// `z_c` stands at `E - offset_from_camera(..)`.
pub fn offset_from_camera(
    basis: &CameraBasis,
    x: f64,
    y: f64,
    tan_half_h: f64,
    tan_half_v: f64,
    depth_m: f64,
) -> Vec3 {
    let x_c = (2.0 * x - 1.0) * tan_half_h * depth_m;
    let y_c = (1.0 - 2.0 * y) * tan_half_v * depth_m;
    basis.right * x_c + basis.up * y_c + basis.forward * depth_m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(from: [f64; 3], at: [f64; 3], fov_deg: f64) -> CameraPose {
        CameraPose {
            look_from_m: Vec3::from(from),
            look_at_m: Vec3::from(at),
            fov_rad: fov_deg.to_radians(),
        }
    }

    #[test]
    fn basis_looking_north() {
        let p = Projector::new(&pose([0.0, 0.0, 0.0], [0.0, 10.0, 0.0], 90.0), 2.0).unwrap();
        assert!((p.basis.right - Vec3::x()).norm() < 1e-15);
        assert!((p.basis.up - Vec3::z()).norm() < 1e-15);
    }

    #[test]
    fn hand_computed_points() {
        // Looking north from the origin, alpha = 90 deg (t_h = 1), aspect 2 (t_v = 0.5).
        let p = Projector::new(&pose([0.0, 0.0, 0.0], [0.0, 10.0, 0.0], 90.0), 2.0).unwrap();
        // On the axis: centre.
        let c = p.project(&Vec3::new(0.0, 4.0, 0.0)).unwrap();
        assert!((c.x - 0.5).abs() < 1e-15 && (c.y - 0.5).abs() < 1e-15 && c.depth_m == 4.0);
        // x_c = 2, z_c = 4: x = 0.5 + 0.5 * 0.5 / 1 = 0.75. y_c = 1: y = 0.5 - 0.5 * 0.25 / 0.5.
        let q = p.project(&Vec3::new(2.0, 4.0, 1.0)).unwrap();
        assert!((q.x - 0.75).abs() < 1e-15, "{q:?}");
        assert!((q.y - 0.25).abs() < 1e-15, "{q:?}");
        // The top-left corner at depth 1: x_c = -1, y_c = 0.5.
        let tl = p.project(&Vec3::new(-1.0, 1.0, 0.5)).unwrap();
        assert!(tl.x.abs() < 1e-15 && tl.y.abs() < 1e-15, "{tl:?}");
        // Behind the camera.
        assert!(p.project(&Vec3::new(0.0, -1.0, 0.0)).is_none());
    }

    #[test]
    fn pitched_down_camera() {
        // From (0,0,10) looking at (0,10,0): pitch -45 deg; the look-at point is centred.
        let p =
            Projector::new(&pose([0.0, 0.0, 10.0], [0.0, 10.0, 0.0], 60.0), 16.0 / 9.0).unwrap();
        assert!((p.basis.pitch_rad() + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        let s = p.project(&Vec3::new(0.0, 10.0, 0.0)).unwrap();
        assert!((s.x - 0.5).abs() < 1e-12 && (s.y - 0.5).abs() < 1e-12);
        assert!((s.depth_m - 200f64.sqrt()).abs() < 1e-12);
        // A point straight below the look-at point is lower on screen.
        assert!(p.project(&Vec3::new(0.0, 10.0, -1.0)).unwrap().y > 0.5);
    }

    #[test]
    fn round_trips_both_ways() {
        let p = Projector::new(&pose([1.0, -2.0, 3.0], [4.0, 5.0, 2.0], 47.0), 1.5).unwrap();
        for &(x, y, z) in &[
            (0.1, 0.9, 2.0),
            (1.0 / 3.0, 1.0 / 3.0, 7.5),
            (0.8, 0.05, 0.3),
        ] {
            let w = p.unproject(x, y, z);
            let s = p.project(&w).unwrap();
            assert!(
                (s.x - x).abs() < 1e-12 && (s.y - y).abs() < 1e-12 && (s.depth_m - z).abs() < 1e-12
            );
            // The ray through (x, y) passes through w.
            let along = p.ray(x, y) * (w - p.look_from_m).norm();
            assert!((p.look_from_m + along - w).norm() < 1e-9);
        }
        let w = Vec3::new(6.0, 9.0, -1.0);
        let s = p.project(&w).unwrap();
        assert!((p.unproject(s.x, s.y, s.depth_m) - w).norm() < 1e-12);
    }

    #[test]
    fn rejects_degenerate_poses() {
        assert!(Projector::new(&pose([0.0; 3], [0.0; 3], 50.0), 1.0).is_none());
        assert!(Projector::new(&pose([0.0; 3], [0.0, 0.0, -1.0], 50.0), 1.0).is_none());
        assert!(CameraBasis::from_yaw_pitch(0.3, (-88.9f64).to_radians()).is_some());
    }
}
