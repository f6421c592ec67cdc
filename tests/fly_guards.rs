//! The stream's guards on the simulated Solo over real MAVLink and real SBP on 127.0.0.1 (issue
//! 5's watchdogs): a predicted geofence breach stops a dash before the vehicle reaches the fence,
//! and a subject's tracker falling silent mid-transition stops `cinepilot fly` and brakes.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/flight.rs"]
mod flight;
#[path = "support/standing_piksi.rs"]
mod standing_piksi;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::io::{BufRead, BufReader};
use std::time::{Duration, Instant};

use cinepilot::core::flight::profile::Geofence;
use cinepilot::core::geometry::Vec3;
use cinepilot::link::{FENCE_HORIZON_S, abort_and_hold, all_of, fence_guard, link_guard};
use flight::{airborne, start_guarded_dash, time_to_slow};
use standing_piksi::standing_piksi;

/// A dash east at 2 m/s towards a fence 6 m from the base station: the guard sees that BRAKE
/// from the next tick would stop the vehicle beyond the fence (it runs on about 1.5 s times its
/// speed) and stops the stream; braked, the vehicle never reaches the fence.
#[test]
fn a_predicted_geofence_breach_stops_the_stream_before_the_fence() {
    let (session, sim) = airborne("udpin:127.0.0.1:0", None);
    let start = sim.truth().position_m;
    let fence = Geofence {
        min_altitude_m: 0.5,
        max_altitude_m: 120.0,
        max_distance_m: start.xy().norm() + 6.0,
    };
    let guard = all_of(vec![
        link_guard(session.clone()),
        fence_guard(
            session.clone(),
            fence.clone(),
            FENCE_HORIZON_S,
            cinepilot::sim::solo::solo_profile().link,
        ),
    ]);
    let stream = start_guarded_dash(&session, &sim, 10.0, Some(guard));
    let mut farthest = 0.0f64;
    while !stream.is_finished() {
        farthest = farthest.max(sim.truth().position_m.xy().norm());
        std::thread::sleep(Duration::from_millis(10));
    }
    let report = stream.join();
    let reason = report
        .stopped
        .clone()
        .expect("the guard stopped the stream");
    assert!(
        reason.contains("geofence: braking would stop the vehicle"),
        "{reason}"
    );
    assert!(report.sent < report.planned, "{report:?}");
    abort_and_hold(&session, None, Duration::from_secs(5)).expect("BRAKE confirmed");
    // BRAKE runs on (a 1.5 s time constant): it stops within several seconds.
    time_to_slow(&sim, 0.2, Duration::from_secs(8)).expect("it stops");
    std::thread::sleep(Duration::from_millis(500));
    farthest = farthest.max(sim.truth().position_m.xy().norm());
    eprintln!("farthest {farthest} m, fence {} m", fence.max_distance_m);
    assert!(
        farthest < fence.max_distance_m,
        "reached {farthest} m, the fence is at {} m",
        fence.max_distance_m
    );
    // It was stopped short of the fence, not at the start: the prediction is BRAKE's run, not
    // more.
    assert!(
        farthest > fence.max_distance_m - 4.0,
        "stopped at {farthest} m, far short of the fence at {} m",
        fence.max_distance_m
    );
}

/// `cinepilot fly --config` with both dancers tracked: once the first move streams, Ana's
/// tracker falls silent; the tracker guard stops the stream, the vehicle is braked, and the
/// summary says so.
#[test]
fn a_tracker_falling_silent_mid_transition_stops_fly_and_brakes() {
    let (ana, ana_port) = standing_piksi(1001, Vec3::new(0.0, 0.0, 0.0), 0.35);
    let (leo, leo_port) = standing_piksi(1002, Vec3::new(1.3, 0.0, 0.0), 2.79);
    let dir = temp_dir::TempDir::new("fly_guards", "tracker");
    let field = dir.write(
        "field.toml",
        &standing_piksi::field_toml(&[("Ana", 1001, ana_port), ("Leo", 1002, leo_port)]),
    );
    let tlogs = dir.0.join("tlogs");
    let mut child = binary::spawn(&[
        "fly",
        "--config",
        temp_dir::path_str(&field),
        "--scene",
        "assets/scenes/dance-duet.toml",
        "--takeoff",
        "3",
        "--to",
        "apex",
        "--to",
        "external:Ana",
        "--tlog-dir",
        tlogs.to_str().expect("a UTF-8 path"),
    ]);
    let stderr = BufReader::new(child.stderr.take().expect("stderr"));
    let mut log = Vec::new();
    let mut ana = Some(ana);
    let deadline = Instant::now() + Duration::from_secs(90);
    for line in stderr.lines().map_while(Result::ok) {
        assert!(Instant::now() < deadline, "{log:#?}");
        let streaming = line.starts_with("fly: to apex");
        log.push(line);
        if streaming && let Some(emitter) = ana.take() {
            std::thread::sleep(Duration::from_secs(1));
            emitter.stop();
        }
    }
    let out = child.wait_with_output().expect("it ends");
    drop(leo);
    let stdout = String::from_utf8(out.stdout).expect("UTF-8");
    assert!(out.status.success(), "{stdout}\n{log:#?}");
    assert!(ana.is_none(), "the first move never streamed: {log:#?}");
    let lines: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON lines"))
        .collect();
    let first = &lines[0];
    eprintln!("{stdout}");
    let stopped = first["stopped"].as_str().unwrap_or_default();
    assert!(stopped.starts_with("tracker Ana:"), "{first}");
    let summary = &lines.last().expect("a summary")["summary"];
    assert_eq!(summary["transitions"], 1, "{summary}");
    assert!(summary["abort_confirm_ms"].as_f64().is_some(), "{summary}");
    assert!(
        log.iter().any(|l| l.contains("tracking error")),
        "no live tracking error: {log:#?}"
    );
}
