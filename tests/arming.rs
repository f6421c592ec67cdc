//! Arming a vehicle that is still booting, over the real link on 127.0.0.1: the take-off waits
//! until the vehicle can arm (GPS fix, EKF position, pre-arm checks), says what is missing as
//! it goes, times out naming what is still missing, ends at an abort-and-hold, and a refusal
//! carries the vehicle's own reasons (STATUSTEXT). The simulated Solo boots as ArduCopter does
//! (`SoloConfig::boot`); `fly` does the same as a process, and keeps its `.tlog` whole when it
//! fails.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::sync::Arc;
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::link::{
    CopterMode, LinkError, LinkUrl, Readiness, Session, SessionSettings, TakeOffTimeouts,
    abort_and_hold,
};
use cinepilot::sim::solo::{BootTimes, DEFAULT_HOME};
use cinepilot::sim::{SoloConfig, SoloServer};
use mavlink::Message;

/// A session and a simulated Solo that boots with `boot`, telemetry requested.
fn booting(boot: BootTimes) -> (Arc<Session>, SoloServer) {
    let session = Session::open(SessionSettings::new(
        LinkUrl::parse("udpin:127.0.0.1:0").unwrap(),
    ))
    .expect("session");
    let mut config = SoloConfig::with_gcs(session.local_addr().expect("address"));
    config.boot = boot;
    let sim = SoloServer::spawn(config).expect("sim");
    session
        .wait_for_heartbeat(Duration::from_secs(10))
        .expect("heartbeat");
    session.request_telemetry().expect("telemetry");
    (Arc::new(session), sim)
}

const NEVER: BootTimes = BootTimes {
    gps_fix_after_s: 1e9,
    position_estimate_after_s: 1e9,
};

#[test]
fn take_off_waits_until_the_vehicle_can_arm_and_says_what_it_lacks_meanwhile() {
    let (session, sim) = booting(BootTimes {
        gps_fix_after_s: 1.0,
        position_estimate_after_s: 3.0,
    });
    let mut seen: Vec<(f64, String)> = Vec::new();
    let mut progress = |r: &Readiness| seen.push((sim.control().now_s(), r.summary()));
    session
        .take_off(3.0, TakeOffTimeouts::default(), &mut progress)
        .expect("take-off once ready");
    let (ready_at_s, last) = seen.last().cloned().expect("progress");
    assert_eq!(last, "ready to arm", "{seen:?}");
    assert!(ready_at_s >= 3.0, "ready at {ready_at_s} s: {seen:?}");
    assert!(
        seen.iter()
            .any(|(t, s)| *t < 1.0 && s.contains("GPS: no 3D fix (fix type 1")),
        "the missing fix was named: {seen:?}"
    );
    assert!(
        seen.iter().any(|(t, s)| *t >= 1.0
            && !s.contains("GPS:")
            && s.contains("EKF: no absolute horizontal position, constant-position mode")
            && s.contains("pre-arm checks failing")),
        "then the missing estimate: {seen:?}"
    );
    assert!(sim.control().armed());
    assert!((sim.truth().position_m.z - 3.0).abs() < 0.3);
}

#[test]
fn arming_a_vehicle_that_is_not_ready_is_refused_with_its_reasons() {
    let (session, _sim) = booting(NEVER);
    // Disarmed, ArduCopter takes GUIDED and leaves it to the arming checks.
    session
        .set_mode(CopterMode::Guided, Duration::from_secs(5))
        .expect("GUIDED while disarmed");
    let refused = session.arm().expect_err("not ready");
    match &refused {
        LinkError::Refused { said, .. } => {
            assert_eq!(said, &vec!["Arm: AHRS: waiting for home".to_string()]);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        refused.to_string(),
        "arming: the vehicle refused (MAV_RESULT_FAILED): the vehicle said: Arm: AHRS: waiting \
         for home"
    );
}

#[test]
fn a_vehicle_that_never_becomes_ready_times_out_naming_what_is_missing() {
    let (session, sim) = booting(NEVER);
    let timeouts = TakeOffTimeouts {
        ready: Duration::from_millis(1500),
        ..TakeOffTimeouts::default()
    };
    let result = session.take_off(3.0, timeouts, &mut |_| {});
    let error = result.expect_err("never ready");
    let text = error.to_string();
    assert!(matches!(error, LinkError::NotReady { .. }), "{error:?}");
    assert!(
        text.starts_with("arming: the vehicle was not ready to arm after 2 s: GPS: no 3D fix"),
        "{text}"
    );
    assert!(text.contains("no home position"), "{text}");
    // Nothing was asked of the vehicle: still STABILIZE, disarmed.
    assert!(!sim.control().armed());
    assert_eq!(session.state().mode(), Some(CopterMode::Stabilize));
}

#[test]
fn abort_and_hold_ends_the_wait_for_readiness() {
    let (session, sim) = booting(NEVER);
    let waiting = session.clone();
    let take_off =
        std::thread::spawn(move || waiting.take_off(3.0, TakeOffTimeouts::default(), &mut |_| {}));
    std::thread::sleep(Duration::from_millis(500));
    let held_at = Instant::now();
    abort_and_hold(&session, None, Duration::from_secs(5)).expect("BRAKE confirmed");
    let result = take_off.join().expect("take-off thread");
    assert!(matches!(result, Err(LinkError::Held { .. })), "{result:?}");
    assert!(held_at.elapsed() < Duration::from_secs(2));
    assert!(!sim.control().armed());
}

/// `fly --vehicle udpout:SIM --base ... ARGS` against `sim`, in the source tree.
fn fly_args(sim: &SoloServer, tlog_dir: &std::path::Path, more: &[&str]) -> Vec<String> {
    let base = [
        DEFAULT_HOME.lat_deg,
        DEFAULT_HOME.lon_deg,
        DEFAULT_HOME.height_m,
    ]
    .map(|v| v.to_string());
    let mut args: Vec<String> = [
        "fly",
        "--vehicle",
        &format!("udpout:{}", sim.local_addr()),
        "--base",
        &base[0],
        &base[1],
        &base[2],
        "--scene",
        "assets/scenes/dance-duet.toml",
        "--tlog-dir",
        &tlog_dir.display().to_string(),
    ]
    .map(String::from)
    .to_vec();
    args.extend(more.iter().map(|s| s.to_string()));
    args
}

fn booting_sim(boot: BootTimes) -> SoloServer {
    // Telemetry goes to whoever sent last (fly, over udpout).
    let mut config = SoloConfig::with_gcs("127.0.0.1:9".parse().unwrap());
    config.home = DEFAULT_HOME;
    config.start_m = Vec3::new(6.0, -3.0, 0.0);
    config.boot = boot;
    SoloServer::spawn(config).expect("sim")
}

#[test]
fn fly_takes_off_once_the_vehicle_is_ready_showing_progress_on_stderr() {
    let sim = booting_sim(BootTimes {
        gps_fix_after_s: 1.0,
        position_estimate_after_s: 4.0,
    });
    let dir = temp_dir::TempDir::new("arming", "fly_waits");
    let args = fly_args(&sim, &dir.0, &["--takeoff", "3", "--to", "apex"]);
    let child = binary::spawn(&args);
    let out = child.wait_with_output().expect("fly ends");
    let stderr = binary::text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let waiting = stderr
        .lines()
        .filter(|l| l.contains("not ready to arm:"))
        .collect::<Vec<_>>();
    assert!(
        waiting.iter().any(|l| l.contains("EKF: ")),
        "the missing estimate was shown: {stderr}"
    );
    assert!(stderr.contains("the vehicle is ready to arm"), "{stderr}");
    assert!(stderr.contains("fly: took off to 3 m"), "{stderr}");
    let stdout = binary::text(&out.stdout);
    assert!(stdout.contains("\"transitions\":1"), "{stdout}");
}

#[test]
fn fly_that_cannot_arm_says_what_is_missing_and_closes_its_session() {
    use clap::Parser;
    let sim = booting_sim(NEVER);
    let dir = temp_dir::TempDir::new("arming", "fly_not_ready");
    let mut args = vec!["cinepilot".to_string()];
    args.extend(fly_args(
        &sim,
        &dir.0,
        &["--takeoff", "3", "--ready-timeout", "1", "--to", "apex"],
    ));
    // In-process, so that what outlives `fly` can be seen.
    let parsed = cinepilot::cli::Args::try_parse_from(&args).expect("arguments");
    let error = cinepilot::cli::run(parsed, &mut Vec::new()).expect_err("cannot arm");
    assert_eq!(error.exit_status(), 3);
    assert!(
        error
            .to_string()
            .starts_with("arming: the vehicle was not ready to arm after 1 s: GPS: no 3D fix"),
        "{error}"
    );
    // The session ended with `fly`: its .tlog is complete on disk and no longer grows (the
    // vehicle still sends), so nothing recorded was left in a buffer.
    let tlog = std::fs::read_dir(&dir.0)
        .expect("tlog dir")
        .map(|e| e.expect("entry").path())
        .find(|p| p.extension().is_some_and(|x| x == "tlog"))
        .expect("a tlog");
    let size = |p: &std::path::Path| std::fs::metadata(p).expect("tlog").len();
    let at_return = size(&tlog);
    std::thread::sleep(Duration::from_millis(1500));
    assert!(sim.control().stats().frames_out > 0);
    assert_eq!(size(&tlog), at_return, "the session outlived fly");
    let (records, _) = cinepilot::link::read_tlog(&std::fs::read(&tlog).expect("tlog"));
    assert!(
        records
            .iter()
            .any(|r| r.frame.message.message_name() == "GPS_RAW_INT"),
        "the vehicle's reports were recorded"
    );
}
