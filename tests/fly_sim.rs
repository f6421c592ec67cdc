//! Flying the simulated Solo over real MAVLink on 127.0.0.1: a whole shot sequence through the
//! `cinepilot fly` binary, abort-and-hold mid-transition, the console dying mid-transition
//! (the vehicle stops by itself after GUID_TIMEOUT), and a lossy relay in between.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/flight.rs"]
mod flight;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use cinepilot::link::{CopterMode, LinkUrl, Session, SessionSettings, abort_and_hold};
use cinepilot::sim::{SoloConfig, SoloServer};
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
fn abort_mid_transition_brakes_below_0_2_m_s_within_2_s_and_holds() {
    let (session, sim) = airborne("udpin:127.0.0.1:0", None);
    let stream = start_dash(&session, &sim, 8.0);
    std::thread::sleep(Duration::from_secs(3));
    assert!(
        sim.truth().velocity_m_s.norm() > 1.5,
        "moving before the abort"
    );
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
    let slowed = time_to_slow(&sim, 0.2, Duration::from_secs(2));
    assert!(
        slowed.is_some(),
        "still {} m/s",
        sim.truth().velocity_m_s.norm()
    );
    // Held: once settled, it stays within 10 cm over a second.
    std::thread::sleep(Duration::from_millis(1500));
    let held = sim.truth().position_m;
    std::thread::sleep(Duration::from_secs(1));
    assert!((sim.truth().position_m - held).norm() < 0.1);
}

#[test]
fn if_the_console_dies_mid_transition_the_vehicle_stops_after_guid_timeout() {
    let (session, sim) = airborne("udpin:127.0.0.1:0", None);
    let stream = start_dash(&session, &sim, 8.0);
    std::thread::sleep(Duration::from_secs(3));
    // The console dies: the stream stops without a BRAKE and nothing more is sent.
    stream.abort_handle().abort();
    let _ = stream.join();
    let died = Instant::now();
    drop(session);
    // GUID_TIMEOUT is 1 s; then the vehicle brakes from 2 m/s.
    let slowed = time_to_slow(&sim, 0.2, Duration::from_secs(4)).expect("it stops by itself");
    assert!(
        slowed > 0.8,
        "it kept flying until the timeout ({slowed} s)"
    );
    assert!(died.elapsed() < Duration::from_secs(4));
}

/// Starts relaying on `socket` between the console (whoever sends from elsewhere) and the
/// vehicle at `vehicle`, dropping a share `loss` of the datagrams each way.
fn lossy_relay(socket: UdpSocket, vehicle: SocketAddr, loss: f64, stop: Arc<AtomicBool>) {
    socket
        .set_read_timeout(Some(Duration::from_millis(5)))
        .expect("timeout");
    std::thread::spawn(move || {
        let mut console: Option<SocketAddr> = None;
        let mut buf = [0u8; 4096];
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        while !stop.load(Ordering::SeqCst) {
            let Ok((n, from)) = socket.recv_from(&mut buf) else {
                continue;
            };
            // xorshift64: a fixed, seeded sequence of drops.
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let dropped = (state % 1000) as f64 / 1000.0 < loss;
            let to = if from == vehicle {
                console
            } else {
                console = Some(from);
                Some(vehicle)
            };
            if let (Some(to), false) = (to, dropped) {
                let _ = socket.send_to(&buf[..n], to);
            }
        }
    });
}

#[test]
fn a_flight_through_a_relay_losing_20_percent_of_frames_still_tracks() {
    let stop = Arc::new(AtomicBool::new(false));
    let relay = UdpSocket::bind("127.0.0.1:0").expect("bind");
    let relay_addr = relay.local_addr().expect("addr");
    // The vehicle sends its telemetry to the relay, and the console talks only to the relay.
    let sim = SoloServer::spawn(SoloConfig::with_gcs(relay_addr)).expect("sim");
    lossy_relay(relay, sim.local_addr(), 0.2, stop.clone());
    let session = Session::open(SessionSettings::new(
        LinkUrl::parse(&format!("udpout:{relay_addr}")).unwrap(),
    ))
    .expect("session");
    session
        .wait_for_heartbeat(Duration::from_secs(10))
        .expect("heartbeat");
    session.request_telemetry().expect("telemetry");
    session.configure_guided_timeout(1.0).expect("GUID_TIMEOUT");
    session
        .take_off(5.0, Duration::from_secs(30))
        .expect("take-off through the lossy link");
    let session = Arc::new(session);
    let stream = start_dash(&session, &sim, 6.0);
    let report = stream.join();
    stop.store(true, Ordering::SeqCst);
    assert_eq!(report.stopped, None);
    assert_eq!(report.sent, report.planned);
    // Position telemetry at 4-10 Hz, a fifth of it lost: tens of comparisons over 6 s.
    assert!(report.compared > 20, "{report:?}");
    assert!(report.tracking_rms_m < 0.5, "{report:?}");
}
