//! End to end on loopback: a simulated Piksi sends real SBP over UDP to 127.0.0.1, the tracking
//! service receives, decodes and filters it on its own thread, and the published head position
//! and gaze follow the simulator's ground truth; fix loss and a dead link are flagged.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::sim::piksi::{LinkImpairment, Motion, MotionScript, NoiseProfile};
use cinepilot::sim::{FixRequest, PiksiConfig, PiksiEmitter, SimPiksi};
use cinepilot::tracking::{
    Delivery, FixMode, GeodeticOrigin, Source, TrackedState, TrackerSettings, TrackerSpec,
    TrackingEvent, TrackingHub,
};

const SENDER: u16 = 777;

fn origin() -> GeodeticOrigin {
    GeodeticOrigin {
        lat_deg: 37.4275,
        lon_deg: -122.1697,
        height_m: 30.0,
    }
}

/// A loopback port free a moment ago.
fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .expect("bind")
        .local_addr()
        .expect("addr")
        .port()
}

/// A hub listening on a fresh loopback port, and a walking simulated Piksi sending to it.
fn walking_pair() -> (TrackingHub, PiksiEmitter, u32) {
    let port = free_port();
    let config = PiksiConfig::new(
        SENDER,
        NoiseProfile::rtk(),
        Motion::new(MotionScript::walking(), Vec3::new(2.0, 1.0, 0.0), 0.0),
        origin(),
        5,
    );
    let start_tow_ms = config.start_tow_ms;
    let mut settings = TrackerSettings::named("Ana");
    settings.origin = Some(origin());
    settings.sender_id = Some(SENDER);
    settings.lever_arm_m = config.lever_arm_m;
    let spec = TrackerSpec {
        settings,
        source: Source::parse(&format!("udp://127.0.0.1:{port}")).expect("url"),
    };
    let hub = TrackingHub::start_with(vec![spec], None, Delivery::Every).expect("starts");
    // Give the hub's socket a moment to bind before the first datagram.
    std::thread::sleep(Duration::from_millis(50));
    let target: SocketAddr = format!("127.0.0.1:{port}").parse().expect("addr");
    let emitter = PiksiEmitter::spawn(
        "loopback",
        SimPiksi::new(config),
        target,
        LinkImpairment::default(),
    )
    .expect("spawns");
    (hub, emitter, start_tow_ms)
}

fn next_state(hub: &TrackingHub) -> TrackedState {
    let until = Instant::now() + Duration::from_secs(10);
    loop {
        let left = until.saturating_duration_since(Instant::now());
        match hub.events().recv_timeout(left).expect("a state in time") {
            TrackingEvent::State { state, .. } => return state,
            _ => continue,
        }
    }
}

#[test]
fn the_published_head_and_gaze_follow_a_walking_subject() {
    let (hub, emitter, start_tow_ms) = walking_pair();
    let control = emitter.control();
    let mut worst_m = 0.0f64;
    let mut worst_gaze_deg = 0.0f64;
    let mut with_gaze = 0;
    for k in 0..40 {
        let state = next_state(&hub);
        let t_sim_s = state.t_s - f64::from(start_tow_ms) / 1000.0;
        let truth = control.truth(t_sim_s);
        assert_eq!(state.fix, FixMode::Fixed);
        if k < 5 {
            continue; // the filter's start-up
        }
        worst_m = worst_m.max((state.position_m - truth.head_m).norm());
        if let Some(gaze) = state.gaze {
            with_gaze += 1;
            worst_gaze_deg = worst_gaze_deg.max(gaze.angle(&truth.gaze()).to_degrees());
        }
    }
    // RTK with centimetre errors, a 22 cm lever arm turned by the estimated attitude.
    assert!(worst_m < 0.06, "head position error up to {worst_m} m");
    assert!(with_gaze > 25, "{with_gaze} states with a gaze");
    assert!(
        worst_gaze_deg < 10.0,
        "gaze error up to {worst_gaze_deg} deg"
    );
    let stats = emitter.stop();
    assert_eq!(stats.dropped, 0);
}

#[test]
fn fix_loss_and_a_dead_link_are_flagged() {
    let (hub, emitter, _) = walking_pair();
    let control = emitter.control();
    for _ in 0..5 {
        assert!(!next_state(&hub).stale);
    }
    control.set_fix(FixRequest::Spp);
    let until = Instant::now() + Duration::from_secs(10);
    let mut saw_change = false;
    while !saw_change {
        let left = until.saturating_duration_since(Instant::now());
        if let TrackingEvent::FixChanged { to, .. } =
            hub.events().recv_timeout(left).expect("in time")
        {
            saw_change = to == FixMode::Spp;
        }
    }
    assert!(next_state(&hub).stale);
    control.set_loss_probability(1.0);
    let silent = loop {
        let left = until.saturating_duration_since(Instant::now());
        if let TrackingEvent::Silent { age_s, .. } =
            hub.events().recv_timeout(left).expect("in time")
        {
            break age_s;
        }
    };
    assert!(silent > 0.5);
    assert!(hub.snapshot(0).is_stale(Instant::now()));
    emitter.stop();
}
