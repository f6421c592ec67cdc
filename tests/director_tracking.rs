//! The director's log takes the trackers' events (issue 14, point 7): on a field configuration
//! whose tracker is a simulated Piksi on loopback, a fix degraded at run time and then a tracker
//! gone silent show in the log (and as warnings), as the console shows it along the bottom.

#[path = "support/standing_piksi.rs"]
mod standing_piksi;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::director::{Director, DirectorConfig};
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_field_config, load_scene, load_shot_library,
    load_vehicle,
};
use cinepilot::sim::FixRequest;
use cinepilot::tracking::FixMode;

const PATIENCE: Duration = Duration::from_secs(20);
const SENDER: u16 = 1301;

/// Wait until `done` holds of the director, or fail with its log.
fn wait_until(director: &Director, what: &str, done: impl Fn(&Director) -> bool) {
    let until = Instant::now() + PATIENCE;
    while !done(director) {
        assert!(
            Instant::now() < until,
            "{what}: not within {PATIENCE:?}; log {:#?}",
            director.snapshot().log
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn logged(director: &Director, needle: &str) -> bool {
    director.snapshot().log.iter().any(|l| l.contains(needle))
}

#[test]
fn the_director_logs_a_fix_degraded_at_run_time_and_a_silent_tracker() {
    let (piksi, port) = standing_piksi::standing_piksi(SENDER, Vec3::new(3.0, 2.0, 0.0), 0.35);
    let dir = temp_dir::TempDir::new("director_tracking", "log");
    let field = load_field_config(&dir.write(
        "field.toml",
        &standing_piksi::field_toml(&[("Ana", SENDER, port)]),
    ))
    .expect("the field configuration");
    let scene_path = cinepilot::cli::bundled_scene_path().with_file_name("dance-duet.toml");
    let config = DirectorConfig {
        scene: load_scene(&scene_path).expect("the bundled scene"),
        library: load_shot_library(&default_shots_path()).expect("the shot library"),
        profile: load_vehicle(&default_vehicle_path()).expect("the Solo"),
        tlog_dir: dir.0.join("tlogs"),
        record: None,
    };
    let director =
        Director::start_configured(config, Some(field), None).expect("the director starts");
    wait_until(&director, "a fixed state", |d| {
        d.trackers()[0]
            .state
            .as_ref()
            .is_some_and(|s| s.fix == FixMode::Fixed)
    });
    let control = piksi.control();
    control.set_fix(FixRequest::Spp);
    wait_until(&director, "the fix change in the log", |d| {
        logged(d, "tracker Ana: fix fixed -> spp")
    });
    let snapshot = director.snapshot();
    assert!(
        snapshot
            .warnings
            .iter()
            .any(|(_, w)| w.contains("Ana: fix fixed -> spp")),
        "a degraded fix is a warning: {:?}",
        snapshot.warnings
    );
    control.set_loss_probability(1.0);
    wait_until(&director, "the silence in the log", |d| {
        logged(d, "tracker Ana: silent for")
    });
    control.set_loss_probability(0.0);
    wait_until(&director, "the states resuming", |d| {
        logged(d, "tracker Ana: states resumed")
    });
}
