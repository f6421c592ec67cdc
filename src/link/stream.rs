//! Streaming a timed trajectory to the vehicle at a steady rate, and abort-and-hold.
//!
//! One thread (`link-stream`) sends sample k of the trajectory at `start + k / rate` on the
//! wall clock: the position target (position, velocity and acceleration feed-forward, yaw and
//! yaw rate) and the gimbal pitch, every tick. Before each tick it looks at the abort flag and
//! at the guard (a callback that names a reason to stop: a stale tracker, a lost link, a
//! predicted geofence breach); either ends the stream at once. While streaming it measures the
//! send jitter and the tracking error between the plan and the vehicle's reported position.
//!
//! Abort-and-hold ([`abort_and_hold`]) sets the flag, which the stream sees before its next
//! send, and switches the vehicle to BRAKE from the calling thread, never queued behind a
//! setpoint, re-sent until the heartbeat confirms it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::core::geometry::Vec3;
use crate::core::timing::TimedTrajectory;
use crate::link::session::{LINK_LOST_AFTER, LinkError, Session};
use crate::link::setpoint::{GimbalCommand, WorldFrame, gimbal_target, position_target};

/// Says why the stream must stop now, or `None` to go on.
pub type Guard = Box<dyn FnMut() -> Option<String> + Send>;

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
        let abort = Arc::new(AtomicBool::new(false));
        let flag = abort.clone();
        let thread = std::thread::Builder::new()
            .name("link-stream".into())
            .spawn(move || run(&session, &trajectory, &settings, guard, &flag))?;
        Ok(Stream {
            abort,
            thread: Some(thread),
        })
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

/// The guard every stream should have: the link is lost (no vehicle heartbeat for
/// [`LINK_LOST_AFTER`]), or the vehicle's reported position is outside the geofence (above
/// `max_altitude_m` over home, or further than `max_distance_m` from it).
pub fn link_guard(session: Arc<Session>, max_altitude_m: f64, max_distance_m: f64) -> Guard {
    Box::new(move || {
        let state = session.state();
        let age_s = state.heartbeat_age_s(Instant::now())?;
        if age_s > LINK_LOST_AFTER.as_secs_f64() {
            return Some(format!("link lost: no heartbeat for {age_s:.1} s"));
        }
        let p = state.position.as_ref()?.value;
        if p.relative_alt_m > max_altitude_m {
            return Some(format!(
                "geofence: {:.1} m above home, over {max_altitude_m} m",
                p.relative_alt_m
            ));
        }
        if let Some(home) = state.home.as_ref() {
            let origin = crate::tracking::GeodeticOrigin {
                lat_deg: home.value.lat_deg,
                lon_deg: home.value.lon_deg,
                height_m: home.value.alt_msl_m,
            };
            let out_m = origin
                .enu_m(p.lat_deg, p.lon_deg, home.value.alt_msl_m)
                .norm();
            if out_m > max_distance_m {
                return Some(format!(
                    "geofence: {out_m:.0} m from home, over {max_distance_m} m"
                ));
            }
        }
        None
    })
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

/// The vehicle's reported position in the world frame, if fresh.
fn reported_position(session: &Session, world: &WorldFrame, since: Instant) -> Option<Vec3> {
    let state = session.state();
    let p = state.position.as_ref()?;
    if p.at < since {
        return None;
    }
    let mut enu = world
        .origin
        .enu_m(p.value.lat_deg, p.value.lon_deg, world.origin.height_m);
    enu.z = world.home_m.z + p.value.relative_alt_m;
    Some(enu)
}

fn run(
    session: &Session,
    trajectory: &TimedTrajectory,
    settings: &StreamSettings,
    mut guard: Option<Guard>,
    abort: &AtomicBool,
) -> StreamReport {
    let period = Duration::from_secs_f64(1.0 / trajectory.rate_hz);
    let target = session.vehicle();
    let mut report = StreamReport {
        planned: trajectory.samples.len(),
        ..StreamReport::default()
    };
    let mut jitters_ms = Vec::with_capacity(trajectory.samples.len());
    let mut squared_error = 0.0;
    let start = Instant::now();
    for (k, sample) in trajectory.samples.iter().enumerate() {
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
        if report.stopped.is_none()
            && let Some(reason) = guard.as_mut().and_then(|g| g())
        {
            abort.store(true, Ordering::SeqCst);
            report.stopped = Some(reason);
        }
        if report.stopped.is_some() {
            break;
        }
        let sent_at = Instant::now();
        let position = position_target(sample, &settings.world, target, session.uptime_ms());
        let gimbal = gimbal_target(sample, settings.gimbal, target);
        if let Err(e) = session.send(&position).and_then(|()| session.send(&gimbal)) {
            report.stopped = Some(format!("cannot send setpoints: {e}"));
            break;
        }
        jitters_ms.push(sent_at.saturating_duration_since(due).as_secs_f64() * 1000.0);
        report.sent += 1;
        // The vehicle follows the plan with some lag: compare where it is against where the
        // plan said it would be one reported sample ago.
        if let Some(actual) = reported_position(session, &settings.world, due - period) {
            let error = (actual - sample.look_from_m).norm();
            squared_error += error * error;
            report.tracking_max_m = report.tracking_max_m.max(error);
            report.compared += 1;
        }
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
