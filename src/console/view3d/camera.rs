//! The viewport's cameras: the drone camera with exactly DESIGN section 3's projection (full
//! sensor or the shot's crop), and a free orbit camera for inspection. Owns the clip matrix
//! that makes the GPU's screen agree with [`Projector::project`] to rounding.

use crate::core::geometry::Vec3;
use crate::core::model::CameraPose;
use crate::core::projection::{MAX_PITCH_RAD, Projector};

/// Near and far planes of the depth range, metres.
pub const NEAR_M: f64 = 0.05;
pub const FAR_M: f64 = 400.0;

/// Column-major 4x4 matrix, as WGSL's `mat4x4<f32>` reads it.
pub type ClipMatrix = [[f32; 4]; 4];

/// The clip matrix of `projector`: for a world point `X` with camera coordinates
/// `(x_c, y_c, z_c)`, clip = `(x_c / t_h, y_c / t_v, a z_c + b, z_c)`, so normalised device
/// coordinates are `x = (x_c / z_c) / t_h` and `y = (y_c / z_c) / t_v`. wgpu's viewport maps them
/// to `0.5 + 0.5 x` from the left and `0.5 - 0.5 y` from the top: DESIGN section 3's screen
/// coordinates. Depth runs from 0 at [`NEAR_M`] to 1 at [`FAR_M`].
pub fn clip_matrix(projector: &Projector) -> ClipMatrix {
    let b = &projector.basis;
    let l = projector.look_from_m;
    let depth_scale = FAR_M / (FAR_M - NEAR_M);
    // Row i of the matrix: `axis_i . X + offset_i`.
    let rows: [(Vec3, f64); 4] = [
        (b.right / projector.tan_half_h, 0.0),
        (b.up / projector.tan_half_v, 0.0),
        (b.forward * depth_scale, -NEAR_M * depth_scale),
        (b.forward, 0.0),
    ];
    let mut m = [[0.0_f32; 4]; 4];
    for (i, (axis, extra)) in rows.iter().enumerate() {
        m[0][i] = axis.x as f32;
        m[1][i] = axis.y as f32;
        m[2][i] = axis.z as f32;
        m[3][i] = (extra - axis.dot(&l)) as f32;
    }
    m
}

/// Where the viewport looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ViewMode {
    /// The drone camera's full sensor (`fov_max`), with the shot's crop drawn on it.
    DroneSensor,
    /// The drone camera's cropped frame, filling the viewport.
    DroneCrop,
    /// A free camera orbiting the subjects.
    Orbit,
}

/// The orbit camera: yaw and pitch around a target, at a distance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Orbit {
    pub yaw_rad: f64,
    pub pitch_rad: f64,
    pub distance_m: f64,
}

/// The orbit camera's horizontal field of view.
pub const ORBIT_FOV_RAD: f64 = 1.0;

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            yaw_rad: -1.2,
            pitch_rad: 0.5,
            distance_m: 18.0,
        }
    }
}

impl Orbit {
    /// Turn by a drag of `(dx, dy)` radians and zoom by `zoom` (> 1 moves closer).
    pub fn drag(&mut self, dx_rad: f64, dy_rad: f64, zoom: f64) {
        self.yaw_rad -= dx_rad;
        let limit = MAX_PITCH_RAD - 0.05;
        self.pitch_rad = (self.pitch_rad + dy_rad).clamp(-limit, limit);
        if zoom.is_finite() && zoom > 0.0 {
            self.distance_m = (self.distance_m / zoom).clamp(1.0, 200.0);
        }
    }

    /// The orbit camera's pose around `target_m`.
    pub fn pose(&self, target_m: &Vec3) -> CameraPose {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        let back = Vec3::new(cp * cy, cp * sy, sp) * self.distance_m;
        CameraPose {
            look_from_m: target_m + back,
            look_at_m: *target_m,
            fov_rad: ORBIT_FOV_RAD,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(m: &ClipMatrix, x: &Vec3) -> [f64; 4] {
        let mut out = [0.0; 4];
        for (i, o) in out.iter_mut().enumerate() {
            *o = f64::from(m[0][i]) * x.x
                + f64::from(m[1][i]) * x.y
                + f64::from(m[2][i]) * x.z
                + f64::from(m[3][i]);
        }
        out
    }

    #[test]
    fn the_clip_matrix_lands_points_where_design_section_3_projects_them() {
        let pose = CameraPose {
            look_from_m: Vec3::new(3.0, -7.0, 2.5),
            look_at_m: Vec3::new(0.2, 0.5, 1.4),
            fov_rad: 1.2,
        };
        let projector = Projector::new(&pose, 16.0 / 9.0).unwrap();
        let m = clip_matrix(&projector);
        for x in [
            Vec3::new(0.0, 0.0, 1.6),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-2.0, 3.0, 2.0),
        ] {
            let s = projector.project(&x).unwrap();
            let c = apply(&m, &x);
            let (nx, ny, nz) = (c[0] / c[3], c[1] / c[3], c[2] / c[3]);
            assert!((0.5 + 0.5 * nx - s.x).abs() < 1e-5, "x {nx} vs {}", s.x);
            assert!((0.5 - 0.5 * ny - s.y).abs() < 1e-5, "y {ny} vs {}", s.y);
            assert!((c[3] - s.depth_m).abs() < 1e-4);
            assert!((0.0..1.0).contains(&nz));
        }
        // The depth range: 0 at the near plane, 1 at the far one.
        let along = |d: f64| projector.look_from_m + projector.basis.forward * d;
        let near = apply(&m, &along(NEAR_M));
        let far = apply(&m, &along(FAR_M));
        assert!((near[2] / near[3]).abs() < 1e-4);
        assert!((far[2] / far[3] - 1.0).abs() < 1e-4);
    }

    #[test]
    fn the_orbit_looks_at_its_target_and_keeps_its_pitch_in_range() {
        let mut orbit = Orbit::default();
        orbit.drag(0.3, 10.0, 2.0);
        assert!(orbit.pitch_rad < MAX_PITCH_RAD);
        let target = Vec3::new(1.0, 2.0, 1.5);
        let pose = orbit.pose(&target);
        assert!(((pose.look_from_m - target).norm() - orbit.distance_m).abs() < 1e-9);
        assert!(Projector::new(&pose, 1.5).is_some());
    }
}
