//! A live shot on the wire: the pure `core::live` controller as a stream's setpoint source, fed
//! by the trackers (or the scene's standing subjects where there are none), measuring the
//! framing error of DESIGN section 10 from what the vehicle reports against the subjects'
//! tracked positions, and publishing what it does for the console and `fly`; each tick, as
//! measured (the controller's step time, the vehicle's reported camera), to an optional
//! [`LiveObserver`] (`report live`).

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use crate::core::framing::{FramingSummary, ReportedCamera, framing_error};
use crate::core::geometry::Vec3;
use crate::core::live::{LiveController, LiveMode, LiveStatus, LiveTick, SubjectTrack};
use crate::core::model::Scene;
use crate::core::shots::ShotLibrary;
use crate::core::timing::{TimedTrajectory, Timing, TrajectorySample};
use crate::link::setpoint::WorldFrame;
use crate::link::{Session, SetpointSource};
use crate::tracking::TrackingHub;

/// How far ahead the guards see a live setpoint (at its velocity), seconds.
const HORIZON_S: f64 = 1.0;
/// Framing errors kept for the console's plot and the summary (at 25 Hz, ten minutes).
const ERRORS_KEPT: usize = 15_000;

/// What a live shot has done so far, shared with whoever shows it.
#[derive(Clone, Debug, Default)]
pub struct LiveProgress {
    pub ticks: usize,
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
        let tracks = scene.subjects.each_ref().map(|s| SubjectTrack {
            position_m: s.position_m,
            velocity_m_s: Vec3::zeros(),
            gaze: Some(s.gaze),
            sigma_m: 0.0,
        });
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
            observer: None,
        }
    }

    /// Have `observer` see every tick as it is measured.
    pub fn observe(&mut self, observer: LiveObserver) {
        self.observer = Some(observer);
    }

    /// What the shot does, for whoever shows it.
    pub fn progress(&self) -> Arc<Mutex<LiveProgress>> {
        self.progress.clone()
    }

    /// Live or locked, settable from any thread while the shot runs.
    pub fn mode(&self) -> Arc<Mutex<LiveMode>> {
        self.mode.clone()
    }

    /// The subjects now: each tracked one carried to now by its velocity (a stale one keeps
    /// its last track: the stream's tracker guard stops the shot).
    fn update_tracks(&mut self) {
        let Subjects::Tracked(hub) = &self.subjects else {
            return;
        };
        let now = Instant::now();
        for snapshot in hub.snapshots() {
            let Some(i) = self.scene.subject_index(&snapshot.name) else {
                continue;
            };
            if let (Some(state), Some(age_s)) = (&snapshot.state, snapshot.age_s(now)) {
                self.tracks[i] = SubjectTrack {
                    position_m: state.position_m + state.velocity_m_s * age_s,
                    velocity_m_s: state.velocity_m_s,
                    gaze: state.gaze.or(self.tracks[i].gaze),
                    sigma_m: state.sigma_m,
                };
            }
        }
    }

    /// The camera as the vehicle reports it now: its position, yaw and gimbal pitch.
    fn reported_camera(&self) -> Option<ReportedCamera> {
        let state = self.session.state();
        let (position_m, _, _) = self.world.vehicle_m(&state)?;
        let yaw_ned = state.attitude.as_ref()?.value.yaw_rad;
        Some(ReportedCamera {
            position_m,
            yaw_rad: std::f64::consts::FRAC_PI_2 - yaw_ned,
            gimbal_pitch_rad: state.gimbal_pitch_rad.as_ref()?.value,
        })
    }

    /// The framing error seen from `camera` against the tracked framed point.
    fn framing_of(&self, camera: &ReportedCamera, tick: &LiveTick, primary: Option<usize>) -> f64 {
        let framed = match primary {
            Some(p) => self.tracks[p].position_m,
            None => 0.5 * (self.tracks[0].position_m + self.tracks[1].position_m),
        };
        framing_error(camera, &tick.framing, &framed)
    }

    /// The guards' view ahead: the setpoint carried on at its velocity.
    fn set_horizon(&mut self, sample: &TrajectorySample) {
        let steps = (HORIZON_S * self.rate_hz).round() as usize;
        self.horizon.samples.clear();
        self.horizon.samples.extend((0..=steps).map(|k| {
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
        let started = *self.started.get_or_insert_with(Instant::now);
        let mode = *self.mode.lock().unwrap_or_else(PoisonError::into_inner);
        if mode != self.controller.mode() {
            self.controller.set_mode(mode);
        }
        self.update_tracks();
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
        let camera = self.reported_camera();
        let error = camera.map(|c| self.framing_of(&c, &tick, primary));
        if let Some(observer) = &mut self.observer {
            observer(&LiveObservation {
                t_s: started.elapsed().as_secs_f64(),
                step_s,
                tick: &tick,
                camera,
                framed: primary,
            });
        }
        {
            let mut progress = self.progress.lock().unwrap_or_else(PoisonError::into_inner);
            progress.ticks += 1;
            progress.min_stop_clearance_m =
                progress.min_stop_clearance_m.min(tick.stop_clearance_m);
            if let Some(e) = error {
                if progress.errors.len() >= ERRORS_KEPT {
                    progress.errors.remove(0);
                }
                progress.errors.push((started.elapsed().as_secs_f64(), e));
            }
            progress.status = Some(tick.status.clone());
            if let LiveStatus::Hold(why) = &tick.status {
                progress.held = Some(why.clone());
                return None;
            }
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
