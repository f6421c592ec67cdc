//! Flying the simulated Solo over real MAVLink on 127.0.0.1: a whole shot sequence through the
//! `cinepilot fly` binary (its own simulated Solo), and abort-and-hold mid-transition through
//! the link's API. (The binary as a process behind a relay, lossy, interrupted or killed, is
//! `fly_process`.)

#[path = "support/binary.rs"]
mod binary;
#[path = "support/flight.rs"]
mod flight;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::link::{CopterMode, abort_and_hold};
use flight::{airborne, start_dash, time_to_slow};

#[test]
fn the_binary_takes_off_and_flies_apex_external_internal_within_half_a_metre() {
    let dir = temp_dir::TempDir::new("fly_sim", "sequence");
    let tlogs = dir.0.join("tlogs");
    let out = binary::cinepilot(&[
        "fly",
        "--scene",
        "assets/scenes/dance-duet.toml",
        "--takeoff",
        "3",
        "--to",
        "apex",
        "--to",
        "external:Ana",
        "--to",
        "internal:Leo",
        "--tlog-dir",
        tlogs.to_str().unwrap(),
    ]);
    let stdout = binary::text(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        binary::text(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(stdout.lines().last().expect("a summary")).expect("JSON");
    let s = &summary["summary"];
    assert_eq!(s["transitions"], 3, "{summary}");
    assert!(s["tracking_rms_m"].as_f64().unwrap() < 0.5, "{summary}");
    assert!(s["min_clearance_m"].as_f64().unwrap() > 0.0, "{summary}");
    assert!(s["abort_confirm_ms"].is_null());
    // The session's tlog was written and reads back.
    let tlog = std::fs::read_dir(&tlogs)
        .expect("tlog dir")
        .next()
        .expect("a tlog")
        .expect("entry")
        .path();
    let (records, counts) = cinepilot::link::read_tlog(&std::fs::read(tlog).expect("read"));
    assert_eq!(counts.bad, 0);
    assert!(records.len() > 500, "{} records", records.len());
}

#[test]
fn abort_mid_transition_brakes_as_arducopter_does_and_holds() {
    let (session, sim) = airborne("udpin:127.0.0.1:0", None);
    let stream = start_dash(&session, &sim, 8.0);
    std::thread::sleep(Duration::from_secs(3));
    assert!(
        sim.truth().velocity_m_s.norm() > 1.5,
        "moving before the abort"
    );
    let speed_m_s = sim.truth().velocity_m_s.norm();
    let aborted_at = Instant::now();
    let confirm = abort_and_hold(
        &session,
        Some(&stream.abort_handle()),
        Duration::from_secs(5),
    )
    .expect("BRAKE confirmed");
    let report = stream.join();
    assert_eq!(report.stopped.as_deref(), Some("aborted"));
    assert!(
        confirm < Duration::from_secs(1),
        "confirmed after {confirm:?}"
    );
    assert_eq!(session.state().mode(), Some(CopterMode::Brake));
    // ArduCopter's BRAKE decays the speed with a 1.5 s time constant (SITL: below 0.2 m/s 1.6 s
    // after an abort at 0.5 m/s): below 0.2 m/s within ln(v / 0.2) of them of the abort call
    // (not of its confirmation), and half a second for the link.
    let within = Duration::from_secs_f64(1.5 * (speed_m_s / 0.2).ln() + 0.5);
    let left = within.saturating_sub(aborted_at.elapsed());
    let slowed = time_to_slow(&sim, 0.2, left);
    assert!(
        slowed.is_some(),
        "from {speed_m_s} m/s, still {} m/s after {within:?}",
        sim.truth().velocity_m_s.norm()
    );
    // Held: once settled, it stays within 10 cm over a second.
    std::thread::sleep(Duration::from_millis(3000));
    let held = sim.truth().position_m;
    std::thread::sleep(Duration::from_secs(1));
    assert!((sim.truth().position_m - held).norm() < 0.1);
}
