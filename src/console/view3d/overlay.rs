//! The viewport's 2D overlay, drawn by egui over the 3D frame with the same projection
//! ([`Projector::project`], DESIGN section 3): the rule-of-thirds lines and the crop rectangle
//! of the shot's frame, the shot's target point, and each subject's eye marker. What the crop
//! leaves out is dimmed by the GPU copy of the 3D frame ([`keep`]), not painted over here.

use egui::{Color32, Painter, Pos2, Rect, Stroke, Vec2};

use crate::console::view3d::gpu::Keep;
use crate::core::model::Scene;
use crate::core::projection::{Projector, ScreenPoint};

/// What the overlay shows.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OverlayToggles {
    pub thirds: bool,
    pub crop: bool,
    pub targets: bool,
    pub eyes: bool,
}

impl Default for OverlayToggles {
    fn default() -> Self {
        OverlayToggles {
            thirds: true,
            crop: true,
            targets: true,
            eyes: true,
        }
    }
}

const THIRDS: Color32 = Color32::from_rgba_premultiplied(150, 150, 150, 150);
const CROP: Color32 = Color32::from_rgb(240, 240, 240);
const TARGET: Color32 = Color32::from_rgb(250, 220, 80);
/// The gain on the sRGB-encoded colour outside the crop.
const OUTSIDE_CROP_GAIN: f32 = 0.57;

/// The point at screen coordinates `s` (0 to 1, DESIGN section 3) of `frame`.
pub fn to_rect(frame: Rect, s: &ScreenPoint) -> Pos2 {
    Pos2::new(
        frame.left() + s.x as f32 * frame.width(),
        frame.top() + s.y as f32 * frame.height(),
    )
}

/// The crop's rectangle inside the sensor's `frame`: centred, `tan(alpha / 2) /
/// tan(alpha_max / 2)` of its size.
pub fn crop_rect(frame: Rect, tan_half_crop: f64, tan_half_sensor: f64) -> Rect {
    let k = (tan_half_crop / tan_half_sensor).clamp(0.0, 1.0) as f32;
    Rect::from_center_size(frame.center(), frame.size() * k)
}

/// What of the sensor's `sensor_frame` stays undimmed: the shot's frame, where the crop is
/// shown and leaves something out; all of it otherwise.
pub fn keep(toggles: &OverlayToggles, sensor_frame: Rect, shot_frame: Rect) -> Keep {
    if !crop_shown(toggles, sensor_frame, shot_frame) || sensor_frame.area() <= 0.0 {
        return Keep::ALL;
    }
    let uv = |p: Pos2| (p - sensor_frame.min) / sensor_frame.size();
    let (min, max) = (uv(shot_frame.min), uv(shot_frame.max));
    Keep {
        rect_uv: [min.x, min.y, max.x, max.y],
        outside_gain: OUTSIDE_CROP_GAIN,
    }
}

/// Whether the crop is shown: asked for, and leaving part of the sensor's frame out.
fn crop_shown(toggles: &OverlayToggles, sensor_frame: Rect, shot_frame: Rect) -> bool {
    toggles.crop && shot_frame.width() < sensor_frame.width() - 0.5
}

/// What one overlay draw needs: the whole rendered frame, the shot's (cropped) frame inside it
/// and the projector into that, the scene, the shot's target point in the shot frame's
/// coordinates, and the subjects' colours.
pub struct OverlayInput<'a> {
    pub sensor_frame: Rect,
    pub shot_frame: Rect,
    pub projector: &'a Projector,
    pub scene: &'a Scene,
    pub target: Option<&'a ScreenPoint>,
    pub colours: [Color32; 2],
}

/// Draw the overlay.
pub fn draw(painter: &Painter, toggles: &OverlayToggles, input: &OverlayInput) {
    let OverlayInput {
        sensor_frame,
        shot_frame,
        projector,
        scene,
        target,
        colours,
    } = *input;
    if crop_shown(toggles, sensor_frame, shot_frame) {
        painter.rect_stroke(
            shot_frame,
            0.0,
            Stroke::new(1.5, CROP),
            egui::StrokeKind::Middle,
        );
    }
    if toggles.thirds {
        let stroke = Stroke::new(1.0, THIRDS);
        for k in [1.0 / 3.0, 2.0 / 3.0] {
            let x = shot_frame.left() + k * shot_frame.width();
            let y = shot_frame.top() + k * shot_frame.height();
            painter.line_segment(
                [
                    Pos2::new(x, shot_frame.top()),
                    Pos2::new(x, shot_frame.bottom()),
                ],
                stroke,
            );
            painter.line_segment(
                [
                    Pos2::new(shot_frame.left(), y),
                    Pos2::new(shot_frame.right(), y),
                ],
                stroke,
            );
        }
    }
    if toggles.targets
        && let Some(t) = target
    {
        let at = to_rect(shot_frame, t);
        let stroke = Stroke::new(2.0, TARGET);
        let r = 9.0;
        painter.line_segment([at - Vec2::new(r, 0.0), at + Vec2::new(r, 0.0)], stroke);
        painter.line_segment([at - Vec2::new(0.0, r), at + Vec2::new(0.0, r)], stroke);
        painter.circle_stroke(at, r * 0.6, stroke);
    }
    if toggles.eyes {
        for (subject, colour) in scene.subjects.iter().zip(colours) {
            if let Some(s) = projector.project(&subject.position_m) {
                let at = to_rect(shot_frame, &s);
                if sensor_frame.expand(8.0).contains(at) {
                    painter.circle_stroke(at, 5.0, Stroke::new(2.0, colour));
                    painter.circle_filled(at, 1.5, colour);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crop_of_half_the_tangent_is_the_centred_half_of_the_frame() {
        let frame = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(160.0, 90.0));
        let crop = crop_rect(frame, 0.5, 1.0);
        assert_eq!(crop.center(), frame.center());
        assert!((crop.width() - 80.0).abs() < 1e-4 && (crop.height() - 45.0).abs() < 1e-4);
        let centre = to_rect(
            crop,
            &ScreenPoint {
                x: 0.5,
                y: 0.5,
                depth_m: 1.0,
            },
        );
        assert_eq!(centre, frame.center());
    }

    #[test]
    fn the_copy_dims_what_a_shown_crop_leaves_out() {
        let frame = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(160.0, 90.0));
        let crop = crop_rect(frame, 0.5, 1.0);
        let shown = keep(&OverlayToggles::default(), frame, crop);
        assert_eq!(shown.rect_uv, [0.25, 0.25, 0.75, 0.75]);
        assert!(shown.outside_gain < 1.0);
        let hidden = OverlayToggles {
            crop: false,
            ..OverlayToggles::default()
        };
        assert_eq!(keep(&hidden, frame, crop), Keep::ALL);
        assert_eq!(keep(&OverlayToggles::default(), frame, frame), Keep::ALL);
    }
}
