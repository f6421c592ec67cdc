//! The framing error of DESIGN section 10 (normative): where a shot's framed point really
//! appears on the frame, seen from the camera pose the vehicle reports, against the shot's
//! target on the frame.
//!
//! Owns: [`ReportedCamera`] (the vehicle's reported position, yaw and gimbal pitch: the camera
//! at the vehicle's centre, the gimbal roll-stabilised), [`framing_error`] for one instant, and
//! [`FramingSummary`] (RMS, p95, max over a segment). Pure: the adapters turn telemetry into a
//! [`ReportedCamera`] and the subjects' true or tracked positions into the framed point.
//!
//! With the projection of DESIGN section 3 giving `(s_x, s_y)` for the framed point `X` and the
//! shot's target `(t_x, t_y)`:
//!
//! `e = sqrt((s_x - t_x)^2 + ((s_y - t_y) / aspect)^2)`, in frame widths (0.02 is 2% of the
//! frame's width). A framed point behind the camera, or any input that is not finite, counts as
//! `e = 1`. The gimbal's pitch is held within the projection's +-89 degrees (a camera looking
//! straight down has no basis with up = +z).

use crate::core::geometry::Vec3;
use crate::core::projection::{CameraBasis, MAX_PITCH_RAD, Projector};
use crate::core::stats::{percentile, rms};
use crate::core::timing::TrajectorySample;

/// The framing error of a framed point behind the camera (or of unusable input), frame widths.
pub const BEHIND_CAMERA_ERROR: f64 = 1.0;

/// The camera pose as the vehicle reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReportedCamera {
    /// The vehicle's reported position (ENU, metres): the camera is taken at its centre.
    pub position_m: Vec3,
    /// The vehicle's reported yaw, radians counter-clockwise from east (ENU; MAVLink's NED yaw
    /// `psi` is `pi/2 - psi` here).
    pub yaw_rad: f64,
    /// The gimbal's reported pitch, radians, positive up.
    pub gimbal_pitch_rad: f64,
}

impl ReportedCamera {
    /// The camera a vehicle at `sample` would report (as commanded: its yaw and gimbal pitch).
    pub fn commanded(sample: &TrajectorySample) -> Self {
        Self {
            position_m: sample.look_from_m,
            yaw_rad: sample.yaw_rad,
            gimbal_pitch_rad: sample.gimbal_pitch_rad,
        }
    }
}

/// A shot's framing as it is meant to be: the target of its framed point on the frame (DESIGN
/// section 4: `(1/3, 1/3)`, `(2/3, 1/3)` or `(1/2, 1/3)`), its field of view alpha and the
/// frame's aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramingTarget {
    pub target_x: f64,
    pub target_y: f64,
    pub fov_rad: f64,
    pub aspect: f64,
}

/// The framing error of `framed_m` seen from `camera` against `target`, in frame widths.
pub fn framing_error(camera: &ReportedCamera, target: &FramingTarget, framed_m: &Vec3) -> f64 {
    let pitch_rad = camera.gimbal_pitch_rad.clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    let usable = camera.position_m.iter().all(|c| c.is_finite())
        && framed_m.iter().all(|c| c.is_finite())
        && camera.yaw_rad.is_finite()
        && pitch_rad.is_finite()
        && target.fov_rad > 0.0
        && target.fov_rad < std::f64::consts::PI
        && target.aspect > 0.0
        && target.aspect.is_finite();
    if !usable {
        return BEHIND_CAMERA_ERROR;
    }
    let Some(basis) = CameraBasis::from_yaw_pitch(camera.yaw_rad, pitch_rad) else {
        return BEHIND_CAMERA_ERROR;
    };
    let projector = Projector::from_basis(
        camera.position_m,
        basis,
        (0.5 * target.fov_rad).tan(),
        target.aspect,
    );
    match projector.project(framed_m) {
        Some(s) => {
            let e = (s.x - target.target_x).hypot((s.y - target.target_y) / target.aspect);
            if e.is_finite() {
                e
            } else {
                BEHIND_CAMERA_ERROR
            }
        }
        None => BEHIND_CAMERA_ERROR,
    }
}

/// The framing error over a segment (a move, a hold, a live shot): RMS, nearest-rank p95 and
/// max, frame widths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramingSummary {
    pub rms: f64,
    pub p95: f64,
    pub max: f64,
    pub samples: usize,
}

impl FramingSummary {
    /// The summary of `errors`; `None` for an empty segment.
    pub fn of(errors: &[f64]) -> Option<Self> {
        (!errors.is_empty()).then(|| Self {
            rms: rms(errors),
            p95: percentile(errors, 0.95),
            max: errors.iter().copied().fold(0.0, f64::max),
            samples: errors.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    const ASPECT: f64 = 16.0 / 9.0;

    /// At the origin, looking east, level: `r = (0, -1, 0)`, `u = (0, 0, 1)`.
    fn east() -> ReportedCamera {
        ReportedCamera {
            position_m: Vec3::zeros(),
            yaw_rad: 0.0,
            gimbal_pitch_rad: 0.0,
        }
    }

    /// A 90 degree lens (`t_h = 1`) with the target at the upper-left third.
    fn thirds() -> FramingTarget {
        FramingTarget {
            target_x: 1.0 / 3.0,
            target_y: 1.0 / 3.0,
            fov_rad: FRAC_PI_2,
            aspect: ASPECT,
        }
    }

    #[test]
    fn hand_computed_errors_in_frame_widths() {
        // On the optical axis: screen (1/2, 1/2), 1/6 off in x and 1/6 in y (over the aspect).
        let e = framing_error(&east(), &thirds(), &Vec3::new(10.0, 0.0, 0.0));
        let expected = (1.0f64 / 6.0).hypot(1.0 / 6.0 / ASPECT);
        assert!((e - expected).abs() < 1e-12, "{e} vs {expected}");
        // 5 m right at 10 m: x_c = 5, s_x = 0.5 + 0.5 * 0.5 = 0.75, at the height that puts it
        // on the target row (s_y = 1/3 needs y_c / z_c = t_v / 3): 0.75 - 1/3 off.
        let t_v = 1.0 / ASPECT;
        let p = Vec3::new(10.0, -5.0, 10.0 * t_v / 3.0);
        let e = framing_error(&east(), &thirds(), &p);
        assert!((e - (0.75 - 1.0 / 3.0)).abs() < 1e-12, "{e}");
        // Exactly on its target: zero.
        let p = Vec3::new(10.0, 10.0 / 3.0, 10.0 * t_v / 3.0);
        assert!(framing_error(&east(), &thirds(), &p) < 1e-12);
    }

    #[test]
    fn yaw_and_pitch_move_the_point_as_the_projection_says() {
        // A point dead ahead, the camera yawed left by d: it appears at
        // 0.5 + 0.5 tan(d) / t_h, level; pitched up by d instead: 0.5 + 0.5 tan(d) / t_v down.
        let centre = FramingTarget {
            target_x: 0.5,
            target_y: 0.5,
            ..thirds()
        };
        let ahead = Vec3::new(20.0, 0.0, 0.0);
        for d in [0.01f64, 0.1, 0.3] {
            let yawed = ReportedCamera {
                yaw_rad: d,
                ..east()
            };
            let e = framing_error(&yawed, &centre, &ahead);
            assert!((e - 0.5 * d.tan()).abs() < 1e-12, "{d}: {e}");
            let pitched = ReportedCamera {
                gimbal_pitch_rad: d,
                ..east()
            };
            let e = framing_error(&pitched, &centre, &ahead);
            // 0.5 tan(d) / t_v down the frame, over the aspect: 0.5 tan(d) frame widths.
            let expected = 0.5 * d.tan();
            assert!((e - expected).abs() < 1e-12, "{d}: {e} vs {expected}");
        }
    }

    #[test]
    fn behind_the_camera_or_unusable_counts_as_one() {
        let behind = Vec3::new(-1.0, 0.0, 0.0);
        assert_eq!(framing_error(&east(), &thirds(), &behind), 1.0);
        let nan = ReportedCamera {
            yaw_rad: f64::NAN,
            ..east()
        };
        assert_eq!(
            framing_error(&nan, &thirds(), &Vec3::new(10.0, 0.0, 0.0)),
            1.0
        );
        let no_lens = FramingTarget {
            fov_rad: 0.0,
            ..thirds()
        };
        assert_eq!(
            framing_error(&east(), &no_lens, &Vec3::new(10.0, 0.0, 0.0)),
            1.0
        );
    }

    #[test]
    fn a_gimbal_straight_down_is_held_at_89_degrees() {
        let down = ReportedCamera {
            position_m: Vec3::new(0.0, 0.0, 10.0),
            gimbal_pitch_rad: -FRAC_PI_2,
            ..east()
        };
        let centre = FramingTarget {
            target_x: 0.5,
            target_y: 0.5,
            ..thirds()
        };
        // Below the camera: at 89 degrees down it is 1 degree off the axis, towards the bottom
        // of the frame: 0.5 tan(1 deg) / t_v down, 0.5 tan(1 deg) frame widths.
        let e = framing_error(&down, &centre, &Vec3::new(0.0, 0.0, 0.0));
        let expected = 0.5 * 1f64.to_radians().tan();
        assert!((e - expected).abs() < 1e-9, "{e} vs {expected}");
    }

    #[test]
    fn the_summary_is_rms_nearest_rank_p95_and_max() {
        let errors: Vec<f64> = (1..=20).map(|k| f64::from(k) / 100.0).collect();
        let s = FramingSummary::of(&errors).unwrap();
        assert_eq!(s.max, 0.20);
        assert_eq!(s.p95, 0.19);
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / 20.0).sqrt();
        assert!((s.rms - rms).abs() < 1e-15);
        assert_eq!(s.samples, 20);
        assert!(FramingSummary::of(&[]).is_none());
    }
}
