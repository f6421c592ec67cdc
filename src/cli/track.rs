//! `cinepilot track`: run the tracking service on one source (`--source URL`) or on a field
//! configuration (`--config FILE`) and print every filtered state as a JSON line, then a summary
//! of what the streams held (DESIGN section 7). Link changes, silences, fix changes and warnings
//! go to stderr, and so does a stream that held no SBP frame or no position solution (an empty
//! or all-junk recording). It ends when every source has ended (files), after `--duration`, or
//! on Ctrl-C.
//!
//! It reads the service's events with [`Delivery::Every`]: nothing is dropped, a tracker waits
//! for this loop when the channel is full, and after a stop the loop drains until every
//! tracker has ended.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use clap::Args;
use serde_json::json;

use crate::cli::CliError;
use crate::files::load_field_config;
use crate::tracking::{
    Delivery, Pace, Source, StreamStats, TrackedState, TrackerSettings, TrackerSnapshot,
    TrackerSpec, TrackingEvent, TrackingHub,
};

#[derive(Debug, Args)]
pub struct TrackArgs {
    /// One source: tcp://HOST:PORT, udp://BIND:PORT, serial:///dev/ttyX?baud=N or file://PATH.sbp.
    #[arg(
        long,
        value_name = "URL",
        required_unless_present = "config",
        conflicts_with = "config"
    )]
    pub source: Option<String>,
    /// A field configuration (base station and trackers).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Replay recordings as fast as possible instead of at recorded speed.
    #[arg(long)]
    pub fast: bool,
    /// The tracker's name in the output, with --source.
    #[arg(long, default_value = "tracker", requires = "source")]
    pub name: String,
    /// Stop after this many seconds (live sources run until Ctrl-C otherwise).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
}

/// How long the event loop waits before looking at the clock and Ctrl-C again.
const TICK: Duration = Duration::from_millis(50);
/// After a stop, how long the trackers get to end (each ends within a read poll or a connect
/// attempt).
const STOP_PATIENCE: Duration = Duration::from_secs(5);

fn specs(args: &TrackArgs) -> Result<Vec<TrackerSpec>, CliError> {
    let mut specs = match (&args.source, &args.config) {
        (Some(url), _) => {
            let source =
                Source::parse(url).map_err(|e| CliError::BadInput(format!("--source: {e}")))?;
            vec![TrackerSpec {
                settings: TrackerSettings::named(&args.name),
                source,
            }]
        }
        (None, Some(path)) => load_field_config(path)?.trackers,
        (None, None) => return Err(CliError::BadInput("give --source or --config".into())),
    };
    for spec in &mut specs {
        if let Source::File { path, pace } = &mut spec.source {
            if args.fast {
                *pace = Pace::Fast;
            }
            let path = path.clone();
            spec.source.open().map_err(|e| {
                CliError::BadInput(format!(
                    "{}: cannot read the recording: {e}",
                    path.display()
                ))
            })?;
        }
    }
    if let Some(d) = args.duration
        && !(d.is_finite() && d > 0.0)
    {
        return Err(CliError::BadInput(format!(
            "--duration: {d} is not a positive number of seconds"
        )));
    }
    Ok(specs)
}

fn state_line(state: &TrackedState) -> serde_json::Value {
    json!({
        "t": state.t_s,
        "tracker": state.tracker,
        "position": state.position_m.as_slice(),
        "velocity": state.velocity_m_s.as_slice(),
        "fix": state.fix.as_str(),
        "sigma_m": state.sigma_m,
        "gaze": state.gaze.map(|g| g.as_slice().to_vec()),
        "stale": state.stale,
    })
}

fn summary_line(stats: &StreamStats) -> serde_json::Value {
    json!({"summary": {
        "frames": stats.frames,
        "crc_errors": stats.crc_errors,
        "by_type": stats.by_type,
    }})
}

/// Sum the counts of several streams.
fn add(total: &mut StreamStats, stats: &StreamStats) {
    total.frames += stats.frames;
    total.crc_errors += stats.crc_errors;
    total.parse_errors += stats.parse_errors;
    total.skipped_bytes += stats.skipped_bytes;
    for (name, n) in &stats.by_type {
        *total.by_type.entry(name.clone()).or_default() += n;
    }
    for (name, n) in &stats.bytes_by_type {
        *total.bytes_by_type.entry(name.clone()).or_default() += n;
    }
}

/// Say on stderr what a stream did not hold: no bytes, no SBP frame, or no position solution.
fn report_empty(snapshot: &TrackerSnapshot) {
    let (name, source, stats) = (&snapshot.name, &snapshot.source, &snapshot.stats);
    if snapshot.bytes == 0 {
        eprintln!("{name}: {source} is empty: no bytes, no SBP frames");
    } else if stats.frames == 0 {
        eprintln!(
            "{name}: {source} held no SBP frame in its {} bytes ({} CRC failures): junk",
            snapshot.bytes, stats.crc_errors
        );
    } else if snapshot.state.is_none() {
        eprintln!(
            "{name}: {source}: {} SBP frames but no position solution",
            stats.frames
        );
    }
}

/// A state to stdout, what a person should read to stderr; whether it was a tracker's end.
fn print_event(event: TrackingEvent, out: &mut impl Write) -> Result<bool, CliError> {
    if let Some(line) = event.line() {
        eprintln!("{line}");
    }
    match event {
        TrackingEvent::State { state, .. } => writeln!(out, "{}", state_line(&state))?,
        TrackingEvent::Ended { .. } => return Ok(true),
        _ => {}
    }
    Ok(false)
}

pub fn run(args: &TrackArgs, out: &mut impl Write) -> Result<(), CliError> {
    let specs = specs(args)?;
    let count = specs.len();
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // A second handler cannot be installed in the same process (tests run `run` in-process
        // more than once); Ctrl-C then just ends the process as usual.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let mut hub = TrackingHub::start_with(specs, None, Delivery::Every)
        .map_err(|e| CliError::BadInput(format!("cannot start the trackers: {e}")))?;
    let deadline = args
        .duration
        .map(|d| Instant::now() + Duration::from_secs_f64(d));
    let mut ended = 0;
    let mut stopped_at: Option<Instant> = None;
    while ended < count {
        if stopped_at.is_none()
            && (interrupted.load(Ordering::SeqCst) || deadline.is_some_and(|d| Instant::now() >= d))
        {
            hub.request_stop();
            stopped_at = Some(Instant::now());
        }
        if stopped_at.is_some_and(|at| at.elapsed() > STOP_PATIENCE) {
            break;
        }
        if let Ok(event) = hub.events().recv_timeout(TICK)
            && print_event(event, out)?
        {
            ended += 1;
        }
    }
    hub.shutdown();
    while let Ok(event) = hub.events().try_recv() {
        print_event(event, out)?;
    }
    // The final counts are in the snapshots once the threads have ended.
    let mut totals = StreamStats::default();
    for snapshot in hub.snapshots() {
        add(&mut totals, &snapshot.stats);
        report_empty(&snapshot);
    }
    writeln!(out, "{}", summary_line(&totals))?;
    Ok(())
}
