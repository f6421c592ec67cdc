//! Live shots in the console's director (issue 15), on the built-in simulator (the simulated
//! Solo and Piksi trackers on loopback): with live shots on, a move's shot stays live when it
//! arrives; the simulated pair walks (a scene script played from the console's control); the
//! framing error is published and low; a preview while the camera follows them is planned from
//! its motion, and flying it hands the stream over with no gap (the stream never stops) and
//! keeps the new shot live; live shots off locks it; abort holds in BRAKE.

#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::core::live::LiveMode;
use cinepilot::core::stats::rms;
use cinepilot::director::{Director, DirectorConfig, FlightState, Snapshot};
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_scene, load_shot_library, load_vehicle,
};
use cinepilot::sim::SceneScript;

/// Whether `done` held within `within_s`.
fn holds_within(director: &Director, within_s: f64, done: impl Fn(&Snapshot) -> bool) -> bool {
    let until = Instant::now() + Duration::from_secs_f64(within_s);
    while Instant::now() < until {
        if done(&director.snapshot()) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    done(&director.snapshot())
}

fn wait(director: &Director, what: &str, within_s: f64, done: impl Fn(&Snapshot) -> bool) {
    let until = Instant::now() + Duration::from_secs_f64(within_s);
    loop {
        let snapshot = director.snapshot();
        if done(&snapshot) {
            return;
        }
        assert!(
            Instant::now() < until,
            "{what}: not within {within_s} s; flight {:?}; live {:?}; log:\n{}",
            snapshot.flight,
            snapshot.live.view,
            snapshot.log.join("\n")
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn shot_index(director: &Director, label: &str) -> usize {
    director
        .snapshot()
        .shots
        .iter()
        .position(|s| s.label == label && s.pose.is_ok())
        .unwrap_or_else(|| panic!("no {label} in {:?}", director.snapshot().shots))
}

fn flying(s: &Snapshot) -> bool {
    matches!(s.flight, FlightState::Flying { .. })
}

fn live_on(s: &Snapshot, label: &str) -> bool {
    s.live
        .view
        .as_ref()
        .is_some_and(|v| v.label == label && !v.moving)
}

#[test]
fn a_live_shot_follows_a_walk_and_hands_over_to_the_next_shot_from_the_moving_camera() {
    let dir = temp_dir::TempDir::new("director_live", "walk");
    let config = DirectorConfig {
        scene: load_scene(std::path::Path::new("assets/scenes/selfie-pair.toml")).expect("scene"),
        library: load_shot_library(&default_shots_path()).expect("library"),
        profile: load_vehicle(&default_vehicle_path()).expect("Solo"),
        tlog_dir: dir.0.join("tlogs"),
        record: None,
    };
    let director = Director::start_simulated(config).expect("the simulated field");
    assert!(director.simulates_trackers());
    wait(&director, "connected", 30.0, |s| {
        s.flight == FlightState::Idle && s.shots.iter().any(|o| o.pose.is_ok())
    });
    director.take_off(3.0);
    wait(&director, "airborne", 60.0, |s| {
        s.flight == FlightState::Idle && s.camera.is_some_and(|c| c.look_from_m.z > 2.5)
    });
    director.set_live(true);
    wait(&director, "live shots on", 5.0, |s| s.live.enabled);
    let apex = shot_index(&director, "apex");
    director.preview(apex);
    wait(&director, "apex previewed", 30.0, |s| {
        s.preview.as_ref().is_some_and(|p| p.label == "apex")
    });
    director.fly();
    wait(&director, "apex live on arrival", 90.0, |s| {
        live_on(s, "apex")
    });
    // The pair walks off together; the camera keeps the apex.
    director
        .play_script(SceneScript::WalkTogether)
        .expect("the simulator plays scripts");
    std::thread::sleep(Duration::from_secs(12));
    let s = director.snapshot();
    assert!(flying(&s), "still streaming: {:?}", s.flight);
    let view = s.live.view.clone().expect("a live view");
    assert_eq!(view.mode, LiveMode::Live);
    let errors: Vec<f64> = s.live.framing.iter().map(|e| e.1).collect();
    assert!(errors.len() > 100, "{} framing errors", errors.len());
    let walk_rms = rms(&errors);
    eprintln!("apex live over the walk: framing rms {walk_rms:.4} (tracked positions)");
    assert!(walk_rms < 0.05, "framing rms {walk_rms}");
    // The next shot, called while the camera follows the walk: planned from its motion. The
    // pair walks at the camera, so a move may be refused (a stop of it would meet their walk)
    // or not be flyable yet; the director then calls it again, as an operator would.
    let close = shot_index(&director, "close-apex");
    let moving_to_close = |s: &Snapshot| {
        s.live
            .view
            .as_ref()
            .is_some_and(|v| v.label == "close-apex" && v.moving)
    };
    let mut attempts = 0;
    while !moving_to_close(&director.snapshot()) {
        attempts += 1;
        assert!(
            attempts <= 5,
            "no hand-over to the close apex in 5 calls; log:\n{}",
            director.snapshot().log.join("\n")
        );
        director.preview(close);
        wait(
            &director,
            "close apex previewed from the moving camera",
            30.0,
            |s| {
                s.preview
                    .as_ref()
                    .is_some_and(|p| p.label == "close-apex" && p.from_motion)
            },
        );
        let preview = director.snapshot().preview.clone().expect("the preview");
        let first = preview.plan.trajectory.samples[0];
        assert!(
            first.velocity_m_s.norm() > 0.2,
            "from the motion: {}",
            first.velocity_m_s
        );
        director.fly();
        if !holds_within(&director, 10.0, moving_to_close) {
            eprintln!("close apex call {attempts}: not handed over (refused or not flyable)");
        }
    }
    eprintln!("handed over to the close apex on call {attempts}");
    wait(&director, "close apex live on arrival", 60.0, |s| {
        live_on(s, "close-apex")
    });
    let s = director.snapshot();
    assert!(flying(&s), "the stream never stopped: {:?}", s.flight);
    assert!(
        !s.log.iter().any(|l| l.contains("stopped")),
        "{}",
        s.log.join("\n")
    );
    // Live shots off: the shot locks, the stream goes on with the safety.
    director.set_live(false);
    wait(&director, "locked", 5.0, |s| {
        s.live
            .view
            .as_ref()
            .is_some_and(|v| v.mode == LiveMode::Locked)
    });
    director.abort();
    wait(&director, "BRAKE confirmed", 10.0, |s| {
        matches!(
            s.flight,
            FlightState::Holding {
                confirmed_ms: Some(_)
            }
        )
    });
    let s = director.snapshot();
    eprintln!("log:\n{}", s.log.join("\n"));
}
