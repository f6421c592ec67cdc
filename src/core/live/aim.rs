//! Aiming: the yaw and gimbal pitch that put a world point at a given place on the frame, seen
//! from a given camera position (up = +z, no roll: the projection of DESIGN section 3 inverted
//! for the view direction). A live shot aims from where its camera is, not from where the
//! composition would have it, so a camera that lags keeps the framed point at its target.

use crate::core::geometry::Vec3;
use crate::core::projection::MAX_PITCH_RAD;

/// Yaw (counter-clockwise from east) and pitch (up), radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub yaw_rad: f64,
    pub pitch_rad: f64,
}

/// The view from `from_m` that shows `point_m` at screen `(x, y)` (0..1, y down) of a frame with
/// `tan_half_h = tan(alpha / 2)` and `aspect`; `None` when the point is (nearly) straight above
/// or below, or the pitch needed is beyond +-89 degrees.
///
/// The ray through `(x, y)` is `f + a r + b u` in the camera basis, `a = (2x - 1) t_h`,
/// `b = (1 - 2y) t_v`. With pitch `p` its height is `sin p + b cos p` over its length
/// `n = sqrt(1 + a^2 + b^2)`, which must equal the point's `d_z / |d|`: so
/// `p = asin(n d_z / (|d| sqrt(1 + b^2))) - atan(b)`. Its horizontal part is `cos p - b sin p`
/// along the yaw and `a` along the right (yaw - 90 degrees), so the yaw is the point's azimuth
/// plus `atan2(a, cos p - b sin p)`.
pub fn view_to(
    from_m: &Vec3,
    point_m: &Vec3,
    screen: (f64, f64),
    tan_half_h: f64,
    aspect: f64,
) -> Option<View> {
    let d = point_m - from_m;
    let distance = d.norm();
    if !(distance > 1e-9 && d.x.hypot(d.y) > 1e-9 * distance) {
        return None;
    }
    let a = (2.0 * screen.0 - 1.0) * tan_half_h;
    let b = (1.0 - 2.0 * screen.1) * tan_half_h / aspect;
    let n = (1.0 + a * a + b * b).sqrt();
    let s = n * d.z / (distance * (1.0 + b * b).sqrt());
    if s.is_nan() || s.abs() > 1.0 {
        return None;
    }
    let pitch_rad = s.asin() - b.atan();
    let along = pitch_rad.cos() - b * pitch_rad.sin();
    if !(pitch_rad.abs() <= MAX_PITCH_RAD && along > 0.0) {
        return None;
    }
    let yaw_rad = d.y.atan2(d.x) + a.atan2(along);
    Some(View { yaw_rad, pitch_rad })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::framing::{FramingTarget, ReportedCamera, framing_error};

    #[test]
    fn the_view_puts_the_point_on_its_target() {
        let aspect = 16.0 / 9.0;
        let from = Vec3::new(1.0, -2.0, 4.0);
        let mut checked = 0;
        for (i, point) in [
            Vec3::new(6.0, 3.0, 1.6),
            Vec3::new(-4.0, 1.0, 1.7),
            Vec3::new(1.5, -9.0, 0.2),
            Vec3::new(2.0, -1.0, 3.9),
        ]
        .iter()
        .enumerate()
        {
            for target in [
                (1.0 / 3.0, 1.0 / 3.0),
                (2.0 / 3.0, 1.0 / 3.0),
                (0.5, 0.5),
                (0.1, 0.9),
            ] {
                let fov_rad = (40.0 + 20.0 * i as f64).to_radians();
                let view =
                    view_to(&from, point, target, (0.5 * fov_rad).tan(), aspect).expect("a view");
                let camera = ReportedCamera {
                    position_m: from,
                    yaw_rad: view.yaw_rad,
                    gimbal_pitch_rad: view.pitch_rad,
                };
                let framing = FramingTarget {
                    target_x: target.0,
                    target_y: target.1,
                    fov_rad,
                    aspect,
                };
                let e = framing_error(&camera, &framing, point);
                assert!(e < 1e-9, "{point:?} at {target:?}: e = {e}");
                checked += 1;
            }
        }
        assert_eq!(checked, 16);
    }

    #[test]
    fn straight_down_has_no_view() {
        let from = Vec3::new(0.0, 0.0, 10.0);
        assert!(view_to(&from, &Vec3::zeros(), (0.5, 0.5), 1.0, 1.5).is_none());
        assert!(view_to(&from, &from, (0.5, 0.5), 1.0, 1.5).is_none());
    }
}
