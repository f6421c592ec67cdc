//! Flying the simulated Solo from a test: a session and a vehicle in the air, its world frame,
//! and a dash to stream. (Used by `fly_sim` and `fly_guards`; each uses what it needs.)
#![allow(dead_code)]

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::core::timing::TimedTrajectory;
use cinepilot::link::setpoint::{GimbalCommand, WorldFrame};
use cinepilot::link::{
    Guard, LinkUrl, Session, SessionSettings, Stream, StreamSettings, TakeOffTimeouts,
};
use cinepilot::sim::{SoloConfig, SoloServer};

#[path = "trajectories.rs"]
mod trajectories;

/// A session and a simulated Solo that has taken off to 5 m.
pub fn airborne(session_url: &str, gcs: Option<SocketAddr>) -> (Arc<Session>, SoloServer) {
    let session =
        Session::open(SessionSettings::new(LinkUrl::parse(session_url).unwrap())).expect("session");
    let gcs = gcs.unwrap_or_else(|| session.local_addr().expect("address"));
    let sim = SoloServer::spawn(SoloConfig::with_gcs(gcs)).expect("sim");
    session
        .wait_for_heartbeat(Duration::from_secs(10))
        .expect("heartbeat");
    session.request_telemetry().expect("telemetry");
    // Read first (ArduCopter's default, 3 s, as the simulated Solo boots), then set and
    // confirmed; the vehicle reads back the new value.
    let was_s = session
        .configure_guided_timeout(1.0)
        .expect("GUID_TIMEOUT confirmed");
    assert_eq!(was_s, 3.0);
    let now_s = session
        .read_param("GUID_TIMEOUT", Duration::from_secs(5))
        .expect("GUID_TIMEOUT read back");
    assert_eq!(now_s, 1.0);
    session
        .take_off(5.0, TakeOffTimeouts::default(), &mut |_| {})
        .expect("take-off");
    // Setpoints in the EKF's frame, with their acceleration (as fly and the console send).
    session
        .request_ekf_origin(Duration::from_secs(3))
        .expect("the simulated Solo reports its EKF origin");
    (Arc::new(session), sim)
}

/// The world frame of the simulated Solo: its boot origin, home where it armed.
pub fn world(session: &Session) -> WorldFrame {
    WorldFrame::of_vehicle(Some(cinepilot::sim::solo::DEFAULT_HOME), &session.state())
        .expect("home")
}

/// East at `speed` for `seconds` from where the vehicle is, eased in over two seconds,
/// at 25 Hz.
pub fn dash(start_m: Vec3, speed_m_s: f64, seconds: f64) -> TimedTrajectory {
    trajectories::at_25_hz(seconds, |t| {
        // Eased in over EASE_S (smoothstep on the speed: the acceleration rises from 0 and
        // falls back to 0 continuously, its peak 1.5 v / EASE_S and its jerk 6 v / EASE_S^2
        // inside ArduCopter's WPNAV_ACCEL and PSC_JERK_XY, as a planned move's are).
        const EASE_S: f64 = 2.0;
        let (x, v, a) = if t < EASE_S {
            let s = t / EASE_S;
            (
                speed_m_s * EASE_S * (s.powi(3) - 0.5 * s.powi(4)),
                speed_m_s * (3.0 * s * s - 2.0 * s.powi(3)),
                speed_m_s * (6.0 * s - 6.0 * s * s) / EASE_S,
            )
        } else {
            (speed_m_s * (t - 0.5 * EASE_S), speed_m_s, 0.0)
        };
        trajectories::Point {
            position_m: start_m + Vec3::new(x, 0.0, 0.0),
            velocity_m_s: Vec3::new(v, 0.0, 0.0),
            acceleration_m_s2: Vec3::new(a, 0.0, 0.0),
            look_at_m: start_m + Vec3::new(x + 5.0, 0.0, -3.0),
            gimbal_pitch_rad: -0.5,
        }
    })
}

pub fn start_dash(session: &Arc<Session>, sim: &SoloServer, seconds: f64) -> Stream {
    start_guarded_dash(session, sim, seconds, None)
}

/// [`start_dash`] with a guard.
pub fn start_guarded_dash(
    session: &Arc<Session>,
    sim: &SoloServer,
    seconds: f64,
    guard: Option<Guard>,
) -> Stream {
    let world = world(session);
    let here = sim.truth().position_m;
    Stream::start(
        session.clone(),
        dash(here, 2.0, seconds),
        StreamSettings {
            world,
            gimbal: GimbalCommand::ManagerV2,
        },
        guard,
    )
    .expect("stream")
}

/// Seconds until the vehicle's true speed falls below `speed_m_s`.
pub fn time_to_slow(sim: &SoloServer, speed_m_s: f64, within: Duration) -> Option<f64> {
    let started = Instant::now();
    while started.elapsed() < within {
        if sim.truth().velocity_m_s.norm() < speed_m_s {
            return Some(started.elapsed().as_secs_f64());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    None
}
