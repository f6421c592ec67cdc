//! The field record (issue 16): a session folder keeps each tracker's bytes as received, and the
//! recording replays through the real tracking path to the states the session saw.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::record::SessionFolder;
use cinepilot::sim::piksi::{LinkImpairment, Motion, MotionScript, NoiseProfile};
use cinepilot::sim::{PiksiConfig, PiksiEmitter, SimPiksi};
use cinepilot::tracking::{
    Delivery, GeodeticOrigin, Source, TrackedState, TrackerSettings, TrackerSpec, TrackingEvent,
    TrackingHub,
};

const SENDER: u16 = 321;

fn origin() -> GeodeticOrigin {
    GeodeticOrigin {
        lat_deg: 37.4275,
        lon_deg: -122.1697,
        height_m: 30.0,
    }
}

fn settings() -> TrackerSettings {
    let mut settings = TrackerSettings::named("Ana");
    settings.origin = Some(origin());
    settings.sender_id = Some(SENDER);
    settings
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cinepilot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every state of `hub` until `count` have come or its trackers have ended.
fn states(hub: &TrackingHub, count: usize) -> Vec<TrackedState> {
    let until = Instant::now() + Duration::from_secs(20);
    let mut out = Vec::new();
    while out.len() < count {
        let left = until.saturating_duration_since(Instant::now());
        match hub.events().recv_timeout(left) {
            Ok(TrackingEvent::State { state, .. }) => out.push(state),
            Ok(TrackingEvent::Ended { .. }) | Err(_) => break,
            Ok(_) => {}
        }
    }
    out
}

#[test]
fn a_trackers_bytes_are_recorded_as_received_and_replay_to_the_same_states() {
    let folder = SessionFolder::create_in(&scratch("record")).expect("a session folder");
    let port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let spec = TrackerSpec {
        settings: settings(),
        source: Source::parse(&format!("udp://127.0.0.1:{port}")).unwrap(),
    };
    let mut hub =
        TrackingHub::start_recording(vec![spec], None, Delivery::Every, Some(&folder)).unwrap();
    std::thread::sleep(Duration::from_millis(50));
    let config = PiksiConfig::new(
        SENDER,
        NoiseProfile::rtk(),
        Motion::new(MotionScript::walking(), Vec3::new(2.0, 1.0, 0.0), 0.0),
        origin(),
        9,
    );
    let target: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    let emitter = PiksiEmitter::spawn(
        "record",
        SimPiksi::new(config),
        target,
        LinkImpairment::default(),
    )
    .unwrap();
    let live = states(&hub, 30);
    assert_eq!(live.len(), 30, "live states");
    emitter.stop();
    // The last epoch's states after the 30th still arrive; let them, then stop.
    std::thread::sleep(Duration::from_millis(200));
    hub.shutdown();
    let received = hub.snapshot(0).bytes;
    let path = folder.tracker_path("Ana");
    let recorded = std::fs::read(&path).expect("the recording");
    assert_eq!(
        recorded.len() as u64,
        received,
        "every byte received is recorded"
    );

    let replay_spec = TrackerSpec {
        settings: settings(),
        source: Source::parse(&format!("file://{}?fast", path.display())).unwrap(),
    };
    let replay_hub = TrackingHub::start_with(vec![replay_spec], None, Delivery::Every).unwrap();
    let replayed = states(&replay_hub, usize::MAX);
    // The same bytes through the same path: the same states, epoch for epoch.
    for state in &live {
        let again = replayed
            .iter()
            .find(|r| r.t_s == state.t_s)
            .unwrap_or_else(|| panic!("epoch {} replayed", state.t_s));
        assert!((again.position_m - state.position_m).norm() < 1e-9);
        assert!((again.velocity_m_s - state.velocity_m_s).norm() < 1e-9);
        assert_eq!(again.fix, state.fix);
    }
    std::fs::remove_dir_all(folder.root().parent().unwrap()).unwrap();
}
