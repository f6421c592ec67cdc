//! A live shot on the wire: the pure `core::live` controller as a stream's setpoint source, fed
//! by the trackers (or the scene's standing subjects where there are none), measuring the
//! framing error of DESIGN section 10 from what the vehicle reports against the subjects'
//! tracked positions, and publishing what it does for the console and `fly`.
//!
//! The same source plays moves: a [`Handoff`] (a move planned from one of its own setpoints,
//! `core::handover`) queued while it streams takes over at the next tick, exactly from where
//! that setpoint was, and when the move ends its shot is kept live from the move's last
//! setpoint, with no gap in the stream. Each live tick, as measured (the controller's step
//! time, the vehicle's reported camera), goes to an optional [`LiveObserver`] (`report live`).

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use crate::core::framing::{FramingSummary, FramingTarget, ReportedCamera, framing_error};
use crate::core::geometry::Vec3;
use crate::core::live::{LiveController, LiveMode, LiveStatus, LiveTick, SubjectTrack};
use crate::core::model::Scene;
use crate::core::shots::{ShotLibrary, ShotRequest};
use crate::core::timing::{TimedTrajectory, Timing, TrajectorySample};
use crate::director::subjects;
use crate::link::setpoint::WorldFrame;
use crate::link::{Session, SetpointSource};
use crate::tracking::TrackingHub;

/// How far ahead the guards see a live setpoint (at its velocity), seconds.
const HORIZON_S: f64 = 1.0;
/// A queued move planned from a setpoint older than this is dropped, seconds.
const STALE_HANDOFF_S: f64 = 0.5;
/// Framing errors kept for the console's plot and the summary (at 25 Hz, ten minutes).
const ERRORS_KEPT: usize = 15_000;

/// A move for a live source to play from one of its setpoints, its shot then kept live.
#[derive(Clone, Debug)]
pub struct Handoff {
    /// The tick whose setpoint the move's first sample is (0 for a stream that opens with it).
    pub from_tick: usize,
    pub trajectory: TimedTrajectory,
    /// The shot it flies to, kept live when it arrives.
    pub request: ShotRequest,
    pub label: String,
    /// The shot's target on the frame, for the framing error while it flies.
    pub framing: FramingTarget,
}

/// What a live source is doing.
#[derive(Clone, Debug, PartialEq)]
pub enum LivePhase {
    /// Flying a move to the shot `label`; it ends at `end_m` (at its last tick).
    Moving {
        label: String,
        end_m: Vec3,
        last_tick: usize,
    },
    /// Keeping the shot live (or locked).
    Live { label: String, mode: LiveMode },
}

/// What a live shot has done so far, shared with whoever shows it.
#[derive(Clone, Debug, Default)]
pub struct LiveProgress {
    pub ticks: usize,
    /// The latest tick and the setpoint it sent: where a move is planned from.
    pub cursor: Option<(usize, TrajectorySample)>,
    pub phase: Option<LivePhase>,
    /// The latest tick's status.
    pub status: Option<LiveStatus>,
    /// Each tick's framing error (frame widths), oldest first, with its time from the start.
    pub errors: Vec<(f64, f64)>,
    /// Why the live shot ended, if it ended by itself (a hold).
    pub held: Option<String>,
    /// The least stop clearance to the moving spheres, metres.
    pub min_stop_clearance_m: f64,
}

impl LiveProgress {
    /// The framing error over the segment so far.
    pub fn framing(&self) -> Option<FramingSummary> {
        let errors: Vec<f64> = self.errors.iter().map(|e| e.1).collect();
        FramingSummary::of(&errors)
    }
}

/// One tick as it was measured, for whoever records a live shot.
#[derive(Clone, Debug)]
pub struct LiveObservation<'a> {
    /// Seconds since the live shot started.
    pub t_s: f64,
    /// The wall time of the tick's [`LiveController::step`], seconds.
    pub step_s: f64,
    pub tick: &'a LiveTick,
    /// The camera as the vehicle reported it at the tick, where it has.
    pub camera: Option<ReportedCamera>,
    /// The framed subject, or `None` for the pair's midpoint.
    pub framed: Option<usize>,
}

/// Called with every tick of a live shot, from the stream's thread.
pub type LiveObserver = Box<dyn FnMut(&LiveObservation) + Send>;

/// Where the subjects come from.
pub enum Subjects {
    /// The scene's, standing where it puts them.
    Standing,
    /// The trackers' (by subject name), each carried to now by its velocity.
    Tracked(Arc<TrackingHub>),
}

/// A live shot as a stream's setpoint source.
pub struct LiveSource {
    controller: LiveController,
    scene: Scene,
    library: ShotLibrary,
    subjects: Subjects,
    session: Arc<Session>,
    world: WorldFrame,
    rate_hz: f64,
    /// Ticks to run (`None`: until stopped).
    ticks: Option<usize>,
    horizon: TimedTrajectory,
    tracks: [SubjectTrack; 2],
    mode: Arc<Mutex<LiveMode>>,
    progress: Arc<Mutex<LiveProgress>>,
    started: Option<Instant>,
    /// A move queued to take over.
    pending: Arc<Mutex<Option<Handoff>>>,
    /// The move being played, if any.
    playing: Option<Handoff>,
    label: String,
    observer: Option<LiveObserver>,
}

impl LiveSource {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        controller: LiveController,
        scene: Scene,
        library: ShotLibrary,
        subjects: Subjects,
        session: Arc<Session>,
        world: WorldFrame,
        rate_hz: f64,
        hold_s: Option<f64>,
    ) -> Self {
        let tracks = subjects::standing_tracks(&scene);
        Self {
            controller,
            scene,
            library,
            subjects,
            session,
            world,
            rate_hz,
            ticks: hold_s.map(|s| (s * rate_hz).round().max(0.0) as usize),
            horizon: TimedTrajectory {
                timing: Timing {
                    shortest_duration_s: HORIZON_S,
                    duration_s: HORIZON_S,
                    pace_factor: 1.0,
                    binding_limit: None,
                    peak_usage: Vec::new(),
                    gimbal_saturation_rad: 0.0,
                },
                rate_hz,
                samples: Vec::new(),
            },
            tracks,
            mode: Arc::new(Mutex::new(LiveMode::Live)),
            progress: Arc::new(Mutex::new(LiveProgress {
                min_stop_clearance_m: f64::INFINITY,
                ..LiveProgress::default()
            })),
            started: None,
            pending: Arc::new(Mutex::new(None)),
            playing: None,
            label: String::new(),
            observer: None,
        }
    }

    /// Have `observer` see every live tick as it is measured.
    pub fn observe(&mut self, observer: LiveObserver) {
        self.observer = Some(observer);
    }

    /// Open with `handoff` (its `from_tick` 0): the move is played first, then its shot kept
    /// live.
    pub fn opening_with(self, handoff: Handoff) -> Self {
        *self.pending.lock().unwrap_or_else(PoisonError::into_inner) = Some(handoff);
        self
    }

    /// Where moves are queued to take over, from any thread while the source streams.
    pub fn handoffs(&self) -> Arc<Mutex<Option<Handoff>>> {
        self.pending.clone()
    }

    /// What the shot does, for whoever shows it.
    pub fn progress(&self) -> Arc<Mutex<LiveProgress>> {
        self.progress.clone()
    }

    /// Live or locked, settable from any thread while the shot runs.
    pub fn mode(&self) -> Arc<Mutex<LiveMode>> {
        self.mode.clone()
    }

    /// The subjects now: each tracked one carried to now by its velocity.
    fn update_tracks(&mut self) {
        if let Subjects::Tracked(hub) = &self.subjects {
            self.tracks = subjects::tracks_now(&self.scene, hub, &self.tracks);
        }
    }

    /// The tracked framed point: the primary's, or the pair's midpoint.
    fn framed_m(&self, primary: Option<usize>) -> Vec3 {
        match primary {
            Some(p) => self.tracks[p].position_m,
            None => 0.5 * (self.tracks[0].position_m + self.tracks[1].position_m),
        }
    }

    /// The framing error now: the vehicle's reported pose against the tracked framed point.
    fn framing_now(&self, target: &FramingTarget, primary: Option<usize>) -> Option<f64> {
        reported_framing(&self.session, &self.world, target, &self.framed_m(primary))
    }

    /// The next setpoint of the move being played (taking a queued one over first), or `None`
    /// where no move plays or it has ended (its shot then kept live from its last setpoint).
    fn move_sample(&mut self, k: usize) -> Option<usize> {
        let queued = self
            .pending
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take_if(|h| h.from_tick <= k);
        // A move planned from a setpoint long past would jump: it is dropped (the worker plans
        // again from a fresh one).
        if let Some(h) = queued.filter(|h| k - h.from_tick <= self.stale_ticks()) {
            self.label = h.label.clone();
            self.playing = Some(h);
        }
        let h = self.playing.as_ref()?;
        let index = k - h.from_tick;
        if index < h.trajectory.samples.len() {
            return Some(index);
        }
        let h = self.playing.take().expect("checked");
        let last = h.trajectory.samples.last().copied();
        if let Some(last) = last {
            self.controller.retarget(h.request, &last);
        }
        None
    }

    /// How many ticks after its setpoint a queued move may still take over.
    fn stale_ticks(&self) -> usize {
        (STALE_HANDOFF_S * self.rate_hz).ceil() as usize
    }

    /// Publish one tick: its setpoint, framing error and status.
    fn publish(
        &mut self,
        k: usize,
        sample: &TrajectorySample,
        error: Option<f64>,
        phase: LivePhase,
        status: Option<&LiveTick>,
    ) -> bool {
        let started = *self.started.get_or_insert_with(Instant::now);
        let mut progress = self.progress.lock().unwrap_or_else(PoisonError::into_inner);
        progress.ticks += 1;
        progress.cursor = Some((k, *sample));
        progress.phase = Some(phase);
        if let Some(e) = error {
            if progress.errors.len() >= ERRORS_KEPT {
                progress.errors.remove(0);
            }
            progress.errors.push((started.elapsed().as_secs_f64(), e));
        }
        if let Some(tick) = status {
            progress.min_stop_clearance_m =
                progress.min_stop_clearance_m.min(tick.stop_clearance_m);
            progress.status = Some(tick.status.clone());
            if let LiveStatus::Hold(why) = &tick.status {
                progress.held = Some(why.clone());
                return false;
            }
        }
        true
    }

    /// The guards' view ahead: the setpoint carried on at its velocity.
    fn set_horizon(&mut self, sample: &TrajectorySample) {
        let steps = (HORIZON_S * self.rate_hz).round() as usize;
        self.horizon.samples.clear();
        // The setpoint itself as it is (its acceleration and jerk fed forward), then carried on.
        self.horizon.samples.push(*sample);
        self.horizon.samples.extend((1..=steps).map(|k| {
            let dt = k as f64 / self.rate_hz;
            TrajectorySample {
                t_s: sample.t_s + dt,
                look_from_m: sample.look_from_m + sample.velocity_m_s * dt,
                look_at_m: sample.look_at_m + sample.velocity_m_s * dt,
                acceleration_m_s2: Vec3::zeros(),
                jerk_m_s3: Vec3::zeros(),
                ..*sample
            }
        }));
    }
}

impl SetpointSource for LiveSource {
    fn tick(&mut self, k: usize) -> Option<(&TimedTrajectory, usize)> {
        if self.ticks.is_some_and(|n| k >= n) {
            return None;
        }
        self.update_tracks();
        if let Some(index) = self.move_sample(k) {
            let h = self.playing.as_ref().expect("a move plays");
            let sample = h.trajectory.samples[index];
            let (framing, label) = (h.framing, h.label.clone());
            let last_tick = h.from_tick + h.trajectory.samples.len() - 1;
            let end_m = h.trajectory.samples[h.trajectory.samples.len() - 1].look_from_m;
            let primary = h.request.primary;
            let error = self.framing_now(&framing, primary);
            let phase = LivePhase::Moving {
                label,
                end_m,
                last_tick,
            };
            self.publish(k, &sample, error, phase, None);
            let h = self.playing.as_ref().expect("a move plays");
            return Some((&h.trajectory, index));
        }
        let mode = *self.mode.lock().unwrap_or_else(PoisonError::into_inner);
        if mode != self.controller.mode() {
            self.controller.set_mode(mode);
        }
        let vehicle = self
            .world
            .vehicle_m(&self.session.state())
            .map(|(p, v, _)| (p, v));
        let stepping = Instant::now();
        let tick = self.controller.step(
            &self.scene,
            &self.tracks,
            vehicle,
            &self.library,
            1.0 / self.rate_hz,
        );
        let step_s = stepping.elapsed().as_secs_f64();
        let primary = self.controller.framed_subject(&self.library);
        let camera = reported_camera(&self.session, &self.world);
        let error = camera.map(|c| framing_error(&c, &tick.framing, &self.framed_m(primary)));
        if let Some(observer) = &mut self.observer {
            let t_s = self.started.map_or(0.0, |s| s.elapsed().as_secs_f64());
            observer(&LiveObservation {
                t_s,
                step_s,
                tick: &tick,
                camera,
                framed: primary,
            });
        }
        let phase = LivePhase::Live {
            label: self.label.clone(),
            mode,
        };
        if !self.publish(k, &tick.sample, error, phase, Some(&tick)) {
            return None;
        }
        self.set_horizon(&tick.sample);
        Some((&self.horizon, 0))
    }

    fn planned(&self) -> usize {
        self.ticks.unwrap_or(0)
    }

    fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
}

/// The framing error of `framed_m` against `target` from where the vehicle reports itself
/// (its position, yaw and gimbal pitch, DESIGN section 10), if it has reported them.
pub fn reported_framing(
    session: &Session,
    world: &WorldFrame,
    target: &FramingTarget,
    framed_m: &Vec3,
) -> Option<f64> {
    reported_camera(session, world).map(|c| framing_error(&c, target, framed_m))
}

/// The camera as the vehicle reports it now: its position, yaw and gimbal pitch.
pub fn reported_camera(session: &Session, world: &WorldFrame) -> Option<ReportedCamera> {
    let state = session.state();
    let (position_m, _, _) = world.vehicle_m(&state)?;
    let yaw_ned = state.attitude.as_ref()?.value.yaw_rad;
    Some(ReportedCamera {
        position_m,
        yaw_rad: std::f64::consts::FRAC_PI_2 - yaw_ned,
        gimbal_pitch_rad: state.gimbal_pitch_rad.as_ref()?.value,
    })
}
