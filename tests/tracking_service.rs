//! The tracking service on real loopback sockets: states published from a TCP source, a silent
//! tracker flagged as soon as its last state is older than 0.5 s, an incomplete epoch closed
//! after a short silence, a dropped TCP source reconnected, the waker called, and a recording
//! replayed at its recorded speed; the bounded event channel (issue 14, point 7): a service
//! nobody reads keeps at most its bound and counts what it drops, and a slow reader of every
//! event loses none.

#[path = "support/sbp_epochs.rs"]
mod sbp_epochs;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use cinepilot::tracking::{
    Delivery, EVENTS_KEPT, FixMode, LinkState, Source, TrackerSettings, TrackerSpec, TrackingEvent,
    TrackingHub,
};
use sbp_epochs::epoch_bytes;

const PATIENCE: Duration = Duration::from_secs(10);

fn tcp_hub(listener: &TcpListener, waker: Option<cinepilot::tracking::Waker>) -> TrackingHub {
    let port = listener.local_addr().expect("bound").port();
    let spec = TrackerSpec {
        settings: TrackerSettings::named("Ana"),
        source: Source::parse(&format!("tcp://127.0.0.1:{port}")).expect("url"),
    };
    TrackingHub::start_with(vec![spec], waker, Delivery::Every).expect("starts")
}

/// Accept the hub's next connection, waiting at most `PATIENCE`.
fn accept(listener: &TcpListener) -> TcpStream {
    listener.set_nonblocking(true).expect("nonblocking");
    let until = Instant::now() + PATIENCE;
    loop {
        match listener.accept() {
            Ok((stream, _)) => {
                stream.set_nonblocking(false).expect("blocking");
                return stream;
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock && Instant::now() < until => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => panic!("the hub did not connect: {e}"),
        }
    }
}

/// The next event that `pick` accepts, skipping others.
fn wait_for<T>(hub: &TrackingHub, mut pick: impl FnMut(&TrackingEvent) -> Option<T>) -> T {
    let until = Instant::now() + PATIENCE;
    loop {
        let left = until.saturating_duration_since(Instant::now());
        let event = hub
            .events()
            .recv_timeout(left)
            .expect("the event arrives in time");
        if let Some(found) = pick(&event) {
            return found;
        }
    }
}

fn state_at(event: &TrackingEvent) -> Option<Instant> {
    match event {
        TrackingEvent::State { at, .. } => Some(*at),
        _ => None,
    }
}

#[test]
fn states_flow_from_tcp_and_a_silence_is_flagged_right_after_half_a_second() {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let wakes = Arc::new(AtomicUsize::new(0));
    let counter = wakes.clone();
    let hub = tcp_hub(
        &listener,
        Some(Arc::new(move || {
            counter.fetch_add(1, Ordering::SeqCst);
        })),
    );
    let mut conn = accept(&listener);
    for k in 0..3 {
        conn.write_all(&epoch_bytes(100_000 + 100 * k, 10 * k as i32))
            .expect("send");
    }
    let mut last = None;
    for _ in 0..3 {
        last = Some(wait_for(&hub, state_at));
    }
    let last = last.expect("three states");
    let snapshot = hub.snapshot(0);
    let state = snapshot.state.as_ref().expect("published");
    assert_eq!(state.fix, FixMode::Fixed);
    assert!((state.t_s - 100.2).abs() < 1e-9, "{}", state.t_s);
    assert!(!snapshot.is_stale(Instant::now()));
    assert!(wakes.load(Ordering::SeqCst) >= 3);

    // The connection stays open but nothing more comes.
    let flagged = wait_for(&hub, |e| match e {
        TrackingEvent::Silent { age_s, .. } => Some((Instant::now(), *age_s)),
        _ => None,
    });
    let after_s = flagged.0.duration_since(last).as_secs_f64();
    assert!(flagged.1 > 0.5, "flagged at an age of {} s", flagged.1);
    // Within a few read polls (20 ms each) of the limit; generous for a loaded machine.
    assert!(after_s < 0.75, "flagged {after_s} s after the last state");
    let snapshot = hub.snapshot(0);
    assert!(snapshot.silent && snapshot.is_stale(Instant::now()));

    conn.write_all(&epoch_bytes(101_000, 0)).expect("send");
    wait_for(&hub, |e| {
        matches!(e, TrackingEvent::Resumed { .. }).then_some(())
    });
    assert!(!hub.snapshot(0).silent);
}

#[test]
fn a_fix_that_drops_below_rtk_float_is_flagged_at_once() {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let hub = tcp_hub(&listener, None);
    let mut conn = accept(&listener);
    conn.write_all(&epoch_bytes(400_000, 0)).expect("send");
    conn.write_all(&sbp_epochs::frames(&sbp_epochs::epoch_in_mode(
        400_100, 0, 1,
    )))
    .expect("send");
    let (from, to) = wait_for(&hub, |e| match e {
        TrackingEvent::FixChanged { from, to, .. } => Some((*from, *to)),
        _ => None,
    });
    assert_eq!((from, to), (FixMode::Fixed, FixMode::Spp));
    let state = wait_for(&hub, |e| match e {
        TrackingEvent::State { state, .. } if state.fix == FixMode::Spp => Some(state.clone()),
        _ => None,
    });
    assert!(state.stale);
    assert!(hub.snapshot(0).is_stale(Instant::now()));
}

#[test]
fn a_dropped_tcp_source_reconnects_and_states_resume() {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let hub = tcp_hub(&listener, None);
    let mut conn = accept(&listener);
    conn.write_all(&epoch_bytes(200_000, 0)).expect("send");
    wait_for(&hub, state_at);
    drop(conn);
    let error = wait_for(&hub, |e| match e {
        TrackingEvent::Link {
            link: LinkState::Reconnecting { error, .. },
            ..
        } => Some(error.clone()),
        _ => None,
    });
    assert!(!error.is_empty());
    let mut conn = accept(&listener);
    wait_for(&hub, |e| {
        matches!(
            e,
            TrackingEvent::Link {
                link: LinkState::Connected,
                ..
            }
        )
        .then_some(())
    });
    conn.write_all(&epoch_bytes(200_100, 5)).expect("send");
    wait_for(&hub, state_at);
    let snapshot = hub.snapshot(0);
    assert_eq!(snapshot.reconnects, 1);
    assert_eq!(snapshot.link, LinkState::Connected);
    assert!(snapshot.stats.frames >= 4, "{:?}", snapshot.stats);
}

#[test]
fn a_refused_connection_is_retried_with_back_off() {
    // A port with no listener: bind one, note it, close it.
    let port = TcpListener::bind("127.0.0.1:0")
        .expect("bind")
        .local_addr()
        .expect("addr")
        .port();
    let spec = TrackerSpec {
        settings: TrackerSettings::named("drone"),
        source: Source::parse(&format!("tcp://127.0.0.1:{port}")).expect("url"),
    };
    let hub = TrackingHub::start_with(vec![spec], None, Delivery::Every).expect("starts");
    let mut delays = Vec::new();
    while delays.len() < 3 {
        if let Some(d) = wait_for(&hub, |e| match e {
            TrackingEvent::Link {
                link: LinkState::Reconnecting { retry_in_s, .. },
                ..
            } => Some(Some(*retry_in_s)),
            TrackingEvent::Link { .. } => Some(None),
            _ => None,
        }) {
            delays.push(d);
        }
    }
    assert!(delays[0] < delays[1] && delays[1] < delays[2], "{delays:?}");
}

#[test]
fn a_recording_replays_at_its_recorded_speed_or_fast() {
    let dir = temp_dir::TempDir::new("tracking_service", "replay");
    let bytes: Vec<u8> = (0..6)
        .flat_map(|k| epoch_bytes(300_000 + 100 * k, 0))
        .collect();
    let path = dir.0.join("six-epochs.sbp");
    std::fs::write(&path, bytes).expect("write");
    for (query, recorded) in [("", true), ("?fast", false)] {
        let spec = TrackerSpec {
            settings: TrackerSettings::named("Ana"),
            source: Source::parse(&format!("file://{}{query}", path.display())).expect("url"),
        };
        let started = Instant::now();
        let hub = TrackingHub::start_with(vec![spec], None, Delivery::Every).expect("starts");
        let mut states = 0;
        let stats = wait_for(&hub, |e| match e {
            TrackingEvent::State { .. } => {
                states += 1;
                None
            }
            TrackingEvent::Ended { stats, .. } => Some(stats.clone()),
            _ => None,
        });
        let elapsed_s = started.elapsed().as_secs_f64();
        assert_eq!(states, 6);
        assert_eq!(stats.frames, 24);
        if recorded {
            // Five 100 ms steps between the first epoch and the last.
            assert!(elapsed_s >= 0.49, "recorded speed took {elapsed_s} s");
        }
    }
}

#[test]
fn an_incomplete_epoch_is_published_after_a_short_silence() {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let hub = tcp_hub(&listener, None);
    let mut conn = accept(&listener);
    // An epoch without its MSG_BASELINE_NED, and then nothing: the rest is not coming.
    let mut messages = sbp_epochs::epoch(500_000, 0);
    messages.pop();
    let sent = Instant::now();
    conn.write_all(&sbp_epochs::frames(&messages))
        .expect("send");
    let first = wait_for(&hub, |e| match e {
        TrackingEvent::State { state, at } => Some(Ok((state.t_s, *at))),
        TrackingEvent::Silent { .. } => Some(Err(())),
        _ => None,
    });
    let (t_s, at) = first.expect("the state comes before the tracker counts as silent");
    assert!((t_s - 500.0).abs() < 1e-9);
    // 50 ms of silence, read in 20 ms polls; generous for a loaded machine.
    let after_s = at.duration_since(sent).as_secs_f64();
    assert!(after_s < 0.4, "published {after_s} s after the epoch");
}

/// A recording of `epochs` epochs whose fix alternates between fixed RTK and single point, so
/// that every epoch after the first changes the fix.
fn alternating_recording(dir: &temp_dir::TempDir, epochs: u32) -> std::path::PathBuf {
    let bytes: Vec<u8> = (0..epochs)
        .flat_map(|k| {
            let mode = if k % 2 == 0 { 4 } else { 1 };
            sbp_epochs::frames(&sbp_epochs::epoch_in_mode(600_000 + 100 * k, 0, mode))
        })
        .collect();
    let path = dir.0.join("alternating.sbp");
    std::fs::write(&path, bytes).expect("write");
    path
}

fn file_spec(path: &std::path::Path) -> TrackerSpec {
    TrackerSpec {
        settings: TrackerSettings::named("Ana"),
        source: Source::parse(&format!("file://{}?fast", path.display())).expect("url"),
    }
}

#[test]
fn a_service_nobody_reads_keeps_at_most_its_bound_and_counts_the_rest() {
    let dir = temp_dir::TempDir::new("tracking_service", "unread");
    let epochs = 2_000;
    let path = alternating_recording(&dir, epochs);
    let hub = TrackingHub::start(vec![file_spec(&path)], None).expect("starts");
    let until = Instant::now() + PATIENCE;
    while hub.snapshot(0).link != LinkState::Ended {
        assert!(Instant::now() < until, "the replay did not end");
        std::thread::sleep(Duration::from_millis(10));
    }
    // Connecting, Connected, a fix change per epoch after the first, Ended (link), Ended.
    let sent = u64::from(epochs - 1) + 4;
    assert_eq!(hub.events().len(), EVENTS_KEPT);
    assert!(
        hub.events_dropped() + EVENTS_KEPT as u64 >= sent,
        "{} dropped",
        hub.events_dropped()
    );
    // Only changes are kept: the states are in the snapshot.
    let kept: Vec<TrackingEvent> = hub.events().try_iter().collect();
    assert!(
        kept.iter()
            .all(|e| !matches!(e, TrackingEvent::State { .. }))
    );
    let changes = kept
        .iter()
        .filter(|e| matches!(e, TrackingEvent::FixChanged { .. }))
        .count();
    assert!(changes >= EVENTS_KEPT - 8, "{changes} fix changes kept");
    let state = hub.snapshot(0).state.clone().expect("the last state");
    assert!((state.t_s - (600.0 + 0.1 * f64::from(epochs - 1))).abs() < 1e-9);
}

#[test]
fn a_slow_reader_of_every_event_loses_none() {
    let dir = temp_dir::TempDir::new("tracking_service", "slow");
    let epochs = 1_000;
    let path = alternating_recording(&dir, epochs);
    let hub =
        TrackingHub::start_with(vec![file_spec(&path)], None, Delivery::Every).expect("starts");
    let (mut states, mut changes, mut seen) = (0, 0, 0u64);
    wait_for(&hub, |e| {
        seen += 1;
        if seen % 100 == 0 {
            // Slower than the replay: the channel fills and the tracker waits.
            std::thread::sleep(Duration::from_millis(20));
        }
        match e {
            TrackingEvent::State { .. } => states += 1,
            TrackingEvent::FixChanged { .. } => changes += 1,
            TrackingEvent::Ended { .. } => return Some(()),
            _ => {}
        }
        None
    });
    assert_eq!((states, changes), (epochs, epochs - 1));
    assert_eq!(hub.events_dropped(), 0);
}
