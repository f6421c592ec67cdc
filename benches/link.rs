//! Vehicle-link timing on loopback (issue 5): abort-and-hold to the BRAKE frame on the wire, and
//! the setpoint stream's jitter at 25 Hz; plus criterion's figure for encoding one tick's
//! setpoints.
//!
//! The vehicle is a bare UDP socket that timestamps what arrives and answers nothing: abort
//! latency is measured from the abort call to the arrival of the first MAV_CMD_DO_SET_MODE
//! (BRAKE) datagram, while a stream is running; jitter is the stream's own measurement of each
//! send against its schedule.

use std::net::UdpSocket;
use std::sync::Arc;
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::core::timing::TimedTrajectory;
use cinepilot::link::frame::MavFramer;
use cinepilot::link::setpoint::{
    GimbalCommand, Target, WorldFrame, gimbal_target, position_target,
};
use cinepilot::link::{LinkUrl, Session, SessionSettings, Stream, StreamSettings, abort_and_hold};
use cinepilot::tracking::GeodeticOrigin;
use criterion::Criterion;

#[path = "../tests/support/trajectories.rs"]
mod trajectories;
use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage};

const ABORT_SAMPLES: usize = 100;
const JITTER_SECONDS: f64 = 20.0;

fn world() -> WorldFrame {
    WorldFrame {
        origin: GeodeticOrigin {
            lat_deg: 37.4275,
            lon_deg: -122.1697,
            height_m: 30.0,
        },
        home_m: Vec3::zeros(),
        ekf_origin_m: None,
    }
}

/// A straight move at 25 Hz lasting `seconds`.
fn trajectory(seconds: f64) -> TimedTrajectory {
    trajectories::straight(Vec3::new(0.0, 0.0, 5.0), 0.5, seconds)
}

fn settings() -> StreamSettings {
    StreamSettings {
        world: world(),
        gimbal: GimbalCommand::ManagerV2,
    }
}

/// A session to a fresh silent "vehicle" socket.
fn pair() -> (Arc<Session>, UdpSocket) {
    let vehicle = UdpSocket::bind("127.0.0.1:0").expect("bind");
    vehicle
        .set_read_timeout(Some(Duration::from_millis(5)))
        .expect("timeout");
    let url =
        LinkUrl::parse(&format!("udpout:{}", vehicle.local_addr().expect("addr"))).expect("url");
    (
        Arc::new(Session::open(SessionSettings::new(url)).expect("session")),
        vehicle,
    )
}

/// Milliseconds from the abort call to the BRAKE request's arrival, one per run.
fn abort_latencies_ms(runs: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(runs);
    for _ in 0..runs {
        let (session, vehicle) = pair();
        let stream =
            Stream::start(session.clone(), trajectory(5.0), settings(), None).expect("stream");
        std::thread::sleep(Duration::from_millis(60));
        let handle = stream.abort_handle();
        let aborter = {
            let session = session.clone();
            std::thread::spawn(move || {
                let started = Instant::now();
                // The silent vehicle never confirms: a short timeout ends the call.
                let _ = abort_and_hold(&session, Some(&handle), Duration::from_millis(100));
                started
            })
        };
        let mut framer = MavFramer::new();
        let mut buf = [0u8; 2048];
        let arrived = loop {
            let Ok(n) = vehicle.recv(&mut buf) else {
                continue;
            };
            let at = Instant::now();
            framer.push(&buf[..n]);
            let mut found = false;
            while let Some(f) = framer.next_frame() {
                found |= matches!(&f.message, MavMessage::COMMAND_LONG(c)
                    if c.command == MavCmd::MAV_CMD_DO_SET_MODE && c.param2 == 17.0);
            }
            if found {
                break at;
            }
        };
        let started = aborter.join().expect("aborter");
        out.push(arrived.saturating_duration_since(started).as_secs_f64() * 1000.0);
        drop(stream);
    }
    out
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() as f64 * q).ceil() as usize).clamp(1, sorted.len());
    sorted[i - 1]
}

fn main() {
    let measuring = std::env::args().any(|a| a == "--bench");
    let mut c = Criterion::default().without_plots().configure_from_args();
    let sample = trajectory(1.0).samples[10];
    let target = Target {
        system_id: 1,
        component_id: 1,
    };
    c.bench_function("setpoint/encode tick", |b| {
        b.iter(|| {
            let p = position_target(&sample, &world(), target, 1000);
            let g = gimbal_target(&sample, GimbalCommand::ManagerV2, target);
            (p, g)
        })
    });
    let (runs, seconds) = if measuring {
        (ABORT_SAMPLES, JITTER_SECONDS)
    } else {
        (3, 1.0)
    };
    let mut aborts = abort_latencies_ms(runs);
    aborts.sort_by(f64::total_cmp);
    let (session, _vehicle) = pair();
    let report = Stream::start(session, trajectory(seconds), settings(), None)
        .expect("stream")
        .join();
    println!();
    println!("| measurement | samples | p50 (ms) | p99 (ms) | max (ms) | target |");
    println!("|---|---|---|---|---|---|");
    println!(
        "| abort call to BRAKE frame on the wire | {} | {:.3} | {:.3} | {:.3} | <= 20 ms |",
        aborts.len(),
        percentile(&aborts, 0.5),
        percentile(&aborts, 0.99),
        aborts.last().copied().unwrap_or(0.0)
    );
    println!(
        "| setpoint send jitter at 25 Hz ({seconds} s) | {} | | {:.3} | {:.3} | p99 <= 2 ms |",
        report.sent, report.jitter_p99_ms, report.jitter_max_ms
    );
}
