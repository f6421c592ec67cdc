//! [`Director`]: the console's session with the field, on its own threads.
//!
//! A worker thread (`director`) owns everything slow: composing every shot from the subjects as
//! tracked now (twice a second), planning a preview when the director picks a shot, streaming
//! the previewed plan on Fly (with the guards of `link::guards`), and take-off, landing and
//! return to launch. The UI never waits for it: it reads the latest [`Snapshot`] (an `ArcSwap`)
//! and sends commands down a channel. Abort-and-hold is not a command: [`Director::abort`] sets
//! the running stream's abort flag at once and sends BRAKE from a thread of its own, retried
//! until the vehicle's heartbeat shows it.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use arc_swap::ArcSwap;
use crossbeam_channel::{Receiver, Sender, unbounded};

use crate::core::flight::VehicleProfile;
use crate::core::flight::profile::GimbalProtocol;
use crate::core::geometry::Side;
use crate::core::model::{CameraPose, Scene};
use crate::core::plan::{Plan, plan_move};
use crate::core::shots::library::Frame;
use crate::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use crate::core::transition::solver::BlendWorkspace;
use crate::director::field::SimulatedField;
use crate::director::{FLIGHT_MARGIN_M, flight_plan_settings, pose, subjects};
use crate::link::setpoint::{GimbalCommand, WorldFrame};
use crate::link::{
    AbortHandle, FENCE_HORIZON_S, LinkUrl, Session, SessionSettings, Stream, StreamSettings,
    all_of, fence_guard, link_guard, tracker_guard,
};
use crate::tracking::{TrackerSnapshot, TrackingHub};

/// How long BRAKE is retried before the hold is reported as unconfirmed.
const BRAKE_TIMEOUT: Duration = Duration::from_secs(5);
/// How often the worker composes the shots again from the tracked subjects.
const RECOMPOSE_EVERY: Duration = Duration::from_millis(500);
/// A preview is flown only from within this distance of where it starts, metres.
const PREVIEW_START_TOLERANCE_M: f64 = 0.5;
/// A preview asked for on the ground starts this high above the vehicle (the console's default
/// take-off height), metres.
pub const PREVIEW_TAKEOFF_HEIGHT_M: f64 = 3.0;
/// How many log lines the snapshot keeps.
const LOG_LINES: usize = 200;

/// What the console starts with.
#[derive(Clone, Debug)]
pub struct DirectorConfig {
    pub scene: Scene,
    pub library: ShotLibrary,
    pub profile: VehicleProfile,
    /// Where the session's `.tlog` goes.
    pub tlog_dir: std::path::PathBuf,
}

/// One shot the director can pick: its label ("internal Ana"), and the composed pose or why
/// there is none.
#[derive(Clone, Debug)]
pub struct ShotOption {
    pub label: String,
    pub shot: ShotType,
    pub primary: Option<usize>,
    pub pose: Result<CameraPose, String>,
}

/// A planned transition, shown before anything flies.
#[derive(Clone, Debug)]
pub struct Preview {
    pub label: String,
    pub plan: Plan,
    /// The scene it was planned in (tracked subjects, spheres with the flight margin).
    pub planning_scene: Scene,
    pub side: Side,
}

/// Where the flight is.
#[derive(Clone, Debug, PartialEq)]
pub enum FlightState {
    /// Connecting to the vehicle and the trackers.
    Starting,
    Idle,
    Planning {
        label: String,
    },
    Flying {
        label: String,
        sent: usize,
        planned: usize,
        tracking_error_m: Option<f64>,
    },
    /// Abort-and-hold: BRAKE sent; `confirmed_ms` once the heartbeat shows it.
    Holding {
        confirmed_ms: Option<f64>,
    },
    /// A director action (take-off, landing, RTL) is under way.
    Acting {
        what: String,
    },
}

/// Everything the UI shows, published by the worker.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The subjects as tracked now (true spheres, grown by the trackers' uncertainty).
    pub scene: Scene,
    pub side: Option<Side>,
    pub shots: Vec<ShotOption>,
    pub preview: Option<Arc<Preview>>,
    pub flight: FlightState,
    /// The vehicle's camera in the world frame, when known.
    pub camera: Option<CameraPose>,
    /// Where the vehicle has been during the current or last transition.
    pub flown_m: Vec<crate::core::geometry::Vec3>,
    pub log: Vec<String>,
}

enum Command {
    Preview(usize),
    Fly,
    TakeOff(f64),
    Land,
    ReturnToLaunch,
}

/// What the worker and the abort path share.
struct Shared {
    session: Arc<Session>,
    hub: Arc<TrackingHub>,
    snapshot: ArcSwap<Snapshot>,
    stream_abort: Mutex<Option<AbortHandle>>,
    stop: AtomicBool,
}

impl Shared {
    /// The running stream's abort handle, if a transition streams.
    fn stream_abort(&self) -> std::sync::MutexGuard<'_, Option<AbortHandle>> {
        self.stream_abort
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    fn update(&self, f: impl FnOnce(&mut Snapshot)) {
        let mut next = Snapshot::clone(&self.snapshot.load());
        f(&mut next);
        self.snapshot.store(Arc::new(next));
    }

    fn log(&self, line: impl Into<String>) {
        let line = line.into();
        self.update(|s| {
            s.log.push(line);
            let extra = s.log.len().saturating_sub(LOG_LINES);
            s.log.drain(..extra);
        });
    }
}

/// The console's session: the simulated field, the trackers, the vehicle link and the worker.
pub struct Director {
    shared: Arc<Shared>,
    profile: VehicleProfile,
    commands: Sender<Command>,
    worker: Option<JoinHandle<()>>,
    _field: Option<SimulatedField>,
}

impl Director {
    /// Start on the built-in simulated field: the simulated Solo under the scene's first
    /// composable shot, a simulated Piksi per subject, all on 127.0.0.1.
    pub fn start_simulated(config: DirectorConfig) -> std::io::Result<Director> {
        let mut settings =
            SessionSettings::new(LinkUrl::parse("udpin:127.0.0.1:0").expect("a valid URL"));
        settings.tlog_dir = Some(config.tlog_dir.clone());
        let session = Arc::new(Session::open(settings)?);
        let gcs = session.local_addr().expect("a UDP link has an address");
        let start = first_shot_camera(&config).unwrap_or(
            config.scene.subjects[0].position_m + crate::core::geometry::Vec3::new(0.0, -8.0, 0.0),
        );
        let field = SimulatedField::start(&config.scene, gcs, start)?;
        let hub = Arc::new(TrackingHub::start(field.specs.clone(), None)?);
        let origin = field.origin;
        let mut director = Director::with(config, session, hub, origin)?;
        director._field = Some(field);
        Ok(director)
    }

    fn with(
        config: DirectorConfig,
        session: Arc<Session>,
        hub: Arc<TrackingHub>,
        origin: crate::tracking::GeodeticOrigin,
    ) -> std::io::Result<Director> {
        let snapshot = Snapshot {
            scene: config.scene.clone(),
            side: None,
            shots: Vec::new(),
            preview: None,
            flight: FlightState::Starting,
            camera: None,
            flown_m: Vec::new(),
            log: Vec::new(),
        };
        let shared = Arc::new(Shared {
            session,
            hub,
            snapshot: ArcSwap::from_pointee(snapshot),
            stream_abort: Mutex::new(None),
            stop: AtomicBool::new(false),
        });
        let config_profile = config.profile.clone();
        let (commands, inbox) = unbounded();
        let worker = std::thread::Builder::new().name("director".into()).spawn({
            let shared = shared.clone();
            move || Worker::new(shared, config, origin).run(&inbox)
        })?;
        Ok(Director {
            shared,
            profile: config_profile,
            commands,
            worker: Some(worker),
            _field: None,
        })
    }

    /// The vehicle profile the director plans for.
    pub fn profile(&self) -> &VehicleProfile {
        &self.profile
    }

    /// The latest state; wait-free.
    pub fn snapshot(&self) -> Arc<Snapshot> {
        self.shared.snapshot.load_full()
    }

    pub fn session(&self) -> &Arc<Session> {
        &self.shared.session
    }

    pub fn trackers(&self) -> Vec<Arc<TrackerSnapshot>> {
        self.shared.hub.snapshots()
    }

    /// Plan a preview to shot `index` of the snapshot's list.
    pub fn preview(&self, index: usize) {
        let _ = self.commands.send(Command::Preview(index));
    }

    /// Stream the current preview.
    pub fn fly(&self) {
        let _ = self.commands.send(Command::Fly);
    }

    pub fn take_off(&self, height_m: f64) {
        let _ = self.commands.send(Command::TakeOff(height_m));
    }

    pub fn land(&self) {
        let _ = self.commands.send(Command::Land);
    }

    pub fn return_to_launch(&self) {
        let _ = self.commands.send(Command::ReturnToLaunch);
    }

    /// Abort-and-hold: stop the stream now (the flag is checked before every setpoint) and put
    /// the vehicle in BRAKE from a thread of its own, confirmed by the heartbeat. Never waits.
    pub fn abort(&self) {
        if let Some(handle) = self.shared.stream_abort().as_ref() {
            handle.abort();
        }
        let shared = self.shared.clone();
        shared.update(|s| s.flight = FlightState::Holding { confirmed_ms: None });
        let _ = std::thread::Builder::new()
            .name("director-brake".into())
            .spawn(move || hold(&shared));
    }
}

impl Drop for Director {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(handle) = self.shared.stream_abort().take() {
            handle.abort();
        }
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// The worker thread's state.
struct Worker {
    shared: Arc<Shared>,
    config: DirectorConfig,
    origin: crate::tracking::GeodeticOrigin,
    roles: Vec<String>,
    workspace: BlendWorkspace,
    stream: Option<Stream>,
    streaming: Option<String>,
}

impl Worker {
    fn new(
        shared: Arc<Shared>,
        config: DirectorConfig,
        origin: crate::tracking::GeodeticOrigin,
    ) -> Worker {
        let roles = subjects::tracked_roles(&config.scene, &shared.hub);
        Worker {
            shared,
            config,
            origin,
            roles,
            workspace: BlendWorkspace::default(),
            stream: None,
            streaming: None,
        }
    }

    fn run(mut self, inbox: &Receiver<Command>) {
        if let Err(e) = self.connect() {
            self.shared.log(format!("vehicle: {e}"));
        }
        self.shared.update(|s| s.flight = FlightState::Idle);
        let mut next_compose = Instant::now();
        while !self.shared.stop.load(Ordering::SeqCst) {
            if Instant::now() >= next_compose {
                next_compose = Instant::now() + RECOMPOSE_EVERY;
                self.recompose();
            }
            self.watch_stream();
            match inbox.recv_timeout(Duration::from_millis(20)) {
                Ok(command) => self.handle(command),
                Err(crossbeam_channel::RecvTimeoutError::Timeout) => {}
                Err(crossbeam_channel::RecvTimeoutError::Disconnected) => break,
            }
        }
    }

    fn connect(&self) -> Result<(), String> {
        let session = &self.shared.session;
        session
            .wait_for_heartbeat(Duration::from_secs(15))
            .map_err(|e| e.to_string())?;
        session.request_telemetry().map_err(|e| e.to_string())?;
        session
            .configure_guided_timeout(self.config.profile.link.guid_timeout_s)
            .map_err(|e| e.to_string())?;
        self.shared.log(format!(
            "vehicle connected; GUID_TIMEOUT {} s; tlog {:?}",
            self.config.profile.link.guid_timeout_s,
            session.tlog_path()
        ));
        Ok(())
    }

    /// The world frame: the base station, with home read again (it moves when the vehicle arms).
    fn world(&self) -> Option<WorldFrame> {
        let home = self.shared.session.state().home.as_ref()?.value;
        Some(WorldFrame {
            origin: self.origin,
            home_m: self
                .origin
                .enu_m(home.lat_deg, home.lon_deg, home.alt_msl_m),
        })
    }

    fn camera(&self) -> Option<CameraPose> {
        let world = self.world()?;
        pose::current_pose(&self.shared.session, &world, &self.config.scene)
    }

    /// Every shot composed in the scene as tracked now.
    fn recompose(&mut self) {
        let tracked = subjects::planning_scene(&self.config.scene, Some(&self.shared.hub), 0.0);
        let planning =
            subjects::planning_scene(&self.config.scene, Some(&self.shared.hub), FLIGHT_MARGIN_M);
        let camera = self.camera();
        let (scene, shots, side) = match (tracked, planning) {
            (Ok(tracked), Ok(planning)) => {
                let side = session_side(&planning).ok();
                (tracked, self.shot_options(&planning, side), side)
            }
            (Err(e), _) | (_, Err(e)) => {
                let shots = self.unavailable(&e);
                (self.shared.snapshot.load().scene.clone(), shots, None)
            }
        };
        self.shared.update(|s| {
            s.scene = scene;
            s.shots = shots;
            s.side = side;
            s.camera = camera;
        });
    }

    fn labels(&self) -> Vec<(String, ShotType, Option<usize>)> {
        let mut out = Vec::new();
        for shot in ShotType::ALL {
            let per_subject = self
                .config
                .library
                .spec(shot)
                .is_some_and(|s| s.frame != Frame::Both);
            if per_subject {
                for (i, subject) in self.config.scene.subjects.iter().enumerate() {
                    out.push((format!("{} {}", shot.as_str(), subject.name), shot, Some(i)));
                }
            } else {
                out.push((shot.as_str().to_string(), shot, None));
            }
        }
        out
    }

    fn unavailable(&self, why: &str) -> Vec<ShotOption> {
        self.labels()
            .into_iter()
            .map(|(label, shot, primary)| ShotOption {
                label,
                shot,
                primary,
                pose: Err(why.to_string()),
            })
            .collect()
    }

    fn shot_options(&self, planning: &Scene, side: Option<Side>) -> Vec<ShotOption> {
        let Some(side) = side else {
            return self.unavailable("the subjects give no line of action");
        };
        self.labels()
            .into_iter()
            .map(|(label, shot, primary)| {
                let request = ShotRequest {
                    shot,
                    primary,
                    side: Some(side),
                };
                let pose = compose(planning, &self.config.library, &request)
                    .map(|s| s.pose)
                    .map_err(|e| e.to_string());
                ShotOption {
                    label,
                    shot,
                    primary,
                    pose,
                }
            })
            .collect()
    }

    fn handle(&mut self, command: Command) {
        match command {
            Command::Preview(index) => self.plan_preview(index),
            Command::Fly => self.fly(),
            Command::TakeOff(height_m) => self.act("take-off", |s| {
                s.take_off(height_m, Duration::from_secs(60))
            }),
            Command::Land => self.act("landing", |s| s.land().map(|_| ())),
            Command::ReturnToLaunch => {
                self.act("return to launch", |s| s.return_to_launch().map(|_| ()))
            }
        }
    }

    fn busy(&self) -> bool {
        self.stream.is_some()
    }

    fn act(&mut self, what: &str, f: impl FnOnce(&Session) -> Result<(), crate::link::LinkError>) {
        if self.busy() {
            self.shared
                .log(format!("{what}: not while a transition streams"));
            return;
        }
        self.shared
            .update(|s| s.flight = FlightState::Acting { what: what.into() });
        let result = f(&self.shared.session);
        match result {
            Ok(()) => self.shared.log(format!("{what}: done")),
            Err(e) => self.shared.log(format!("{what}: {e}")),
        }
        self.shared.update(|s| {
            if matches!(s.flight, FlightState::Acting { .. }) {
                s.flight = FlightState::Idle;
            }
        });
    }

    fn plan_preview(&mut self, index: usize) {
        if self.busy() {
            self.shared.log("preview: not while a transition streams");
            return;
        }
        self.recompose();
        let snapshot = self.shared.snapshot.load_full();
        let Some(option) = snapshot.shots.get(index).cloned() else {
            return;
        };
        let label = option.label.clone();
        self.shared.update(|s| {
            s.flight = FlightState::Planning {
                label: label.clone(),
            }
        });
        let result = self.plan_to(&option);
        self.shared.update(|s| {
            s.flight = FlightState::Idle;
            match &result {
                Ok(preview) => s.preview = Some(Arc::new(preview.clone())),
                Err(_) => s.preview = None,
            }
        });
        match result {
            Ok(p) => self.shared.log(format!(
                "preview {label}: {:.1} s ({})",
                p.plan.trajectory.timing.duration_s,
                p.plan
                    .trajectory
                    .timing
                    .binding_limit
                    .map_or("no binding limit", |l| l.as_str())
            )),
            Err(e) => self.shared.log(format!("preview {label}: {e}")),
        }
    }

    fn plan_to(&mut self, option: &ShotOption) -> Result<Preview, String> {
        let to = option.pose.clone()?;
        let planning =
            subjects::planning_scene(&self.config.scene, Some(&self.shared.hub), FLIGHT_MARGIN_M)?;
        let side = session_side(&planning).map_err(|e| e.to_string())?;
        let mut from = self.camera().ok_or("the vehicle's pose is unknown")?;
        // On the ground, the move starts where take-off will put the camera.
        let floor_m = self.config.profile.geofence.min_altitude_m;
        if from.look_from_m.z < floor_m {
            from.look_from_m.z = PREVIEW_TAKEOFF_HEIGHT_M.max(floor_m);
            self.shared.log(format!(
                "preview {}: from {PREVIEW_TAKEOFF_HEIGHT_M} m above the vehicle; take off first",
                option.label
            ));
        }
        from.look_at_m = to.look_at_m;
        from.look_at_m.z = from.look_at_m.z.min(from.look_from_m.z);
        let plan = plan_move(
            &planning,
            &from,
            &to,
            side,
            &self.config.profile,
            &flight_plan_settings(&self.config.profile),
            &mut self.workspace,
        )
        .map_err(|e| e.to_string())?;
        Ok(Preview {
            label: option.label.clone(),
            plan,
            planning_scene: planning,
            side,
        })
    }

    fn fly(&mut self) {
        if self.busy() {
            return;
        }
        let Some(preview) = self.shared.snapshot.load().preview.clone() else {
            self.shared.log("fly: pick a shot to preview first");
            return;
        };
        let (Some(world), Some(camera)) = (self.world(), self.camera()) else {
            self.shared.log("fly: the vehicle's position is unknown");
            return;
        };
        let start = preview.plan.trajectory.samples[0].look_from_m;
        let off = (camera.look_from_m - start).norm();
        if off > PREVIEW_START_TOLERANCE_M {
            self.shared.log(format!(
                "fly: the vehicle is {off:.1} m from where the preview starts; preview again"
            ));
            return;
        }
        let gimbal = match self.config.profile.link.gimbal_protocol {
            GimbalProtocol::GimbalManagerV2 => GimbalCommand::ManagerV2,
            GimbalProtocol::MountControl => GimbalCommand::MountControl,
        };
        let session = &self.shared.session;
        // Resuming from a hold is this explicit action: back to GUIDED first.
        if session.state().mode() != Some(crate::link::CopterMode::Guided)
            && let Err(e) =
                session.set_mode(crate::link::CopterMode::Guided, Duration::from_secs(5))
        {
            self.shared
                .log(format!("fly: cannot switch to GUIDED: {e}"));
            return;
        }
        let guard = all_of(vec![
            link_guard(session.clone()),
            fence_guard(
                session.clone(),
                self.config.profile.geofence.clone(),
                FENCE_HORIZON_S,
            ),
            tracker_guard(self.shared.hub.clone(), self.roles.clone()),
        ]);
        match Stream::start(
            session.clone(),
            preview.plan.trajectory.clone(),
            StreamSettings { world, gimbal },
            Some(guard),
        ) {
            Ok(stream) => {
                *self.shared.stream_abort() = Some(stream.abort_handle());
                self.streaming = Some(preview.label.clone());
                self.stream = Some(stream);
                self.shared.update(|s| s.flown_m.clear());
                self.shared.log(format!("fly {}: streaming", preview.label));
            }
            Err(e) => self.shared.log(format!("fly: cannot stream: {e}")),
        }
    }

    /// Publish the running stream's progress; when it ends, report it (and hold if a guard
    /// stopped it).
    fn watch_stream(&mut self) {
        let Some(stream) = &self.stream else {
            return;
        };
        let label = self.streaming.clone().unwrap_or_default();
        let camera = self.camera();
        if !stream.is_finished() {
            let p = stream.progress();
            self.shared.update(|s| {
                if !matches!(s.flight, FlightState::Holding { .. }) {
                    s.flight = FlightState::Flying {
                        label,
                        sent: p.sent,
                        planned: p.planned,
                        tracking_error_m: p.tracking_error_m,
                    };
                }
                if let Some(c) = camera {
                    s.flown_m.push(c.look_from_m);
                }
            });
            return;
        }
        let report = self.stream.take().expect("checked").join();
        self.streaming = None;
        *self.shared.stream_abort() = None;
        self.shared.log(format!(
            "fly {label}: {} of {} setpoints, tracking {:.2} m RMS{}",
            report.sent,
            report.planned,
            report.tracking_rms_m,
            report
                .stopped
                .as_ref()
                .map_or(String::new(), |r| format!(", stopped: {r}"))
        ));
        let holding = matches!(
            self.shared.snapshot.load().flight,
            FlightState::Holding { .. }
        );
        match (&report.stopped, holding) {
            (Some(_), false) => {
                // A guard stopped it: hold, as far as the link allows.
                hold(&self.shared);
            }
            (None, false) => self.shared.update(|s| {
                s.flight = FlightState::Idle;
                s.preview = None;
            }),
            _ => {}
        }
    }
}

/// Where the first composable shot of the scene as given puts the camera: the simulated Solo
/// stands under it, as a drone operator would put it down.
fn first_shot_camera(config: &DirectorConfig) -> Option<crate::core::geometry::Vec3> {
    let mut scene = config.scene.clone();
    for s in &mut scene.subjects {
        s.d_min_m += FLIGHT_MARGIN_M;
    }
    let side = session_side(&scene).ok()?;
    ShotType::ALL.into_iter().find_map(|shot| {
        let request = ShotRequest {
            shot,
            primary: Some(0),
            side: Some(side),
        };
        compose(&scene, &config.library, &request)
            .ok()
            .map(|s| s.pose.look_from_m)
    })
}

/// Hold: BRAKE, retried until the heartbeat shows it; the snapshot says when it is confirmed.
fn hold(shared: &Shared) {
    shared.update(|s| s.flight = FlightState::Holding { confirmed_ms: None });
    let started = Instant::now();
    match shared.session.brake(BRAKE_TIMEOUT) {
        Ok(_) => {
            let ms = started.elapsed().as_secs_f64() * 1000.0;
            shared.update(|s| {
                if matches!(s.flight, FlightState::Holding { .. }) {
                    s.flight = FlightState::Holding {
                        confirmed_ms: Some(ms),
                    };
                }
            });
            shared.log(format!("hold: BRAKE confirmed in {ms:.0} ms"));
        }
        Err(e) => shared.log(format!("hold: BRAKE not confirmed: {e}")),
    }
}
