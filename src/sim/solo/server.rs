//! The UDP server: thread `sim-solo` runs a [`SimSolo`] on the wall clock and speaks MAVLink 2
//! (the `mavlink` crate's framing, system 1 component 1) on a loopback socket.
//!
//! Owns the thread, the socket, the shared state and the handle. Like a vehicle's UDP link it
//! sends telemetry to the configured GCS address and to whoever last sent to it (the console
//! may listen on 14550 and send from anywhere); replies go the same way. The socket is bound to
//! 127.0.0.1:0 (or `[::1]:0`), so only loopback peers can reach it, and only a loopback GCS is
//! accepted: the simulator must never put a fake vehicle on a real network. Inbound datagrams
//! may hold several frames, MAVLink 1 or 2; bytes that do not decode are counted and dropped.
//! The physics steps at 400 Hz of simulated time, caught up to the wall clock about every
//! millisecond. A [`SoloControl`] (cloneable, any thread) reads the truth and sets the wind or
//! a GPS failure; [`SoloServer::stop`] (or dropping it) stops and joins the thread.

use std::io::ErrorKind;
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::error::MessageReadError;
use mavlink::{MavHeader, MavlinkReader, write_v2_msg};

use super::config::SoloConfig;
use super::modes::FlightMode;
use super::onboard_piksi::OnboardPiksi;
use super::vehicle::{SimSolo, SoloTruth};
use super::wind::WindConfig;
use crate::sim::piksi::SimError;

/// How long the thread waits for a datagram before stepping the physics again.
const RECEIVE_WAIT: Duration = Duration::from_millis(1);
/// Datagrams taken per loop at most, so a flood cannot stall the physics.
const MAX_DATAGRAMS_PER_LOOP: usize = 64;
/// Frames decoded from one datagram at most.
const MAX_FRAMES_PER_DATAGRAM: usize = 64;

/// What the server has done so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SoloStats {
    pub datagrams_in: u64,
    pub frames_in: u64,
    /// Frames with a good CRC that did not parse (unknown enum values and the like).
    pub frames_rejected: u64,
    pub frames_out: u64,
    pub send_errors: u64,
    pub piksi_frames_out: u64,
}

struct Shared {
    sim: SimSolo,
    stats: SoloStats,
}

/// Run-time control of a running simulated Solo; clones share it.
#[derive(Clone)]
pub struct SoloControl {
    shared: Arc<Mutex<Shared>>,
}

impl SoloControl {
    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The ground truth now (ENU).
    pub fn truth(&self) -> SoloTruth {
        self.lock().sim.truth()
    }

    /// Seconds since the vehicle booted (simulated, kept to the wall clock).
    pub fn now_s(&self) -> f64 {
        self.lock().sim.now_s()
    }

    pub fn mode(&self) -> FlightMode {
        self.lock().sim.mode()
    }

    pub fn armed(&self) -> bool {
        self.lock().sim.armed()
    }

    pub fn set_wind(&self, wind: WindConfig) {
        self.lock().sim.set_wind(wind);
    }

    pub fn wind(&self) -> WindConfig {
        self.lock().sim.wind()
    }

    /// Lose (false) or regain the position estimate: a GPS failure.
    pub fn set_position_ok(&self, ok: bool) {
        self.lock().sim.set_position_ok(ok);
    }

    pub fn stats(&self) -> SoloStats {
        self.lock().stats
    }
}

/// A simulated Solo serving MAVLink over UDP from its own thread.
pub struct SoloServer {
    control: SoloControl,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    local_addr: SocketAddr,
    piksi_addr: Option<SocketAddr>,
}

fn loopback_any(like: &SocketAddr) -> SocketAddr {
    match like {
        SocketAddr::V4(_) => (Ipv4Addr::LOCALHOST, 0).into(),
        SocketAddr::V6(_) => (Ipv6Addr::LOCALHOST, 0).into(),
    }
}

impl SoloServer {
    /// Start thread `sim-solo` for the vehicle `config` describes. Refuses a GCS or Piksi
    /// target that is not loopback.
    pub fn spawn(config: SoloConfig) -> Result<Self, SimError> {
        let gcs = config.gcs_addr;
        if !gcs.ip().is_loopback() {
            return Err(SimError::NotLoopback(gcs));
        }
        let piksi = match &config.piksi {
            Some(p) => Some(OnboardPiksi::new(&config, p)?),
            None => None,
        };
        let piksi_addr = piksi.as_ref().and_then(OnboardPiksi::local_addr);
        let socket = UdpSocket::bind(loopback_any(&gcs))?;
        socket.set_read_timeout(Some(RECEIVE_WAIT))?;
        let local_addr = socket.local_addr()?;
        let link = Link {
            header: MavHeader {
                system_id: u32::from(config.system_id),
                component_id: config.component_id,
                sequence: 0,
            },
            socket,
            gcs,
            peer: None,
        };
        let control = SoloControl {
            shared: Arc::new(Mutex::new(Shared {
                sim: SimSolo::new(config),
                stats: SoloStats::default(),
            })),
        };
        let stop = Arc::new(AtomicBool::new(false));
        let thread = std::thread::Builder::new().name("sim-solo".into()).spawn({
            let control = control.clone();
            let stop = Arc::clone(&stop);
            move || run(&control, link, piksi, &stop)
        })?;
        Ok(Self {
            control,
            stop,
            thread: Some(thread),
            local_addr,
            piksi_addr,
        })
    }

    pub fn control(&self) -> SoloControl {
        self.control.clone()
    }

    /// The vehicle's address: send MAVLink here.
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Where the onboard Piksi's datagrams come from, if it has one.
    pub fn piksi_addr(&self) -> Option<SocketAddr> {
        self.piksi_addr
    }

    pub fn truth(&self) -> SoloTruth {
        self.control.truth()
    }

    pub fn set_wind(&self, wind: WindConfig) {
        self.control.set_wind(wind);
    }

    /// Stop the thread, join it, and say what it did.
    pub fn stop(mut self) -> SoloStats {
        self.halt();
        self.control.stats()
    }

    fn halt(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            // A panic in the thread has already been reported by the panic hook.
            let _ = thread.join();
        }
    }
}

impl Drop for SoloServer {
    fn drop(&mut self) {
        self.halt();
    }
}

/// The vehicle's end of the MAVLink link.
struct Link {
    header: MavHeader,
    socket: UdpSocket,
    gcs: SocketAddr,
    peer: Option<SocketAddr>,
}

impl Link {
    /// Send each message to the GCS and the last peer.
    fn send(&mut self, messages: &[MavMessage], stats: &mut SoloStats) {
        let mut bytes = Vec::with_capacity(300);
        for message in messages {
            bytes.clear();
            if write_v2_msg(&mut bytes, self.header, message).is_err() {
                stats.send_errors += 1;
                continue;
            }
            self.header.sequence = self.header.sequence.wrapping_add(1);
            let peer = self.peer.filter(|p| *p != self.gcs);
            for to in std::iter::once(self.gcs).chain(peer) {
                match self.socket.send_to(&bytes, to) {
                    Ok(_) => stats.frames_out += 1,
                    Err(_) => stats.send_errors += 1,
                }
            }
        }
    }
}

/// Every frame in one datagram, with a count of those that did not parse.
fn decode(datagram: &[u8]) -> (Vec<MavMessage>, u64) {
    let mut reader = MavlinkReader::new(datagram);
    let (mut messages, mut rejected) = (Vec::new(), 0);
    for _ in 0..MAX_FRAMES_PER_DATAGRAM {
        match reader.read_any_message::<MavMessage>() {
            Ok((_, message)) => messages.push(message),
            Err(MessageReadError::Parse(_)) => rejected += 1,
            Err(_) => break,
        }
    }
    (messages, rejected)
}

fn run(control: &SoloControl, mut link: Link, mut piksi: Option<OnboardPiksi>, stop: &AtomicBool) {
    let start = Instant::now();
    let mut buffer = vec![0u8; 65_536];
    while !stop.load(Ordering::Relaxed) {
        for _ in 0..MAX_DATAGRAMS_PER_LOOP {
            let (n, from) = match link.socket.recv_from(&mut buffer) {
                Ok(received) => received,
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => break,
                // E.g. ICMP "port unreachable" from a GCS not listening yet: keep serving.
                Err(_) => break,
            };
            let (messages, rejected) = decode(&buffer[..n]);
            let mut shared = control.lock();
            let Shared { sim, stats } = &mut *shared;
            stats.datagrams_in += 1;
            stats.frames_in += messages.len() as u64;
            stats.frames_rejected += rejected;
            if from.ip().is_loopback() {
                link.peer = Some(from);
            }
            for message in &messages {
                let replies = sim.handle(message);
                link.send(&replies, stats);
            }
        }
        let mut shared = control.lock();
        let Shared { sim, stats } = &mut *shared;
        let behind_s = start.elapsed().as_secs_f64() - sim.now_s();
        if behind_s > 0.0 {
            let out = sim.step(behind_s);
            link.send(&out, stats);
        }
        if let Some(piksi) = piksi.as_mut() {
            piksi.follow(&sim.truth());
            stats.piksi_frames_out = piksi.frames_sent;
        }
    }
}
