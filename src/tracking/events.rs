//! What the tracking service tells its reader, and how it is delivered.
//!
//! Owns [`TrackingEvent`], the two ways of delivering it ([`Delivery`]) and the sending side. The
//! channel is bounded either way ([`EVENTS_KEPT`]), so a service nobody reads never grows:
//! - [`Delivery::Changes`] (the console, `fly`): only what changes a tracker's standing (link,
//!   silence, resumption, fix changes, notes, the end), never the states, which the snapshots
//!   carry; a change that finds the channel full is dropped and counted, and the tracker thread
//!   never waits. With the states left out, a reader that drains now and then (the director's
//!   log) sees every change unless hundreds pile up unread;
//! - [`Delivery::Every`] (`cinepilot track`): every event, states included, none ever dropped
//!   while the service runs: a tracker thread that finds the channel full waits for the reader
//!   (back-pressure: a file is read no faster than it is printed, a socket's own buffer takes up
//!   the slack). The reader must drain until the trackers end; after a stop, a thread waits at
//!   most [`STOP_GRACE`] for it before dropping (and counting) what is left.

use std::cell::Cell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use crossbeam_channel::{SendTimeoutError, Sender};

use crate::tracking::decode::StreamStats;
use crate::tracking::fix::FixMode;
use crate::tracking::service::{LinkState, Waker};
use crate::tracking::source::POLL_S;
use crate::tracking::tracker::TrackedState;

/// Events kept for a reader, as the vehicle link keeps its own.
pub const EVENTS_KEPT: usize = 256;
/// After a stop, how long a tracker thread of [`Delivery::Every`] waits for room in the
/// channel before it drops what is left.
pub const STOP_GRACE: Duration = Duration::from_secs(1);

/// Which events reach the channel, and what happens when it is full.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Delivery {
    /// Changes only (no states); dropped and counted when the channel is full.
    #[default]
    Changes,
    /// Every event; the tracker thread waits for room.
    Every,
}

/// Everything the service publishes, in order, per tracker.
#[derive(Clone, Debug)]
pub enum TrackingEvent {
    State {
        state: TrackedState,
        at: Instant,
    },
    Link {
        tracker: String,
        link: LinkState,
    },
    /// The latest state grew older than the stale limit.
    Silent {
        tracker: String,
        age_s: f64,
    },
    /// States arrive again after a silence.
    Resumed {
        tracker: String,
    },
    FixChanged {
        tracker: String,
        from: FixMode,
        to: FixMode,
    },
    Note {
        tracker: String,
        text: String,
    },
    /// The thread has finished (a file's end, or a stop); the stream's final counts.
    Ended {
        tracker: String,
        stats: StreamStats,
    },
}

impl TrackingEvent {
    /// The line a person should read about this event, naming its tracker (`Ana: fix fixed ->
    /// spp`), or `None` for states and routine link steps.
    pub fn line(&self) -> Option<String> {
        match self {
            TrackingEvent::Link {
                tracker,
                link:
                    LinkState::Reconnecting {
                        attempt,
                        error,
                        retry_in_s,
                    },
            } => Some(format!(
                "{tracker}: {error}; retry {attempt} in {retry_in_s:.1} s"
            )),
            TrackingEvent::Silent { tracker, age_s } => {
                Some(format!("{tracker}: silent for {age_s:.2} s"))
            }
            TrackingEvent::Resumed { tracker } => Some(format!("{tracker}: states resumed")),
            TrackingEvent::FixChanged { tracker, from, to } => Some(format!(
                "{tracker}: fix {} -> {}",
                from.as_str(),
                to.as_str()
            )),
            TrackingEvent::Note { tracker, text } => Some(format!("{tracker}: {text}")),
            _ => None,
        }
    }

    /// Whether the event is bad news for the director: a fix that got worse, a silence, a
    /// link's first failure, a warning.
    pub fn is_warning(&self) -> bool {
        match self {
            TrackingEvent::FixChanged { from, to, .. } => to > from,
            TrackingEvent::Silent { .. } | TrackingEvent::Note { .. } => true,
            TrackingEvent::Link {
                link: LinkState::Reconnecting { attempt, .. },
                ..
            } => *attempt == 1,
            _ => false,
        }
    }
}

/// One tracker thread's sending side.
pub(crate) struct EventSender {
    sender: Sender<TrackingEvent>,
    delivery: Delivery,
    dropped: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    waker: Option<Waker>,
    /// When this thread first found the channel full after a stop.
    stop_waited_since: Cell<Option<Instant>>,
}

impl EventSender {
    pub(crate) fn new(
        sender: Sender<TrackingEvent>,
        delivery: Delivery,
        dropped: Arc<AtomicU64>,
        stop: Arc<AtomicBool>,
        waker: Option<Waker>,
    ) -> Self {
        Self {
            sender,
            delivery,
            dropped,
            stop,
            waker,
            stop_waited_since: Cell::new(None),
        }
    }

    /// Deliver `event` as the delivery says, then wake the reader (a state is in the snapshot
    /// even when it is not sent).
    pub(crate) fn send(&self, event: TrackingEvent) {
        match self.delivery {
            Delivery::Changes => {
                if !matches!(event, TrackingEvent::State { .. })
                    && self.sender.try_send(event).is_err_and(|e| e.is_full())
                {
                    self.dropped.fetch_add(1, Ordering::Relaxed);
                }
            }
            Delivery::Every => self.send_waiting(event),
        }
        if let Some(waker) = &self.waker {
            waker();
        }
    }

    fn send_waiting(&self, mut event: TrackingEvent) {
        let poll = Duration::from_secs_f64(POLL_S);
        loop {
            match self.sender.send_timeout(event, poll) {
                // A reader that has gone away is not the tracker's problem.
                Ok(()) | Err(SendTimeoutError::Disconnected(_)) => return,
                Err(SendTimeoutError::Timeout(back)) => event = back,
            }
            if self.stop.load(Ordering::SeqCst) {
                let since = self.stop_waited_since.get().unwrap_or_else(Instant::now);
                self.stop_waited_since.set(Some(since));
                if since.elapsed() >= STOP_GRACE {
                    self.dropped.fetch_add(1, Ordering::Relaxed);
                    return;
                }
            }
        }
    }
}
