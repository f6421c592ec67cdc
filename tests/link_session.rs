//! The vehicle link's session against a scripted vehicle on a loopback UDP socket (real MAVLink
//! 2 frames both ways): the ground-station heartbeat, telemetry into the vehicle state, bad
//! frames counted and ignored, commands re-sent until acknowledged, a mode change confirmed by
//! the heartbeat, the `.tlog` of both directions, a stream stopped by abort-and-hold before
//! BRAKE, and signing.

#[path = "support/temp_dir.rs"]
mod temp_dir;
#[path = "support/trajectories.rs"]
mod trajectories;

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use cinepilot::link::frame::MavFramer;
use cinepilot::link::setpoint::{GimbalCommand, WorldFrame};
use cinepilot::link::signing::Signing;
use cinepilot::link::{
    CopterMode, LinkError, LinkUrl, Session, SessionSettings, Stream, StreamSettings,
    TakeOffTimeouts, abort_and_hold, encode_v2, read_tlog,
};
use mavlink::dialects::ardupilotmega::{
    COMMAND_ACK_DATA, EKF_STATUS_REPORT_DATA, EkfStatusFlags, GPS_RAW_INT_DATA, GpsFixType,
    HEARTBEAT_DATA, HOME_POSITION_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavResult,
    MavState, MavType,
};
use mavlink::{MavHeader, Message};

/// What the scripted vehicle received: when, from whom, what, and whether it was signed.
type Received = Arc<Mutex<Vec<(Instant, MavHeader, MavMessage, bool)>>>;

/// A scripted vehicle: answers heartbeats with its mode, acks commands after `ignore_first`
/// copies, switches mode on MAV_CMD_DO_SET_MODE, and logs what it received.
struct FakeVehicle {
    addr: SocketAddr,
    mode: Arc<AtomicU32>,
    received: Received,
    /// The autopilot stops sending anything (it dies; its gimbal may go on).
    mute: Arc<AtomicBool>,
    /// A MAVLink gimbal on the same system beats too (component 154, custom_mode 0).
    gimbal: Arc<AtomicBool>,
    /// A mode the vehicle neither acknowledges nor switches to (`u32::MAX`: none).
    deaf_to: Arc<AtomicU32>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

fn heartbeat(mode: u32) -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: mode,
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// What says the scripted vehicle can arm: a 3D fix, an EKF with an absolute position, a home.
fn ready_telemetry() -> [MavMessage; 3] {
    [
        MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
            time_usec: 0,
            lat: 374_275_000,
            lon: -1_221_697_000,
            alt: 30_000,
            eph: 70,
            epv: 110,
            vel: 0,
            cog: 0,
            fix_type: GpsFixType::GPS_FIX_TYPE_3D_FIX,
            satellites_visible: 14,
        }),
        MavMessage::EKF_STATUS_REPORT(EKF_STATUS_REPORT_DATA {
            velocity_variance: 0.02,
            pos_horiz_variance: 0.02,
            pos_vert_variance: 0.02,
            compass_variance: 0.01,
            terrain_alt_variance: 0.0,
            flags: EkfStatusFlags::EKF_ATTITUDE
                | EkfStatusFlags::EKF_VELOCITY_HORIZ
                | EkfStatusFlags::EKF_VELOCITY_VERT
                | EkfStatusFlags::EKF_POS_HORIZ_ABS
                | EkfStatusFlags::EKF_POS_VERT_ABS,
        }),
        MavMessage::HOME_POSITION(HOME_POSITION_DATA {
            latitude: 374_275_000,
            longitude: -1_221_697_000,
            altitude: 30_000,
            x: 0.0,
            y: 0.0,
            z: 0.0,
            q: [1.0, 0.0, 0.0, 0.0],
            approach_x: 0.0,
            approach_y: 0.0,
            approach_z: 0.0,
        }),
    ]
}

const VEHICLE: MavHeader = MavHeader {
    system_id: 1,
    component_id: 1,
    sequence: 0,
};

const GIMBAL: MavHeader = MavHeader {
    system_id: 1,
    component_id: 154,
    sequence: 0,
};

fn gimbal_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GIMBAL,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

impl FakeVehicle {
    fn start(ignore_first: u32, junk: Vec<u8>) -> FakeVehicle {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
        socket
            .set_read_timeout(Some(Duration::from_millis(10)))
            .expect("timeout");
        let addr = socket.local_addr().expect("addr");
        let mode = Arc::new(AtomicU32::new(0));
        let received = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let mute = Arc::new(AtomicBool::new(false));
        let gimbal = Arc::new(AtomicBool::new(false));
        let (m, r, s, quiet) = (mode.clone(), received.clone(), stop.clone(), mute.clone());
        let with_gimbal = gimbal.clone();
        let deaf_to = Arc::new(AtomicU32::new(u32::MAX));
        let deaf = deaf_to.clone();
        let thread = std::thread::spawn(move || {
            let mut framer = MavFramer::new();
            let mut peer = None;
            let mut buf = [0u8; 2048];
            let mut next_beat = Instant::now();
            let mut commands_seen = 0;
            while !s.load(Ordering::SeqCst) {
                if let Ok((n, from)) = socket.recv_from(&mut buf) {
                    if peer.is_none() && !junk.is_empty() {
                        let _ = socket.send_to(&junk, from);
                    }
                    peer = Some(from);
                    framer.push(&buf[..n]);
                }
                while let Some(f) = framer.next_frame() {
                    r.lock()
                        .unwrap()
                        .push((Instant::now(), f.header, f.message.clone(), f.signed));
                    if let MavMessage::COMMAND_LONG(c) = &f.message {
                        commands_seen += 1;
                        if commands_seen <= ignore_first
                            || (c.command == MavCmd::MAV_CMD_DO_SET_MODE
                                && c.param2 as u32 == deaf.load(Ordering::SeqCst))
                        {
                            continue;
                        }
                        if c.command == MavCmd::MAV_CMD_DO_SET_MODE {
                            m.store(c.param2 as u32, Ordering::SeqCst);
                        }
                        let ack = MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                            command: c.command,
                            result: MavResult::MAV_RESULT_ACCEPTED,
                        });
                        if let Some(p) = peer {
                            let _ = socket.send_to(&encode_v2(VEHICLE, &ack), p);
                        }
                        // A mode change shows in the next heartbeat at once.
                        next_beat = Instant::now();
                    }
                }
                if let Some(p) = peer
                    && Instant::now() >= next_beat
                {
                    if !quiet.load(Ordering::SeqCst) {
                        let beat = heartbeat(m.load(Ordering::SeqCst));
                        let _ = socket.send_to(&encode_v2(VEHICLE, &beat), p);
                        for message in ready_telemetry() {
                            let _ = socket.send_to(&encode_v2(VEHICLE, &message), p);
                        }
                    }
                    if with_gimbal.load(Ordering::SeqCst) {
                        let _ = socket.send_to(&encode_v2(GIMBAL, &gimbal_heartbeat()), p);
                    }
                    next_beat = Instant::now() + Duration::from_millis(100);
                }
            }
        });
        FakeVehicle {
            addr,
            mode,
            received,
            mute,
            gimbal,
            deaf_to,
            stop,
            thread: Some(thread),
        }
    }

    fn count(&self, pick: impl Fn(&MavMessage) -> bool) -> usize {
        self.received
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, _, m, _)| pick(m))
            .count()
    }
}

impl Drop for FakeVehicle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn session_to(vehicle: &FakeVehicle, tlog_dir: Option<&std::path::Path>) -> Session {
    let mut settings =
        SessionSettings::new(LinkUrl::parse(&format!("udpout:{}", vehicle.addr)).expect("url"));
    settings.tlog_dir = tlog_dir.map(|d| d.to_owned());
    Session::open(settings).expect("opens")
}

#[test]
fn heartbeats_flow_both_ways_and_a_mode_change_is_confirmed_by_the_heartbeat() {
    let vehicle = FakeVehicle::start(0, Vec::new());
    let dir = temp_dir::TempDir::new("link_session", "modes");
    let mut session = session_to(&vehicle, Some(&dir.0));
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    assert_eq!(session.state().mode(), Some(CopterMode::Stabilize));
    let took = session
        .set_mode(CopterMode::Guided, Duration::from_secs(5))
        .expect("guided");
    assert!(took < Duration::from_secs(2), "{took:?}");
    assert_eq!(vehicle.mode.load(Ordering::SeqCst), 4);
    // A gimbal's heartbeat (custom_mode 0, STABILIZE's number) does not change the mode.
    vehicle.gimbal.store(true, Ordering::SeqCst);
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(session.state().mode(), Some(CopterMode::Guided));
    let gcs_beats = vehicle
        .count(|m| matches!(m, MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS));
    assert!(gcs_beats >= 1);
    // The tlog holds both directions.
    let path = session.tlog_path().expect("a tlog");
    session.close();
    let (records, counts) = read_tlog(&std::fs::read(path).expect("tlog"));
    assert_eq!(counts.bad, 0);
    let from_gcs = records
        .iter()
        .filter(|r| r.frame.header.system_id == 255)
        .count();
    let from_vehicle = records
        .iter()
        .filter(|r| r.frame.header.system_id == 1)
        .count();
    assert!(
        from_gcs >= 2 && from_vehicle >= 2,
        "{from_gcs} {from_vehicle}"
    );
}

#[test]
fn commands_are_resent_until_acknowledged_and_bad_frames_are_counted() {
    // Junk, a truncated frame, a bit-flipped frame and an unknown message id come first.
    let good = encode_v2(VEHICLE, &heartbeat(0));
    let mut junk = vec![0u8, 1, 2, 0xFD, 3];
    let mut flipped = good.clone();
    flipped[11] ^= 0x20;
    junk.extend_from_slice(&flipped);
    let mut unknown = good.clone();
    unknown[7] = 0xEE;
    unknown[8] = 0xEE;
    junk.extend_from_slice(&unknown);
    // A good CRC over a payload that does not parse: MAV_AUTOPILOT 200 does not exist.
    let mut unparsable = good.clone();
    unparsable[15] = 200;
    let crc = mavlink::calculate_crc(&unparsable[1..19], MavMessage::extra_crc(0));
    unparsable[19..21].copy_from_slice(&crc.to_le_bytes());
    junk.extend_from_slice(&unparsable);
    junk.extend_from_slice(&good[..6]);
    let vehicle = FakeVehicle::start(2, junk);
    let session = session_to(&vehicle, None);
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    session
        .command(
            "arming",
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            Duration::from_secs(5),
        )
        .expect("acknowledged");
    let sent = vehicle.count(|m| matches!(m, MavMessage::COMMAND_LONG(_)));
    assert!(sent >= 3, "sent {sent} times");
    let stats = session.stats();
    assert!(stats.crc_errors >= 1, "{stats:?}");
    assert!(stats.unknown >= 1, "{stats:?}");
    assert_eq!(stats.parse_errors, 1, "{stats:?}");
    assert!(stats.truncated >= 1, "{stats:?}");
    assert!(stats.by_name["HEARTBEAT"] >= 1);
}

#[test]
fn abort_and_hold_stops_the_stream_before_brake_and_waits_for_the_heartbeat() {
    use cinepilot::core::timing::TimedTrajectory;
    let vehicle = FakeVehicle::start(0, Vec::new());
    let session = Arc::new(session_to(&vehicle, None));
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    let trajectory: TimedTrajectory = support_trajectory();
    let world = WorldFrame {
        origin: cinepilot::tracking::GeodeticOrigin {
            lat_deg: 37.4275,
            lon_deg: -122.1697,
            height_m: 30.0,
        },
        home_m: cinepilot::core::geometry::Vec3::zeros(),
        ekf_origin_m: None,
    };
    let stream = Stream::start(
        session.clone(),
        trajectory,
        StreamSettings {
            world,
            gimbal: GimbalCommand::MountControl,
        },
        None,
    )
    .expect("streams");
    std::thread::sleep(Duration::from_millis(400));
    let took = abort_and_hold(
        &session,
        Some(&stream.abort_handle()),
        Duration::from_secs(5),
    )
    .expect("brake confirmed");
    let report = stream.join();
    assert_eq!(report.stopped.as_deref(), Some("aborted"));
    assert!(
        report.sent >= 5 && report.sent < report.planned,
        "{report:?}"
    );
    assert_eq!(vehicle.mode.load(Ordering::SeqCst), 17);
    assert!(took < Duration::from_secs(1), "{took:?}");
    // No setpoint after the first BRAKE request.
    let received = vehicle.received.lock().unwrap().clone();
    let brake_at = received
        .iter()
        .find(|(_, _, m, _)| matches!(m, MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_DO_SET_MODE && c.param2 == 17.0))
        .map(|(t, _, _, _)| *t)
        .expect("a BRAKE request");
    let late = received
        .iter()
        .filter(|(t, _, m, _)| {
            *t > brake_at && matches!(m, MavMessage::SET_POSITION_TARGET_GLOBAL_INT(_))
        })
        .count();
    assert_eq!(late, 0, "setpoints after BRAKE");
}

#[test]
fn abort_and_hold_ends_an_action_under_way_and_nothing_it_sends_follows_the_brake() {
    let vehicle = FakeVehicle::start(0, Vec::new());
    // The vehicle does not take GUIDED: the take-off keeps asking for it.
    vehicle.deaf_to.store(4, Ordering::SeqCst);
    let session = Arc::new(session_to(&vehicle, None));
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    let taking_off = session.clone();
    let take_off = std::thread::spawn(move || {
        taking_off.take_off(5.0, TakeOffTimeouts::default(), &mut |_| {})
    });
    std::thread::sleep(Duration::from_millis(600));
    abort_and_hold(&session, None, Duration::from_secs(5)).expect("BRAKE confirmed");
    let aborted_at = Instant::now();
    let result = take_off.join().expect("take-off thread");
    assert!(matches!(result, Err(LinkError::Held { .. })), "{result:?}");
    assert!(aborted_at.elapsed() < Duration::from_millis(500));
    assert_eq!(vehicle.mode.load(Ordering::SeqCst), 17);
    // Only BRAKE requests after the first one: no GUIDED, no arming, no take-off.
    let received = vehicle.received.lock().unwrap().clone();
    let is_brake = |m: &MavMessage| {
        matches!(m, MavMessage::COMMAND_LONG(c)
            if c.command == MavCmd::MAV_CMD_DO_SET_MODE && c.param2 == 17.0)
    };
    let brake_at = received
        .iter()
        .find(|(_, _, m, _)| is_brake(m))
        .map(|(t, _, _, _)| *t)
        .expect("a BRAKE request");
    let guided_before = received
        .iter()
        .filter(|(t, _, m, _)| {
            *t < brake_at
                && matches!(m, MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_DO_SET_MODE)
        })
        .count();
    assert!(guided_before >= 2, "GUIDED asked {guided_before} times");
    let late = received
        .iter()
        .filter(|(t, _, m, _)| {
            *t > brake_at && matches!(m, MavMessage::COMMAND_LONG(_)) && !is_brake(m)
        })
        .count();
    assert_eq!(late, 0, "commands after BRAKE");
    // Resuming is an explicit action, and it is carried out.
    session
        .set_mode(CopterMode::Land, Duration::from_secs(5))
        .expect("LAND after the hold");
}

#[test]
// REQUEST_DATA_STREAM is deprecated in MAVLink and still what older ArduCopter needs.
#[allow(deprecated)]
fn telemetry_falls_back_to_request_data_stream_where_message_intervals_go_unanswered() {
    // Older firmware: no command is ever acknowledged.
    let vehicle = FakeVehicle::start(u32::MAX, Vec::new());
    let session = session_to(&vehicle, None);
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    let asked_at = Instant::now();
    session.request_telemetry().expect("asked");
    // One unanswered request is enough to fall back; the rest are not waited for.
    assert!(asked_at.elapsed() < Duration::from_millis(1500));
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(
        vehicle.count(|m| matches!(m, MavMessage::REQUEST_DATA_STREAM(r) if r.start_stop == 1)),
        1
    );
}

#[test]
fn a_stream_stops_itself_when_the_vehicle_falls_silent() {
    let vehicle = FakeVehicle::start(0, Vec::new());
    let session = Arc::new(session_to(&vehicle, None));
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    let world = WorldFrame {
        origin: cinepilot::tracking::GeodeticOrigin {
            lat_deg: 37.4275,
            lon_deg: -122.1697,
            height_m: 30.0,
        },
        home_m: cinepilot::core::geometry::Vec3::zeros(),
        ekf_origin_m: None,
    };
    let stream = Stream::start(
        session.clone(),
        support_trajectory(),
        StreamSettings {
            world,
            gimbal: GimbalCommand::ManagerV2,
        },
        Some(cinepilot::link::link_guard(session.clone())),
    )
    .expect("streams");
    std::thread::sleep(Duration::from_millis(300));
    // The autopilot falls silent; its gimbal's heartbeats do not keep the link alive.
    vehicle.gimbal.store(true, Ordering::SeqCst);
    vehicle.mute.store(true, Ordering::SeqCst);
    let report = stream.join();
    let reason = report.stopped.clone().expect("stopped by the guard");
    assert!(reason.starts_with("link lost"), "{reason}");
    // Two seconds of silence, then the next tick stops it: well before the 4 s plan ends.
    assert!(report.sent < report.planned, "{report:?}");
}

#[test]
fn a_tcp_link_that_drops_is_reconnected() {
    use std::io::Write;
    use std::net::TcpListener;
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let url = format!("tcpout:{}", listener.local_addr().expect("addr"));
    let accept = |listener: &TcpListener| {
        listener.set_nonblocking(true).expect("nonblocking");
        let until = Instant::now() + Duration::from_secs(10);
        loop {
            match listener.accept() {
                Ok((stream, _)) => return stream,
                Err(_) if Instant::now() < until => std::thread::sleep(Duration::from_millis(5)),
                Err(e) => panic!("no connection: {e}"),
            }
        }
    };
    let session_thread = {
        let url = url.clone();
        std::thread::spawn(move || {
            Session::open(SessionSettings::new(LinkUrl::parse(&url).unwrap()))
        })
    };
    let mut first = accept(&listener);
    let session = session_thread.join().unwrap().expect("session");
    first
        .write_all(&encode_v2(VEHICLE, &heartbeat(0)))
        .expect("send");
    session
        .wait_for_heartbeat(Duration::from_secs(5))
        .expect("heartbeat");
    drop(first);
    // The session reconnects by itself; the vehicle's heartbeat arrives on the new connection.
    let mut second = accept(&listener);
    second
        .write_all(&encode_v2(VEHICLE, &heartbeat(4)))
        .expect("send");
    let until = Instant::now() + Duration::from_secs(5);
    while session.state().mode() != Some(CopterMode::Guided) {
        assert!(
            Instant::now() < until,
            "no heartbeat after the reconnection"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn with_signing_required_outgoing_frames_are_signed_and_unsigned_ones_are_dropped() {
    let vehicle = FakeVehicle::start(0, Vec::new());
    let mut settings =
        SessionSettings::new(LinkUrl::parse(&format!("udpout:{}", vehicle.addr)).expect("url"));
    settings.signing = Some(Signing {
        key: [42u8; 32],
        link_id: 3,
        require_signed: true,
    });
    let session = Session::open(settings).expect("opens");
    std::thread::sleep(Duration::from_millis(1500));
    // The scripted vehicle does not sign: nothing of it is taken, and it is counted.
    assert!(session.state().heartbeat.is_none());
    assert!(
        session.signing_counts().unsigned >= 1,
        "{:?}",
        session.signing_counts()
    );
    let received = vehicle.received.lock().unwrap().clone();
    assert!(!received.is_empty());
    assert!(received.iter().all(|(_, _, _, signed)| *signed));
}

/// A short straight move at 25 Hz (4 s), as the planner would produce.
fn support_trajectory() -> cinepilot::core::timing::TimedTrajectory {
    trajectories::straight(
        cinepilot::core::geometry::Vec3::new(0.0, 0.0, 5.0),
        1.0,
        4.0,
    )
}
