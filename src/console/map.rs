//! The top-down map: the subjects with their safety spheres and gaze, the line of action and
//! the session's side of it, the drone and its frustum, the previewed move's two basis paths (dashed, in the subjects'
//! colours) and its blended path, the flown path and the geofence, north up, fitted to the
//! view.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};

use crate::core::flight::VehicleProfile;
use crate::core::geometry::Vec3;
use crate::core::timing::TrajectorySample;
use crate::director::Snapshot;

/// Colours per subject, in scene order.
pub const SUBJECT_COLOURS: [Color32; 2] = [
    Color32::from_rgb(230, 120, 60),
    Color32::from_rgb(70, 150, 230),
];
const PREVIEW: Color32 = Color32::from_rgb(250, 220, 80);
const FLOWN: Color32 = Color32::from_rgb(120, 220, 120);
const DRONE: Color32 = Color32::WHITE;
const FENCE: Color32 = Color32::from_rgb(230, 64, 50);
const SIDE: Color32 = Color32::from_rgb(200, 200, 200);
/// Length of the frustum's edges on the map, metres.
const FRUSTUM_M: f64 = 6.0;
/// Points per basis path drawn.
const BASIS_STEPS: usize = 64;

/// World (east, north) metres to the screen, north up.
struct Frame {
    centre_m: (f64, f64),
    px_per_m: f32,
    rect: Rect,
}

impl Frame {
    fn fit(rect: Rect, points: &[Vec3]) -> Frame {
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for p in points {
            lo = (lo.0.min(p.x), lo.1.min(p.y));
            hi = (hi.0.max(p.x), hi.1.max(p.y));
        }
        let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(10.0) * 1.2;
        Frame {
            centre_m: ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0),
            px_per_m: (rect.width().min(rect.height()) / span as f32).max(0.1),
            rect,
        }
    }

    fn to_screen(&self, p: &Vec3) -> Pos2 {
        let c = self.rect.center();
        Pos2::new(
            c.x + ((p.x - self.centre_m.0) as f32) * self.px_per_m,
            c.y - ((p.y - self.centre_m.1) as f32) * self.px_per_m,
        )
    }
}

/// Draw the map into the rest of `ui`; `scrubbed` is the preview's virtual camera at the
/// timeline's time.
pub fn draw(
    ui: &mut Ui,
    snapshot: &Snapshot,
    scrubbed: Option<&TrajectorySample>,
    profile: &VehicleProfile,
) {
    let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::hover());
    let rect = response.rect;
    let subjects = &snapshot.scene.subjects;
    let mut points: Vec<Vec3> = subjects
        .iter()
        .flat_map(|s| {
            let r = s.d_min_m;
            [
                s.position_m + Vec3::new(r, r, 0.0),
                s.position_m - Vec3::new(r, r, 0.0),
            ]
        })
        .collect();
    if let Some(c) = &snapshot.camera {
        points.push(c.look_from_m);
    }
    if let Some(p) = &snapshot.preview {
        points.extend(p.plan.trajectory.samples.iter().map(|s| s.look_from_m));
    }
    let frame = Frame::fit(rect, &points);
    // A 5 m grid.
    let grid = Stroke::new(1.0, Color32::from_gray(45));
    let step_px = 5.0 * frame.px_per_m;
    if step_px > 4.0 {
        let origin = frame.to_screen(&Vec3::zeros());
        let mut x = origin.x - ((origin.x - rect.left()) / step_px).floor() * step_px;
        while x < rect.right() {
            painter.line_segment(
                [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
                grid,
            );
            x += step_px;
        }
        let mut y = origin.y - ((origin.y - rect.top()) / step_px).floor() * step_px;
        while y < rect.bottom() {
            painter.line_segment(
                [Pos2::new(rect.left(), y), Pos2::new(rect.right(), y)],
                grid,
            );
            y += step_px;
        }
    }
    // The line of action through the subjects, drawn well past them.
    let (a, b) = (subjects[0].position_m, subjects[1].position_m);
    let along = (b - a).normalize() * 100.0;
    painter.line_segment(
        [frame.to_screen(&(a - along)), frame.to_screen(&(b + along))],
        Stroke::new(1.0, Color32::from_gray(110)),
    );
    for (subject, colour) in subjects.iter().zip(SUBJECT_COLOURS) {
        let centre = frame.to_screen(&subject.position_m);
        let radius = subject.d_min_m as f32 * frame.px_per_m;
        // Outlined, not filled: a filled disc is the costliest thing on the map for a
        // software rasteriser.
        painter.circle_stroke(centre, radius, Stroke::new(2.0, colour));
        painter.circle_filled(centre, 4.0, colour);
        let gaze = Vec2::new(subject.gaze.x as f32, -subject.gaze.y as f32) * 18.0;
        painter.arrow(centre, gaze, Stroke::new(2.0, colour));
        painter.text(
            centre + Vec2::new(6.0, 6.0),
            egui::Align2::LEFT_TOP,
            &subject.name,
            egui::FontId::proportional(13.0),
            colour,
        );
    }
    // The geofence: its horizontal circle around the base station.
    let fence = &profile.geofence;
    painter.circle_stroke(
        frame.to_screen(&Vec3::zeros()),
        fence.max_distance_m as f32 * frame.px_per_m,
        Stroke::new(1.5, FENCE),
    );
    if let Some(preview) = &snapshot.preview {
        let line: Vec<Pos2> = preview
            .plan
            .trajectory
            .samples
            .iter()
            .map(|s| frame.to_screen(&s.look_from_m))
            .collect();
        painter.add(egui::Shape::line(line, Stroke::new(2.0, PREVIEW)));
        // The paper's blending figure, live: both basis paths over the blend between them.
        let paths = preview.plan.problem.basis();
        for (basis, colour) in [
            (&paths.a, SUBJECT_COLOURS[0]),
            (&paths.b, SUBJECT_COLOURS[1]),
        ] {
            let line: Vec<Pos2> = (0..=BASIS_STEPS)
                .map(|k| frame.to_screen(&basis.at(k as f64 / BASIS_STEPS as f64)))
                .collect();
            painter.add(egui::Shape::dashed_line(
                &line,
                Stroke::new(1.2, colour.gamma_multiply(0.8)),
                6.0,
                4.0,
            ));
        }
    }
    if snapshot.flown_m.len() > 1 {
        let line: Vec<Pos2> = snapshot
            .flown_m
            .iter()
            .map(|p| frame.to_screen(p))
            .collect();
        painter.add(egui::Shape::line(line, Stroke::new(2.0, FLOWN)));
    }
    if let Some(s) = scrubbed {
        let at = frame.to_screen(&s.look_from_m);
        let view = s.look_at_m - s.look_from_m;
        let dir = Vec2::new(view.x as f32, -view.y as f32).normalized() * 30.0;
        painter.arrow(at, dir, Stroke::new(1.5, PREVIEW));
        painter.circle_stroke(at, 6.0, Stroke::new(2.0, PREVIEW));
    }
    if let Some(camera) = &snapshot.camera {
        let at = frame.to_screen(&camera.look_from_m);
        // The frustum's horizontal edges, FRUSTUM_M long.
        let view = camera.look_at_m - camera.look_from_m;
        let yaw = view.y.atan2(view.x);
        for edge in [-0.5, 0.5] {
            let a = yaw + edge * camera.fov_rad;
            let tip = camera.look_from_m + Vec3::new(a.cos(), a.sin(), 0.0) * FRUSTUM_M;
            painter.line_segment([at, frame.to_screen(&tip)], Stroke::new(1.0, DRONE));
        }
        painter.circle_filled(at, 5.0, DRONE);
    }
    // The session's side of the line of action: an arrow along its normal, from between the
    // subjects.
    if let (Some(side), Some(line)) = (
        snapshot.side,
        crate::core::geometry::LineOfAction::through(&a, &b),
    ) {
        let mid = frame.to_screen(&((a + b) / 2.0));
        let n = line.normal_into(side);
        let arrow = Vec2::new(n.x as f32, -n.y as f32) * 40.0;
        painter.arrow(mid, arrow, Stroke::new(1.5, SIDE));
        painter.text(
            mid + arrow * 1.15,
            egui::Align2::CENTER_CENTER,
            format!("side {:+}", side.as_i8()),
            egui::FontId::proportional(12.0),
            SIDE,
        );
    }
}
