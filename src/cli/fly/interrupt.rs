//! Ctrl-C in `fly`: abort-and-hold, from the signal's own thread and at once, at any moment
//! after the link is open: while a transition streams (its stream is stopped before the BRAKE),
//! during a take-off (which ends there: see `Session::brake`), or between moves. Before the
//! vehicle has been heard there is nothing to hold: the `.tlog` is flushed and `fly` exits
//! with status 130.
//!
//! Owns [`Interrupt`]: the flag, the running stream's abort handle, and the hold's outcome.
//! A stream is started under the same lock the handler takes, so the handler either sees it
//! (and stops it before the BRAKE) or `fly` sees the flag and starts none.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use crate::link::{AbortHandle, Session, Stream, abort_and_hold};

/// How long the handler's BRAKE is re-sent before it gives up.
const BRAKE_TIMEOUT: Duration = Duration::from_secs(5);

#[derive(Default)]
struct State {
    stream: Option<AbortHandle>,
    /// The hold's confirmation time (ms), or why there was none; `None` until it ends.
    held: Option<Result<f64, String>>,
}

/// Ctrl-C's handler and what it shares with `fly`'s own thread.
#[derive(Clone, Default)]
pub struct Interrupt {
    state: Arc<Mutex<State>>,
    /// Set (once) under `state`'s lock.
    interrupted: Arc<AtomicBool>,
}

impl Interrupt {
    /// Install the handler for `session` (once per process). The handler holds the session
    /// weakly: when `fly` ends, however it ends, the session closes and its `.tlog` is
    /// flushed; a Ctrl-C after that only exits.
    pub fn install(session: &Arc<Session>) -> Interrupt {
        let interrupt = Interrupt::default();
        let handler = interrupt.clone();
        let session = Arc::downgrade(session);
        // An error means a handler is already installed (a second `fly` in one process, as
        // in tests); Ctrl-C then keeps its first meaning.
        let _ = ctrlc::set_handler(move || match session.upgrade() {
            Some(session) => handler.hold(&session),
            None => std::process::exit(130),
        });
        interrupt
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// What the handler does: stop the stream (if any), then BRAKE until confirmed.
    pub fn hold(&self, session: &Session) {
        let stream = {
            let state = self.lock();
            self.interrupted.store(true, Ordering::SeqCst);
            state.stream.clone()
        };
        if session.state().heartbeat.is_none() {
            eprintln!("fly: interrupted before the vehicle was heard");
            session.flush_tlog();
            std::process::exit(130);
        }
        eprintln!("fly: interrupted: abort-and-hold");
        let outcome = abort_and_hold(session, stream.as_ref(), BRAKE_TIMEOUT)
            .map(|took| took.as_secs_f64() * 1000.0)
            .map_err(|e| e.to_string());
        self.lock().held = Some(outcome);
    }

    pub fn is_set(&self) -> bool {
        self.interrupted.load(Ordering::SeqCst)
    }

    /// Start a stream unless Ctrl-C came first; the handler stops it from then on.
    pub fn start_stream(
        &self,
        start: impl FnOnce() -> std::io::Result<Stream>,
    ) -> Option<std::io::Result<Stream>> {
        let mut state = self.lock();
        if self.is_set() {
            return None;
        }
        let started = start();
        state.stream = started.as_ref().ok().map(Stream::abort_handle);
        Some(started)
    }

    /// The stream has ended.
    pub fn stream_ended(&self) {
        self.lock().stream = None;
    }

    /// Wait for the handler's hold to end: its confirmation time in milliseconds, or why it
    /// was not confirmed.
    pub fn held(&self) -> Result<f64, String> {
        let until = Instant::now() + BRAKE_TIMEOUT + Duration::from_secs(1);
        while Instant::now() < until {
            if let Some(outcome) = self.lock().held.clone() {
                return outcome;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Err("the hold did not end".into())
    }
}
