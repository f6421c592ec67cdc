//! The `cinepilot fly` binary as a process, against the simulated Solo behind a UDP relay on
//! 127.0.0.1: a whole shot sequence with a fifth of the datagrams lost each way, Ctrl-C
//! mid-transition and during a take-off (abort-and-hold), and the process killed
//! mid-transition (the vehicle stops by itself after GUID_TIMEOUT).

#[path = "support/flight.rs"]
mod flight;
#[path = "support/fly_child.rs"]
mod fly_child;
#[path = "support/relay.rs"]
mod relay;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::sim::solo::{DEFAULT_HOME, FlightMode};
use cinepilot::sim::{SoloConfig, SoloServer};
use flight::time_to_slow;
use fly_child::Fly;
use relay::Relay;

/// The simulated Solo standing at (6, -3) with its home at the default origin, and a relay
/// losing `loss` of the datagrams each way in front of it.
fn vehicle_behind_relay(loss: f64) -> (SoloServer, Relay) {
    let (socket, relay_addr) = Relay::bind();
    let mut config = SoloConfig::with_gcs(relay_addr);
    config.home = DEFAULT_HOME;
    config.start_m = Vec3::new(6.0, -3.0, 0.0);
    let sim = SoloServer::spawn(config).expect("sim");
    let relay = Relay::start(socket, sim.local_addr(), loss);
    (sim, relay)
}

/// `fly` against the vehicle behind `relay`: take off to `takeoff_m`, then `to`, shot by shot.
fn start(relay: &Relay, takeoff_m: f64, to: &[&str]) -> (Fly, temp_dir::TempDir) {
    let dir = temp_dir::TempDir::new("fly_process", &format!("{}", relay.addr.port()));
    let base = [
        DEFAULT_HOME.lat_deg,
        DEFAULT_HOME.lon_deg,
        DEFAULT_HOME.height_m,
    ]
    .map(|v| v.to_string());
    let mut args = vec![
        "--vehicle".to_string(),
        format!("udpout:{}", relay.addr),
        "--base".into(),
        base[0].clone(),
        base[1].clone(),
        base[2].clone(),
        "--scene".into(),
        "assets/scenes/dance-duet.toml".into(),
        "--takeoff".into(),
        takeoff_m.to_string(),
        "--tlog-dir".into(),
        dir.0.display().to_string(),
    ];
    for shot in to {
        args.push("--to".into());
        args.push((*shot).into());
    }
    (Fly::spawn(&args), dir)
}

#[test]
fn a_flight_through_a_relay_losing_20_percent_of_frames_still_completes_within_tolerance() {
    let (sim, relay) = vehicle_behind_relay(0.2);
    let (fly, _dir) = start(&relay, 3.0, &["apex", "external:Ana", "internal:Leo"]);
    let s = fly.summary();
    assert_eq!(s["transitions"], 3, "{s}");
    assert!(s["abort_confirm_ms"].is_null(), "{s}");
    assert!(s["tracking_rms_m"].as_f64().unwrap() < 0.5, "{s}");
    assert!(s["min_clearance_m"].as_f64().unwrap() > 0.0, "{s}");
    // Where the last move left it: at rest, still flying the shot.
    assert_eq!(sim.control().mode(), FlightMode::Guided);
    assert!(sim.truth().velocity_m_s.norm() < 0.3);
}

#[test]
fn ctrl_c_mid_transition_stops_the_stream_and_holds_the_vehicle_in_brake() {
    let (sim, relay) = vehicle_behind_relay(0.0);
    let (mut fly, _dir) = start(&relay, 3.0, &["apex", "external:Ana"]);
    fly.wait_for("fly: to apex", Duration::from_secs(60));
    // Mid-move: the first progress line comes a second into the stream.
    fly.wait_for("setpoints, tracking error", Duration::from_secs(10));
    let speed = sim.truth().velocity_m_s.norm();
    let interrupted_at = Instant::now();
    fly.interrupt();
    let slowed = time_to_slow(&sim, 0.2, Duration::from_secs(2));
    assert!(
        slowed.is_some(),
        "from {speed} m/s: still {} m/s",
        sim.truth().velocity_m_s.norm()
    );
    let s = fly.summary();
    assert_eq!(s["transitions"], 1, "{s}");
    let confirm_ms = s["abort_confirm_ms"].as_f64().expect("BRAKE confirmed");
    assert!(confirm_ms < 1000.0, "{s}");
    assert!(interrupted_at.elapsed() < Duration::from_secs(5));
    assert_eq!(sim.control().mode(), FlightMode::Brake);
    // Held: it stays within 10 cm over a second.
    std::thread::sleep(Duration::from_secs(1));
    let held = sim.truth().position_m;
    std::thread::sleep(Duration::from_secs(1));
    assert!((sim.truth().position_m - held).norm() < 0.1);
}

#[test]
fn ctrl_c_during_the_take_off_holds_the_vehicle_where_it_is() {
    let (sim, relay) = vehicle_behind_relay(0.0);
    let (mut fly, _dir) = start(&relay, 20.0, &["apex"]);
    fly.wait_for("GUID_TIMEOUT was 3 s, now 1 s", Duration::from_secs(30));
    let until = Instant::now() + Duration::from_secs(20);
    while sim.truth().position_m.z < 3.0 {
        assert!(Instant::now() < until, "no climb: {:?}", sim.truth());
        std::thread::sleep(Duration::from_millis(20));
    }
    fly.interrupt();
    let s = fly.summary();
    assert_eq!(s["transitions"], 0, "{s}");
    assert!(s["abort_confirm_ms"].as_f64().is_some(), "{s}");
    assert_eq!(sim.control().mode(), FlightMode::Brake);
    // The climb stops there and then: BRAKE's vertical stop, far below the 20 m asked for.
    std::thread::sleep(Duration::from_secs(8));
    let height_m = sim.truth().position_m.z;
    assert!(height_m < 12.0, "climbed on to {height_m} m");
    std::thread::sleep(Duration::from_secs(1));
    assert!((sim.truth().position_m.z - height_m).abs() < 0.1);
}

#[test]
fn killed_mid_transition_the_vehicle_flies_on_for_guid_timeout_then_stops() {
    let (sim, relay) = vehicle_behind_relay(0.0);
    let (mut fly, _dir) = start(&relay, 3.0, &["apex", "external:Ana"]);
    fly.wait_for("fly: to external", Duration::from_secs(90));
    // Well into the move, and moving.
    let until = Instant::now() + Duration::from_secs(10);
    while sim.truth().velocity_m_s.norm() < 0.5 {
        assert!(Instant::now() < until, "not moving: {:?}", sim.truth());
        std::thread::sleep(Duration::from_millis(20));
    }
    let speed_m_s = sim.truth().velocity_m_s.norm();
    fly.child.kill().expect("killed");
    let killed_at = Instant::now();
    let _ = fly.child.wait();
    let slowed_s = time_to_slow(&sim, 0.2, Duration::from_secs(6)).expect("it stops by itself");
    // GUID_TIMEOUT (1 s, set on connect) of the last setpoint carried on, then its stop.
    assert!(
        slowed_s > 0.8,
        "stopped after {slowed_s} s: before GUID_TIMEOUT"
    );
    assert!(
        slowed_s < 1.0 + speed_m_s / 1.0 + 0.5,
        "stopped only after {slowed_s} s from {speed_m_s} m/s"
    );
    assert!(killed_at.elapsed() < Duration::from_secs(7));
    assert_eq!(sim.control().mode(), FlightMode::Guided);
}
