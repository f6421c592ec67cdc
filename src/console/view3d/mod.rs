//! The main 3D viewport: the scene seen from the drone camera with exactly DESIGN section 3's
//! projection (the full sensor with the shot's crop on it, or the crop alone), or from a free
//! orbit camera, with the composition overlay on top.
//!
//! Files, one concern each:
//! - `scene`: the draw lists (pure; benchmarked);
//! - `camera`: the clip matrix of a [`Projector`] and the orbit camera;
//! - `gpu`: wgpu pipelines and the paint callback;
//! - `overlay`: thirds, crop, target and eye markers, drawn by egui.

pub mod camera;
pub mod gpu;
pub mod overlay;
pub mod scene;

use std::sync::Arc;

use egui::{Color32, Rect, Sense, Ui, Vec2};

use crate::core::flight::profile::Geofence;
use crate::core::geometry::Vec3;
use crate::core::model::{CameraPose, Scene};
use crate::core::projection::{Projector, ScreenPoint};

pub use camera::{Orbit, ViewMode};
pub use overlay::OverlayToggles;
pub use scene::Layers;

/// The viewport's settings, kept between runs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ViewSettings {
    pub mode: ViewMode,
    pub orbit: Orbit,
    pub layers: Layers,
    pub overlay: OverlayToggles,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            mode: ViewMode::DroneSensor,
            orbit: Orbit::default(),
            layers: Layers::default(),
            overlay: OverlayToggles::default(),
        }
    }
}

/// What one frame of the viewport shows.
#[derive(Clone, Copy, Debug)]
pub struct ViewInput<'a> {
    pub scene: &'a Scene,
    /// The camera the drone modes look through (the vehicle's, or the preview's virtual camera
    /// while it plays), with its crop as `fov_rad`.
    pub camera: Option<&'a CameraPose>,
    /// The shot's target point on its (cropped) frame.
    pub target: Option<&'a ScreenPoint>,
    pub planned_m: &'a [Vec3],
    pub flown_m: &'a [Vec3],
    /// The vehicle's camera, drawn as the drone.
    pub drone: Option<&'a CameraPose>,
    pub virtual_camera: Option<&'a CameraPose>,
    pub geofence: Option<&'a Geofence>,
}

const BACKGROUND: [f32; 4] = [0.09, 0.10, 0.11, 1.0];

/// The frame of one viewport draw: where it goes, how it projects.
#[derive(Clone, Copy, Debug)]
pub struct ViewFrame {
    /// The rendered frame (the whole sensor in [`ViewMode::DroneSensor`]).
    pub frame: Rect,
    /// The shot's frame: the crop inside `frame`, or `frame` itself.
    pub shot_frame: Rect,
    /// Renders into `frame`.
    pub render: Projector,
    /// Projects into `shot_frame`.
    pub shot: Projector,
}

/// The largest rectangle of `aspect` centred in `area`, on whole pixels.
pub fn fit_aspect(area: Rect, aspect: f32, pixels_per_point: f32) -> Rect {
    let size = if area.width() / area.height() > aspect {
        Vec2::new(area.height() * aspect, area.height())
    } else {
        Vec2::new(area.width(), area.width() / aspect)
    };
    let snap = |x: f32| (x * pixels_per_point).round() / pixels_per_point;
    let rect = Rect::from_center_size(area.center(), size);
    Rect::from_min_max(
        egui::pos2(snap(rect.min.x), snap(rect.min.y)),
        egui::pos2(snap(rect.max.x), snap(rect.max.y)),
    )
}

/// Where and how the viewport draws in `area` with these settings, or `None` when the drone
/// camera has no defined basis.
pub fn view_frame(
    area: Rect,
    pixels_per_point: f32,
    input: &ViewInput,
    settings: &ViewSettings,
) -> Option<ViewFrame> {
    let intrinsics = &input.scene.camera;
    let aspect = intrinsics.aspect;
    let drone_camera = input.camera.filter(|_| settings.mode != ViewMode::Orbit);
    let Some(pose) = drone_camera else {
        let centre =
            (input.scene.subjects[0].position_m + input.scene.subjects[1].position_m) / 2.0;
        let frame = fit_aspect(area, area.aspect_ratio(), pixels_per_point);
        let projector = Projector::new(
            &settings.orbit.pose(&centre),
            f64::from(frame.aspect_ratio()),
        )?;
        return Some(ViewFrame {
            frame,
            shot_frame: frame,
            render: projector,
            shot: projector,
        });
    };
    let frame = fit_aspect(area, aspect as f32, pixels_per_point);
    let crop = Projector::new(pose, aspect)?;
    if settings.mode == ViewMode::DroneCrop {
        return Some(ViewFrame {
            frame,
            shot_frame: frame,
            render: crop,
            shot: crop,
        });
    }
    let sensor_pose = CameraPose {
        fov_rad: intrinsics.fov_max_rad.max(pose.fov_rad),
        ..*pose
    };
    let sensor = Projector::new(&sensor_pose, aspect)?;
    Some(ViewFrame {
        frame,
        shot_frame: overlay::crop_rect(frame, crop.tan_half_h, sensor.tan_half_h),
        render: sensor,
        shot: crop,
    })
}

/// The viewport's mode and layer controls.
pub fn controls(ui: &mut Ui, settings: &mut ViewSettings) {
    ui.horizontal(|ui| {
        ui.selectable_value(&mut settings.mode, ViewMode::DroneSensor, "Drone camera");
        ui.selectable_value(&mut settings.mode, ViewMode::DroneCrop, "Crop");
        ui.selectable_value(&mut settings.mode, ViewMode::Orbit, "Orbit");
        ui.separator();
        ui.menu_button("Layers", |ui| {
            let l = &mut settings.layers;
            ui.checkbox(&mut l.grid, "Ground grid");
            ui.checkbox(&mut l.spheres, "Safety spheres");
            ui.checkbox(&mut l.line_of_action, "Line of action");
            ui.checkbox(&mut l.paths, "Planned and flown paths");
            ui.checkbox(&mut l.geofence, "Geofence");
            ui.separator();
            let o = &mut settings.overlay;
            ui.checkbox(&mut o.thirds, "Rule of thirds");
            ui.checkbox(&mut o.crop, "Crop rectangle");
            ui.checkbox(&mut o.targets, "Shot target");
            ui.checkbox(&mut o.eyes, "Eye markers");
        });
    });
}

/// Draw the viewport into the rest of `ui`.
pub fn show(ui: &mut Ui, input: &ViewInput, settings: &mut ViewSettings) {
    let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::drag());
    let area = response.rect;
    if settings.mode == ViewMode::Orbit || input.camera.is_none() {
        let drag = response.drag_delta();
        let zoom = if response.hovered() {
            ui.input(|i| i.zoom_delta() * (i.smooth_scroll_delta.y / 300.0).exp())
        } else {
            1.0
        };
        settings.orbit.drag(
            f64::from(drag.x) * 0.01,
            f64::from(drag.y) * 0.01,
            f64::from(zoom),
        );
    }
    let ppp = ui.ctx().pixels_per_point();
    let Some(view) = view_frame(area, ppp, input, settings) else {
        painter.text(
            area.center(),
            egui::Align2::CENTER_CENTER,
            "the camera looks straight up or down: no view",
            egui::FontId::proportional(14.0),
            Color32::LIGHT_GRAY,
        );
        return;
    };
    let lists = scene::build(&scene::SceneInput {
        scene: input.scene,
        planned_m: input.planned_m,
        flown_m: input.flown_m,
        drone: input.drone,
        virtual_camera: input.virtual_camera,
        geofence: input.geofence,
        layers: settings.layers,
        viewer_m: view.render.look_from_m,
    });
    let size_px = [
        (view.frame.width() * ppp).round() as u32,
        (view.frame.height() * ppp).round() as u32,
    ];
    painter.add(
        gpu::ViewCallback {
            lists: Arc::new(lists),
            clip_from_world: camera::clip_matrix(&view.render),
            size_px,
            clear: BACKGROUND,
            // The crop and orbit views show the shot's whole frame: nothing is dimmed.
            keep: overlay::keep(&settings.overlay, view.frame, view.shot_frame),
        }
        .into_shape(view.frame),
    );
    let drone_view = settings.mode != ViewMode::Orbit && input.camera.is_some();
    if drone_view {
        overlay::draw(
            &painter,
            &settings.overlay,
            &overlay::OverlayInput {
                sensor_frame: view.frame,
                shot_frame: view.shot_frame,
                projector: &view.shot,
                scene: input.scene,
                target: input.target,
                colours: crate::console::map::SUBJECT_COLOURS,
            },
        );
    }
    let caption = match (settings.mode, input.camera) {
        (ViewMode::Orbit, _) => "orbit: drag to turn, scroll to zoom".to_string(),
        (_, None) => "no drone camera yet: orbit view".to_string(),
        (_, Some(pose)) => format!(
            "drone camera, {:.0}° of {:.0}° ({:.2}x crop)",
            pose.fov_rad.to_degrees(),
            input.scene.camera.fov_max_rad.to_degrees(),
            (0.5 * input.scene.camera.fov_max_rad).tan() / (0.5 * pose.fov_rad).tan()
        ),
    };
    painter.text(
        view.frame.left_top() + Vec2::new(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        caption,
        egui::FontId::proportional(12.0),
        Color32::from_gray(200),
    );
}
