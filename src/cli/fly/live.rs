//! `fly --live`: the last shot kept live once its move ends (DESIGN section 10). Streams the
//! live shot's setpoints with the flight's guards, prints its status as it changes and its
//! framing error once a second, and ends with the vehicle held (BRAKE): after `--hold`
//! seconds, when no safe motion is left (the director warned at once), when a guard stops it,
//! or on Ctrl-C.

use std::io::Write;
use std::sync::{Arc, PoisonError};
use std::time::{Duration, Instant};

use serde_json::json;

use crate::cli::CliError;
use crate::cli::fly::interrupt::Interrupt;
use crate::cli::fly::tally::Tally;
use crate::core::flight::VehicleProfile;
use crate::core::live::{LiveController, LiveStatus};
use crate::core::model::Scene;
use crate::core::shots::{ShotLibrary, ShotRequest};
use crate::core::timing::TrajectorySample;
use crate::director::FLIGHT_MARGIN_M;
use crate::director::live::{LiveObserver, LiveSource, Subjects};
use crate::director::pose::{clearance_m, current_pose};
use crate::director::subjects;
use crate::link::setpoint::{GimbalCommand, WorldFrame};
use crate::link::{Session, Stream, StreamSettings, abort_and_hold, flight_guards};
use crate::tracking::TrackingHub;

/// How often the framing error is printed while the shot is live.
const PROGRESS_EVERY: Duration = Duration::from_secs(1);
const BRAKE_TIMEOUT: Duration = Duration::from_secs(5);
/// How long a new status must last before it is said.
const STATUS_SETTLE: Duration = Duration::from_millis(500);

/// What the live segment needs from the flight.
pub struct LiveFlight<'a> {
    pub session: &'a Arc<Session>,
    pub profile: &'a VehicleProfile,
    pub library: &'a ShotLibrary,
    pub scene: &'a Scene,
    pub hub: Option<&'a Arc<TrackingHub>>,
    pub roles: &'a [String],
    pub world: WorldFrame,
    pub gimbal: GimbalCommand,
    pub interrupt: &'a Interrupt,
}

/// Keep `request` live from the setpoint `start` (its move's last) for `hold_s` seconds (or
/// until Ctrl-C), writing its JSON line to `out` and adding its framing to `tally`; `observer`
/// (if any) sees every tick.
pub fn fly_live(
    flight: &LiveFlight,
    request: ShotRequest,
    start: &TrajectorySample,
    hold_s: Option<f64>,
    observer: Option<LiveObserver>,
    tally: &mut Tally,
    out: &mut impl Write,
) -> Result<(), CliError> {
    if let Some(s) = hold_s
        && !(s.is_finite() && s >= 0.0)
    {
        return Err(CliError::BadInput(format!(
            "--hold: {s} s is not a duration"
        )));
    }
    let controller = LiveController::new(
        request,
        start,
        flight.profile,
        flight.profile.live,
        FLIGHT_MARGIN_M,
    );
    let mut source = LiveSource::new(
        controller,
        flight.scene.clone(),
        flight.library.clone(),
        match flight.hub {
            Some(hub) => Subjects::Tracked(hub.clone()),
            None => Subjects::Standing,
        },
        flight.session.clone(),
        flight.world,
        flight.profile.link.setpoint_rate_hz,
        hold_s,
    );
    if let Some(observer) = observer {
        source.observe(observer);
    }
    let progress = source.progress();
    eprintln!(
        "fly: {} is live{}",
        request.shot.as_str(),
        hold_s.map_or(" until Ctrl-C".to_string(), |s| format!(" for {s:.1} s"))
    );
    let started = flight.interrupt.start_stream(|| {
        Stream::start_source(
            flight.session.clone(),
            Box::new(source),
            StreamSettings {
                world: flight.world,
                gimbal: flight.gimbal,
            },
            Some(flight_guards(
                flight.session,
                flight.profile,
                flight.hub.map(|h| (h, flight.roles)),
            )),
        )
    });
    let Some(started) = started else {
        return Ok(());
    };
    let stream =
        started.map_err(|e| CliError::NoSafeResult(format!("cannot start the live shot: {e}")))?;
    let began = Instant::now();
    let mut next_progress = began + PROGRESS_EVERY;
    let mut pending = None;
    let mut said = None;
    while !stream.is_finished() {
        let now = Instant::now();
        let (status, framing) = {
            let p = progress.lock().unwrap_or_else(PoisonError::into_inner);
            (p.status.clone(), p.errors.last().map(|e| e.1))
        };
        // A change of status is said once it has lasted STATUS_SETTLE (no flicker between
        // following and backing away); a warning or a hold at once.
        let urgent = matches!(
            status,
            Some(LiveStatus::Hold(_)) | Some(LiveStatus::Escaping { short_m: Some(_) })
        );
        let kind = status.as_ref().map(|s| (std::mem::discriminant(s), urgent));
        if kind != pending.as_ref().map(|(_, k, _)| *k) {
            pending = status.clone().zip(kind).map(|(s, k)| (s, k, now));
        }
        if let Some((s, k, since)) = &pending {
            let settled = urgent || now.duration_since(*since) >= STATUS_SETTLE;
            if settled && Some(*k) != said {
                eprintln!(
                    "fly: [{:.1} s] {}",
                    began.elapsed().as_secs_f64(),
                    s.describe()
                );
                said = Some(*k);
            }
        }
        if now >= next_progress {
            next_progress += PROGRESS_EVERY;
            if let Some(e) = framing {
                eprintln!(
                    "fly: [{:.1} s] live framing error {:.1}% of the frame width",
                    began.elapsed().as_secs_f64(),
                    100.0 * e
                );
            }
        }
        // The clearance to the subjects as tracked now (true spheres, no margin).
        if let (Ok(filmed), Some(pose)) = (
            subjects::planning_scene(flight.scene, flight.hub, 0.0),
            current_pose(flight.session, &flight.world, flight.scene),
        ) {
            tally.min_clearance_m = tally
                .min_clearance_m
                .min(clearance_m(&filmed, &pose.look_from_m));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let report = stream.join();
    flight.interrupt.stream_ended();
    let progress = progress
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .clone();
    let framing = progress.framing();
    if let Some(f) = &framing {
        tally.add_framing(&progress.errors.iter().map(|e| e.1).collect::<Vec<_>>());
        eprintln!(
            "fly: live for {:.1} s: framing error rms {:.1}%, p95 {:.1}%, max {:.1}% of the frame width",
            began.elapsed().as_secs_f64(),
            100.0 * f.rms,
            100.0 * f.p95,
            100.0 * f.max
        );
    }
    let stopped = if flight.interrupt.is_set() {
        Some("aborted".to_string())
    } else {
        progress.held.clone().or(report.stopped.clone())
    };
    if !flight.interrupt.is_set() {
        if let Some(why) = &progress.held {
            eprintln!("fly: HOLD: {why}; braking");
        } else if let Some(why) = &report.stopped {
            eprintln!("fly: live shot stopped: {why}; braking");
        }
        // However it ended, the vehicle holds where it is (the live setpoints moved it).
        match abort_and_hold(flight.session, None, BRAKE_TIMEOUT) {
            Ok(took) if stopped.is_some() => {
                tally.abort_confirm_ms = Some(took.as_secs_f64() * 1000.0);
            }
            Ok(_) => {}
            Err(e) => eprintln!("fly: BRAKE not confirmed after the live shot: {e}"),
        }
    }
    writeln!(
        out,
        "{}",
        json!({"live": request.shot.as_str(), "duration_s": began.elapsed().as_secs_f64(),
               "sent": report.sent, "stopped": stopped,
               "framing_rms": framing.map(|f| f.rms), "framing_p95": framing.map(|f| f.p95),
               "framing_max": framing.map(|f| f.max),
               "min_stop_clearance_m": progress.min_stop_clearance_m.is_finite()
                   .then_some(progress.min_stop_clearance_m),
               "tracking_rms_m": report.tracking_rms_m, "stream_jitter_p99_ms": report.jitter_p99_ms})
    )?;
    Ok(())
}
