//! The director console driven through egui_kittest, on the built-in simulated field (the
//! simulated Solo and a simulated Piksi per subject, over real MAVLink and SBP on 127.0.0.1):
//! a shot button and its shortcut produce a preview, a shot that cannot be composed says why
//! (and previews nothing), take-off waits for its confirmation, Enter flies the preview (the vehicle moves), and
//! Space during the transition puts the vehicle into BRAKE, where it holds; and a console
//! started on a field configuration (real SBP from simulated Piksis standing elsewhere than the
//! scene says) composes around where the trackers are, and names a bad configuration.

#[path = "support/standing_piksi.rs"]
mod standing_piksi;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::console::ConsoleApp;
use cinepilot::core::geometry::Vec3;
use cinepilot::director::{Director, DirectorConfig, FlightState};
use cinepilot::files::{default_shots_path, default_vehicle_path, load_scene, load_shot_library};
use cinepilot::link::CopterMode;
use egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

fn console(name: &str) -> (ConsoleApp, temp_dir::TempDir) {
    console_of(name, "dance-duet.toml")
}

/// A console on the simulated field of the bundled scene `scene`.
fn console_of(name: &str, scene: &str) -> (ConsoleApp, temp_dir::TempDir) {
    let dir = temp_dir::TempDir::new("console", name);
    let config = config_of(scene, &dir);
    let director = Director::start_simulated(config).expect("the simulated field starts");
    (ConsoleApp::new(director), dir)
}

/// The director's configuration for the bundled scene `scene`, its tlogs in `dir`.
fn config_of(scene: &str, dir: &temp_dir::TempDir) -> DirectorConfig {
    let scene_path = cinepilot::cli::bundled_scene_path().with_file_name(scene);
    DirectorConfig {
        scene: load_scene(&scene_path).expect("the bundled scene"),
        library: load_shot_library(&default_shots_path()).expect("the shot library"),
        profile: cinepilot::files::load_vehicle(&default_vehicle_path()).expect("the Solo"),
        tlog_dir: dir.0.join("tlogs"),
    }
}

fn harness(app: ConsoleApp) -> Harness<'static, ConsoleApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_ui_state(|ui, app: &mut ConsoleApp| app.show(ui), app)
}

/// Step the UI (in real time: the director works on its own threads) until `done`.
fn step_until(
    harness: &mut Harness<'_, ConsoleApp>,
    within: Duration,
    what: &str,
    mut done: impl FnMut(&ConsoleApp) -> bool,
) {
    let started = Instant::now();
    while !done(harness.state()) {
        assert!(
            started.elapsed() < within,
            "{what}: not within {within:?}; log {:#?}",
            harness.state().director().snapshot().log
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.step();
}

/// The vehicle's camera position as the console last saw it.
fn camera_m(harness: &Harness<'_, ConsoleApp>) -> cinepilot::core::geometry::Vec3 {
    let snapshot = harness.state().director().snapshot();
    snapshot.camera.expect("the vehicle's pose").look_from_m
}

/// Connected, and every shot of the duet composed from the tracked subjects.
fn ready(harness: &mut Harness<'_, ConsoleApp>) {
    step_until(harness, Duration::from_secs(30), "shots composed", |app| {
        let s = app.director().snapshot();
        s.flight == FlightState::Idle
            && s.camera.is_some()
            && s.shots.iter().any(|o| o.pose.is_ok())
    });
}

#[test]
fn a_shot_button_and_its_shortcut_produce_a_preview() {
    let (app, _dir) = console("preview");
    let mut harness = harness(app);
    ready(&mut harness);
    harness.get_by_label("1  apex").click();
    step_until(
        &mut harness,
        Duration::from_secs(10),
        "apex preview",
        |app| {
            app.director()
                .snapshot()
                .preview
                .as_ref()
                .is_some_and(|p| p.label == "apex")
        },
    );
    harness.get_by_label("Fly  (Enter)");
    harness.get_by_label_contains("Preview: apex");
    // The timeline plays the preview: the scrubber moves on.
    // (The preview panel sizes itself over a frame or two before its buttons stay put.)
    harness.run_steps(3);
    harness.get_by_label("Play").click();
    harness.run_steps(2);
    harness.get_by_label("Pause");
    // The shortcut for the second shot previews it too.
    let second = harness.state().director().snapshot().shots[1].label.clone();
    harness.key_press(Key::Num2);
    step_until(
        &mut harness,
        Duration::from_secs(10),
        "shortcut preview",
        |app| {
            app.director()
                .snapshot()
                .preview
                .as_ref()
                .is_some_and(|p| p.label == second)
        },
    );
    let preview = harness
        .state()
        .director()
        .snapshot()
        .preview
        .clone()
        .expect("a preview");
    assert!(preview.plan.trajectory.timing.duration_s > 0.0);
    assert!(preview.plan.blend.min_clearance_m >= 0.0);
}

#[test]
fn a_shot_that_cannot_be_composed_says_why() {
    // In the selfie pair, the external shots cannot be composed (the two screen targets are
    // further apart than any camera can put them).
    let (app, _dir) = console_of("disabled", "selfie-pair.toml");
    let mut harness = harness(app);
    ready(&mut harness);
    let snapshot = harness.state().director().snapshot();
    let (index, option) = snapshot
        .shots
        .iter()
        .enumerate()
        .find(|(_, o)| o.pose.is_err())
        .expect("a shot that cannot be composed");
    let reason = option.pose.clone().unwrap_err();
    assert!(reason.starts_with("cannot compose external"), "{reason}");
    let button = format!("{}  {}", index + 1, option.label);
    harness.get_by_label(&button).hover();
    // The tooltip shows once the pointer has rested a moment.
    harness.run_steps(90);
    harness.get_by_label_contains("cannot compose external");
    // Clicking it previews nothing.
    harness.get_by_label(&button).click();
    harness.run_steps(5);
    std::thread::sleep(Duration::from_millis(300));
    harness.step();
    assert!(harness.state().director().snapshot().preview.is_none());
}

#[test]
fn enter_flies_the_preview_and_space_holds_in_brake() {
    let (app, _dir) = console("fly");
    let mut harness = harness(app);
    ready(&mut harness);
    // Take-off waits for its confirmation.
    harness.get_by_label("Take off…").click();
    // (A window takes a frame to size itself before it shows.)
    harness.run_steps(3);
    assert_eq!(
        harness.state().director().session().state().mode(),
        Some(CopterMode::Stabilize),
        "nothing happens before the confirmation"
    );
    harness.get_by_label("Confirm take off").click();
    step_until(&mut harness, Duration::from_secs(60), "airborne", |app| {
        let s = app.director().snapshot();
        let up = s.camera.as_ref().is_some_and(|c| c.look_from_m.z > 2.5);
        up && s.flight == FlightState::Idle
    });
    // The drone is seen through the tracking path too: its onboard Piksi agrees with the
    // vehicle's own position to within a few centimetres (RTK noise, antenna offset, lag).
    let tracked = harness
        .state()
        .director()
        .trackers()
        .into_iter()
        .find(|t| t.name == cinepilot::director::field::DRONE_TRACKER)
        .and_then(|t| t.state.clone())
        .expect("the drone's tracker has a state");
    let gap_m = (tracked.position_m - camera_m(&harness)).norm();
    assert!(
        gap_m < 0.3,
        "tracked drone {gap_m} m from the vehicle's report"
    );
    harness.get_by_label("1  apex").click();
    step_until(
        &mut harness,
        Duration::from_secs(10),
        "apex preview",
        |app| app.director().snapshot().preview.is_some(),
    );
    let start = camera_m(&harness);
    harness.key_press(Key::Enter);
    step_until(&mut harness, Duration::from_secs(10), "moving", |app| {
        let s = app.director().snapshot();
        let moved = s
            .camera
            .as_ref()
            .is_some_and(|c| (c.look_from_m - start).norm() > 0.5);
        moved && matches!(s.flight, FlightState::Flying { .. })
    });
    harness.key_press(Key::Space);
    step_until(
        &mut harness,
        Duration::from_secs(5),
        "BRAKE confirmed",
        |app| {
            matches!(
                app.director().snapshot().flight,
                FlightState::Holding {
                    confirmed_ms: Some(_)
                }
            )
        },
    );
    assert_eq!(
        harness.state().director().session().state().mode(),
        Some(CopterMode::Brake)
    );
    harness.get_by_label_contains("HOLDING");
    // It holds: after settling, it stays within 10 cm for a second. (BRAKE stops a climb or a
    // descent over a few seconds, as ArduCopter's vertical shaping does: see the README.)
    std::thread::sleep(Duration::from_secs(6));
    harness.step();
    let held = camera_m(&harness);
    std::thread::sleep(Duration::from_secs(1));
    harness.step();
    std::thread::sleep(Duration::from_millis(300));
    harness.step();
    let now = camera_m(&harness);
    assert!(
        (now - held).norm() < 0.1,
        "drifted {} m: {held:?} -> {now:?}",
        (now - held).norm()
    );
}

/// The console on a field configuration (`--config`): the subjects are where their trackers
/// say, not where the scene puts them, and the simulated Solo flies among them.
#[test]
fn a_console_on_a_field_configuration_composes_around_the_trackers() {
    use cinepilot::console::settings::Endpoints;
    // 3 m east and 2 m north of where the scene stands them.
    let (_ana, ana_port) = standing_piksi::standing_piksi(1101, Vec3::new(3.0, 2.0, 0.0), 0.35);
    let (_leo, leo_port) = standing_piksi::standing_piksi(1102, Vec3::new(4.3, 2.0, 0.0), 2.79);
    let dir = temp_dir::TempDir::new("console", "field");
    let field = dir.write(
        "field.toml",
        &standing_piksi::field_toml(&[("Ana", 1101, ana_port), ("Leo", 1102, leo_port)]),
    );
    let config = config_of("dance-duet.toml", &dir);
    let scene_ana = config.scene.subjects[0].position_m;
    // A configuration that is not there is an error naming it.
    let missing = Endpoints {
        field_config: dir.0.join("nope.toml").display().to_string(),
        vehicle: String::new(),
    };
    let e = cinepilot::console::connect(config.clone(), &missing)
        .err()
        .expect("no such file");
    assert!(e.contains("nope.toml"), "{e}");
    let endpoints = Endpoints {
        field_config: field.display().to_string(),
        vehicle: String::new(),
    };
    let director = cinepilot::console::connect(config, &endpoints).expect("connects");
    let app = ConsoleApp::new(director).connected_to(endpoints);
    let mut harness = harness(app);
    ready(&mut harness);
    harness.get_by_label_contains("field.toml");
    let snapshot = harness.state().director().snapshot();
    let ana = snapshot.scene.subjects[0].position_m;
    let horizontal = |v: Vec3| (v.x * v.x + v.y * v.y).sqrt();
    assert!(
        horizontal(ana - Vec3::new(3.0, 2.0, 0.0)) < 0.3,
        "Ana is tracked at {ana:?}"
    );
    assert!(horizontal(ana - scene_ana) > 2.0);
    // A shot composed around the tracked subjects previews from the simulated Solo.
    harness.key_press(Key::Num1);
    step_until(&mut harness, Duration::from_secs(10), "preview", |app| {
        app.director().snapshot().preview.is_some()
    });
}
