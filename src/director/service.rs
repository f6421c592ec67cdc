//! [`Director`]: the console's session with the field, on its own threads.
//!
//! A worker thread (`director`) owns everything slow: composing every shot from the subjects as
//! tracked now (twice a second), planning a preview when the director picks a shot, streaming
//! the previewed plan on Fly (with the guards of `link::guards`), and take-off, landing and
//! return to launch. The UI never waits for it: it reads the latest [`Snapshot`] (an `ArcSwap`)
//! and sends commands down a channel. Abort-and-hold is not a command: [`Director::abort`] sets
//! the running stream's abort flag at once and sends BRAKE from a thread of its own, retried
//! until the vehicle's heartbeat shows it.
//!
//! The trackers' events (fix changes, drop-outs, silences) go into the log as they come, from a
//! thread of their own (`director-tracking`), so they are not held up by a slow action.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use arc_swap::ArcSwap;
use crossbeam_channel::{Sender, unbounded};

use crate::core::flight::{MovePace, VehicleProfile};
use crate::core::shots::{ShotRequest, ShotType, compose, session_side};
use crate::director::FLIGHT_MARGIN_M;
use crate::director::field::{SimulatedField, VehicleStart, simulated_vehicle};
use crate::director::snapshot::{DirectorConfig, FlightState, Snapshot};
use crate::director::worker::{Worker, hold};
use crate::files::FieldConfig;
use crate::link::{AbortHandle, LinkUrl, Session, SessionSettings};
use crate::record::EventLog;
use crate::tracking::{Delivery, TrackerSnapshot, TrackingEvent, TrackingHub};

/// How long BRAKE is retried before the hold is reported as unconfirmed.
pub(crate) const BRAKE_TIMEOUT: Duration = Duration::from_secs(5);
/// How often the worker composes the shots again from the tracked subjects.
pub(crate) const RECOMPOSE_EVERY: Duration = Duration::from_millis(500);
/// A preview is flown only from within this distance of where it starts, metres.
pub(crate) const PREVIEW_START_TOLERANCE_M: f64 = 0.5;
/// A preview asked for on the ground starts this high above the vehicle (the console's default
/// take-off height), metres.
pub const PREVIEW_TAKEOFF_HEIGHT_M: f64 = 3.0;
/// How many log lines the snapshot keeps.
pub(crate) const LOG_LINES: usize = 200;
/// How many recent warnings the snapshot keeps for the toasts.
pub(crate) const WARNINGS_KEPT: usize = 16;

pub(crate) enum Command {
    Preview(usize),
    Fly,
    TakeOff(f64),
    Land,
    ReturnToLaunch,
    /// The pace factor for the next previews (at least 1).
    SetPace(f64),
    /// Whether the next previews are filmed or repositioning moves.
    SetMovePace(MovePace),
    /// Keep each move's shot live when it arrives (and switch a live shot between live and
    /// locked).
    SetLive(bool),
}

/// What the worker and the abort path share.
pub(crate) struct Shared {
    pub(crate) session: Arc<Session>,
    pub(crate) hub: Arc<TrackingHub>,
    pub(crate) snapshot: ArcSwap<Snapshot>,
    pub(crate) stream_abort: Mutex<Option<AbortHandle>>,
    pub(crate) stop: AtomicBool,
    /// The session's event log, when it keeps a record.
    pub(crate) events: Option<EventLog>,
    /// Whether the record's first write error has been said.
    record_error_said: AtomicBool,
}

impl Shared {
    /// The running stream's abort handle, if a transition streams.
    pub(crate) fn stream_abort(&self) -> std::sync::MutexGuard<'_, Option<AbortHandle>> {
        self.stream_abort
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    pub(crate) fn update(&self, f: impl FnOnce(&mut Snapshot)) {
        let mut next = Snapshot::clone(&self.snapshot.load());
        f(&mut next);
        self.snapshot.store(Arc::new(next));
    }

    /// Log a warning, and publish it for the console's toasts.
    pub(crate) fn warn(&self, line: impl Into<String>) {
        let line = line.into();
        self.update(|s| {
            s.warnings_seen += 1;
            s.warnings.push((s.warnings_seen, line.clone()));
            let extra = s.warnings.len().saturating_sub(WARNINGS_KEPT);
            s.warnings.drain(..extra);
        });
        self.record("warning", &line);
        self.push_log(format!("WARNING: {line}"));
    }

    /// Log what the trackers report (fix changes, drop-outs, silences); bad news as warnings.
    pub(crate) fn tracking_event(&self, event: &TrackingEvent) {
        if let Some(line) = event.line() {
            let line = format!("tracker {line}");
            if event.is_warning() {
                self.warn(line);
            } else {
                self.log(line);
            }
        }
    }

    pub(crate) fn log(&self, line: impl Into<String>) {
        let line = line.into();
        self.record("log", &line);
        self.push_log(line);
    }

    /// Keep `line` in the event log as an `event`; a record that cannot be written is said
    /// once, as a warning in the director's log (the session goes on).
    fn record(&self, event: &str, line: &str) {
        let Some(events) = &self.events else {
            return;
        };
        if events
            .log(event, serde_json::json!({ "line": line }))
            .is_err()
            && !self.record_error_said.swap(true, Ordering::SeqCst)
        {
            let why = events.error().unwrap_or_default();
            self.push_log(format!(
                "WARNING: the session's record is incomplete: {why}"
            ));
        }
    }

    fn push_log(&self, line: String) {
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
    _field: Option<SimulatedParts>,
}

/// The simulated hardware a director runs on, kept until it is dropped.
#[derive(Default)]
struct SimulatedParts {
    _field: Option<SimulatedField>,
    _vehicle: Option<crate::sim::SoloServer>,
}

impl Director {
    /// Start on the built-in simulated field: the simulated Solo under the scene's first
    /// composable shot and facing it, a simulated Piksi per subject, all on 127.0.0.1.
    pub fn start_simulated(config: DirectorConfig) -> std::io::Result<Director> {
        let mut settings =
            SessionSettings::new(LinkUrl::parse("udpin:127.0.0.1:0").expect("a valid URL"));
        place_tlog(&mut settings, &config);
        let session = Arc::new(Session::open(settings)?);
        let gcs = session.local_addr().expect("a UDP link has an address");
        let field = SimulatedField::start(&config.scene, gcs, vehicle_start(&config))?;
        let hub = Arc::new(start_trackers(field.specs.clone(), &config)?);
        let origin = field.origin;
        let mut director = Director::with(config, session, hub, Some(origin))?;
        director._field = Some(SimulatedParts {
            _field: Some(field),
            _vehicle: None,
        });
        Ok(director)
    }

    /// Start on a configured field: the trackers of `field` (its base station is the ENU
    /// origin), and the vehicle at `vehicle` (a Solo, or an ArduCopter SITL). With no field
    /// configuration the subjects stand where the scene puts them and the vehicle's home is the
    /// origin; with no vehicle the simulated Solo stands in, under the scene's first shot.
    pub fn start_configured(
        config: DirectorConfig,
        field: Option<FieldConfig>,
        vehicle: Option<SessionSettings>,
    ) -> std::io::Result<Director> {
        let simulated = vehicle.is_none();
        let mut settings = vehicle.unwrap_or_else(|| {
            SessionSettings::new(LinkUrl::parse("udpin:127.0.0.1:0").expect("a valid URL"))
        });
        place_tlog(&mut settings, &config);
        let session = Arc::new(Session::open(settings)?);
        let origin = match (&field, simulated) {
            (Some(f), _) => Some(f.base),
            (None, true) => Some(crate::sim::solo::DEFAULT_HOME),
            (None, false) => None,
        };
        let sim = if simulated {
            let gcs = session.local_addr().expect("a UDP link has an address");
            let start = vehicle_start(&config);
            let home = origin.expect("set for the simulated Solo");
            Some(SimulatedParts {
                _field: None,
                _vehicle: Some(simulated_vehicle(gcs, start, home, None)?),
            })
        } else {
            None
        };
        let specs = field.map(|f| f.trackers).unwrap_or_default();
        let hub = Arc::new(start_trackers(specs, &config)?);
        let mut director = Director::with(config, session, hub, origin)?;
        director._field = sim;
        Ok(director)
    }

    fn with(
        config: DirectorConfig,
        session: Arc<Session>,
        hub: Arc<TrackingHub>,
        origin: Option<crate::tracking::GeodeticOrigin>,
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
            warnings: Vec::new(),
            warnings_seen: 0,
            live: Default::default(),
        };
        let events = match &config.record {
            Some(folder) => Some(EventLog::create(&folder.events_path())?),
            None => None,
        };
        if let Some(events) = &events {
            let _ = events.log_session(
                "console",
                serde_json::json!({ "tlog": session.tlog_path() }),
            );
        }
        let shared = Arc::new(Shared {
            session,
            hub,
            snapshot: ArcSwap::from_pointee(snapshot),
            stream_abort: Mutex::new(None),
            stop: AtomicBool::new(false),
            events,
            record_error_said: AtomicBool::new(false),
        });
        let weak = Arc::downgrade(&shared);
        shared
            .hub
            .forward_events("director-tracking", move |event| {
                if let Some(shared) = weak.upgrade() {
                    shared.tracking_event(&event);
                }
            })?;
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

    /// Plan the next previews at `pace` times the shortest flyable duration (at least 1).
    pub fn set_pace(&self, pace: f64) {
        if pace.is_finite() && pace >= 1.0 {
            let _ = self.commands.send(Command::SetPace(pace));
        }
    }

    /// Time the next previews as filmed moves (the cinematic limits bind) or as repositioning
    /// (the vehicle's and gimbal's own limits only; safety unchanged).
    pub fn set_move_pace(&self, pace: MovePace) {
        let _ = self.commands.send(Command::SetMovePace(pace));
    }

    /// Live shots on: each move's shot is kept live when it arrives, a live shot follows its
    /// subjects; off: a live shot is locked (holds its pose, the safety still on) and the next
    /// moves end at rest, as the paper's.
    pub fn set_live(&self, live: bool) {
        let _ = self.commands.send(Command::SetLive(live));
    }

    /// Whether the subjects' trackers are the built-in simulator's (scene scripts can play).
    pub fn simulates_trackers(&self) -> bool {
        self._field.as_ref().is_some_and(|f| f._field.is_some())
    }

    /// Play `script` on the built-in simulated field's trackers from now on (the subjects start
    /// walking from where they stand, laid out around the vehicle's camera); an error (also
    /// warned) where the trackers are real or the vehicle's position is unknown.
    pub fn play_script(&self, script: crate::sim::SceneScript) -> Result<(), String> {
        self.try_play_script(script)
            .inspect_err(|e| self.shared.warn(format!("simulator: {e}")))
    }

    fn try_play_script(&self, script: crate::sim::SceneScript) -> Result<(), String> {
        let Some(field) = self._field.as_ref().and_then(|f| f._field.as_ref()) else {
            return Err("scene scripts play on the built-in simulated trackers only".into());
        };
        let snapshot = self.snapshot();
        let camera_m = snapshot
            .camera
            .map(|c| c.look_from_m)
            .ok_or("the vehicle's position is unknown: no camera to lay the script out around")?;
        let motions = script.motions(&snapshot.scene, camera_m);
        for (emitter, motion) in field.trackers.iter().zip(motions) {
            emitter.control().play(motion);
        }
        self.shared
            .log(format!("simulator: {script} ({})", script.describe()));
        Ok(())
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

/// Where the simulated Solo starts: under the camera of the scene's first composable shot,
/// facing that shot's look-at point, as a drone operator would put it down; where no shot
/// composes, 8 m south of the first subject, facing the subjects' midpoint.
fn vehicle_start(config: &DirectorConfig) -> VehicleStart {
    let [a, b] = &config.scene.subjects;
    first_shot_camera(config).map_or_else(
        || VehicleStart {
            at_m: a.position_m + crate::core::geometry::Vec3::new(0.0, -8.0, 0.0),
            facing_m: (a.position_m + b.position_m) / 2.0,
        },
        |pose| VehicleStart {
            at_m: pose.look_from_m,
            facing_m: pose.look_at_m,
        },
    )
}

/// The camera of the first composable shot of the scene as given.
fn first_shot_camera(config: &DirectorConfig) -> Option<crate::core::model::CameraPose> {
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
            .map(|s| s.pose)
    })
}

/// The tlog goes in the session's record where it keeps one, else in the tlog folder.
fn place_tlog(settings: &mut SessionSettings, config: &DirectorConfig) {
    match &config.record {
        Some(folder) => settings.tlog_path = Some(folder.tlog_path()),
        None => settings.tlog_dir = Some(config.tlog_dir.clone()),
    }
}

/// The trackers, their bytes recorded where the session keeps a record.
fn start_trackers(
    specs: Vec<crate::tracking::TrackerSpec>,
    config: &DirectorConfig,
) -> std::io::Result<TrackingHub> {
    TrackingHub::start_recording(specs, None, Delivery::Changes, config.record.as_ref())
}
