//! The director's worker thread: connects, composes the shots from the tracked subjects twice a
//! second, plans previews, streams them with their guards and watches the stream, runs the
//! explicit actions; and [`hold`], the BRAKE-until-confirmed both it and the abort path use.
//! Live shots (`live`): moves flown as live sources, planned from the moving camera.

mod live;

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use crossbeam_channel::Receiver;

use crate::core::flight::MovePace;
use crate::core::geometry::Side;
use crate::core::model::{CameraPose, Scene};
use crate::core::plan::plan_move;
use crate::core::shots::library::Frame;
use crate::core::shots::{ShotRequest, ShotType, compose, session_side};
use crate::core::transition::solver::BlendWorkspace;
use crate::director::live::reported_framing;
use crate::director::service::{
    BRAKE_TIMEOUT, Command, PREVIEW_START_TOLERANCE_M, PREVIEW_TAKEOFF_HEIGHT_M, RECOMPOSE_EVERY,
    Shared,
};
use crate::director::snapshot::{DirectorConfig, FlightState, Preview, ShotOption};
use crate::director::{FLIGHT_MARGIN_M, flight_plan_settings, pose, subjects};
use crate::link::setpoint::{GimbalCommand, WorldFrame};
use crate::link::{Readiness, Session, Stream, StreamSettings, TakeOffTimeouts, flight_guards};

/// The worker thread's state.
pub(crate) struct Worker {
    shared: Arc<Shared>,
    config: DirectorConfig,
    /// The ENU origin: the base station, or (with none) the vehicle's first home.
    origin: Option<crate::tracking::GeodeticOrigin>,
    roles: Vec<String>,
    workspace: BlendWorkspace,
    stream: Option<Stream>,
    streaming: Option<String>,
    /// How the next previews are timed: as filmed moves, or as repositioning.
    move_pace: MovePace,
    /// Whether each move's shot is kept live when it arrives.
    live_enabled: bool,
    /// The live source streaming, if the stream is one.
    live: Option<live::LiveStream>,
    /// The framing error of a plain move flying: (seconds since it started, frame widths).
    framing: Vec<(f64, f64)>,
    streamed_at: Option<Instant>,
    /// The shot a preview from the moving camera was asked for (tried again until planned).
    wanted_preview: Option<String>,
}

impl Worker {
    pub(crate) fn new(
        shared: Arc<Shared>,
        config: DirectorConfig,
        origin: Option<crate::tracking::GeodeticOrigin>,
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
            move_pace: MovePace::Filmed,
            live_enabled: false,
            live: None,
            framing: Vec::new(),
            streamed_at: None,
            wanted_preview: None,
        }
    }

    pub(crate) fn run(mut self, inbox: &Receiver<Command>) {
        if let Err(e) = self.connect() {
            self.shared.warn(format!("vehicle: {e}"));
        }
        self.shared.update(|s| s.flight = FlightState::Idle);
        let mut next_compose = Instant::now();
        while !self.shared.stop.load(Ordering::SeqCst) {
            if Instant::now() >= next_compose {
                next_compose = Instant::now() + RECOMPOSE_EVERY;
                self.recompose();
                self.refresh_live_preview();
            }
            self.watch_stream();
            match inbox.recv_timeout(Duration::from_millis(20)) {
                Ok(command) => self.handle(command),
                Err(crossbeam_channel::RecvTimeoutError::Timeout) => {}
                Err(crossbeam_channel::RecvTimeoutError::Disconnected) => break,
            }
        }
    }

    fn connect(&mut self) -> Result<(), String> {
        let session = self.shared.session.clone();
        session
            .wait_for_heartbeat(Duration::from_secs(15))
            .map_err(|e| e.to_string())?;
        session.request_telemetry().map_err(|e| e.to_string())?;
        let guid_was_s = session
            .configure_guided_timeout(self.config.profile.link.guid_timeout_s)
            .map_err(|e| e.to_string())?;
        let tlog = session
            .tlog_path()
            .map_or_else(|| "none".to_string(), |p| p.display().to_string());
        self.shared.log(format!(
            "vehicle connected; GUID_TIMEOUT was {guid_was_s} s, now {} s; tlog {tlog}",
            self.config.profile.link.guid_timeout_s
        ));
        if self.origin.is_none() {
            // No base station: the vehicle's home as it is now is the ENU origin, for good.
            let deadline = Instant::now() + Duration::from_secs(15);
            while self.origin.is_none() && Instant::now() < deadline {
                self.origin =
                    session
                        .state()
                        .home
                        .as_ref()
                        .map(|h| crate::tracking::GeodeticOrigin {
                            lat_deg: h.value.lat_deg,
                            lon_deg: h.value.lon_deg,
                            height_m: h.value.alt_msl_m,
                        });
                std::thread::sleep(Duration::from_millis(20));
            }
            self.origin
                .ok_or("the vehicle reports no home: no world frame")?;
            self.shared
                .log("no base station: the vehicle's home is the ENU origin");
        }
        Ok(())
    }

    /// The world frame: the base station, with home read again (it moves when the vehicle arms).
    fn world(&self) -> Option<WorldFrame> {
        WorldFrame::of_vehicle(Some(self.origin?), &self.shared.session.state())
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
                target: None,
                framing: None,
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
                let composed =
                    compose(planning, &self.config.library, &request).map_err(|e| e.to_string());
                ShotOption {
                    label,
                    shot,
                    primary,
                    target: composed.as_ref().ok().map(|s| s.framed_screen),
                    framing: composed
                        .as_ref()
                        .ok()
                        .map(|s| s.framing_target(&planning.camera)),
                    pose: composed.map(|s| s.pose),
                }
            })
            .collect()
    }

    fn handle(&mut self, command: Command) {
        match command {
            Command::Preview(index) => self.plan_preview(index),
            Command::Fly => self.fly(),
            Command::TakeOff(height_m) => {
                let shared = self.shared.clone();
                // What the vehicle still lacks goes to the status line and the log as it changes.
                let mut progress = move |r: &Readiness| {
                    let what = if r.is_ready() {
                        "take-off".to_string()
                    } else {
                        format!("take-off: waiting, {}", r.summary())
                    };
                    shared.update(|s| s.flight = FlightState::Acting { what: what.clone() });
                    shared.log(if r.is_ready() {
                        "take-off: the vehicle is ready to arm".to_string()
                    } else {
                        format!("take-off: not ready to arm: {}", r.summary())
                    });
                };
                self.act("take-off", |s| {
                    s.take_off(height_m, TakeOffTimeouts::default(), &mut progress)
                })
            }
            Command::Land => self.act("landing", |s| s.land().map(|_| ())),
            Command::SetPace(pace) => self.config.profile.pace_factor = pace,
            Command::SetMovePace(pace) => self.move_pace = pace,
            Command::SetLive(live) => self.set_live(live),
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
            Err(e) => self.shared.warn(format!("{what}: {e}")),
        }
        self.shared.update(|s| {
            if matches!(s.flight, FlightState::Acting { .. }) {
                s.flight = FlightState::Idle;
            }
        });
    }

    fn plan_preview(&mut self, index: usize) {
        if self.busy() && !self.streaming_live() {
            self.shared.log("preview: not while a transition streams");
            return;
        }
        self.recompose();
        let snapshot = self.shared.snapshot.load_full();
        let Some(option) = snapshot.shots.get(index).cloned() else {
            return;
        };
        let label = option.label.clone();
        let live = self.streaming_live();
        if !live {
            self.shared.update(|s| {
                s.flight = FlightState::Planning {
                    label: label.clone(),
                }
            });
        }
        self.wanted_preview = live.then(|| label.clone());
        let result = if live {
            self.preview_from_live(&option)
        } else {
            self.plan_to(&option)
        };
        self.shared.update(|s| {
            if !live {
                s.flight = FlightState::Idle;
            }
            match &result {
                Ok(preview) => s.preview = Some(Arc::new(preview.clone())),
                Err(_) => s.preview = None,
            }
        });
        match result {
            Ok(p) => self.shared.log(format!(
                "preview {label}: {} {:.1} s ({})",
                p.pace.as_str(),
                p.plan.trajectory.timing.duration_s,
                p.plan
                    .trajectory
                    .timing
                    .binding_limit
                    .map_or("no binding limit", |l| l.as_str())
            )),
            Err(e) => self.shared.warn(format!("preview {label}: {e}")),
        }
    }

    /// The request of `option` on the session's side.
    fn request_of(option: &ShotOption, side: Side) -> ShotRequest {
        ShotRequest {
            shot: option.shot,
            primary: option.primary,
            side: Some(side),
        }
    }

    fn preview_from_live(&mut self, option: &ShotOption) -> Result<Preview, String> {
        let side = self
            .shared
            .snapshot
            .load()
            .side
            .ok_or("the subjects give no line of action")?;
        self.plan_from_live(option, Self::request_of(option, side))
            .map(|(p, _)| p)
    }

    fn plan_to(&mut self, option: &ShotOption) -> Result<Preview, String> {
        let to = option.pose.clone()?;
        let framing = option.framing.ok_or("the shot has no composition")?;
        let planning =
            subjects::planning_scene(&self.config.scene, Some(&self.shared.hub), FLIGHT_MARGIN_M)?;
        let side = session_side(&planning).map_err(|e| e.to_string())?;
        let mut from = self.camera().ok_or("the vehicle's pose is unknown")?;
        // On the ground, the move starts where take-off will put the camera.
        let floor_m = self.config.profile.geofence.min_altitude_m;
        if pose::on_the_ground(&from, floor_m) {
            from.look_from_m = pose::lifted_m(&from, PREVIEW_TAKEOFF_HEIGHT_M, floor_m);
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
            &self.config.profile.paced(self.move_pace),
            &flight_plan_settings(&self.config.profile),
            &mut self.workspace,
        )
        .map_err(|e| e.to_string())?;
        for y in &plan.yielded {
            let name = &self.config.scene.subjects[y.subject].name;
            let line = format!("preview {}: {}", option.label, y.describe(name));
            if y.inside_true_sphere() {
                self.shared.warn(line);
            } else {
                self.shared.log(line);
            }
        }
        Ok(Preview {
            label: option.label.clone(),
            target: option.target,
            plan,
            planning_scene: planning,
            side,
            pace: self.move_pace,
            request: Self::request_of(option, side),
            framing,
            from_motion: false,
        })
    }

    fn fly(&mut self) {
        let Some(preview) = self.shared.snapshot.load().preview.clone() else {
            self.shared.log("fly: pick a shot to preview first");
            return;
        };
        if self.streaming_live() {
            if preview.from_motion {
                self.fly_from_live(&preview);
            } else {
                self.shared.log("fly: preview again (the camera moves)");
            }
            return;
        }
        if self.busy() {
            return;
        }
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
        let gimbal = GimbalCommand::from(self.config.profile.link.gimbal_protocol);
        let session = &self.shared.session;
        // Setpoints go in the EKF's own frame, the only one in which ArduCopter takes their
        // acceleration (link::setpoint): ask for its origin the first time.
        let world = if world.ekf_origin_m.is_none() {
            if session.request_ekf_origin(Duration::from_secs(1)).is_none() {
                self.shared.warn(
                    "fly: the vehicle reports no EKF origin: setpoints in WGS84, without their \
                     acceleration feed-forward",
                );
            }
            self.world().unwrap_or(world)
        } else {
            world
        };
        // Resuming from a hold is this explicit action: back to GUIDED first.
        if session.state().mode() != Some(crate::link::CopterMode::Guided)
            && let Err(e) =
                session.set_mode(crate::link::CopterMode::Guided, Duration::from_secs(5))
        {
            self.shared
                .log(format!("fly: cannot switch to GUIDED: {e}"));
            return;
        }
        let guard = flight_guards(
            session,
            &self.config.profile,
            Some((&self.shared.hub, self.roles.as_slice())),
        );
        let started = if self.live_enabled {
            self.start_live(&preview, world, gimbal)
        } else {
            Stream::start(
                session.clone(),
                preview.plan.trajectory.clone(),
                StreamSettings { world, gimbal },
                Some(guard),
            )
            .map_err(|e| e.to_string())
        };
        match started {
            Ok(stream) => {
                self.framing.clear();
                self.streamed_at = Some(Instant::now());
                *self.shared.stream_abort() = Some(stream.abort_handle());
                self.streaming = Some(preview.label.clone());
                self.stream = Some(stream);
                self.shared.update(|s| s.flown_m.clear());
                self.shared.log(format!("fly {}: streaming", preview.label));
            }
            Err(e) => self.shared.warn(format!("fly: cannot stream: {e}")),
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
        let finished = stream.is_finished();
        if self.live.is_some() {
            self.watch_live();
        } else if !finished {
            self.watch_framing();
        }
        let Some(stream) = &self.stream else {
            return;
        };
        if !finished {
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
        self.end_live();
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
            (Some(why), false) => {
                self.shared
                    .warn(format!("fly {label} stopped ({why}): holding"));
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

impl Worker {
    /// The framing error of the plain move flying, against its shot's target.
    fn watch_framing(&mut self) {
        let (Some(preview), Some(world), Some(at)) = (
            self.shared.snapshot.load().preview.clone(),
            self.world(),
            self.streamed_at,
        ) else {
            return;
        };
        let tracks = subjects::tracks_now(
            &self.config.scene,
            &self.shared.hub,
            &subjects::standing_tracks(&self.config.scene),
        );
        let framed_m = match preview.request.primary {
            Some(p) => tracks[p].position_m,
            None => 0.5 * (tracks[0].position_m + tracks[1].position_m),
        };
        let Some(e) = reported_framing(&self.shared.session, &world, &preview.framing, &framed_m)
        else {
            return;
        };
        self.framing.push((at.elapsed().as_secs_f64(), e));
        self.framing = live::recent(&self.framing);
        let shown = self.framing.clone();
        self.shared.update(|s| s.live.framing = shown.clone());
    }
}

/// Hold: BRAKE, retried until the heartbeat shows it; the snapshot says when it is confirmed.
pub(crate) fn hold(shared: &Shared) {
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
        Err(e) => shared.warn(format!("hold: BRAKE not confirmed: {e}")),
    }
}
