//! The console's director keeps the session's record (issue 16) when given a folder: its tlog,
//! each simulated tracker's bytes as received, and an event log of everything it logged, timed.

#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::director::{Director, DirectorConfig, FlightState};
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_scene, load_shot_library, load_vehicle,
};
use cinepilot::link::read_tlog;
use cinepilot::record::SessionFolder;
use serde_json::Value;

#[test]
fn the_directors_log_its_tlog_and_its_trackers_bytes_are_kept() {
    let dir = temp_dir::TempDir::new("director_record", "preview");
    let folder = SessionFolder::at(&dir.0.join("session")).expect("the folder");
    let config = DirectorConfig {
        scene: load_scene(std::path::Path::new("assets/scenes/selfie-pair.toml")).expect("scene"),
        library: load_shot_library(&default_shots_path()).expect("library"),
        profile: load_vehicle(&default_vehicle_path()).expect("Solo"),
        tlog_dir: dir.0.join("tlogs"),
        record: Some(folder.clone()),
    };
    let director = Director::start_simulated(config).expect("the simulated field");
    let until = Instant::now() + Duration::from_secs(30);
    let previewed = loop {
        let s = director.snapshot();
        if s.flight == FlightState::Idle && s.shots.iter().any(|o| o.pose.is_ok()) {
            let apex = s
                .shots
                .iter()
                .position(|o| o.label == "apex")
                .expect("apex");
            director.preview(apex);
            break true;
        }
        assert!(Instant::now() < until, "not connected: {:?}", s.flight);
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(previewed);
    let until = Instant::now() + Duration::from_secs(30);
    while director.snapshot().preview.is_none() {
        assert!(Instant::now() < until, "no preview");
        std::thread::sleep(Duration::from_millis(50));
    }
    let log = director.snapshot().log.clone();
    drop(director);

    assert!(!dir.0.join("tlogs").exists(), "the tlog is in the record");
    let (records, counts) = read_tlog(&std::fs::read(folder.tlog_path()).expect("the tlog"));
    assert!(!records.is_empty() && counts.bad == 0, "{counts:?}");
    for name in ["Maya", "Theo"] {
        let bytes = std::fs::read(folder.tracker_path(name)).expect("a recording");
        assert!(bytes.len() > 1000, "{name}: {} bytes", bytes.len());
    }
    let text = std::fs::read_to_string(folder.events_path()).expect("the event log");
    let events: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(events[0]["event"], "session");
    // Every line of the director's log is in the record (two threads log: the order of two
    // lines logged at once may differ).
    let mut logged: Vec<String> = events
        .iter()
        .filter(|e| e["event"] == "log")
        .map(|e| e["line"].as_str().unwrap().to_string())
        .collect();
    let mut plain: Vec<String> = log
        .iter()
        .filter(|l| !l.starts_with("WARNING: "))
        .cloned()
        .collect();
    logged.sort();
    plain.sort();
    assert_eq!(logged, plain, "{text}");
    assert!(
        logged.iter().any(|l| l.starts_with("preview apex")),
        "{text}"
    );
}
