//! The simulated Solo (issue 5) over real MAVLink 2 on loopback UDP, the test acting as the
//! ground station with its own socket and the `mavlink` crate's framing: heartbeat and
//! telemetry rates; arming, takeoff, GUIDED arcs, BRAKE, GUID_TIMEOUT (1 s and the 3 s default),
//! LOITER without sticks, LAND; the gimbal; garbage on the link; loopback only; and the
//! simulated Piksi it carries.

#![allow(deprecated)] // REQUEST_DATA_STREAM and MAV_CMD_DO_MOUNT_CONTROL: ArduCopter honours them.

use std::collections::VecDeque;
use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::sim::piksi::SimError;
use cinepilot::sim::solo::{FlightMode, SoloConfig, SoloPiksiConfig, SoloServer};
use cinepilot::tracking::{GeodeticOrigin, decode_all};
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, GIMBAL_MANAGER_SET_PITCHYAW_DATA, GimbalManagerFlags, HEARTBEAT_DATA,
    MavAutopilot, MavCmd, MavDataStream, MavFrame, MavMessage, MavModeFlag, MavParamType,
    MavResult, MavState, MavType, PARAM_REQUEST_READ_DATA, PARAM_SET_DATA,
    PositionTargetTypemask as Mask, REQUEST_DATA_STREAM_DATA, SET_POSITION_TARGET_GLOBAL_INT_DATA,
    SET_POSITION_TARGET_LOCAL_NED_DATA,
};
use mavlink::{MavHeader, MavlinkReader, Message, write_v2_msg};
use sbp::Sbp;

/// The test's ground station.
struct Gcs {
    socket: UdpSocket,
    vehicle: SocketAddr,
    sequence: u8,
    pending: VecDeque<(Instant, MavMessage)>,
}

impl Gcs {
    fn new() -> Self {
        let socket = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
        socket
            .set_read_timeout(Some(Duration::from_millis(20)))
            .unwrap();
        Self {
            vehicle: socket.local_addr().unwrap(),
            socket,
            sequence: 0,
            pending: VecDeque::new(),
        }
    }

    fn addr(&self) -> SocketAddr {
        self.socket.local_addr().unwrap()
    }

    /// A simulated Solo sending to this ground station.
    fn fly(config: impl FnOnce(&mut SoloConfig)) -> (Self, SoloServer) {
        let mut gcs = Self::new();
        let mut c = SoloConfig::with_gcs(gcs.addr());
        config(&mut c);
        let server = SoloServer::spawn(c).unwrap();
        gcs.vehicle = server.local_addr();
        (gcs, server)
    }

    fn send_bytes(&self, bytes: &[u8]) {
        self.socket.send_to(bytes, self.vehicle).unwrap();
    }

    fn send(&mut self, message: &MavMessage) {
        let header = MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: self.sequence,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let mut bytes = Vec::new();
        write_v2_msg(&mut bytes, header, message).unwrap();
        self.send_bytes(&bytes);
    }

    /// The next message, within `timeout`.
    fn recv(&mut self, timeout: Duration) -> Option<(Instant, MavMessage)> {
        let deadline = Instant::now() + timeout;
        let mut buffer = [0u8; 2048];
        loop {
            if let Some(m) = self.pending.pop_front() {
                return Some(m);
            }
            if Instant::now() >= deadline {
                return None;
            }
            if let Ok((n, _)) = self.socket.recv_from(&mut buffer) {
                let at = Instant::now();
                let mut reader = MavlinkReader::new(&buffer[..n]);
                while let Ok((header, message)) = reader.read_any_message::<MavMessage>() {
                    assert_eq!((header.system_id, header.component_id), (1, 1));
                    self.pending.push_back((at, message));
                }
            }
        }
    }

    /// Forget what has arrived so far: what comes next is fresh.
    fn drain(&mut self) {
        self.pending.clear();
        self.socket.set_nonblocking(true).unwrap();
        let mut buffer = [0u8; 2048];
        while self.socket.recv_from(&mut buffer).is_ok() {}
        self.socket.set_nonblocking(false).unwrap();
    }

    /// The first message `pick` accepts, within `timeout`.
    fn wait_for<T>(
        &mut self,
        timeout: Duration,
        mut pick: impl FnMut(&MavMessage) -> Option<T>,
    ) -> Option<T> {
        let deadline = Instant::now() + timeout;
        while let Some(left) = deadline.checked_duration_since(Instant::now()) {
            match self.recv(left) {
                Some((_, m)) => {
                    if let Some(t) = pick(&m) {
                        return Some(t);
                    }
                }
                None => return None,
            }
        }
        None
    }

    /// Everything received over `duration`, with arrival times.
    fn collect(&mut self, duration: Duration) -> Vec<(Instant, MavMessage)> {
        let deadline = Instant::now() + duration;
        let mut out = Vec::new();
        while let Some(left) = deadline.checked_duration_since(Instant::now()) {
            if let Some(m) = self.recv(left) {
                out.push(m);
            }
        }
        out
    }

    /// Send a COMMAND_LONG and wait for its ACK. What had arrived before is dropped first: a
    /// socket left unread fills up, and a full one would drop the ACK.
    fn command(&mut self, command: MavCmd, params: [f32; 7]) -> MavResult {
        self.drain();
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            param5: params[4],
            param6: params[5],
            param7: params[6],
            command,
            target_system: 1,
            target_component: 1,
            confirmation: 0,
        }));
        self.wait_for(Duration::from_secs(2), |m| match m {
            MavMessage::COMMAND_ACK(a) if a.command == command => Some(a.result),
            _ => None,
        })
        .expect("COMMAND_ACK")
    }

    fn set_mode(&mut self, mode: FlightMode) -> MavResult {
        let flag = f32::from(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits());
        self.command(
            MavCmd::MAV_CMD_DO_SET_MODE,
            [flag, mode.custom_mode() as f32, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    }

    /// The next heartbeat sent from now.
    fn heartbeat(&mut self) -> HEARTBEAT_DATA {
        self.drain();
        self.wait_for(Duration::from_secs(2), |m| match m {
            MavMessage::HEARTBEAT(h) => Some(h.clone()),
            _ => None,
        })
        .expect("HEARTBEAT")
    }

    /// GUIDED, armed, at `height_m` above home.
    fn take_off(&mut self, server: &SoloServer, height_m: f32) {
        assert_eq!(
            self.set_mode(FlightMode::Guided),
            MavResult::MAV_RESULT_ACCEPTED
        );
        assert_eq!(
            self.command(
                MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
            ),
            MavResult::MAV_RESULT_ACCEPTED
        );
        assert_eq!(
            self.command(
                MavCmd::MAV_CMD_NAV_TAKEOFF,
                [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, height_m]
            ),
            MavResult::MAV_RESULT_ACCEPTED
        );
        let reached = until(Duration::from_secs(15), || {
            let t = server.truth();
            (t.position_m.z - f64::from(height_m)).abs() < 0.05 && t.velocity_m_s.norm() < 0.05
        });
        assert!(reached, "{:?}", server.truth());
    }

    fn param_set(&mut self, name: &str, value: f32) -> f32 {
        self.drain();
        self.send(&MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }));
        self.param_value(name)
    }

    fn param_read(&mut self, name: &str) -> f32 {
        self.drain();
        self.send(&MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: -1,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
        }));
        self.param_value(name)
    }

    fn param_value(&mut self, name: &str) -> f32 {
        self.wait_for(Duration::from_secs(2), |m| match m {
            MavMessage::PARAM_VALUE(v) if v.param_id.to_str() == Ok(name) => Some(v.param_value),
            _ => None,
        })
        .expect("PARAM_VALUE")
    }
}

/// Poll `done` every 10 ms until it holds or `timeout` passes.
fn until(timeout: Duration, mut done: impl FnMut() -> bool) -> bool {
    let deadline = Instant::now() + timeout;
    while Instant::now() < deadline {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    done()
}

fn sleep_s(s: f64) {
    std::thread::sleep(Duration::from_secs_f64(s));
}

/// A LOCAL_NED setpoint from ENU vectors; `None` groups are ignored; yaw ignored.
fn local(p: Option<Vec3>, v: Option<Vec3>, a: Option<Vec3>) -> MavMessage {
    let mut mask =
        Mask::POSITION_TARGET_TYPEMASK_YAW_IGNORE | Mask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
    let mut group = |v: Option<Vec3>, bits: u16| {
        if v.is_none() {
            mask |= Mask::from_bits_retain(bits);
        }
        v.unwrap_or_else(Vec3::zeros)
    };
    let (p, v, a) = (group(p, 0x7), group(v, 0x38), group(a, 0x1C0));
    MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms: 0,
        x: p.y as f32,
        y: p.x as f32,
        z: -p.z as f32,
        vx: v.y as f32,
        vy: v.x as f32,
        vz: -v.z as f32,
        afx: a.y as f32,
        afy: a.x as f32,
        afz: -a.z as f32,
        yaw: 0.0,
        yaw_rate: 0.0,
        type_mask: mask,
        target_system: 1,
        target_component: 1,
        coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
    })
}

#[test]
fn heartbeat_comes_at_1_hz_with_the_mode() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    let window = gcs.collect(Duration::from_millis(3500));
    let beats: Vec<&HEARTBEAT_DATA> = window
        .iter()
        .filter_map(|(_, m)| match m {
            MavMessage::HEARTBEAT(h) => Some(h),
            _ => None,
        })
        .collect();
    assert!((3..=4).contains(&beats.len()), "{} heartbeats", beats.len());
    let h = beats[0];
    assert_eq!(h.mavtype, MavType::MAV_TYPE_QUADROTOR);
    assert_eq!(h.autopilot, MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA);
    assert_eq!(h.custom_mode, 0);
    assert!(
        h.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    );
    assert!(
        !h.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
    );
    assert_eq!(h.system_status, MavState::MAV_STATE_STANDBY);
    // Telemetry at its default rates: position 4 Hz, attitude 4 Hz, status 2 Hz.
    let count = |id: u32| window.iter().filter(|(_, m)| m.message_id() == id).count();
    assert!(
        (12..=16).contains(&count(33)),
        "GLOBAL_POSITION_INT {}",
        count(33)
    );
    assert!((12..=16).contains(&count(30)), "ATTITUDE {}", count(30));
    for id in [1, 24, 32, 74, 147, 193, 285, 158] {
        assert!(count(id) >= 6, "message {id}: {}", count(id));
    }
    assert_eq!(
        gcs.set_mode(FlightMode::Guided),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let guided = gcs
        .wait_for(Duration::from_secs(2), |m| match m {
            MavMessage::HEARTBEAT(h) if h.custom_mode == 4 => Some(h.clone()),
            _ => None,
        })
        .expect("a GUIDED heartbeat");
    assert!(
        guided
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED)
    );
    // An unknown or unsimulated mode is refused.
    let flag = f32::from(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits());
    let poshold = gcs.command(
        MavCmd::MAV_CMD_DO_SET_MODE,
        [flag, 16.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(poshold, MavResult::MAV_RESULT_FAILED);
    server.stop();
}

#[test]
fn telemetry_rates_follow_requests() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    let interval = gcs.command(
        MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
        [33.0, 50_000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(interval, MavResult::MAV_RESULT_ACCEPTED);
    gcs.send(&MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
        req_message_rate: 0,
        target_system: 1,
        target_component: 1,
        req_stream_id: MavDataStream::MAV_DATA_STREAM_EXTRA1,
        start_stop: 0,
    }));
    gcs.collect(Duration::from_millis(300));
    let window = gcs.collect(Duration::from_secs(2));
    let count = |id: u32| window.iter().filter(|(_, m)| m.message_id() == id).count();
    assert!(
        (36..=44).contains(&count(33)),
        "GLOBAL_POSITION_INT {}",
        count(33)
    );
    assert_eq!(count(30), 0, "ATTITUDE");
    // HOME_POSITION on request; a message it never sends is refused.
    let home = gcs.command(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [242.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(home, MavResult::MAV_RESULT_ACCEPTED);
    let home = gcs
        .wait_for(Duration::from_secs(1), |m| match m {
            MavMessage::HOME_POSITION(h) => Some(h.clone()),
            _ => None,
        })
        .expect("HOME_POSITION");
    assert_eq!(
        (home.latitude, home.longitude),
        (374_275_000, -1_221_697_000)
    );
    let never = gcs.command(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [9999.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(never, MavResult::MAV_RESULT_FAILED);
    server.stop();
}

#[test]
fn arm_and_take_off_to_5_m_with_the_piksi_on_board() {
    let piksi = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
    piksi
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    let piksi_addr = piksi.local_addr().unwrap();
    let (mut gcs, server) = Gcs::fly(|c| c.piksi = Some(SoloPiksiConfig::rtk(piksi_addr)));
    // Not armable in STABILIZE, and no takeoff unarmed.
    let stabilize = gcs.command(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(stabilize, MavResult::MAV_RESULT_FAILED);
    gcs.take_off(&server, 5.0);
    gcs.drain();
    let relative_alt_mm = gcs
        .wait_for(Duration::from_secs(2), |m| match m {
            MavMessage::GLOBAL_POSITION_INT(g) => Some(g.relative_alt),
            _ => None,
        })
        .unwrap();
    assert!((relative_alt_mm - 5000).abs() < 60, "{relative_alt_mm}");
    let h = gcs.heartbeat();
    assert!(
        h.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
    );
    assert_eq!(h.system_status, MavState::MAV_STATE_ACTIVE);
    // The Piksi on board reports the antenna, 10 cm above the centre, in fixed RTK.
    let mut bytes = Vec::new();
    let mut buffer = [0u8; 1024];
    let deadline = Instant::now() + Duration::from_millis(600);
    while Instant::now() < deadline {
        if let Ok((n, _)) = piksi.recv_from(&mut buffer) {
            bytes.extend_from_slice(&buffer[..n]);
        }
    }
    let (messages, _) = decode_all(&bytes[..]);
    let baseline = messages
        .iter()
        .rev()
        .find_map(|m| match m {
            Sbp::MsgBaselineNed(b) => Some(b.clone()),
            _ => None,
        })
        .expect("MSG_BASELINE_NED");
    assert_eq!(baseline.flags & 0x7, 4, "fixed RTK");
    let enu = Vec3::new(
        f64::from(baseline.e),
        f64::from(baseline.n),
        -f64::from(baseline.d),
    ) / 1000.0;
    let antenna = server.truth().position_m + Vec3::new(0.0, 0.0, 0.1);
    assert!((enu - antenna).norm() < 0.15, "{enu:?} vs {antenna:?}");
    let stats = server.stop();
    assert!(stats.piksi_frames_out > 100 && stats.frames_in >= 3);
}

/// Fly a 10 m radius arc at 2 m/s for 7 s at 25 Hz, each setpoint made by `message` from ENU
/// position, velocity and acceleration; the RMS distance to the plan after the first 3 s.
fn arc_rms_m(
    gcs: &mut Gcs,
    server: &SoloServer,
    message: impl Fn(Vec3, Vec3, Vec3) -> MavMessage,
) -> f64 {
    let (r, speed) = (10.0, 2.0);
    let w = speed / r;
    let centre = server.truth().position_m + Vec3::new(0.0, r, 0.0);
    let start = Instant::now();
    let (mut sum, mut n) = (0.0, 0);
    for i in 0..175 {
        let t = f64::from(i) * 0.04;
        let th = w * t;
        let p = centre + Vec3::new(r * th.sin(), -r * th.cos(), 0.0);
        let v = Vec3::new(speed * th.cos(), speed * th.sin(), 0.0);
        let a = Vec3::new(-speed * w * th.sin(), speed * w * th.cos(), 0.0);
        gcs.send(&message(p, v, a));
        if t > 3.0 {
            let e = (server.truth().position_m - p).norm();
            sum += e * e;
            n += 1;
        }
        let next = start + Duration::from_secs_f64(t + 0.04);
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    (sum / f64::from(n)).sqrt()
}

#[test]
fn a_guided_arc_with_acceleration_is_followed_closely_from_local_ned_only() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    gcs.take_off(&server, 5.0);
    // SET_POSITION_TARGET_LOCAL_NED: ArduCopter takes the acceleration feed-forward.
    let local_rms = arc_rms_m(&mut gcs, &server, |p, v, a| {
        local(Some(p), Some(v), Some(a))
    });
    // SET_POSITION_TARGET_GLOBAL_INT: it takes position and velocity and drops the
    // acceleration (`set_destination_posvel`), as the real autopilot did on SITL.
    let home = GeodeticOrigin {
        lat_deg: 37.4275,
        lon_deg: -122.1697,
        height_m: 30.0,
    };
    let global_rms = arc_rms_m(&mut gcs, &server, |p, v, a| {
        let (lat, lon, _) = home.geodetic(p);
        MavMessage::SET_POSITION_TARGET_GLOBAL_INT(SET_POSITION_TARGET_GLOBAL_INT_DATA {
            time_boot_ms: 0,
            lat_int: (lat * 1e7).round() as i32,
            lon_int: (lon * 1e7).round() as i32,
            alt: p.z as f32,
            vx: v.y as f32,
            vy: v.x as f32,
            vz: 0.0,
            afx: a.y as f32,
            afy: a.x as f32,
            afz: 0.0,
            yaw: 0.0,
            yaw_rate: 0.0,
            type_mask: Mask::POSITION_TARGET_TYPEMASK_YAW_IGNORE
                | Mask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE,
            target_system: 1,
            target_component: 1,
            coordinate_frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        })
    });
    println!("arc RMS: {local_rms:.3} m from LOCAL_NED, {global_rms:.3} m from GLOBAL_INT");
    // The pure core gives 0.07 m and 0.26 m; the wall clock's jitter adds a little.
    assert!(local_rms < 0.2, "RMS {local_rms} m");
    assert!(
        global_rms > local_rms + 0.1,
        "{global_rms} against {local_rms} m"
    );
    server.stop();
}

#[test]
fn brake_runs_on_as_arducopter_does_then_holds() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    gcs.take_off(&server, 5.0);
    for _ in 0..100 {
        gcs.send(&local(None, Some(Vec3::new(0.0, 4.0, 0.0)), None));
        sleep_s(0.04);
    }
    assert!((server.truth().velocity_m_s.y - 4.0).abs() < 0.2);
    assert_eq!(
        gcs.set_mode(FlightMode::Brake),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let braked = Instant::now();
    // ArduCopter's BRAKE decays the speed with a 1.5 s time constant (its shaping gain
    // PSC_JERK_XY / BRAKE_MODE_DECEL_RATE; 1.38 s times the speed run on, on SITL): from 4 m/s to
    // 0.1 m/s takes ln 40 of them, about 5.5 s.
    let tau_s: f64 = 1.5;
    let expected_s = tau_s * (4.0f64 / 0.1).ln();
    assert!(until(Duration::from_secs_f64(expected_s + 1.0), || server
        .truth()
        .velocity_m_s
        .norm()
        < 0.1));
    let took_s = braked.elapsed().as_secs_f64();
    assert!(
        took_s > 0.7 * expected_s,
        "stopped in {took_s} s: harder than ArduCopter"
    );
    println!(
        "stopped {:.2} s after BRAKE",
        braked.elapsed().as_secs_f64()
    );
    // The velocity I term learned the drag of 4 m/s; unlearning it brings the vehicle back a
    // little behind where it stopped, over a few seconds.
    let stop = server.truth().position_m;
    let mut back = 0.0f64;
    while braked.elapsed() < Duration::from_secs(12) {
        sleep_s(0.05);
        back = back.max((server.truth().position_m - stop).norm());
    }
    assert!(back < 0.4, "came back {back} m");
    let hold = server.truth().position_m;
    for _ in 0..20 {
        sleep_s(0.1);
        assert!((server.truth().position_m - hold).norm() < 0.05);
    }
    assert_eq!(server.truth().mode, FlightMode::Brake);
    server.stop();
}

/// Stream 2 m/s east for 2 s, stop, and see it fly on for about `timeout_s` and then stop.
fn drifts_for_the_timeout(timeout_s: f32, set: bool) {
    let (mut gcs, server) = Gcs::fly(|_| {});
    if set {
        assert_eq!(gcs.param_set("GUID_TIMEOUT", timeout_s), timeout_s);
    }
    assert_eq!(gcs.param_read("GUID_TIMEOUT"), timeout_s);
    gcs.take_off(&server, 5.0);
    for _ in 0..50 {
        gcs.send(&local(None, Some(Vec3::new(2.0, 0.0, 0.0)), None));
        sleep_s(0.04);
    }
    let last = Instant::now();
    let timeout = f64::from(timeout_s);
    sleep_s(timeout - 0.3);
    let v = server.truth().velocity_m_s;
    assert!(
        (v.x - 2.0).abs() < 0.15,
        "{v:?} {:.2} s after the last setpoint",
        last.elapsed().as_secs_f64()
    );
    assert!(until(Duration::from_secs_f64(3.0), || server
        .truth()
        .velocity_m_s
        .norm()
        < 0.1));
    let stopped = last.elapsed().as_secs_f64();
    // The stop from 2 m/s takes about 1.5 s (2.5 m/s^2, jerk 5 m/s^3).
    assert!(
        stopped > timeout + 0.5 && stopped < timeout + 2.6,
        "stopped after {stopped:.2} s"
    );
    let hold = server.truth().position_m;
    sleep_s(1.0);
    assert!((server.truth().position_m - hold).norm() < 0.1);
    server.stop();
}

#[test]
fn guid_timeout_of_1_s_drifts_then_stops() {
    drifts_for_the_timeout(1.0, true);
}

#[test]
fn guid_timeout_default_3_s_drifts_then_stops() {
    drifts_for_the_timeout(3.0, false);
}

#[test]
fn loiter_without_sticks_sinks() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    gcs.take_off(&server, 5.0);
    assert_eq!(
        gcs.set_mode(FlightMode::Loiter),
        MavResult::MAV_RESULT_ACCEPTED
    );
    sleep_s(2.5);
    gcs.drain();
    let sink_cm_s = gcs
        .wait_for(Duration::from_secs(1), |m| match m {
            MavMessage::GLOBAL_POSITION_INT(g) => Some(g.vz),
            _ => None,
        })
        .unwrap();
    assert!(sink_cm_s > 150, "vz {sink_cm_s} cm/s");
    assert!(until(Duration::from_secs(5), || server.truth().on_ground));
    server.stop();
}

#[test]
fn land_lands_and_disarms() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    gcs.take_off(&server, 2.0);
    assert_eq!(
        gcs.command(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert_eq!(gcs.heartbeat().custom_mode, FlightMode::Land.custom_mode());
    sleep_s(2.0);
    let v = server.truth().velocity_m_s.z;
    assert!((v + 0.5).abs() < 0.05, "{v}");
    let disarmed = gcs.wait_for(Duration::from_secs(8), |m| match m {
        MavMessage::HEARTBEAT(h) => (!h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED))
        .then_some(()),
        _ => None,
    });
    assert!(disarmed.is_some());
    let t = server.truth();
    assert!(t.on_ground && !t.armed && t.position_m.z.abs() < 1e-9);
    server.stop();
}

#[test]
fn the_gimbal_follows_the_gimbal_manager() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    let pitch_yaw = |pitch_deg: f32, yaw_rad: f32| {
        MavMessage::GIMBAL_MANAGER_SET_PITCHYAW(GIMBAL_MANAGER_SET_PITCHYAW_DATA {
            flags: GimbalManagerFlags::empty(),
            pitch: pitch_deg.to_radians(),
            yaw: yaw_rad,
            pitch_rate: f32::NAN,
            yaw_rate: f32::NAN,
            target_system: 1,
            target_component: 1,
            gimbal_device_id: 0,
        })
    };
    // As ArduCopter's AP_Mount: a pitch without a yaw is not an angle command, and is dropped.
    gcs.send(&pitch_yaw(-45.0, f32::NAN));
    sleep_s(1.0);
    assert!(server.truth().gimbal_pitch_rad.abs() < 1e-6);
    // Pitch with the yaw straight ahead in the vehicle's frame, as cinepilot sends it.
    gcs.send(&pitch_yaw(-30.0, 0.0));
    sleep_s(1.0);
    gcs.drain();
    let pitch_cdeg = gcs
        .wait_for(Duration::from_secs(1), |m| match m {
            MavMessage::MOUNT_STATUS(s) => Some(s.pointing_a),
            _ => None,
        })
        .unwrap();
    assert_eq!(pitch_cdeg, -3000);
    let q = gcs
        .wait_for(Duration::from_secs(1), |m| match m {
            MavMessage::GIMBAL_DEVICE_ATTITUDE_STATUS(s) => Some(s.q),
            _ => None,
        })
        .unwrap();
    assert!(
        (2.0 * q[2].atan2(q[0]) - (-30f32).to_radians()).abs() < 1e-3,
        "{q:?}"
    );
    let mount = gcs.command(
        MavCmd::MAV_CMD_DO_MOUNT_CONTROL,
        [-60.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0],
    );
    assert_eq!(mount, MavResult::MAV_RESULT_ACCEPTED);
    assert!(until(Duration::from_secs(2), || (server
        .truth()
        .gimbal_pitch_rad
        .to_degrees()
        + 60.0)
        .abs()
        < 0.01));
    server.stop();
}

fn gcs_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

#[test]
fn garbage_on_the_link_is_ignored() {
    let (mut gcs, server) = Gcs::fly(|_| {});
    gcs.heartbeat();
    // Noise, a truncated frame, a frame with a broken CRC, an id the dialect lacks, a MAVLink 1
    // frame, a frame with a good CRC and a bad enum value, and a message for system 7.
    gcs.send_bytes(&[0x00, 0xFD, 0x01, 0xFE, 0x55, 0xAA]);
    let mut ping = Vec::new();
    let header = MavHeader {
        system_id: 255,
        component_id: 190,
        sequence: 0,
    };
    let arm = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        param1: 1.0,
        param2: 0.0,
        param3: 0.0,
        param4: 0.0,
        param5: 0.0,
        param6: 0.0,
        param7: 0.0,
        command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        target_system: 1,
        target_component: 1,
        confirmation: 0,
    });
    write_v2_msg(&mut ping, header, &arm).unwrap();
    gcs.send_bytes(&ping[..ping.len() - 3]);
    let mut broken = ping.clone();
    let last = broken.len() - 1;
    broken[last] ^= 0xFF;
    gcs.send_bytes(&broken);
    let mut unknown = ping.clone();
    unknown[7] = 0xEE;
    unknown[8] = 0xEE;
    gcs.send_bytes(&unknown);
    let mut v1 = Vec::new();
    mavlink::write_v1_msg(&mut v1, header, &gcs_heartbeat()).unwrap();
    gcs.send_bytes(&v1);
    let mut bad_enum = Vec::new();
    write_v2_msg(&mut bad_enum, header, &gcs_heartbeat()).unwrap();
    let len = usize::from(bad_enum[1]);
    bad_enum[10 + 4] = 200; // no such MAV_TYPE
    let crc = mavlink::calculate_crc(&bad_enum[1..10 + len], MavMessage::extra_crc(0));
    bad_enum[10 + len..12 + len].copy_from_slice(&crc.to_le_bytes());
    gcs.send_bytes(&bad_enum);
    let mut elsewhere = arm.clone();
    if let MavMessage::COMMAND_LONG(c) = &mut elsewhere {
        c.target_system = 7;
    }
    gcs.send(&elsewhere);
    // The vehicle is still here, unarmed (the arm attempts never arrived whole), and answers.
    gcs.collect(Duration::from_millis(300));
    let version = gcs.command(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(version, MavResult::MAV_RESULT_ACCEPTED);
    let h = gcs.heartbeat();
    assert!(
        !h.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
    );
    let stats = server.stop();
    assert!(
        stats.datagrams_in >= 8 && stats.frames_rejected >= 1,
        "{stats:?}"
    );
}

#[test]
fn only_loopback_peers_are_served() {
    let outside: SocketAddr = "192.0.2.10:14550".parse().unwrap();
    let refused = SoloServer::spawn(SoloConfig::with_gcs(outside));
    assert!(matches!(refused, Err(SimError::NotLoopback(a)) if a == outside));
    let mut config = SoloConfig::with_gcs((Ipv4Addr::LOCALHOST, 14551).into());
    config.piksi = Some(SoloPiksiConfig::rtk(outside));
    assert!(matches!(
        SoloServer::spawn(config),
        Err(SimError::NotLoopback(_))
    ));
    let server =
        SoloServer::spawn(SoloConfig::with_gcs((Ipv4Addr::LOCALHOST, 14551).into())).unwrap();
    assert!(server.local_addr().ip().is_loopback());
    server.stop();
}
