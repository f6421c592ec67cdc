//! Streaming a timed trajectory to the vehicle at a steady rate, and abort-and-hold.
//!
//! One thread (`link-stream`) sends sample k of the trajectory at `start + k / rate` on the
//! wall clock: the position target (position, velocity and acceleration feed-forward, yaw and
//! yaw rate) and the gimbal pitch, every tick. Before each tick it looks at the abort flag and
//! at the guard (a callback that names a reason to stop: a stale tracker, a lost link, a
//! predicted geofence breach; see `guards`); either ends the stream at once. While streaming it
//! measures the send jitter and the tracking error between the plan and the vehicle's reported
//! position, live ([`Stream::progress`]) and in the report at the end.
//!
//! Abort-and-hold ([`abort_and_hold`]) sets the flag, which the stream sees before its next
//! send, and switches the vehicle to BRAKE from the calling thread, never queued behind a
//! setpoint, re-sent until the heartbeat confirms it. The stream is one of the session's
//! actions (see `Session::brake`): it sends each setpoint only if no hold has come since it
//! started, checked under the gate the hold counts itself under, so no setpoint can follow a
//! BRAKE request onto the wire, whoever asked for the BRAKE.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::core::geometry::Vec3;
use crate::core::timing::TimedTrajectory;
use crate::link::session::{LinkError, Session};
use crate::link::setpoint::{GimbalCommand, WorldFrame, gimbal_target, position_target};

/// What a stream sends, tick by tick: a planned trajectory, or a live shot computed as it goes.
pub trait SetpointSource: Send {
    /// The setpoint of tick `k` (due `k / rate` after the stream's start) as sample `index` of
    /// a trajectory (the one the guards look along), or `None` to end the stream.
    fn tick(&mut self, k: usize) -> Option<(&TimedTrajectory, usize)>;
    /// The ticks planned, where known (a live shot's may be open-ended: 0).
    fn planned(&self) -> usize;
    /// Ticks per second.
    fn rate_hz(&self) -> f64;
}

impl SetpointSource for TimedTrajectory {
    fn tick(&mut self, k: usize) -> Option<(&TimedTrajectory, usize)> {
        (k < self.samples.len()).then_some((&*self, k))
    }

    fn planned(&self) -> usize {
        self.samples.len()
    }

    fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
}

/// Says why the stream must stop now, or `None` to go on; asked before every send.
pub type Guard = Box<dyn FnMut(&GuardTick) -> Option<String> + Send>;

/// What a guard is asked about: the sample about to be sent, of which trajectory, in which
/// world frame.
pub struct GuardTick<'a> {
    pub index: usize,
    pub trajectory: &'a TimedTrajectory,
    pub world: &'a WorldFrame,
}

/// How far a running stream has got, updated every tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StreamProgress {
    pub sent: usize,
    pub planned: usize,
    /// The latest plan-against-vehicle distance, metres (`None` before the first comparison).
    pub tracking_error_m: Option<f64>,
    /// RMS of the comparisons so far, metres.
    pub tracking_rms_m: f64,
}

/// How a trajectory is streamed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamSettings {
    pub world: WorldFrame,
    pub gimbal: GimbalCommand,
}

/// What a finished (or stopped) stream measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StreamReport {
    pub sent: usize,
    pub planned: usize,
    /// Why it stopped early, if it did.
    pub stopped: Option<String>,
    /// |actual - planned| send time, milliseconds.
    pub jitter_p99_ms: f64,
    pub jitter_max_ms: f64,
    /// Plan against the vehicle's reported position (GLOBAL_POSITION_INT), metres.
    pub tracking_rms_m: f64,
    pub tracking_max_m: f64,
    /// Where the plan and the vehicle were compared.
    pub compared: usize,
}

/// A running stream.
pub struct Stream {
    abort: Arc<AtomicBool>,
    progress: Arc<Mutex<StreamProgress>>,
    thread: Option<JoinHandle<StreamReport>>,
}

/// The flag that stops a stream; cheap to clone and to set from any thread.
#[derive(Clone, Debug)]
pub struct AbortHandle(Arc<AtomicBool>);

impl AbortHandle {
    pub fn abort(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    pub fn is_aborted(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

impl Stream {
    /// Start streaming `trajectory` (its samples at its own rate) now.
    pub fn start(
        session: Arc<Session>,
        trajectory: TimedTrajectory,
        settings: StreamSettings,
        guard: Option<Guard>,
    ) -> std::io::Result<Stream> {
        Self::start_source(session, Box::new(trajectory), settings, guard)
    }

    /// Start streaming what `source` gives, tick by tick at its rate, now.
    pub fn start_source(
        session: Arc<Session>,
        mut source: Box<dyn SetpointSource>,
        settings: StreamSettings,
        guard: Option<Guard>,
    ) -> std::io::Result<Stream> {
        let abort = Arc::new(AtomicBool::new(false));
        // A hold from here on ends the stream.
        let epoch = session.holds();
        let progress = Arc::new(Mutex::new(StreamProgress {
            planned: source.planned(),
            ..StreamProgress::default()
        }));
        let flag = abort.clone();
        let shared = progress.clone();
        let thread = std::thread::Builder::new()
            .name("link-stream".into())
            .spawn(move || {
                run(
                    &session,
                    epoch,
                    source.as_mut(),
                    &settings,
                    guard,
                    &flag,
                    &shared,
                )
            })?;
        Ok(Stream {
            abort,
            progress,
            thread: Some(thread),
        })
    }

    /// Where the stream is now, and how closely the vehicle follows.
    pub fn progress(&self) -> StreamProgress {
        *self.progress.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub fn abort_handle(&self) -> AbortHandle {
        AbortHandle(self.abort.clone())
    }

    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Wait for the end of the stream.
    pub fn join(mut self) -> StreamReport {
        self.thread
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default()
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        if let Some(t) = self.thread.take() {
            self.abort.store(true, Ordering::SeqCst);
            let _ = t.join();
        }
    }
}

/// Stop the stream (if any) and put the vehicle in BRAKE, confirmed by its heartbeat; returns
/// the time from the call to the confirmation.
pub fn abort_and_hold(
    session: &Session,
    stream: Option<&AbortHandle>,
    timeout: Duration,
) -> Result<Duration, LinkError> {
    let started = Instant::now();
    if let Some(handle) = stream {
        handle.abort();
    }
    session.brake(timeout)?;
    Ok(started.elapsed())
}

/// The vehicle's reported position in the world frame, if it arrived after `since`.
fn reported_position(session: &Session, world: &WorldFrame, since: Instant) -> Option<Vec3> {
    let (position, _, at) = world.vehicle_m(&session.state())?;
    (at >= since).then_some(position)
}

/// The stream's thread: `epoch` is the session's holds when it started.
fn run(
    session: &Session,
    epoch: u64,
    source: &mut dyn SetpointSource,
    settings: &StreamSettings,
    mut guard: Option<Guard>,
    abort: &AtomicBool,
    progress: &Mutex<StreamProgress>,
) -> StreamReport {
    let period = Duration::from_secs_f64(1.0 / source.rate_hz());
    let target = session.vehicle();
    let mut report = StreamReport {
        planned: source.planned(),
        ..StreamReport::default()
    };
    let mut jitters_ms = Vec::with_capacity(source.planned());
    let mut squared_error = 0.0;
    let start = Instant::now();
    for k in 0.. {
        let due = start + period * k as u32;
        loop {
            if abort.load(Ordering::SeqCst) {
                report.stopped = Some("aborted".into());
                break;
            }
            let now = Instant::now();
            if now >= due {
                break;
            }
            std::thread::sleep((due - now).min(Duration::from_millis(1)));
        }
        if report.stopped.is_some() {
            break;
        }
        // The source computes the tick's setpoint when it is due (a live shot's, from the
        // subjects as they are then).
        let Some((trajectory, index)) = source.tick(k) else {
            break;
        };
        let sample = &trajectory.samples[index];
        if let Some(reason) = guard.as_mut().and_then(|g| {
            g(&GuardTick {
                index,
                trajectory,
                world: &settings.world,
            })
        }) {
            abort.store(true, Ordering::SeqCst);
            report.stopped = Some(reason);
        }
        if report.stopped.is_some() {
            break;
        }
        let position = position_target(sample, &settings.world, target, session.uptime_ms());
        let gimbal = gimbal_target(sample, settings.gimbal, target);
        let sent_at = Instant::now();
        let send = |m| session.send_for(Some(epoch), "streaming", m);
        match send(&position).and_then(|()| send(&gimbal)) {
            Ok(()) => {}
            Err(LinkError::Held { .. }) => {
                report.stopped = Some("aborted".into());
                break;
            }
            Err(e) => {
                report.stopped = Some(format!("cannot send setpoints: {e}"));
                break;
            }
        }
        jitters_ms.push(sent_at.saturating_duration_since(due).as_secs_f64() * 1000.0);
        report.sent += 1;
        // Compare the vehicle's latest reported position (one that arrived within the last
        // tick) with this tick's sample. The
        // report's own age (up to a telemetry period) counts as error: the figure is an upper
        // bound on how far the vehicle is off its plan.
        if let Some(actual) = reported_position(session, &settings.world, due - period) {
            let error = (actual - sample.look_from_m).norm();
            squared_error += error * error;
            report.tracking_max_m = report.tracking_max_m.max(error);
            report.compared += 1;
            let mut shared = progress.lock().unwrap_or_else(PoisonError::into_inner);
            shared.tracking_error_m = Some(error);
            shared.tracking_rms_m = (squared_error / report.compared as f64).sqrt();
        }
        progress.lock().unwrap_or_else(PoisonError::into_inner).sent = report.sent;
    }
    if report.compared > 0 {
        report.tracking_rms_m = (squared_error / report.compared as f64).sqrt();
    }
    jitters_ms.sort_by(f64::total_cmp);
    if let Some(&max) = jitters_ms.last() {
        report.jitter_max_ms = max;
        let i = ((jitters_ms.len() as f64 * 0.99).ceil() as usize).clamp(1, jitters_ms.len());
        report.jitter_p99_ms = jitters_ms[i - 1];
    }
    report
}
