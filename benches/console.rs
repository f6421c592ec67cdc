//! The console's per-frame work on the CPU (issue 6; target well under 16 ms):
//! - `view3d_scene`: the 3D viewport's draw lists (grid, subjects, spheres, line of action,
//!   geofence, a previewed move of 25 Hz samples, a flown path of 1,000 points, two drones);
//! - `console_frame`: one whole console frame at 1280x720 with a preview showing, headless:
//!   egui's layout of every panel, the plots, the map and the viewport's draw lists, and egui's
//!   tessellation into triangles. What the GPU then does is not in it (the README gives the
//!   frame rate measured in the window).
//!
//! The console runs on the built-in simulated field (loopback), as `cargo run --release` does.

use std::time::{Duration, Instant};

use cinepilot::console::ConsoleApp;
use cinepilot::console::view3d::scene::{Layers, SceneInput, build};
use cinepilot::core::geometry::Vec3;
use cinepilot::core::model::CameraPose;
use cinepilot::core::plan::{PlanSettings, plan_move};
use cinepilot::core::shots::{ShotRequest, ShotType, compose, session_side};
use cinepilot::core::transition::solver::BlendWorkspace;
use cinepilot::director::{Director, DirectorConfig, FlightState};
use cinepilot::files::{default_shots_path, default_vehicle_path, load_scene, load_shot_library};
use criterion::{Criterion, criterion_group, criterion_main};

fn config() -> DirectorConfig {
    DirectorConfig {
        scene: load_scene(&cinepilot::cli::bundled_scene_path()).expect("the bundled scene"),
        library: load_shot_library(&default_shots_path()).expect("the shot library"),
        profile: cinepilot::files::load_vehicle(&default_vehicle_path()).expect("the Solo"),
        tlog_dir: std::env::temp_dir().join("cinepilot-bench-console"),
        record: None,
    }
}

fn bench_scene(c: &mut Criterion) {
    let config = config();
    let scene = &config.scene;
    let side = session_side(scene).expect("a side");
    let shot = |shot: ShotType, primary: Option<usize>| {
        compose(
            scene,
            &config.library,
            &ShotRequest {
                shot,
                primary,
                side: Some(side),
            },
        )
        .expect("composes")
        .pose
    };
    let (from, to) = (
        shot(ShotType::Apex, None),
        shot(ShotType::External, Some(0)),
    );
    let plan = plan_move(
        scene,
        &from,
        &to,
        side,
        &config.profile,
        &PlanSettings::default(),
        &mut BlendWorkspace::default(),
    )
    .expect("a plan");
    let planned: Vec<Vec3> = plan
        .trajectory
        .samples
        .iter()
        .map(|s| s.look_from_m)
        .collect();
    let flown: Vec<Vec3> = (0..1000)
        .map(|k| planned[k * (planned.len() - 1) / 999] + Vec3::new(0.02, 0.0, 0.0))
        .collect();
    let virtual_camera: CameraPose = plan.trajectory.samples[planned.len() / 2].pose();
    let input = SceneInput {
        scene,
        planned_m: &planned,
        flown_m: &flown,
        drone: Some(&from),
        virtual_camera: Some(&virtual_camera),
        geofence: Some(&config.profile.geofence),
        layers: Layers::default(),
        viewer_m: virtual_camera.look_from_m,
    };
    let lists = build(&input);
    eprintln!(
        "view3d_scene: {} solid, {} line and {} translucent vertices",
        lists.solids.len(),
        lists.lines.len(),
        lists.translucent.len()
    );
    c.bench_function("view3d_scene", |b| b.iter(|| build(&input)));
}

/// One headless console frame at 1280x720.
fn frame(ctx: &egui::Context, app: &mut ConsoleApp, time_s: f64) -> usize {
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1280.0, 720.0),
        )),
        time: Some(time_s),
        ..Default::default()
    };
    let mut output = ctx.run_ui(input, |ui| app.show(ui));
    output.textures_delta.clear();
    ctx.tessellate(output.shapes, output.pixels_per_point).len()
}

fn bench_console_frame(c: &mut Criterion) {
    let director = Director::start_simulated(config()).expect("the simulated field");
    let ctx = egui::Context::default();
    let mut app = ConsoleApp::new(director);
    let started = Instant::now();
    // Connect, compose, and preview the external shot of the first subject.
    let mut time_s = 0.0;
    while app.director().snapshot().flight != FlightState::Idle
        || !app
            .director()
            .snapshot()
            .shots
            .iter()
            .any(|s| s.pose.is_ok())
    {
        assert!(started.elapsed() < Duration::from_secs(30), "no field");
        time_s += 0.05;
        frame(&ctx, &mut app, time_s);
        std::thread::sleep(Duration::from_millis(20));
    }
    app.director().preview(4);
    while app.director().snapshot().preview.is_none() {
        assert!(started.elapsed() < Duration::from_secs(40), "no preview");
        time_s += 0.05;
        frame(&ctx, &mut app, time_s);
        std::thread::sleep(Duration::from_millis(20));
    }
    let meshes = frame(&ctx, &mut app, time_s);
    eprintln!("console_frame: {meshes} clipped meshes per frame");
    c.bench_function("console_frame", |b| {
        b.iter(|| {
            time_s += 1.0 / 60.0;
            frame(&ctx, &mut app, time_s)
        })
    });
}

criterion_group! {
    name = benches;
    // No plots: plotters finds no system font on a bare machine.
    config = Criterion::default().without_plots();
    targets = bench_scene, bench_console_frame
}
criterion_main!(benches);
