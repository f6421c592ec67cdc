//! The 3D viewport rendered by wgpu on a software adapter (Mesa lavapipe or llvmpipe; CI installs
//! mesa-vulkan-drivers), headless through egui_kittest:
//! - the GPU's picture agrees with DESIGN section 3's projection: at the screen point where
//!   `Projector::project` puts each subject's eye point, the picture shows that subject's head in
//!   its colour, in the sensor view and in the crop view, at one sample per pixel (what a
//!   software rasteriser gets) and at four (what a GPU gets);
//! - what the shot's crop leaves out is dimmed, and the safety spheres tint the picture, seen
//!   from outside and from within a sphere;
//! - snapshots of the drone camera's view (with its overlay) and of the orbit view, compared with
//!   the stored images in `tests/snapshots/` with a tolerance (`UPDATE_SNAPSHOTS=1` rewrites
//!   them).
//!
//! The scene is fixed (the bundled duet, the close-apex shot composed from it, a planned move from
//! a fixed start), so the pictures do not depend on any clock.

use cinepilot::console::view3d::gpu::Rendering;
use cinepilot::console::view3d::{self, ViewInput, ViewMode, ViewSettings, scene::SUBJECT_RGBA};
use cinepilot::core::flight::VehicleProfile;
use cinepilot::core::geometry::Vec3;
use cinepilot::core::model::{CameraPose, Scene};
use cinepilot::core::plan::{PlanSettings, plan_move};
use cinepilot::core::projection::{Projector, ScreenPoint};
use cinepilot::core::shots::{ShotRequest, ShotType, compose, session_side};
use cinepilot::core::transition::solver::BlendWorkspace;
use cinepilot::files::{default_shots_path, default_vehicle_path, load_scene, load_shot_library};
use egui_kittest::wgpu::{WgpuTestRenderer, create_render_state, default_wgpu_setup};
use egui_kittest::{Harness, SnapshotOptions};

const SIZE: egui::Vec2 = egui::vec2(640.0, 360.0);

struct Fixture {
    scene: Scene,
    shot: CameraPose,
    target: ScreenPoint,
    planned_m: Vec<Vec3>,
    profile: VehicleProfile,
}

fn fixture() -> Fixture {
    let path = cinepilot::cli::bundled_scene_path();
    let scene = load_scene(&path).expect("the bundled scene");
    let library = load_shot_library(&default_shots_path()).expect("the shot library");
    let side = session_side(&scene).expect("a side");
    let shot = compose(
        &scene,
        &library,
        &ShotRequest {
            shot: ShotType::CloseApex,
            primary: None,
            side: Some(side),
        },
    )
    .expect("the close apex composes");
    let profile = cinepilot::files::load_vehicle(&default_vehicle_path()).expect("the Solo");
    let from = CameraPose {
        look_from_m: shot.pose.look_from_m + Vec3::new(6.0, -4.0, 2.0),
        ..shot.pose
    };
    let plan = plan_move(
        &scene,
        &from,
        &shot.pose,
        side,
        &profile,
        &PlanSettings::default(),
        &mut BlendWorkspace::default(),
    )
    .expect("a plan");
    Fixture {
        scene,
        shot: shot.pose,
        target: shot.framed_screen,
        planned_m: plan
            .trajectory
            .samples
            .iter()
            .map(|s| s.look_from_m)
            .collect(),
        profile,
    }
}

/// A harness that draws the viewport of `f` with `settings`, rendered by wgpu with
/// `samples` per pixel (`None`: as the adapter's rendering says).
fn harness_with(
    f: &Fixture,
    settings: ViewSettings,
    samples: Option<u32>,
) -> Harness<'_, ViewSettings> {
    let render_state = create_render_state(
        default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    match samples {
        None => {
            view3d::gpu::register(&render_state);
        }
        Some(samples) => {
            let info = render_state.adapter.get_info();
            let rendering = Rendering {
                samples,
                ..Rendering::new(&info.name, info.device_type)
            };
            view3d::gpu::install(&render_state, &rendering);
        }
    }
    let mut harness = Harness::builder()
        .with_size(SIZE)
        .renderer(WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(
            |ui, settings: &mut ViewSettings| {
                let input = ViewInput {
                    scene: &f.scene,
                    camera: Some(&f.shot),
                    target: Some(&f.target),
                    planned_m: &f.planned_m,
                    flown_m: &[],
                    drone: None,
                    virtual_camera: None,
                    geofence: Some(&f.profile.geofence),
                };
                egui::CentralPanel::default()
                    .frame(egui::Frame::NONE)
                    .show(ui, |ui| view3d::show(ui, &input, settings));
            },
            settings,
        );
    harness.run();
    harness
}

fn harness(f: &Fixture, settings: ViewSettings) -> Harness<'_, ViewSettings> {
    harness_with(f, settings, None)
}

/// How close `pixel` is to `colour` (an sRGB colour as the scene gives it, shaded by at most the
/// scene's light): the hue must match, whatever the shading.
fn same_hue(pixel: [u8; 4], colour: [f32; 4]) -> bool {
    let p = [pixel[0], pixel[1], pixel[2]].map(|c| f32::from(c) / 255.0);
    let norm = |v: [f32; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-6);
        v.map(|c| c / n)
    };
    let (a, b) = (norm(p), norm([colour[0], colour[1], colour[2]]));
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] > 0.98
}

/// The pixel (in the rendered image) at screen point `s` of the frame `frame`.
fn pixel_at(image: &image::RgbaImage, frame: egui::Rect, s: &ScreenPoint, ppp: f32) -> [u8; 4] {
    let x = (frame.left() + s.x as f32 * frame.width()) * ppp;
    let y = (frame.top() + s.y as f32 * frame.height()) * ppp;
    image.get_pixel(x as u32, y as u32).0
}

/// The viewport's input for the fixture's shot camera alone: its scene, nothing else drawn.
fn bare_input(f: &Fixture) -> ViewInput<'_> {
    ViewInput {
        scene: &f.scene,
        camera: Some(&f.shot),
        target: None,
        planned_m: &[],
        flown_m: &[],
        drone: None,
        virtual_camera: None,
        geofence: None,
    }
}

fn check_heads_where_projected(mode: ViewMode, samples: u32) {
    let f = fixture();
    let mut settings = ViewSettings {
        mode,
        ..ViewSettings::default()
    };
    // Nothing drawn over the heads but the scene itself.
    settings.overlay.eyes = false;
    settings.overlay.targets = false;
    settings.overlay.thirds = false;
    settings.layers.spheres = false;
    let mut h = harness_with(&f, settings, Some(samples));
    let image = h.render().expect("rendered");
    let ppp = h.ctx.pixels_per_point();
    let area = egui::Rect::from_min_size(egui::Pos2::ZERO, SIZE);
    let input = bare_input(&f);
    let view = view3d::view_frame(area, ppp, &input, &settings).expect("a view");
    let projector = view.render;
    for (subject, colour) in f.scene.subjects.iter().zip(SUBJECT_RGBA) {
        let s = projector.project(&subject.position_m).expect("in front");
        assert!(
            s.in_frame(),
            "{} projects out of the frame: {s:?}",
            subject.name
        );
        let pixel = pixel_at(&image, view.frame, &s, ppp);
        assert!(
            same_hue(pixel, colour),
            "{mode:?}, {samples} samples: at {}'s eye point {s:?} the picture is {pixel:?}, not its colour {colour:?}",
            subject.name
        );
        // And the DESIGN projection of the shot's own camera puts it at the same pixel.
        let shot_projector = Projector::new(&f.shot, f.scene.camera.aspect).expect("a basis");
        let t = shot_projector
            .project(&subject.position_m)
            .expect("in front");
        let on_shot = pixel_at(&image, view.shot_frame, &t, ppp);
        assert!(
            same_hue(on_shot, colour),
            "{mode:?}: shot frame pixel {on_shot:?}"
        );
    }
    // Off the subjects, above the horizon, the picture is the background.
    let sky = pixel_at(
        &image,
        view.frame,
        &ScreenPoint {
            x: 0.02,
            y: 0.06,
            depth_m: 1.0,
        },
        ppp,
    );
    assert!(!same_hue(sky, SUBJECT_RGBA[0]) && !same_hue(sky, SUBJECT_RGBA[1]));
}

#[test]
fn the_gpu_draws_each_head_where_design_section_3_projects_it_on_the_sensor() {
    check_heads_where_projected(ViewMode::DroneSensor, 1);
    check_heads_where_projected(ViewMode::DroneSensor, 4);
}

#[test]
fn the_gpu_draws_each_head_where_design_section_3_projects_it_in_the_crop() {
    check_heads_where_projected(ViewMode::DroneCrop, 1);
    check_heads_where_projected(ViewMode::DroneCrop, 4);
}

/// The sensor view of the fixture with `edit` applied to its settings (nothing drawn over the
/// picture), its frames, and the pixel-per-point scale.
fn sensor_view(
    f: &Fixture,
    edit: impl FnOnce(&mut ViewSettings),
) -> (image::RgbaImage, view3d::ViewFrame, f32) {
    let mut settings = ViewSettings::default();
    settings.overlay.eyes = false;
    settings.overlay.targets = false;
    settings.overlay.thirds = false;
    edit(&mut settings);
    let mut h = harness(f, settings);
    let image = h.render().expect("rendered");
    let ppp = h.ctx.pixels_per_point();
    let input = bare_input(f);
    let area = egui::Rect::from_min_size(egui::Pos2::ZERO, SIZE);
    let view = view3d::view_frame(area, ppp, &input, &settings).expect("a view");
    (image, view, ppp)
}

fn luma(p: [u8; 4]) -> f32 {
    0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])
}

#[test]
fn what_the_crop_leaves_out_is_dimmed() {
    // The fixture's camera at 70% of its field of view: a crop of the sensor.
    let mut f = fixture();
    f.shot.fov_rad *= 0.7;
    let (shown, view, ppp) = sensor_view(&f, |_| {});
    let (hidden, _, _) = sensor_view(&f, |s| s.overlay.crop = false);
    assert!(
        view.shot_frame.width() < view.frame.width() - 4.0,
        "the fixture's shot is cropped"
    );
    // Halfway between the crop's edge and the frame's, at mid-height and near the top.
    let inset = (view.shot_frame.left() - view.frame.left()) / 2.0;
    let x = ((view.frame.left() + inset) * ppp) as u32;
    for y in [view.frame.center().y, view.frame.top() + 0.3 * inset] {
        let y = (y * ppp) as u32;
        let (dim, full) = (shown.get_pixel(x, y).0, hidden.get_pixel(x, y).0);
        let ratio = luma(dim) / luma(full).max(1.0);
        assert!(
            luma(full) > 10.0 && (0.45..0.7).contains(&ratio),
            "outside the crop at ({x}, {y}): {dim:?} dimmed, {full:?} not ({ratio:.2})"
        );
    }
    // Inside the crop nothing changes.
    let c = view.shot_frame.center();
    let (x, y) = (
        (c.x * ppp) as u32,
        ((c.y - 0.4 * view.shot_frame.height()) * ppp) as u32,
    );
    assert_eq!(shown.get_pixel(x, y), hidden.get_pixel(x, y));
}

#[test]
fn the_safety_spheres_tint_the_picture_from_outside_and_from_within() {
    let f = fixture();
    let sky = ScreenPoint {
        x: 0.5,
        y: 0.08,
        depth_m: 1.0,
    };
    // The close apex puts the camera just outside the spheres: its tint covers nearly all of the
    // frame, sky included. Backed off 20 m, the camera sees the spheres whole, from outside,
    // and the sky above them is clear.
    let far = Fixture {
        shot: CameraPose {
            look_from_m: f.shot.look_from_m
                + (f.shot.look_from_m - f.shot.look_at_m).normalize() * 20.0,
            ..f.shot
        },
        ..fixture()
    };
    // Inside the first subject's sphere, looking away from the second: only the sphere around
    // the camera can tint the sky (its inner side, as the back faces of the spheres seen from
    // outside are culled).
    let (a, b) = (
        f.scene.subjects[0].position_m,
        f.scene.subjects[1].position_m,
    );
    let away = (a - b).normalize();
    let inside = Fixture {
        shot: CameraPose {
            look_from_m: a + away * (0.5 * f.scene.subjects[0].d_min_m),
            look_at_m: a + away * (2.0 * f.scene.subjects[0].d_min_m),
            ..f.shot
        },
        ..fixture()
    };
    for (fixture, tinted_sky) in [(&f, true), (&inside, true), (&far, false)] {
        let (with, view, ppp) = sensor_view(fixture, |_| {});
        let (without, _, _) = sensor_view(fixture, |s| s.layers.spheres = false);
        let (a, b) = (
            pixel_at(&with, view.frame, &sky, ppp),
            pixel_at(&without, view.frame, &sky, ppp),
        );
        assert_eq!(
            a != b,
            tinted_sky,
            "the sky: {a:?} with spheres, {b:?} without"
        );
        // Beside each head, inside its sphere's outline: tinted either way.
        for subject in &fixture.scene.subjects {
            let beside = subject.position_m + view.render.basis.right * (0.5 * subject.d_min_m);
            if let Some(s) = view.render.project(&beside).filter(|s| s.in_frame()) {
                let (a, b) = (
                    pixel_at(&with, view.frame, &s, ppp),
                    pixel_at(&without, view.frame, &s, ppp),
                );
                assert_ne!(a, b, "{}'s sphere is not drawn at {s:?}", subject.name);
            }
        }
    }
}

/// Per-pixel colour tolerance (kittest's YIQ distance) and how many pixels may pass it: the
/// software rasterisers of different Mesa versions differ on the odd line pixel.
fn options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(2.0).max_failed_pixels(400)
}

#[test]
fn the_drone_camera_view_matches_its_snapshot() {
    let f = fixture();
    let mut h = harness(&f, ViewSettings::default());
    h.snapshot_options("viewport-drone-camera", &options());
}

#[test]
fn the_orbit_view_matches_its_snapshot() {
    let f = fixture();
    let settings = ViewSettings {
        mode: ViewMode::Orbit,
        ..ViewSettings::default()
    };
    let mut h = harness(&f, settings);
    h.snapshot_options("viewport-orbit", &options());
}
