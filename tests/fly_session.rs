//! `cinepilot fly --session-dir DIR` (issue 16's record): the session's folder holds the
//! `.tlog`, each tracker's bytes as received and the event log with every printed line.

#[path = "support/fly_child.rs"]
mod fly_child;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use cinepilot::link::read_tlog;
use cinepilot::tracking::decode::Framer;
use fly_child::Fly;
use serde_json::Value;

/// `fly` taking off to the apex, live for `hold_s` while B walks away, its record in `session`.
fn recorded_fly_args(session: &std::path::Path, hold_s: &str) -> Vec<String> {
    [
        "--scene",
        "assets/scenes/selfie-pair.toml",
        "--takeoff",
        "3",
        "--reposition",
        "--to",
        "apex",
        "--live",
        "--hold",
        hold_s,
        "--script",
        "walk-away",
        "--session-dir",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([session.display().to_string()])
    .collect()
}

#[test]
fn a_flight_keeps_its_tlog_its_trackers_bytes_and_its_events() {
    let dir = temp_dir::TempDir::new("fly_session", "record");
    let session = dir.0.join("session");
    let args = recorded_fly_args(&session, "3");
    let out = Fly::spawn(&args).output();

    let tlog = std::fs::read(session.join("vehicle.tlog")).expect("the tlog");
    let (records, counts) = read_tlog(&tlog);
    assert!(records.len() > 100 && counts.bad == 0, "{counts:?}");
    for name in ["Maya", "Theo"] {
        let bytes = std::fs::read(session.join("trackers").join(format!("{name}.sbp")))
            .unwrap_or_else(|e| panic!("{name}'s recording: {e}"));
        let mut framer = Framer::new();
        framer.push(&bytes);
        let mut messages = 0;
        while framer.next_message().is_some() {
            messages += 1;
        }
        assert!(messages > 500, "{name}: {messages} messages recorded");
        assert_eq!(framer.stats.crc_errors, 0, "{name}");
    }
    let text = std::fs::read_to_string(session.join("events.jsonl")).expect("the event log");
    let events: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let kinds: Vec<&str> = events
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(kinds.first(), Some(&"session"), "{kinds:?}");
    assert!(kinds.contains(&"connected"), "{kinds:?}");
    assert_eq!(events.last().unwrap()["event"], "end");
    assert_eq!(events.last().unwrap()["ok"], true);
    // Every line printed is among the events, parsed: the summary last of them.
    let printed: Vec<&Value> = events
        .iter()
        .filter(|e| e["event"] == "output")
        .map(|e| &e["line"])
        .collect();
    assert_eq!(printed.len(), out.transitions.len() + 1);
    assert_eq!(printed.last().unwrap()["summary"], out.summary);
    let log = std::fs::read_to_string(session.join("cinepilot.log")).expect("the log file");
    assert!(log.contains("fly: vehicle connected"), "{log}");
    assert!(log.contains("fly: done"), "{log}");
    let times: Vec<f64> = events.iter().map(|e| e["t_s"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "in time order");
}

#[test]
fn killed_with_sigkill_the_record_is_readable_to_the_last_second() {
    use std::time::{Duration, SystemTime, UNIX_EPOCH};
    let dir = temp_dir::TempDir::new("fly_session", "killed");
    let session = dir.0.join("session");
    let args = recorded_fly_args(&session, "60");
    let mut fly = Fly::spawn(&args);
    fly.wait_for("live framing error", Duration::from_secs(90));
    std::thread::sleep(Duration::from_secs(2));
    let killed_s = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    fly.child.kill().expect("SIGKILL"); // no chance to flush anything
    fly.child.wait().expect("reaped");

    // The tlog: every record readable, the last within a second (and a frame's gap) of the kill.
    let tlog = std::fs::read(session.join("vehicle.tlog")).expect("the tlog");
    let (records, counts) = read_tlog(&tlog);
    assert_eq!(counts.bad, 0, "{counts:?}");
    let last_s = records.last().expect("records").unix_us as f64 / 1e6;
    eprintln!("the tlog ends {:.2} s before the kill", killed_s - last_s);
    assert!(
        killed_s - last_s <= 1.25,
        "the tlog ends {:.2} s before the kill",
        killed_s - last_s
    );
    // The event log: every complete line is an event (a torn last line at most).
    let text = std::fs::read_to_string(session.join("events.jsonl")).expect("the event log");
    let lines: Vec<&str> = text.lines().collect();
    let complete = if text.ends_with('\n') {
        lines.len()
    } else {
        lines.len() - 1
    };
    for line in &lines[..complete] {
        serde_json::from_str::<Value>(line).expect("an event");
    }
    let session_s = serde_json::from_str::<Value>(lines[0]).unwrap()["t_unix_s"]
        .as_f64()
        .unwrap();
    // Each tracker's recording spans the session to within a second of the kill (the trackers
    // start within half a second of the session).
    for name in ["Maya", "Theo"] {
        let bytes = std::fs::read(session.join("trackers").join(format!("{name}.sbp"))).unwrap();
        let mut framer = Framer::new();
        framer.push(&bytes);
        let mut tows = Vec::new();
        while let Some(msg) = framer.next_message() {
            if let sbp::Sbp::MsgPosLlh(m) = msg {
                tows.push(f64::from(m.tow) / 1000.0);
            }
        }
        assert_eq!(framer.stats.crc_errors, 0, "{name}");
        let span_s = tows.last().unwrap() - tows.first().unwrap();
        let lost_s = (killed_s - session_s) - span_s;
        eprintln!("{name}: {lost_s:.2} s of the session not in the recording");
        assert!(lost_s <= 1.5, "{name}: {lost_s:.2} s missing");
    }
}
