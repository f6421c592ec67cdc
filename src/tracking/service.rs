//! The tracking service: one named background thread per tracker that reads its source, decodes,
//! estimates and publishes, without ever blocking whoever reads the results.
//!
//! Publication: the latest [`TrackerSnapshot`] of each tracker sits behind an `ArcSwap` (a
//! reader takes an `Arc` of it, wait-free), events go on a bounded channel as the reader's
//! [`Delivery`] says (module `events`), and an optional waker is called after each publication
//! so a UI can repaint. Health: a tracker whose last state is older than its stale limit (0.5 s)
//! is flagged silent within one poll ([`POLL_S`]) of the limit; a fix below RTK float marks its
//! states stale. A socket that drops or cannot connect is retried with exponential back-off
//! (0.1 s doubling to 2 s), and every attempt is published. An epoch still open when a live
//! source has sent nothing for [`EPOCH_SILENCE_S`], or when its connection drops, is closed
//! then: the rest of it is not coming (module `epoch`).

use std::collections::BTreeMap;
use std::io::Read;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use arc_swap::ArcSwap;
use crossbeam_channel::Receiver;
use sbp::Sbp;

use crate::record::{RecordWriter, SessionFolder};
use crate::tracking::decode::{Framer, StreamStats, type_name};
use crate::tracking::events::{Delivery, EVENTS_KEPT, EventSender, TrackingEvent};
use crate::tracking::fix::FixMode;
use crate::tracking::source::{POLL_S, Pace, Source, is_timeout};
use crate::tracking::tracker::{TrackedState, Tracker, TrackerSettings};

/// First reconnection delay, seconds; it doubles up to [`BACKOFF_MAX_S`].
const BACKOFF_MIN_S: f64 = 0.1;
const BACKOFF_MAX_S: f64 = 2.0;
/// Rates are measured over windows of this length, seconds.
const RATE_WINDOW_S: f64 = 1.0;
/// A live source silent this long has sent the whole of its open epoch, seconds: a receiver
/// sends an epoch's messages back to back, within a few milliseconds.
pub const EPOCH_SILENCE_S: f64 = 0.05;

/// Called after every publication (e.g. `egui::Context::request_repaint`).
pub type Waker = Arc<dyn Fn() + Send + Sync>;

/// One tracker to run: how to estimate, and where its bytes come from.
#[derive(Clone, Debug)]
pub struct TrackerSpec {
    pub settings: TrackerSettings,
    pub source: Source,
}

/// The state of a tracker's source.
#[derive(Clone, Debug, PartialEq)]
pub enum LinkState {
    Connecting,
    Connected,
    /// The last attempt failed or the connection dropped; the next attempt is in `retry_in_s`.
    Reconnecting {
        attempt: u32,
        error: String,
        retry_in_s: f64,
    },
    /// A file reached its end, or the service was stopped.
    Ended,
}

/// What a reader sees of one tracker.
#[derive(Clone, Debug)]
pub struct TrackerSnapshot {
    pub name: String,
    pub source: String,
    pub link: LinkState,
    /// Successful connections after the first.
    pub reconnects: u32,
    /// The latest filtered state, and when it was published.
    pub state: Option<TrackedState>,
    pub state_at: Option<Instant>,
    /// Flagged when the last state grew older than the stale limit.
    pub silent: bool,
    pub stats: StreamStats,
    pub bytes: u64,
    /// Messages per second by type over the last full window.
    pub rates_hz: BTreeMap<String, f64>,
    /// When each message type last arrived.
    pub last_message_at: BTreeMap<String, Instant>,
    pub stale_after_s: f64,
}

impl TrackerSnapshot {
    fn new(spec: &TrackerSpec) -> Self {
        Self {
            name: spec.settings.name.clone(),
            source: spec.source.to_string(),
            link: LinkState::Connecting,
            reconnects: 0,
            state: None,
            state_at: None,
            silent: false,
            stats: StreamStats::default(),
            bytes: 0,
            rates_hz: BTreeMap::new(),
            last_message_at: BTreeMap::new(),
            stale_after_s: spec.settings.stale_after_s,
        }
    }

    /// Seconds since the latest state was published.
    pub fn age_s(&self, now: Instant) -> Option<f64> {
        self.state_at
            .map(|at| now.saturating_duration_since(at).as_secs_f64())
    }

    /// Not to be trusted now: no state, a state older than the stale limit, or a stale state
    /// (fix below RTK float).
    pub fn is_stale(&self, now: Instant) -> bool {
        match (&self.state, self.age_s(now)) {
            (Some(state), Some(age)) => state.stale || age > self.stale_after_s,
            _ => true,
        }
    }
}

/// The running service.
pub struct TrackingHub {
    snapshots: Vec<Arc<ArcSwap<TrackerSnapshot>>>,
    events: Receiver<TrackingEvent>,
    dropped: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl TrackingHub {
    /// Start one thread per tracker, delivering [`Delivery::Changes`]: for a reader that needs
    /// the trackers' changes but reads the states from the snapshots (the console, `fly`).
    pub fn start(specs: Vec<TrackerSpec>, waker: Option<Waker>) -> std::io::Result<Self> {
        Self::start_with(specs, waker, Delivery::Changes)
    }

    /// Start one thread per tracker, delivering events as `delivery` says.
    pub fn start_with(
        specs: Vec<TrackerSpec>,
        waker: Option<Waker>,
        delivery: Delivery,
    ) -> std::io::Result<Self> {
        Self::start_recording(specs, waker, delivery, None)
    }

    /// Start as [`TrackingHub::start_with`], each tracker's bytes also recorded as received
    /// into `folder`'s `trackers/NAME.sbp` (flushed at least once a second). A recording that
    /// cannot be written is said once, as a note of its tracker; the tracking goes on.
    pub fn start_recording(
        specs: Vec<TrackerSpec>,
        waker: Option<Waker>,
        delivery: Delivery,
        folder: Option<&SessionFolder>,
    ) -> std::io::Result<Self> {
        let (sender, events) = crossbeam_channel::bounded(EVENTS_KEPT);
        let dropped = Arc::new(AtomicU64::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let mut snapshots = Vec::new();
        let mut threads = Vec::new();
        for spec in specs {
            let slot = Arc::new(ArcSwap::from_pointee(TrackerSnapshot::new(&spec)));
            snapshots.push(slot.clone());
            let recorder = match folder {
                Some(f) => Some(RecordWriter::create(&f.tracker_path(&spec.settings.name))?),
                None => None,
            };
            let mut worker = Worker {
                recorder,
                record_error_said: false,
                snapshot: TrackerSnapshot::new(&spec),
                tracker: Tracker::new(spec.settings.clone()),
                spec,
                slot,
                events: EventSender::new(
                    sender.clone(),
                    delivery,
                    dropped.clone(),
                    stop.clone(),
                    waker.clone(),
                ),
                stop: stop.clone(),
                window: RateWindow::default(),
                last_fix: None,
            };
            let name = format!("tracker-{}", worker.spec.settings.name);
            threads.push(
                std::thread::Builder::new()
                    .name(name)
                    .spawn(move || worker.run())?,
            );
        }
        Ok(Self {
            snapshots,
            events,
            dropped,
            stop,
            threads,
        })
    }

    pub fn len(&self) -> usize {
        self.snapshots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.snapshots.is_empty()
    }

    /// The latest snapshot of tracker `index` (wait-free).
    pub fn snapshot(&self, index: usize) -> Arc<TrackerSnapshot> {
        self.snapshots[index].load_full()
    }

    pub fn snapshots(&self) -> Vec<Arc<TrackerSnapshot>> {
        self.snapshots.iter().map(|s| s.load_full()).collect()
    }

    /// The event stream (drain with `try_iter` in a UI, or block on `recv` in a command).
    pub fn events(&self) -> &Receiver<TrackingEvent> {
        &self.events
    }

    /// Events dropped because the channel was full (see [`Delivery`]).
    pub fn events_dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Hand every event to `f`, in order, on a thread of its own named `name`, until every
    /// tracker has ended: for a reader that only logs them. Nobody else should read the events
    /// then (each goes to one reader).
    pub fn forward_events(
        &self,
        name: &str,
        mut f: impl FnMut(TrackingEvent) + Send + 'static,
    ) -> std::io::Result<JoinHandle<()>> {
        let events = self.events.clone();
        std::thread::Builder::new()
            .name(name.to_string())
            .spawn(move || events.iter().for_each(&mut f))
    }

    /// Ask every thread to stop, without waiting: a reader of [`Delivery::Every`] goes on
    /// draining until each tracker's `Ended`, then calls [`TrackingHub::shutdown`].
    pub fn request_stop(&self) {
        self.stop.store(true, Ordering::SeqCst);
    }

    /// Stop every thread and wait for them; their last events stay in the channel.
    pub fn shutdown(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
    }
}

impl Drop for TrackingHub {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// Message counts per type over the current rate window.
#[derive(Default)]
struct RateWindow {
    started: Option<Instant>,
    counts: BTreeMap<String, u64>,
}

/// One tracker's thread.
struct Worker {
    /// The raw recording of the bytes received, when the session keeps one.
    recorder: Option<RecordWriter>,
    record_error_said: bool,
    spec: TrackerSpec,
    tracker: Tracker,
    snapshot: TrackerSnapshot,
    slot: Arc<ArcSwap<TrackerSnapshot>>,
    events: EventSender,
    stop: Arc<AtomicBool>,
    window: RateWindow,
    last_fix: Option<FixMode>,
}

impl Worker {
    fn run(&mut self) {
        let mut attempt = 0u32;
        let mut connected_once = false;
        let mut framer = Framer::new();
        while !self.stopped() {
            self.set_link(LinkState::Connecting);
            match self.spec.source.open() {
                Ok(reader) => {
                    if connected_once {
                        self.snapshot.reconnects += 1;
                    }
                    connected_once = true;
                    attempt = 0;
                    self.set_link(LinkState::Connected);
                    let error = self.read(reader, &mut framer);
                    if !self.spec.source.reconnects() || self.stopped() {
                        break;
                    }
                    // The rest of the open epoch went with the connection.
                    self.close_epoch();
                    attempt += 1;
                    self.wait_to_retry(attempt, error);
                }
                Err(e) => {
                    if !self.spec.source.reconnects() {
                        self.note(format!("cannot open {}: {e}", self.spec.source));
                        break;
                    }
                    attempt += 1;
                    self.wait_to_retry(attempt, e.to_string());
                }
            }
        }
        framer.finish();
        self.drain(&mut framer);
        self.close_epoch();
        self.snapshot.stats = framer.stats.clone();
        self.snapshot.bytes = framer.bytes;
        self.set_link(LinkState::Ended);
        self.send(TrackingEvent::Ended {
            tracker: self.spec.settings.name.clone(),
            stats: framer.stats,
        });
    }

    fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// Read until the source ends or fails; returns why.
    fn read(&mut self, mut reader: Box<dyn Read + Send>, framer: &mut Framer) -> String {
        let mut pacer = match &self.spec.source {
            Source::File {
                pace: Pace::Recorded,
                ..
            } => Some(Pacer::default()),
            _ => None,
        };
        let mut buffer = vec![0u8; 65_536];
        let mut last_bytes_at = Instant::now();
        loop {
            if self.stopped() {
                return "stopped".into();
            }
            match reader.read(&mut buffer) {
                Ok(0) => return "the connection closed".into(),
                Ok(n) => {
                    last_bytes_at = Instant::now();
                    self.record(&buffer[..n]);
                    framer.push(&buffer[..n]);
                    while let Some(msg) = framer.next_message() {
                        if let Some(pacer) = pacer.as_mut() {
                            pacer.wait_for(&msg, &self.stop);
                        }
                        self.message(&msg);
                    }
                    self.snapshot.stats = framer.stats.clone();
                    self.snapshot.bytes = framer.bytes;
                }
                Err(e) if is_timeout(&e) => {
                    self.record(&[]);
                    if self.tracker.has_open_epoch()
                        && last_bytes_at.elapsed().as_secs_f64() >= EPOCH_SILENCE_S
                    {
                        self.close_epoch();
                    }
                }
                Err(e) => return e.to_string(),
            }
            self.watch_health();
        }
    }

    /// Append `bytes` to the raw recording (nothing: just let it flush on time); its first
    /// error becomes a note.
    fn record(&mut self, bytes: &[u8]) {
        let Some(recorder) = self.recorder.as_mut() else {
            return;
        };
        let written = if bytes.is_empty() {
            recorder.tick()
        } else {
            recorder.write(bytes)
        };
        if written.is_err() && !self.record_error_said {
            self.record_error_said = true;
            let text = recorder
                .error()
                .unwrap_or("cannot write the recording")
                .to_string();
            self.note(format!("recording lost: {text}"));
        }
    }

    /// Close the tracker's open epoch (the rest of it is not coming) and publish its state.
    fn close_epoch(&mut self) {
        if let Some(state) = self.tracker.finish() {
            self.publish_state(state);
        }
    }

    /// Messages left in the framer after the end of the stream.
    fn drain(&mut self, framer: &mut Framer) {
        while let Some(msg) = framer.next_message() {
            self.message(&msg);
        }
    }

    fn message(&mut self, msg: &Sbp) {
        let now = Instant::now();
        let name = type_name(msg);
        *self.window.counts.entry(name.clone()).or_default() += 1;
        self.snapshot.last_message_at.insert(name, now);
        let started = *self.window.started.get_or_insert(now);
        let window_s = now.duration_since(started).as_secs_f64();
        if window_s >= RATE_WINDOW_S {
            self.snapshot.rates_hz = std::mem::take(&mut self.window.counts)
                .into_iter()
                .map(|(k, n)| (k, n as f64 / window_s))
                .collect();
            self.window.started = Some(now);
        }
        for state in self.tracker.ingest(msg) {
            self.publish_state(state);
        }
        for text in self.tracker.take_notes() {
            self.note(text);
        }
    }

    fn publish_state(&mut self, state: TrackedState) {
        let now = Instant::now();
        let tracker = self.spec.settings.name.clone();
        if self.last_fix != Some(state.fix) {
            if let Some(from) = self.last_fix {
                self.send(TrackingEvent::FixChanged {
                    tracker: tracker.clone(),
                    from,
                    to: state.fix,
                });
            }
            self.last_fix = Some(state.fix);
        }
        if self.snapshot.silent {
            self.snapshot.silent = false;
            self.send(TrackingEvent::Resumed {
                tracker: tracker.clone(),
            });
        }
        self.snapshot.state = Some(state.clone());
        self.snapshot.state_at = Some(now);
        self.publish();
        self.send(TrackingEvent::State { state, at: now });
    }

    /// Flag a silence as soon as the latest state is older than the limit.
    fn watch_health(&mut self) {
        if self.snapshot.silent {
            return;
        }
        let Some(age) = self.snapshot.age_s(Instant::now()) else {
            return;
        };
        if age > self.snapshot.stale_after_s {
            self.snapshot.silent = true;
            self.publish();
            self.send(TrackingEvent::Silent {
                tracker: self.spec.settings.name.clone(),
                age_s: age,
            });
        }
    }

    fn wait_to_retry(&mut self, attempt: u32, error: String) {
        let delay_s = (BACKOFF_MIN_S * 2f64.powi(attempt.saturating_sub(1).min(16) as i32))
            .min(BACKOFF_MAX_S);
        self.set_link(LinkState::Reconnecting {
            attempt,
            error,
            retry_in_s: delay_s,
        });
        let until = Instant::now() + Duration::from_secs_f64(delay_s);
        while Instant::now() < until && !self.stopped() {
            std::thread::sleep(Duration::from_secs_f64(POLL_S));
            self.watch_health();
        }
    }

    fn set_link(&mut self, link: LinkState) {
        self.snapshot.link = link.clone();
        self.publish();
        self.send(TrackingEvent::Link {
            tracker: self.spec.settings.name.clone(),
            link,
        });
    }

    fn note(&mut self, text: String) {
        self.send(TrackingEvent::Note {
            tracker: self.spec.settings.name.clone(),
            text,
        });
    }

    fn publish(&self) {
        self.slot.store(Arc::new(self.snapshot.clone()));
    }

    fn send(&self, event: TrackingEvent) {
        self.events.send(event);
    }
}

/// Replays a recording at its recorded speed: each navigation message waits until its GPS time
/// of week, counted from the first one, has elapsed on the wall clock.
#[derive(Default)]
struct Pacer {
    first: Option<(u32, Instant)>,
}

impl Pacer {
    fn wait_for(&mut self, msg: &Sbp, stop: &AtomicBool) {
        let tow_ms = match msg {
            Sbp::MsgGpsTime(m) => m.tow,
            Sbp::MsgPosLlh(m) => m.tow,
            _ => return,
        };
        let Some((first_ms, start)) = self.first else {
            self.first = Some((tow_ms, Instant::now()));
            return;
        };
        let elapsed_ms = tow_ms.wrapping_sub(first_ms);
        if elapsed_ms > 7 * 24 * 3_600_000 {
            // Earlier than the first (a reordered or rolled-over time): do not wait.
            return;
        }
        let due = start + Duration::from_millis(u64::from(elapsed_ms));
        while !stop.load(Ordering::SeqCst) {
            let now = Instant::now();
            if now >= due {
                return;
            }
            std::thread::sleep((due - now).min(Duration::from_secs_f64(POLL_S)));
        }
    }
}
