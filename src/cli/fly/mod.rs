//! `cinepilot fly`: connect to a vehicle (or start the simulated Solo), optionally take off,
//! then for each `--to SHOT` plan from the vehicle's current pose, show the plan, stream it and
//! report its tracking error; end with the summary line of DESIGN section 7. With
//! `--reposition` the first move is timed as repositioning (not filmed: the vehicle's own yaw
//! and gimbal rates instead of the cinematic ones). Ctrl-C is abort-and-hold. With no field configuration the vehicle's home is the ENU origin and the
//! subjects come from the scene; with one (`--config`), the base station is the origin and each
//! subject with a tracker is planned around where the tracker says it is.
//!
//! While a transition streams, its guards stop it (and the vehicle is braked) when the link is
//! lost, the vehicle is outside the geofence or predicted to be within a second, or a tracked
//! subject's tracker goes stale; the tracking error is printed once a second.

mod interrupt;
mod live;
mod record;
mod scripted;
mod tally;

use crate::director::pose::{clearance_m, current_pose};
use crate::director::{FLIGHT_MARGIN_M, flight_plan_settings, subjects};

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Args;
use serde_json::json;

use crate::cli::CliError;
use crate::core::flight::MovePace;
use crate::core::geometry::Vec3;
use crate::core::plan::plan_move;
use crate::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use crate::core::transition::solver::BlendWorkspace;
use crate::director::field::DEFAULT_SEED;
use crate::files::{default_vehicle_path, load_field_config, load_scene, load_vehicle};
use crate::link::setpoint::{GimbalCommand, WorldFrame};
use crate::link::signing::{Signing, load_key};
use crate::link::{
    LinkError, LinkUrl, Readiness, Session, SessionSettings, SettleTolerance, Stream,
    StreamSettings, TakeOffTimeouts, abort_and_hold, flight_guards, settle,
};
use crate::record::{EventLog, SessionFolder};
use crate::sim::{SceneScript, SoloConfig, SoloServer};
use crate::tracking::{Delivery, GeodeticOrigin, TrackingHub};
use interrupt::Interrupt;
use live::{LiveFlight, fly_live};
use record::{FlyRecord, Teed};
pub use scripted::{LiveWatch, script_camera_m};
use scripted::{observer_of, scripted_trackers};
use tally::Tally;

#[derive(Debug, Args)]
pub struct FlyArgs {
    /// The vehicle: udpin:HOST:PORT, udpout:HOST:PORT, tcpout:HOST:PORT or serial:DEV:BAUD.
    /// Without it, the simulated Solo is started on 127.0.0.1.
    #[arg(long, value_name = "URL")]
    pub vehicle: Option<String>,
    /// The scene (subjects, camera).
    #[arg(long, value_name = "FILE")]
    pub scene: PathBuf,
    /// The shots to fly to, in order: SHOT, or SHOT:NAME to frame that subject.
    #[arg(long = "to", value_name = "SHOT[:NAME]", required = true, value_parser = parse_target)]
    pub to: Vec<(ShotType, Option<String>)>,
    /// The subject single-subject shots frame when a --to names none (default: the first).
    #[arg(long, value_name = "NAME")]
    pub primary: Option<String>,
    /// Arm and take off to this height above home first (an explicit director action). It
    /// first waits until the vehicle can arm (GPS fix, EKF, pre-arm checks), printing what is
    /// missing and the vehicle's own reasons.
    #[arg(long, value_name = "M")]
    pub takeoff: Option<f64>,
    /// How long --takeoff waits for the vehicle to become ready to arm, seconds.
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    pub ready_timeout: f64,
    /// Vehicle profile (default assets/vehicles/solo.toml).
    #[arg(long = "vehicle-profile", value_name = "FILE")]
    pub vehicle_profile: Option<PathBuf>,
    /// The ENU origin (the RTK base station): latitude, longitude (degrees), height (m). Without
    /// it the vehicle's home is the origin (the simulated Solo's own origin when fly starts it).
    #[arg(long, num_args = 3, value_names = ["LAT", "LON", "ALT"], allow_negative_numbers = true)]
    pub base: Option<Vec<f64>>,
    /// A field configuration: its base station is the ENU origin, and the scene's subjects with
    /// a tracker there are planned around where their trackers say (and guarded by them).
    #[arg(long, value_name = "FILE", conflicts_with = "base")]
    pub config: Option<PathBuf>,
    /// Where the session's .tlog goes (default: tlogs in the platform's data directory,
    /// ~/.local/share/cinepilot/tlogs on Linux; with --session-dir, that folder).
    #[arg(long, value_name = "DIR")]
    pub tlog_dir: Option<PathBuf>,
    /// Keep the session's record in this folder (made if need be): the .tlog as vehicle.tlog
    /// (unless --tlog-dir), each tracker's bytes as received (trackers/NAME.sbp) and the event
    /// log (events.jsonl, every stdout line among its events).
    #[arg(long, value_name = "DIR")]
    pub session_dir: Option<PathBuf>,
    /// The first --to is a repositioning move, not filmed: timed by the vehicle's and gimbal's
    /// own yaw and tilt rates instead of the cinematic ones (every other limit, the spheres and
    /// the geofence as for any move). For getting into position after take-off.
    #[arg(long)]
    pub reposition: bool,
    /// MAVLink 2 signing key (32 bytes or 64 hex digits); outgoing frames are signed.
    #[arg(long, value_name = "FILE")]
    pub signing_key: Option<PathBuf>,
    /// With --signing-key: drop unsigned frames from the vehicle.
    #[arg(long, requires = "signing_key")]
    pub require_signed: bool,
    /// Keep the last shot live once its move ends: the composition kept as the subjects move
    /// (DESIGN section 10), for --hold seconds (default: until Ctrl-C), then hold (BRAKE).
    #[arg(long)]
    pub live: bool,
    /// With --live: how long the shot stays live, seconds.
    #[arg(long, value_name = "S", requires = "live")]
    pub hold: Option<f64>,
    /// Simulated trackers for the scene's subjects that move as this scene script says
    /// (walk-together, walk-away, at-camera, circling, jog, stop-and-go), from the moment the
    /// shot goes live; without --config.
    #[arg(long, value_name = "NAME", conflicts_with = "config")]
    pub script: Option<SceneScript>,
    /// The seed of the simulated Solo's and the simulated trackers' noise.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_SEED)]
    pub seed: u64,
}

impl FlyArgs {
    /// How move `k` (0-based, in `--to` order) is timed.
    pub fn pace_of(&self, k: usize) -> MovePace {
        if self.reposition && k == 0 {
            MovePace::Repositioning
        } else {
            MovePace::Filmed
        }
    }
}

fn parse_target(s: &str) -> Result<(ShotType, Option<String>), String> {
    let (shot, name) = match s.split_once(':') {
        Some((shot, name)) => (shot, Some(name.to_string())),
        None => (s, None),
    };
    Ok((crate::cli::shot::parse_shot_type(shot)?, name))
}

const CONNECT_TIMEOUT: Duration = Duration::from_secs(15);
/// How often the tracking error is printed while a transition streams.
const PROGRESS_EVERY: Duration = Duration::from_secs(1);

const BRAKE_TIMEOUT: Duration = Duration::from_secs(5);
/// How long the EKF origin is asked for.
const EKF_ORIGIN_TIMEOUT: Duration = Duration::from_secs(3);
/// The longest wait for the vehicle to come to rest on a shot before the next move.
const SETTLE_TIMEOUT: Duration = Duration::from_secs(5);
pub fn run(args: &FlyArgs, library: &ShotLibrary, out: &mut impl Write) -> Result<(), CliError> {
    fly(args, library, out, None)
}

/// [`run`], with `watch` seeing every tick of the live segment (`report live`).
pub fn run_watched(
    args: &FlyArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
    watch: LiveWatch,
) -> Result<(), CliError> {
    fly(args, library, out, Some(watch))
}

fn fly(
    args: &FlyArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
    watch: Option<LiveWatch>,
) -> Result<(), CliError> {
    let record = match &args.session_dir {
        Some(dir) => Some(
            SessionFolder::at(dir)
                .and_then(FlyRecord::open)
                .map_err(|e| {
                    CliError::BadInput(format!(
                        "--session-dir {}: cannot keep the session there: {e}",
                        dir.display()
                    ))
                })?,
        ),
        None => None,
    };
    let events = record.as_ref().map(|r| r.events.clone());
    let log = |event: &str, fields: serde_json::Value| {
        if let Some(events) = &events {
            let _ = events.log(event, fields);
        }
    };
    if let Some(events) = &events {
        let _ = events.log_session("fly", serde_json::Value::Null);
    }
    tracing::info!(session = ?args.session_dir, "fly: starting");
    let mut teed = Teed::new(out, events.clone());
    let result = fly_recorded(args, library, &mut teed, watch, record.as_ref());
    match &result {
        Ok(()) => {
            log("end", json!({ "ok": true }));
            tracing::info!("fly: done");
        }
        Err(e) => {
            log("end", json!({ "ok": false, "error": e.to_string() }));
            // main says the error on stderr; the log file keeps it.
            tracing::info!("fly: ended with an error: {e}");
        }
    }
    if let Some(error) = events.as_ref().and_then(EventLog::error) {
        eprintln!("fly: the session's record is incomplete: {error}");
        tracing::error!("the session's record is incomplete: {error}");
    }
    result
}

fn fly_recorded(
    args: &FlyArgs,
    library: &ShotLibrary,
    out: &mut impl Write,
    watch: Option<LiveWatch>,
    record: Option<&FlyRecord>,
) -> Result<(), CliError> {
    let scene = load_scene(&args.scene)?;
    let field = args.config.as_deref().map(load_field_config).transpose()?;
    let scripted = match args.script {
        Some(script) => Some(scripted_trackers(args, &scene, library, script)?),
        None => None,
    };
    let specs = match (&field, &scripted) {
        (Some(f), _) => Some(f.trackers.clone()),
        (None, Some(t)) => Some(t.specs.clone()),
        (None, None) => None,
    };
    let hub = match specs {
        Some(specs) => Some(Arc::new(
            TrackingHub::start_recording(specs, None, Delivery::Changes, record.map(|r| &r.folder))
                .map_err(|e| CliError::BadInput(format!("cannot start the trackers: {e}")))?,
        )),
        None => None,
    };
    let roles = hub
        .as_deref()
        .map_or_else(Vec::new, |h| subjects::tracked_roles(&scene, h));
    if let Some(hub) = &hub {
        // The trackers' fix changes, drop-outs and silences, as they come.
        let events = record.map(|r| r.events.clone());
        hub.forward_events("fly-tracking", move |event| {
            if let Some(line) = event.line() {
                eprintln!("fly: tracker {line}");
                if let Some(events) = &events {
                    let _ = events.log("tracker", json!({ "line": line }));
                }
            }
        })
        .map_err(|e| CliError::BadInput(format!("cannot start the trackers: {e}")))?;
        eprintln!("fly: waiting for the trackers of {}", roles.join(", "));
        subjects::wait_for_trackers(hub, &roles, CONNECT_TIMEOUT)
            .map_err(CliError::NoSafeResult)?;
    }
    let profile = load_vehicle(
        &args
            .vehicle_profile
            .clone()
            .unwrap_or_else(default_vehicle_path),
    )?;
    let subject = |name: &String| {
        scene.subject_index(name).ok_or_else(|| {
            CliError::BadInput(format!(
                "{}: no subject called {name}",
                args.scene.display()
            ))
        })
    };
    let default_primary = args.primary.as_ref().map(subject).transpose()?;
    let primaries = args
        .to
        .iter()
        .map(|(_, name)| match name {
            Some(n) => subject(n).map(Some),
            None => Ok(default_primary),
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Each shot is composed from the scene as it is when its move starts.
    let compose_shot = |k: usize| {
        let planning_scene = subjects::planning_scene(&scene, hub.as_ref(), FLIGHT_MARGIN_M)
            .map_err(CliError::NoSafeResult)?;
        let side =
            session_side(&planning_scene).map_err(|e| CliError::NoSafeResult(e.to_string()))?;
        let shot_type = args.to[k].0;
        let request = ShotRequest {
            shot: shot_type,
            primary: primaries[k],
            side: Some(side),
        };
        let shot = compose(&planning_scene, library, &request)
            .map_err(|e| CliError::NoSafeResult(format!("no {} shot: {e}", shot_type.as_str())))?;
        Ok::<_, CliError>((planning_scene, side, shot))
    };
    let first_shot = compose_shot(0)?.2;
    if !(args.ready_timeout.is_finite() && args.ready_timeout >= 0.0) {
        return Err(CliError::BadInput(format!(
            "--ready-timeout: {} s is not a timeout",
            args.ready_timeout
        )));
    }
    let signing = match &args.signing_key {
        Some(path) => Some(Signing {
            key: load_key(path).map_err(CliError::BadInput)?,
            link_id: 1,
            require_signed: args.require_signed,
        }),
        None => None,
    };

    // The vehicle, or the simulated Solo standing under the first shot's camera.
    let url = match &args.vehicle {
        Some(u) => LinkUrl::parse(u).map_err(|e| CliError::BadInput(format!("--vehicle: {e}")))?,
        None => LinkUrl::parse("udpin:127.0.0.1:0").expect("a valid connection string"),
    };
    let mut settings = SessionSettings::new(url);
    match (record, &args.tlog_dir) {
        (Some(r), None) => settings.tlog_path = Some(r.folder.tlog_path()),
        _ => settings.tlog_dir = Some(crate::cli::console::tlog_dir(args.tlog_dir.as_ref())?),
    }
    settings.signing = signing;
    let session = Arc::new(
        Session::open(settings)
            .map_err(|e| CliError::BadInput(format!("cannot open the vehicle link: {e}")))?,
    );
    let _sim = match &args.vehicle {
        Some(_) => None,
        None => {
            let gcs = session.local_addr().expect("a UDP link has an address");
            let mut config = SoloConfig::with_gcs(gcs);
            config.home = crate::sim::solo::DEFAULT_HOME;
            let first = first_shot.pose.look_from_m;
            config.start_m = Vec3::new(first.x, first.y, 0.0);
            config.profile = profile.clone();
            config.seed = args.seed;
            Some(SoloServer::spawn(config).map_err(|e| CliError::BadInput(e.to_string()))?)
        }
    };
    // From here on Ctrl-C is abort-and-hold.
    let interrupt = Interrupt::install(&session);
    let fail = |e: crate::link::LinkError| CliError::NoSafeResult(e.to_string());
    session.wait_for_heartbeat(CONNECT_TIMEOUT).map_err(fail)?;
    eprintln!("fly: vehicle connected; tlog {:?}", session.tlog_path());
    tracing::info!(tlog = ?session.tlog_path(), "fly: vehicle connected");
    if let Some(r) = record {
        let _ = r
            .events
            .log("connected", json!({ "tlog": session.tlog_path() }));
    }
    session.request_telemetry().map_err(fail)?;
    let guid_was_s = session
        .configure_guided_timeout(profile.link.guid_timeout_s)
        .map_err(fail)?;
    eprintln!(
        "fly: GUID_TIMEOUT was {guid_was_s} s, now {} s",
        profile.link.guid_timeout_s
    );
    // What the vehicle still lacks before it can arm, on stderr as it changes.
    let waiting_since = Instant::now();
    let mut said_ready = false;
    let mut progress = |r: &Readiness| {
        let t_s = waiting_since.elapsed().as_secs_f64();
        if !r.is_ready() {
            eprintln!("fly: [{t_s:.1} s] not ready to arm: {}", r.summary());
        } else if !said_ready {
            said_ready = true;
            eprintln!("fly: [{t_s:.1} s] the vehicle is ready to arm");
        }
    };
    let ready_within = Duration::from_secs_f64(args.ready_timeout);
    // A take-off first waits until the vehicle can arm, however long its GPS and EKF take
    // (home, which the moves are planned in, comes with them).
    if args.takeoff.is_some() {
        match session.wait_ready_to_arm(ready_within, &mut progress) {
            Ok(()) => {}
            Err(LinkError::Held { .. }) if interrupt.is_set() => {
                let mut tally = Tally::default();
                tally.abort_confirm_ms = held_ms(&interrupt);
                writeln!(out, "{}", tally.summary())?;
                return Ok(());
            }
            Err(e) => return Err(fail(e)),
        }
    }
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    while session.state().position.is_none() || session.state().home.is_none() {
        if Instant::now() > deadline {
            let lacking = Readiness::assess(&session.state(), Instant::now());
            return Err(CliError::NoSafeResult(format!(
                "the vehicle reports no position or home after {} s ({})",
                CONNECT_TIMEOUT.as_secs(),
                lacking.summary()
            )));
        }
        session.wait_for_news(Duration::from_millis(100));
    }
    // Setpoints go in the EKF's own frame, the only one in which ArduCopter takes their
    // acceleration (link::setpoint).
    match session.request_ekf_origin(EKF_ORIGIN_TIMEOUT) {
        Some(o) => eprintln!(
            "fly: EKF origin {:.7} {:.7} {:.1} m: setpoints with acceleration feed-forward",
            o.lat_deg, o.lon_deg, o.alt_msl_m
        ),
        None => eprintln!(
            "fly: the vehicle reports no EKF origin: setpoints in WGS84 (ArduCopter then \
             drops their acceleration feed-forward)"
        ),
    }
    // The ENU origin: the field's base station (the simulated Solo's boot origin), or with no
    // field configuration the vehicle's home. Home moves when the vehicle arms, so the frame
    // is read again before every move.
    let base = match (&args.base, &field, &args.vehicle) {
        (Some(b), _, _) => Some(GeodeticOrigin {
            lat_deg: b[0],
            lon_deg: b[1],
            height_m: b[2],
        }),
        (None, Some(f), _) => Some(f.base),
        (None, None, Some(_)) if scripted.is_some() => Some(crate::sim::solo::DEFAULT_HOME),
        (None, None, Some(_)) => None,
        (None, None, None) => Some(crate::sim::solo::DEFAULT_HOME),
    };
    let world_now = || WorldFrame::of_vehicle(base, &session.state()).expect("home is known");
    if let Some(h) = args.takeoff {
        if !(h.is_finite() && h > 0.0 && h <= profile.geofence.max_altitude_m) {
            return Err(CliError::BadInput(format!(
                "--takeoff: {h} m is not a take-off height"
            )));
        }
        let timeouts = TakeOffTimeouts {
            ready: ready_within,
            ..TakeOffTimeouts::default()
        };
        match session.take_off(h, timeouts, &mut progress) {
            Ok(()) => eprintln!("fly: took off to {h} m"),
            Err(LinkError::Held { .. }) if interrupt.is_set() => {
                let mut tally = Tally::default();
                tally.abort_confirm_ms = held_ms(&interrupt);
                writeln!(out, "{}", tally.summary())?;
                return Ok(());
            }
            Err(e) => return Err(fail(e)),
        }
    }

    let gimbal = GimbalCommand::from(profile.link.gimbal_protocol);
    let plan_settings = flight_plan_settings(&profile);
    let mut workspace = BlendWorkspace::default();
    let mut tally = Tally::default();
    if args.live {
        tally.expect_framing();
    }
    // The last move's shot and final setpoint, and the frame it was flown in: where a live
    // shot starts.
    let mut last_move = None;
    for (k, (shot_type, _)) in args.to.iter().enumerate() {
        if interrupt.is_set() {
            tally.abort_confirm_ms = held_ms(&interrupt);
            break;
        }
        let (planning_scene, side, shot) = compose_shot(k)?;
        // The subjects as tracked now, without the flight margin: what clearance is measured to.
        let filmed =
            subjects::planning_scene(&scene, hub.as_ref(), 0.0).map_err(CliError::NoSafeResult)?;
        let world = world_now();
        let mut from = current_pose(&session, &world, &scene)
            .ok_or_else(|| CliError::NoSafeResult("the vehicle's pose is unknown".into()))?;
        // The move starts facing the shot's look-at point (the vehicle turns to it at its own
        // yaw rate as the stream starts): an arbitrary current view direction would bend the
        // look-at path past the gimbal's stops.
        from.look_at_m = shot.pose.look_at_m;
        // ... but never above the level: the gimbal cannot look up.
        from.look_at_m.z = from.look_at_m.z.min(from.look_from_m.z);
        let pace = args.pace_of(k);
        let plan = plan_move(
            &planning_scene,
            &from,
            &shot.pose,
            side,
            &profile.paced(pace),
            &plan_settings,
            &mut workspace,
        )
        .map_err(|e| CliError::NoSafeResult(format!("to {}: {e}", shot_type.as_str())))?;
        for y in &plan.yielded {
            let name = &scene.subjects[y.subject].name;
            eprintln!("fly: to {}: {}", shot_type.as_str(), y.describe(name));
        }
        let timing = &plan.trajectory.timing;
        eprintln!(
            "fly: to {} ({}): {:.1} s ({}), clearance {:.2} m",
            shot_type.as_str(),
            pace.as_str(),
            timing.duration_s,
            timing
                .binding_limit
                .map_or("no binding limit", |l| l.as_str()),
            plan.blend.min_clearance_m
        );
        let started = interrupt.start_stream(|| {
            Stream::start(
                session.clone(),
                plan.trajectory.clone(),
                StreamSettings { world, gimbal },
                Some(flight_guards(
                    &session,
                    &profile,
                    hub.as_ref().map(|h| (h, roles.as_slice())),
                )),
            )
        });
        let Some(started) = started else {
            // Ctrl-C came before the stream: the hold is under way.
            tally.abort_confirm_ms = held_ms(&interrupt);
            break;
        };
        let stream =
            started.map_err(|e| CliError::NoSafeResult(format!("cannot start streaming: {e}")))?;
        let mut next_progress = Instant::now() + PROGRESS_EVERY;
        while !stream.is_finished() {
            if Instant::now() >= next_progress {
                next_progress += PROGRESS_EVERY;
                let p = stream.progress();
                if let Some(error) = p.tracking_error_m {
                    eprintln!(
                        "fly: {}/{} setpoints, tracking error {error:.2} m (rms {:.2} m)",
                        p.sent, p.planned, p.tracking_rms_m
                    );
                }
            }
            if let Some(pose) = current_pose(&session, &world, &scene) {
                tally.min_clearance_m = tally
                    .min_clearance_m
                    .min(clearance_m(&filmed, &pose.look_from_m));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let report = stream.join();
        interrupt.stream_ended();
        tally.add(&report);
        if interrupt.is_set() {
            tally.abort_confirm_ms = held_ms(&interrupt);
        } else if let Some(reason) = &report.stopped {
            // The guard stopped the stream: hold, as far as the link allows.
            eprintln!("fly: stream stopped: {reason}; braking");
            if let Ok(took) = abort_and_hold(&session, None, BRAKE_TIMEOUT) {
                tally.abort_confirm_ms = Some(took.as_secs_f64() * 1000.0);
            }
        }
        writeln!(
            out,
            "{}",
            json!({"transition": tally.transitions, "to": shot_type.as_str(),
                   "pace": pace.as_str(), "duration_s": timing.duration_s,
                   "binding_limit": timing.binding_limit.map(|l| l.as_str()),
                   "sent": report.sent, "planned": report.planned, "stopped": report.stopped,
                   "tracking_rms_m": report.tracking_rms_m, "tracking_max_m": report.tracking_max_m,
                   "stream_jitter_p99_ms": report.jitter_p99_ms})
        )?;
        if tally.abort_confirm_ms.is_some() || report.stopped.is_some() {
            break;
        }
        if k + 1 == args.to.len() {
            let request = ShotRequest {
                shot: *shot_type,
                primary: primaries[k],
                side: Some(side),
            };
            last_move = plan
                .trajectory
                .samples
                .last()
                .map(|end| (request, *end, world));
        }
        // Let the vehicle come to rest on the shot before the next move is planned from its
        // pose (it overshoots a stop and returns slowly).
        if k + 1 < args.to.len() {
            let end_m = plan.trajectory.samples.last().map(|s| s.look_from_m);
            if let Some(end_m) = end_m {
                let s = settle(
                    &session,
                    &world,
                    &end_m,
                    SettleTolerance::default(),
                    SETTLE_TIMEOUT,
                    || interrupt.is_set(),
                );
                if s.settled {
                    eprintln!(
                        "fly: settled on the shot in {:.1} s ({:.2} m off)",
                        s.waited_s, s.off_m
                    );
                } else {
                    eprintln!(
                        "fly: not settled after {:.1} s: {:.2} m off the shot at {:.2} m/s",
                        s.waited_s, s.off_m, s.speed_m_s
                    );
                }
            }
        }
    }
    if args.live
        && let Some((request, end, world)) = last_move
        && !interrupt.is_set()
    {
        if let Some(trackers) = &scripted
            && trackers.start_paths()
        {
            eprintln!(
                "fly: the subjects start: {}",
                args.script.map_or("", |s| s.describe())
            );
        }
        let flight = LiveFlight {
            session: &session,
            profile: &profile,
            library,
            scene: &scene,
            hub: hub.as_ref(),
            roles: &roles,
            world,
            gimbal,
            interrupt: &interrupt,
        };
        let observer = watch.map(|w| observer_of(w, scripted.as_ref()));
        fly_live(&flight, request, &end, args.hold, observer, &mut tally, out)?;
        if interrupt.is_set() {
            tally.abort_confirm_ms = held_ms(&interrupt);
        }
    }
    writeln!(out, "{}", tally.summary())?;
    Ok(())
}

/// The hold Ctrl-C started: its confirmation time, or `None` (and why, on stderr).
fn held_ms(interrupt: &Interrupt) -> Option<f64> {
    interrupt
        .held()
        .map_err(|e| eprintln!("fly: BRAKE not confirmed: {e}"))
        .ok()
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;
    use crate::cli::{Args, Command};

    fn fly_args(extra: &[&str]) -> FlyArgs {
        let mut argv = vec!["cinepilot", "fly", "--scene", "s.toml"];
        argv.extend_from_slice(&["--to", "apex", "--to", "internal:Ana"]);
        argv.extend_from_slice(extra);
        match Args::try_parse_from(argv).expect("valid arguments").command {
            Some(Command::Fly(args)) => args,
            other => panic!("not fly: {other:?}"),
        }
    }

    #[test]
    fn reposition_times_the_first_move_only_as_repositioning() {
        let args = fly_args(&["--reposition"]);
        assert_eq!(args.pace_of(0), MovePace::Repositioning);
        assert_eq!(args.pace_of(1), MovePace::Filmed);
        let args = fly_args(&[]);
        assert_eq!(args.pace_of(0), MovePace::Filmed);
        assert_eq!(args.tlog_dir, None, "the data directory's tlogs by default");
    }
}
