//! The vehicle link judged against the real autopilot: ArduPilot's ArduCopter as SITL
//! (`../shared/sitl`), started by each test itself (`support/sitl.rs`). They run where
//! `CINEPILOT_SITL` names the SITL start script, as `.ci/run` sets it:
//!
//! ```sh
//! CINEPILOT_SITL=../shared/sitl/start.sh cargo test --test sitl
//! ```
//!
//! Elsewhere each test says on stderr that it did not run. What they check: `cinepilot fly`
//! through sphere-touching shots in calm air and in wind (tracking, clearance to the true
//! spheres, the summary), abort-and-hold mid-move by Ctrl-C and through the console's director,
//! the binary killed mid-move (GUID_TIMEOUT), the gimbal following the commanded pitch, the
//! built-in simulated Solo beside the real one on the same move, and a short live shot with
//! simulated trackers on a walking pair (`fly --live --script`).

#[path = "support/fly_child.rs"]
mod fly_child;
#[path = "support/sitl.rs"]
mod sitl;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::link::CopterMode;
use fly_child::{Fly, FlyOutput};
use sitl::{ORIGIN, Sitl, SitlSetup};

/// Where the vehicle boots for the dance duet: 6 m north of the dancers, facing them.
fn setup(instance: u32) -> SitlSetup {
    SitlSetup {
        instance,
        start_m: (0.65, 6.0),
        heading_deg: 180.0,
        gimbal: false,
        wind_m_s: 0.0,
    }
}

/// `fly` against `sitl`: the dance duet, take off to 3 m, then `to`, shot by shot.
fn fly(sitl: &Sitl, dir: &temp_dir::TempDir, to: &[&str]) -> Fly {
    fly_vehicle(&sitl.url(), dir, to)
}

/// `fly` against the vehicle at `url`, as [`fly`] does.
fn fly_vehicle(url: &str, dir: &temp_dir::TempDir, to: &[&str]) -> Fly {
    Fly::spawn(&fly_args(url, dir, to))
}

/// [`fly_vehicle`]'s arguments.
fn fly_args(url: &str, dir: &temp_dir::TempDir, to: &[&str]) -> Vec<String> {
    let base = [ORIGIN.lat_deg, ORIGIN.lon_deg, ORIGIN.height_m].map(|v| v.to_string());
    let mut args: Vec<String> = [
        "--vehicle",
        url,
        "--base",
        &base[0],
        &base[1],
        &base[2],
        "--scene",
        "assets/scenes/dance-duet.toml",
        "--takeoff",
        "3",
        "--tlog-dir",
        &dir.0.display().to_string(),
    ]
    .map(String::from)
    .to_vec();
    for shot in to {
        args.push("--to".into());
        args.push((*shot).into());
    }
    args
}

/// Through shots that stand on the margin sphere, where the vehicle stops a few centimetres
/// inside the margin (issue 14's sequence, and one more).
const TOUCHING: [&str; 4] = ["apex", "internal", "close-apex", "external:Leo"];

fn check_flown(out: &FlyOutput, rms_max_m: f64, max_max_m: f64) {
    assert_eq!(out.summary["transitions"], TOUCHING.len(), "{}", out.stderr);
    for t in &out.transitions {
        let rms = t["tracking_rms_m"].as_f64().unwrap();
        let max = t["tracking_max_m"].as_f64().unwrap();
        assert!(t["stopped"].is_null(), "{t}");
        assert!(rms <= rms_max_m && max <= max_max_m, "{t}");
    }
    let clearance = out.summary["min_clearance_m"].as_f64().unwrap();
    assert!(clearance >= 0.0, "inside a true sphere: {}", out.summary);
    assert!(out.summary["abort_confirm_ms"].is_null());
}

#[test]
fn fly_through_sphere_touching_shots_in_calm_air() {
    let Some(sitl) = Sitl::start(setup(11)) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "calm");
    let out = fly(&sitl, &dir, &TOUCHING).output();
    check_flown(&out, 0.10, 0.20);
}

#[test]
fn fly_through_sphere_touching_shots_in_wind() {
    let Some(sitl) = Sitl::start(SitlSetup {
        wind_m_s: 3.0,
        ..setup(12)
    }) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "wind");
    let out = fly(&sitl, &dir, &TOUCHING).output();
    check_flown(&out, 0.20, 0.40);
}

/// A live shot on the real autopilot: the issue's targets are not met there yet (the framing
/// error rises while B walks away, 8% RMS and 22% p95 in one run, where the simulated Solo keeps
/// it within 1%), so this checks that the live segment runs to its end with the framing
/// measured and sane, and the camera outside every sphere.
#[test]
fn a_live_shot_with_simulated_trackers_on_the_real_autopilot() {
    // The framing error needs the gimbal's reported pitch: SITL with its servo gimbal.
    let Some(sitl) = Sitl::start(SitlSetup {
        gimbal: true,
        ..setup(18)
    }) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "live");
    // Simulated trackers on the dancers (their ENU origin at SITL's, --base): B stands 3 s,
    // turns and walks 8.4 m away from A once the shot is live; the real autopilot flies it.
    let mut args = fly_args(&sitl.url(), &dir, &["apex"]);
    args.extend(["--live", "--hold", "14", "--script", "walk-away"].map(String::from));
    let out = Fly::spawn(&args).output();
    let s = &out.summary;
    let rms = s["framing_rms"].as_f64().expect("framing_rms");
    let p95 = s["framing_p95"].as_f64().expect("framing_p95");
    let clearance = s["min_clearance_m"].as_f64().expect("min_clearance_m");
    eprintln!(
        "walk-away live on ArduCopter SITL: framing rms {rms:.4}, p95 {p95:.4}, \
         clearance {clearance:.2} m; {s}"
    );
    assert!(rms.is_finite() && (0.0..=0.15).contains(&rms), "{s}");
    assert!(p95.is_finite() && (0.0..=0.40).contains(&p95), "{s}");
    assert!(clearance >= 0.0, "inside a sphere: {s}");
    let live = out.transitions.last().expect("the live line");
    assert_eq!(live["live"], "apex", "{live}");
    assert!(live["stopped"].is_null(), "{live}");
    assert!(live["sent"].as_u64().is_some_and(|n| n >= 300), "{live}");
}

/// Once the move to `shot` is under way and the vehicle moves at over 0.5 m/s; its speed.
fn mid_move(fly: &mut Fly, sitl: &Sitl, shot: &str) -> f64 {
    fly.wait_for(&format!("fly: to {shot} "), Duration::from_secs(120));
    sitl.wait_faster_than(0.5, Duration::from_secs(20))
}

#[test]
fn ctrl_c_mid_move_brakes_and_holds() {
    let Some(sitl) = Sitl::start(setup(13)) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "ctrl_c");
    let mut fly = fly(&sitl, &dir, &["apex", "internal"]);
    let speed_m_s = mid_move(&mut fly, &sitl, "internal");
    fly.interrupt();
    let slowed_s = sitl.time_to_slow(0.2, Duration::from_secs(2));
    assert!(
        slowed_s.is_some(),
        "from {speed_m_s:.2} m/s, still {:.2} m/s 2 s after Ctrl-C",
        sitl.speed_m_s()
    );
    let summary = fly.summary();
    let confirm_ms = summary["abort_confirm_ms"]
        .as_f64()
        .expect("BRAKE confirmed");
    assert!(confirm_ms < 2000.0, "{summary}");
    assert_eq!(sitl.observer.state().mode(), Some(CopterMode::Brake));
    let (held, _) = sitl.vehicle().expect("the vehicle's position");
    let drift_m = sitl.drift_m(held, 10.0);
    assert!(drift_m <= 0.3, "drifted {drift_m:.2} m in BRAKE");
    eprintln!(
        "SITL Ctrl-C: from {speed_m_s:.2} m/s, below 0.2 m/s after {:.2} s, BRAKE confirmed in \
         {confirm_ms:.0} ms, held within {drift_m:.3} m for 10 s",
        slowed_s.unwrap()
    );
}

#[test]
fn killed_mid_move_the_vehicle_stops_by_itself_after_guid_timeout() {
    let Some(sitl) = Sitl::start(setup(14)) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "killed");
    let mut fly = fly(&sitl, &dir, &["apex", "internal"]);
    let speed_m_s = mid_move(&mut fly, &sitl, "internal");
    fly.child.kill().expect("killed");
    let _ = fly.child.wait();
    let slowed_s = sitl
        .time_to_slow(0.2, Duration::from_secs(8))
        .expect("it stops by itself");
    // GUID_TIMEOUT (1 s, set on connect): the last setpoint carried on, then the stop.
    assert!(slowed_s > 0.5, "stopped after {slowed_s:.2} s");
    assert!(
        slowed_s < 1.0 + speed_m_s / 1.0 + 1.5,
        "stopped only after {slowed_s:.2} s from {speed_m_s:.2} m/s"
    );
    eprintln!("SITL killed: from {speed_m_s:.2} m/s, below 0.2 m/s after {slowed_s:.2} s");
}

#[test]
fn the_gimbal_follows_the_commanded_pitch() {
    let Some(sitl) = Sitl::start(SitlSetup {
        gimbal: true,
        ..setup(15)
    }) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "gimbal");
    // From a level shot to one pitched down by the library's 35-45 degrees, and back.
    let out = fly(&sitl, &dir, &["apex", "apex-above", "apex"]).output();
    assert_eq!(out.summary["transitions"], 3, "{}", out.stderr);
    let tlog = std::fs::read_dir(&dir.0)
        .expect("tlog dir")
        .map(|e| e.expect("entry").path())
        .find(|p| p.extension().is_some_and(|x| x == "tlog"))
        .expect("a tlog");
    let (errors_deg, deepest_deg) = gimbal_errors(&std::fs::read(tlog).expect("tlog"));
    assert!(errors_deg.len() > 50, "{} comparisons", errors_deg.len());
    assert!(
        deepest_deg < -30.0,
        "the gimbal went down to {deepest_deg:.1} deg only"
    );
    let p95 = percentile(&errors_deg, 0.95);
    let max = percentile(&errors_deg, 1.0);
    eprintln!(
        "SITL gimbal: commanded pitch reached within {p95:.2} deg (p95), {max:.2} deg (max) over \
         {} reports, down to {deepest_deg:.1} deg",
        errors_deg.len()
    );
    // The servo gimbal follows a moving command by a fraction of a second.
    assert!(p95 <= 3.0 && max <= 5.0, "p95 {p95:.2}, max {max:.2} deg");
}

/// From fly's `.tlog`: for each gimbal report (GIMBAL_DEVICE_ATTITUDE_STATUS) that follows a
/// commanded pitch (MAV_CMD_DO_MOUNT_CONTROL) by under 0.2 s, the angle between them; and the
/// lowest pitch reported.
// MAV_CMD_DO_MOUNT_CONTROL is deprecated in MAVLink and what the Solo profile sends.
#[allow(deprecated)]
fn gimbal_errors(tlog: &[u8]) -> (Vec<f64>, f64) {
    use cinepilot::link::VehicleState;
    use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage};
    let (records, _) = cinepilot::link::read_tlog(tlog);
    let mut commanded: Option<(u64, f64)> = None;
    let mut errors = Vec::new();
    let mut deepest = 0.0f64;
    for r in records {
        match &r.frame.message {
            MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_DO_MOUNT_CONTROL => {
                commanded = Some((r.unix_us, f64::from(c.param1)));
            }
            m @ MavMessage::GIMBAL_DEVICE_ATTITUDE_STATUS(_) => {
                let mut state = VehicleState::default();
                state.update(m, Instant::now());
                let reported = state.gimbal_pitch_rad.expect("a pitch").value.to_degrees();
                deepest = deepest.min(reported);
                if let Some((at, pitch)) = commanded
                    && r.unix_us.saturating_sub(at) < 200_000
                {
                    errors.push((reported - pitch).abs());
                }
            }
            _ => {}
        }
    }
    (errors, deepest)
}

/// The `q` quantile (nearest rank) of `values`.
fn percentile(values: &[f64], q: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

#[test]
fn the_consoles_director_flies_a_preview_and_aborts_it() {
    use cinepilot::director::{Director, DirectorConfig, FlightState};
    use cinepilot::files::{
        FieldConfig, default_shots_path, default_vehicle_path, load_scene, load_shot_library,
        load_vehicle,
    };
    use cinepilot::link::{LinkUrl, SessionSettings};
    let Some(sitl) = Sitl::start(setup(16)) else {
        return;
    };
    let dir = temp_dir::TempDir::new("sitl", "director");
    let config = DirectorConfig {
        scene: load_scene(&cinepilot::cli::bundled_scene_path()).expect("scene"),
        library: load_shot_library(&default_shots_path()).expect("library"),
        profile: load_vehicle(&default_vehicle_path()).expect("Solo"),
        tlog_dir: dir.0.join("tlogs"),
        record: None,
    };
    let field = FieldConfig {
        base: ORIGIN,
        trackers: Vec::new(),
    };
    let vehicle = SessionSettings::new(LinkUrl::parse(&sitl.url()).expect("url"));
    let director =
        Director::start_configured(config, Some(field), Some(vehicle)).expect("director");
    let wait = |what: &str, within: Duration, done: &dyn Fn() -> bool| {
        let until = Instant::now() + within;
        while !done() {
            assert!(
                Instant::now() < until,
                "{what}: not within {within:?}; log:\n{}",
                director.snapshot().log.join("\n")
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let idle = || matches!(director.snapshot().flight, FlightState::Idle);
    wait("connected", Duration::from_secs(30), &idle);
    director.take_off(3.0);
    wait("airborne", Duration::from_secs(90), &|| {
        idle() && sitl.vehicle().is_some_and(|(p, _)| p.z > 2.7)
    });
    let label = "internal Ana";
    let index = director
        .snapshot()
        .shots
        .iter()
        .position(|s| s.label == label)
        .expect("the shot");
    director.preview(index);
    wait("previewed", Duration::from_secs(20), &|| {
        director
            .snapshot()
            .preview
            .as_ref()
            .is_some_and(|p| p.label == label)
    });
    director.fly();
    let speed_m_s = sitl.wait_faster_than(0.5, Duration::from_secs(30));
    director.abort();
    let slowed_s = sitl.time_to_slow(0.2, Duration::from_secs(2));
    assert!(
        slowed_s.is_some(),
        "from {speed_m_s:.2} m/s: still {:.2} m/s",
        sitl.speed_m_s()
    );
    wait("BRAKE confirmed", Duration::from_secs(5), &|| {
        matches!(
            director.snapshot().flight,
            FlightState::Holding {
                confirmed_ms: Some(_)
            }
        )
    });
    assert_eq!(sitl.observer.state().mode(), Some(CopterMode::Brake));
    let (held, _) = sitl.vehicle().expect("position");
    let drift_m = sitl.drift_m(held, 10.0);
    assert!(drift_m <= 0.3, "drifted {drift_m:.2} m");
    eprintln!(
        "SITL director: from {speed_m_s:.2} m/s, below 0.2 m/s after {:.2} s, held within \
         {drift_m:.3} m for 10 s",
        slowed_s.unwrap()
    );
}

/// One run of the comparison move: take-off, apex, internal, abort-and-hold mid-internal.
#[derive(Debug)]
struct Compared {
    apex_rms_m: f64,
    apex_max_m: f64,
    internal_rms_m: f64,
    internal_max_m: f64,
    /// Speed at the abort, and from there to rest: the distance and the time to 0.2 m/s.
    abort_speed_m_s: f64,
    stop_m: f64,
    slowed_s: f64,
    /// From the abort call to the heartbeat that tells BRAKE.
    confirmed_ms: f64,
}

/// Fly the comparison move, watching the vehicle through `watch` (position, velocity).
fn compared(mut fly: Fly, watch: &dyn Fn() -> Option<(Vec3, Vec3)>) -> Compared {
    fly.wait_for("fly: to internal ", Duration::from_secs(120));
    let speed = || watch().map_or(0.0, |(_, v)| v.norm());
    let until = Instant::now() + Duration::from_secs(20);
    while speed() < 0.5 {
        assert!(Instant::now() < until, "not moving");
        std::thread::sleep(Duration::from_millis(10));
    }
    let (from, velocity) = watch().expect("position");
    let aborted = Instant::now();
    fly.interrupt();
    let mut slowed_s = None;
    let mut last = from;
    let until = Instant::now() + Duration::from_secs(6);
    while Instant::now() < until {
        let (p, v) = watch().expect("position");
        last = p;
        if slowed_s.is_none() && v.norm() < 0.2 {
            slowed_s = Some(aborted.elapsed().as_secs_f64());
        }
        if v.norm() < 0.03 {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = fly.output();
    let t = |k: usize, what: &str| out.transitions[k][what].as_f64().expect(what);
    Compared {
        apex_rms_m: t(0, "tracking_rms_m"),
        apex_max_m: t(0, "tracking_max_m"),
        internal_rms_m: t(1, "tracking_rms_m"),
        internal_max_m: t(1, "tracking_max_m"),
        abort_speed_m_s: velocity.norm(),
        stop_m: (last - from).norm(),
        slowed_s: slowed_s.expect("below 0.2 m/s within 6 s"),
        confirmed_ms: out.summary["abort_confirm_ms"]
            .as_f64()
            .expect("abort_confirm_ms"),
    }
}

#[test]
fn the_simulated_solo_flies_the_same_move_as_the_real_autopilot() {
    use cinepilot::sim::{SoloConfig, SoloServer};
    let Some(sitl) = Sitl::start(setup(17)) else {
        return;
    };
    let real_dir = temp_dir::TempDir::new("sitl", "compare_real");
    let real = compared(fly(&sitl, &real_dir, &["apex", "internal"]), &|| {
        sitl.vehicle()
    });
    drop(sitl);
    // The simulated Solo, standing where SITL booted, reached through the same link.
    let mut config = SoloConfig::with_gcs("127.0.0.1:9".parse().unwrap());
    config.home = ORIGIN;
    config.start_m = Vec3::new(setup(0).start_m.0, setup(0).start_m.1, 0.0);
    config.start_heading_rad = setup(0).heading_deg.to_radians();
    let sim = SoloServer::spawn(config).expect("sim");
    let sim_dir = temp_dir::TempDir::new("sitl", "compare_sim");
    let url = format!("udpout:{}", sim.local_addr());
    let simulated = compared(fly_vehicle(&url, &sim_dir, &["apex", "internal"]), &|| {
        let t = sim.truth();
        Some((t.position_m, t.velocity_m_s))
    });
    eprintln!(
        "| | apex RMS / max (m) | internal RMS / max (m) | abort at (m/s) | BRAKE confirmed (ms) \
         | BRAKE: stop (m), below 0.2 m/s after (s) |\n|---|---|---|---|---|---|"
    );
    for (name, c) in [("ArduCopter SITL", &real), ("simulated Solo", &simulated)] {
        eprintln!(
            "| {name} | {:.3} / {:.3} | {:.3} / {:.3} | {:.2} | {:.0} | {:.2}, {:.2} |",
            c.apex_rms_m,
            c.apex_max_m,
            c.internal_rms_m,
            c.internal_max_m,
            c.abort_speed_m_s,
            c.confirmed_ms,
            c.stop_m,
            c.slowed_s
        );
    }
    // Agreement: tracking within 5 cm, the stop within a factor of two.
    for (a, b) in [
        (real.apex_rms_m, simulated.apex_rms_m),
        (real.internal_rms_m, simulated.internal_rms_m),
    ] {
        assert!((a - b).abs() <= 0.05, "{real:?}\n{simulated:?}");
    }
    // Both tell BRAKE by a heartbeat at once (ArduCopter sends one on every mode change; a 1 Hz
    // heartbeat alone would take 500 ms on average).
    for c in [&real, &simulated] {
        assert!(c.confirmed_ms < 100.0, "{real:?}\n{simulated:?}");
    }
    let per_speed = |c: &Compared| c.stop_m / c.abort_speed_m_s;
    let ratio = per_speed(&simulated) / per_speed(&real);
    assert!(
        (0.5..=2.0).contains(&ratio),
        "stopping distances per m/s: {ratio:.2} x\n{real:?}\n{simulated:?}"
    );
}
