//! The director console driven through egui_kittest, on the built-in simulated field (the
//! simulated Solo and a simulated Piksi per subject, over real MAVLink and SBP on 127.0.0.1):
//! a shot button and its shortcut produce a preview, a shot that cannot be composed says why
//! (and previews nothing), take-off waits for its confirmation, Enter flies the preview (the vehicle moves), and
//! Space during the transition puts the vehicle into BRAKE, where it holds; and a console
//! started on a field configuration (real SBP from simulated Piksis standing elsewhere than the
//! scene says) composes around where the trackers are, and names a bad configuration. Also
//! (issue 14): Play plays a preview at real frame intervals to its end, from where it was
//! scrubbed to; on the ground at start-up the drone camera shows the subjects from the take-off
//! height; and a repositioning preview is shorter than the filmed one where the cinematic rates
//! bind, keeping the vehicle's limits and every sphere.

#[path = "support/standing_piksi.rs"]
mod standing_piksi;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::console::{ConsoleApp, ViewSource};
use cinepilot::core::flight::{Limit, MovePace, limit_usage};
use cinepilot::core::geometry::Vec3;
use cinepilot::core::projection::Projector;
use cinepilot::core::transition::blend::BlendSubject;
use cinepilot::director::{Director, DirectorConfig, FLIGHT_MARGIN_M, FlightState, Preview};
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
        record: None,
    }
}

fn harness(app: ConsoleApp) -> Harness<'static, ConsoleApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_ui_state(|ui, app: &mut ConsoleApp| app.show(ui), app)
}

/// A frame interval at 60 fps or so, seconds: what a display gives the console.
const FRAME_S: f32 = 0.016;

/// A harness whose every step is one real frame interval ([`FRAME_S`]) later.
fn harness_at_frame_rate(app: ConsoleApp) -> Harness<'static, ConsoleApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .with_step_dt(FRAME_S)
        .build_ui_state(|ui, app: &mut ConsoleApp| app.show(ui), app)
}

/// The current preview, once it is the one labelled `label` (and paced `pace`).
fn preview_of(
    harness: &mut Harness<'_, ConsoleApp>,
    label: &str,
    pace: MovePace,
) -> std::sync::Arc<Preview> {
    step_until(harness, Duration::from_secs(20), label, |app| {
        app.director()
            .snapshot()
            .preview
            .as_ref()
            .is_some_and(|p| p.label == label && p.pace == pace)
    });
    harness
        .state()
        .director()
        .snapshot()
        .preview
        .clone()
        .expect("a preview")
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

#[test]
fn play_plays_the_preview_at_real_frame_intervals_to_its_end_and_from_a_scrub() {
    let (app, _dir) = console("play");
    let mut harness = harness_at_frame_rate(app);
    ready(&mut harness);
    harness.get_by_label("1  apex").click();
    let preview = preview_of(&mut harness, "apex", MovePace::Filmed);
    let duration_s = preview.plan.trajectory.timing.duration_s;
    assert!(duration_s > 3.0, "a preview of {duration_s} s");
    harness.run_steps(3);
    harness.get_by_label("Play").click();
    harness.step();
    let started = harness.state().timeline();
    assert!(started.playing);
    // Each frame advances the time by the frame's interval: ten frames, ten intervals.
    harness.run_steps(10);
    let t_s = harness.state().timeline().t_s;
    let expected_s = started.t_s + 10.0 * f64::from(FRAME_S);
    assert!(
        (t_s - expected_s).abs() < 1e-4,
        "after 10 frames of {FRAME_S} s the time is {t_s} s, not {expected_s} s"
    );
    // A playing preview is an animation: the console asks to be drawn again at once, so that
    // each frame's interval is the time that passed.
    let delay = harness.output().viewport_output[&egui::ViewportId::ROOT].repaint_delay;
    assert_eq!(delay, Duration::ZERO, "while playing");
    assert_eq!(
        harness.state().current_drone_view().map(|v| v.source),
        Some(ViewSource::Preview)
    );
    // It plays on to the end, and stops there.
    let frames = (duration_s / f64::from(FRAME_S)).ceil() as usize + 10;
    for _ in 0..frames {
        if !harness.state().timeline().playing {
            break;
        }
        harness.step();
    }
    let end = harness.state().timeline();
    assert!(!end.playing, "still playing after {frames} frames: {end:?}");
    assert_eq!(end.t_s, duration_s);
    harness.step();
    harness.get_by_label("Play");
    // Scrubbed to 2.3 s, Play plays on from there.
    let slider = harness.get_by_role_and_label(egui::accesskit::Role::Slider, "s");
    slider.set_value_accesskit(2.3);
    harness.step();
    let scrubbed = harness.state().timeline();
    assert!(
        (scrubbed.t_s - 2.3).abs() < 1e-9 && !scrubbed.playing,
        "{scrubbed:?}"
    );
    harness.get_by_label("Play").click();
    harness.step();
    harness.run_steps(10);
    let t_s = harness.state().timeline().t_s;
    assert!(
        t_s > 2.3 + 9.0 * f64::from(FRAME_S) && t_s < 2.3 + 12.0 * f64::from(FRAME_S),
        "played from the scrub to {t_s} s"
    );
}

#[test]
fn on_the_ground_the_drone_camera_shows_the_subjects_from_the_take_off_height() {
    let (app, _dir) = console("first-look");
    let mut harness = harness(app);
    ready(&mut harness);
    let snapshot = harness.state().director().snapshot();
    let live = snapshot.camera.expect("the vehicle's camera");
    assert!(live.look_from_m.z < 0.5, "on the ground: {live:?}");
    let view = harness.state().current_drone_view().expect("a view");
    let height_m = harness.state().settings().takeoff_height_m;
    assert_eq!(view.source, ViewSource::AfterTakeOff { height_m });
    assert!((view.camera.look_from_m.z - height_m).abs() < 1e-9);
    let projector =
        Projector::new(&view.camera, snapshot.scene.camera.aspect).expect("a camera basis");
    for subject in &snapshot.scene.subjects {
        let on_screen = projector.project(&subject.position_m);
        assert!(
            on_screen.is_some_and(|s| s.in_frame()),
            "{} is not in the view from the take-off height: {on_screen:?} (camera {:?})",
            subject.name,
            view.camera
        );
    }
    // The vehicle itself faces them: the subjects' midpoint is ahead of it, within the field
    // of view.
    let [a, b] = &snapshot.scene.subjects;
    let to_centre = (a.position_m + b.position_m) / 2.0 - live.look_from_m;
    let facing = live.look_at_m - live.look_from_m;
    let bearing = |v: Vec3| v.y.atan2(v.x);
    let off_rad = (bearing(to_centre) - bearing(facing) + std::f64::consts::PI)
        .rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    assert!(
        off_rad.abs() < snapshot.scene.camera.fov_max_rad / 2.0,
        "the vehicle faces {:.0} deg away from the subjects",
        off_rad.to_degrees()
    );
    // And the view says it is not the live one.
    harness.get_by_label_contains("take-off height, not live");
}

#[test]
fn a_repositioning_preview_is_shorter_where_the_cinematic_rates_bind_and_keeps_the_vehicle_limits_and_every_sphere()
 {
    let (app, _dir) = console("reposition");
    let mut harness = harness(app);
    ready(&mut harness);
    // A move from the ground where the footage's pan or tilt rate binds.
    let shots = harness.state().director().snapshot().shots.clone();
    let cinematic = [Limit::CinematicYawRate, Limit::CinematicGimbalRate];
    let mut filmed = None;
    for (i, shot) in shots.iter().enumerate().filter(|(_, s)| s.pose.is_ok()) {
        harness.state().director().preview(i);
        let preview = preview_of(&mut harness, &shot.label, MovePace::Filmed);
        let binding = preview.plan.trajectory.timing.binding_limit;
        if binding.is_some_and(|l| cinematic.contains(&l)) {
            filmed = Some((i, preview));
            break;
        }
    }
    let (index, filmed) = filmed.expect("a move whose cinematic rates bind");
    harness.get_by_label("Reposition (not filmed)").click();
    harness.step();
    harness.state().director().preview(index);
    let moved = preview_of(&mut harness, &filmed.label, MovePace::Repositioning);
    harness.step();
    harness.get_by_label_contains("repositioning (not filmed)");
    let (filmed_s, moved_s) = (
        filmed.plan.trajectory.timing.duration_s,
        moved.plan.trajectory.timing.duration_s,
    );
    assert!(
        moved_s < 0.9 * filmed_s,
        "repositioning takes {moved_s:.2} s, filmed {filmed_s:.2} s"
    );
    // Every sample keeps every limit of the vehicle (the cinematic ones aside), the link-loss
    // rule around the true spheres included, and stays outside every sphere.
    let profile = harness.state().director().profile().clone();
    let spheres: Vec<BlendSubject> = moved
        .planning_scene
        .subjects
        .iter()
        .map(|s| BlendSubject {
            position_m: s.position_m,
            d_min_m: s.d_min_m - FLIGHT_MARGIN_M,
        })
        .collect();
    for sample in &moved.plan.trajectory.samples {
        for (limit, usage) in limit_usage(&sample.flight(), &profile, &spheres) {
            if !cinematic.contains(&limit) {
                assert!(
                    usage <= 1.0 + 1e-9,
                    "{limit} used {usage:.3} at {:.2} s",
                    sample.t_s
                );
            }
        }
        for sphere in &spheres {
            let gap_m = (sample.look_from_m - sphere.position_m).norm() - sphere.d_min_m;
            assert!(
                gap_m > 0.0,
                "{gap_m} m inside a sphere at {:.2} s",
                sample.t_s
            );
        }
    }
    assert!(moved.plan.blend.min_clearance_m >= 0.0);
}
