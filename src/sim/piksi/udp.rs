//! The UDP emitter: a named background thread that paces a [`SimPiksi`] to the wall clock and
//! sends each frame (`sbp::to_vec`) as one UDP datagram, to loopback only.
//!
//! Owns the thread, the socket and the shared control state. The generator stays pure: the
//! thread reads the clock, asks the generator for what is due, passes each frame through the
//! [`Link`] (loss, extra delay) and sends it when its time comes. A [`PiksiControl`] handle,
//! cloneable and usable from any thread, changes the fix mode, the link and the interactive
//! target at run time, starts a path script and reads the truth; [`PiksiEmitter::stop`] (or
//! dropping the emitter) stops the thread and joins it. Only loopback targets are accepted: the
//! simulator must never put fake positions on a real network.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::SimError;
use super::generator::{FixRequest, SimPiksi};
use super::link::{Link, LinkImpairment};
use super::motion::{Motion, MotionTarget};
use super::truth::Truth;

/// The longest the thread sleeps before looking at the stop flag again.
const MAX_SLEEP: Duration = Duration::from_millis(20);
/// Separates the link's generator from the receiver's, for the same seed.
const LINK_SEED_SALT: u64 = 0x11AC_5EED_0000_0001;

/// What the emitter has done so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EmitterStats {
    pub generated: u64,
    pub sent: u64,
    /// Lost on purpose (the link's loss probability).
    pub dropped: u64,
    pub send_errors: u64,
    pub encode_errors: u64,
}

struct Shared {
    sim: SimPiksi,
    link: Link,
    stats: EmitterStats,
}

/// Run-time control of a running emitter; clones share the same receiver.
#[derive(Clone)]
pub struct PiksiControl {
    shared: Arc<Mutex<Shared>>,
    /// The emitter's clock: simulation time 0.
    started: Instant,
}

impl PiksiControl {
    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub fn set_fix(&self, request: FixRequest) {
        self.lock().sim.set_fix(request);
    }

    pub fn set_link(&self, impairment: LinkImpairment) {
        self.lock().link.set(impairment);
    }

    pub fn set_loss_probability(&self, loss_probability: f64) {
        let mut shared = self.lock();
        let current = shared.link.impairment();
        shared.link.set(LinkImpairment {
            loss_probability,
            ..current
        });
    }

    pub fn set_extra_delay_s(&self, extra_delay_s: f64) {
        let mut shared = self.lock();
        let current = shared.link.impairment();
        shared.link.set(LinkImpairment {
            extra_delay_s,
            ..current
        });
    }

    /// Walk to `target` from now on (interactive scripts only).
    pub fn set_target(&self, target: MotionTarget) -> Result<(), SimError> {
        self.lock().sim.set_target(target)
    }

    /// Start the path now (path scripts only): `Ok(false)` if it had already started.
    pub fn start_path(&self) -> Result<bool, SimError> {
        let mut shared = self.lock();
        let now_s = shared.sim.now_s();
        shared.sim.start_path(now_s)
    }

    /// Move as `motion` from now on (a path starts at once).
    pub fn play(&self, motion: Motion) {
        self.lock().sim.play(motion);
    }

    /// When the path was started (simulation time), if it has been.
    pub fn path_started_s(&self) -> Option<f64> {
        self.lock().sim.path_started_s()
    }

    /// Simulation time: seconds since the emitter started, as far as its thread has advanced
    /// the receiver (up to one of its sleeps behind the clock).
    pub fn now_s(&self) -> f64 {
        self.lock().sim.now_s()
    }

    /// The emitter's clock now: seconds since it started (the time the truth is at now).
    pub fn clock_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    pub fn truth(&self, t_s: f64) -> Truth {
        self.lock().sim.truth(t_s)
    }

    pub fn stats(&self) -> EmitterStats {
        self.lock().stats
    }
}

/// A frame waiting for its send time; ordered by time, then by generation order.
struct Pending {
    send_s: f64,
    sequence: u64,
    bytes: Vec<u8>,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Pending {}

impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Pending {
    fn cmp(&self, other: &Self) -> Ordering {
        self.send_s
            .total_cmp(&other.send_s)
            .then(self.sequence.cmp(&other.sequence))
    }
}

/// A simulated Piksi sending over UDP from its own thread.
pub struct PiksiEmitter {
    control: PiksiControl,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    local_addr: SocketAddr,
}

impl PiksiEmitter {
    /// Start thread `sim-piksi-<name>` sending `sim`'s stream to `target`, which must be a
    /// loopback address.
    pub fn spawn(
        name: &str,
        sim: SimPiksi,
        target: SocketAddr,
        impairment: LinkImpairment,
    ) -> Result<Self, SimError> {
        if !target.ip().is_loopback() {
            return Err(SimError::NotLoopback(target));
        }
        let local: SocketAddr = match target {
            SocketAddr::V4(_) => (Ipv4Addr::LOCALHOST, 0).into(),
            SocketAddr::V6(_) => (Ipv6Addr::LOCALHOST, 0).into(),
        };
        let socket = UdpSocket::bind(local)?;
        let local_addr = socket.local_addr()?;
        let link = Link::new(impairment, sim.config().seed ^ LINK_SEED_SALT);
        let control = PiksiControl {
            shared: Arc::new(Mutex::new(Shared {
                sim,
                link,
                stats: EmitterStats::default(),
            })),
            started: Instant::now(),
        };
        let stop = Arc::new(AtomicBool::new(false));
        let thread = std::thread::Builder::new()
            .name(format!("sim-piksi-{name}"))
            .spawn({
                let control = control.clone();
                let stop = Arc::clone(&stop);
                move || run(&control, &socket, target, &stop)
            })?;
        Ok(Self {
            control,
            stop,
            thread: Some(thread),
            local_addr,
        })
    }

    pub fn control(&self) -> PiksiControl {
        self.control.clone()
    }

    /// The address the datagrams come from.
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Stop the thread, join it, and say what it did.
    pub fn stop(mut self) -> EmitterStats {
        self.halt();
        self.control.stats()
    }

    fn halt(&mut self) {
        self.stop.store(true, AtomicOrdering::Relaxed);
        if let Some(thread) = self.thread.take() {
            // A panic in the thread has already been reported by the panic hook.
            let _ = thread.join();
        }
    }
}

impl Drop for PiksiEmitter {
    fn drop(&mut self) {
        self.halt();
    }
}

/// The thread: generate what is due, queue it through the link, send what is ready, sleep.
fn run(control: &PiksiControl, socket: &UdpSocket, target: SocketAddr, stop: &AtomicBool) {
    let start = control.started;
    let mut queue: BinaryHeap<Reverse<Pending>> = BinaryHeap::new();
    let mut sequence = 0u64;
    while !stop.load(AtomicOrdering::Relaxed) {
        let now_s = start.elapsed().as_secs_f64();
        let next_due_s = {
            let mut shared = control.lock();
            let Shared { sim, link, stats } = &mut *shared;
            for (due_s, message) in sim.advance_to(now_s) {
                stats.generated += 1;
                let Some(send_s) = link.admit(due_s) else {
                    stats.dropped += 1;
                    continue;
                };
                match sbp::to_vec(&message) {
                    Ok(bytes) => {
                        queue.push(Reverse(Pending {
                            send_s,
                            sequence,
                            bytes,
                        }));
                        sequence += 1;
                    }
                    Err(_) => stats.encode_errors += 1,
                }
            }
            sim.next_due_s()
        };
        let (mut sent, mut failed) = (0, 0);
        while queue.peek().is_some_and(|p| p.0.send_s <= now_s) {
            let Some(Reverse(frame)) = queue.pop() else {
                break;
            };
            match socket.send_to(&frame.bytes, target) {
                Ok(_) => sent += 1,
                Err(_) => failed += 1,
            }
        }
        if sent + failed > 0 {
            let mut shared = control.lock();
            shared.stats.sent += sent;
            shared.stats.send_errors += failed;
        }
        let wake_s = queue
            .peek()
            .map_or(next_due_s, |p| p.0.send_s.min(next_due_s));
        let sleep = Duration::from_secs_f64((wake_s - start.elapsed().as_secs_f64()).max(0.0));
        std::thread::sleep(sleep.min(MAX_SLEEP));
    }
}
