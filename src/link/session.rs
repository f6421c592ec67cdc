//! A live MAVLink session with one vehicle: the reader thread (framing, the `.tlog`, the vehicle
//! state, the link watchdog), the ground-station heartbeat at 1 Hz, commands retried until
//! acknowledged, mode changes confirmed by the heartbeat, parameters, and abort-and-hold. The
//! director's actions built on them (arming, take-off, ...) are in `actions`.
//!
//! Waiters (a command's acknowledgement, a mode, a parameter) are woken by the reader as each
//! batch of frames arrives, not by polling.
//!
//! Every frame in and out goes to the session's `.tlog`. Sends are never queued: any thread may
//! send at once through the shared socket, which is what lets abort-and-hold overtake a
//! setpoint stream.

use std::io;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use arc_swap::ArcSwap;
use crossbeam_channel::{Receiver, Sender};
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavParamType,
    MavResult, MavState, MavType, PARAM_REQUEST_READ_DATA, PARAM_SET_DATA,
};
use mavlink::{MavHeader, SigningData};

use crate::link::connection::{LinkUrl, Transport, is_timeout};
use crate::link::frame::{LinkStats, MavFramer, encode_v2};
use crate::link::setpoint::Target;
use crate::link::signing::{Signing, raw_of};
use crate::link::tlog::TlogWriter;
use crate::link::vehicle::{CopterMode, VehicleState};

/// Nothing from the autopilot (heartbeat or telemetry) for this long: the link is lost.
pub const LINK_LOST_AFTER: Duration = Duration::from_secs(2);
/// Reconnection back-off of a TCP link.
const RECONNECT_MIN: Duration = Duration::from_millis(100);
const RECONNECT_MAX: Duration = Duration::from_secs(2);
/// A command is re-sent this often until acknowledged.
pub(super) const RETRY_EVERY: Duration = Duration::from_millis(250);
/// Abort-and-hold re-sends the mode change this often until the heartbeat shows it.
const ABORT_RETRY_EVERY: Duration = Duration::from_millis(50);
/// Link events kept for a reader; later ones are dropped while it is full.
const EVENTS_KEPT: usize = 256;

/// How to open a session.
#[derive(Clone, Debug)]
pub struct SessionSettings {
    pub url: LinkUrl,
    /// The ground station's identity (MAVProxy and QGroundControl use 255).
    pub gcs_system_id: u8,
    pub gcs_component_id: u8,
    pub vehicle: Target,
    /// Where the session's `.tlog` goes (a new file named by the time); `None` records nothing.
    pub tlog_dir: Option<PathBuf>,
    /// The session's `.tlog` exactly (a session folder's `vehicle.tlog`); before `tlog_dir`.
    pub tlog_path: Option<PathBuf>,
    /// MAVLink 2 signing, when the vehicle has been given a key.
    pub signing: Option<Signing>,
}

impl SessionSettings {
    pub fn new(url: LinkUrl) -> Self {
        Self {
            url,
            gcs_system_id: 255,
            gcs_component_id: 190,
            vehicle: Target {
                system_id: 1,
                component_id: 1,
            },
            tlog_dir: None,
            tlog_path: None,
            signing: None,
        }
    }
}

/// What signing saw on the inbound path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SigningCounts {
    /// Frames whose signature verified.
    pub verified: u64,
    /// Unsigned frames while signing is on (dropped when it is required).
    pub unsigned: u64,
    /// Signed frames whose signature or timestamp failed (always dropped).
    pub rejected: u64,
}

/// What happened on the link, in order.
#[derive(Clone, Debug)]
pub enum LinkEvent {
    /// The first heartbeat, or the first after a loss.
    Connected,
    /// Nothing from the autopilot for [`LINK_LOST_AFTER`].
    Lost,
    ModeChanged {
        from: Option<CopterMode>,
        to: CopterMode,
    },
    StatusText(String),
    Ack {
        command: MavCmd,
        result: MavResult,
    },
}

/// Why a director action failed.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("cannot send to the vehicle: {0}")]
    Io(#[from] io::Error),
    #[error("{what}: no answer from the vehicle within {timeout_s:.1} s{}", said_suffix(.said))]
    Timeout {
        what: String,
        timeout_s: f64,
        /// The vehicle's warnings meanwhile (STATUSTEXT), if any.
        said: Vec<String>,
    },
    #[error("{what}: the vehicle refused ({result:?}){}", said_suffix(.said))]
    Refused {
        what: String,
        result: MavResult,
        /// Why, in the vehicle's words: the warnings (STATUSTEXT) sent with the refusal.
        said: Vec<String>,
    },
    /// The vehicle did not become armable in time.
    #[error("arming: the vehicle was not ready to arm after {waited_s:.0} s: {missing}")]
    NotReady { waited_s: f64, missing: String },
    /// Abort-and-hold came while the action was under way: it sends nothing more.
    #[error("{what}: stopped by abort-and-hold")]
    Held { what: String },
}

/// `": the vehicle said: a; b"`, or nothing.
fn said_suffix(said: &[String]) -> String {
    if said.is_empty() {
        String::new()
    } else {
        format!(": the vehicle said: {}", said.join("; "))
    }
}

/// How long a refusal waits for the vehicle's reasons when none came with it (ArduCopter
/// queues its STATUSTEXT beside the COMMAND_ACK, so it may follow it).
const REASONS_GRACE: Duration = Duration::from_millis(300);

struct Shared {
    settings: SessionSettings,
    transport: Transport,
    sequence: AtomicU8,
    tlog: Mutex<Option<TlogWriter>>,
    state: ArcSwap<VehicleState>,
    stats: ArcSwap<LinkStats>,
    stop: AtomicBool,
    events: Sender<LinkEvent>,
    started: Instant,
    signing: Option<SigningData>,
    signing_counts: ArcSwap<SigningCounts>,
    /// Counts the holds (BRAKE requests): a director action begun before the latest one sends
    /// nothing more, so no GUIDED, arming or take-off can follow a BRAKE onto the wire.
    holds: AtomicU64,
    /// Held while an action checks `holds` and sends, and while a hold counts itself.
    action_gate: Mutex<()>,
    /// Counts the reader's batches (and holds): waiters sleep on `news_arrived` until it moves.
    news: Mutex<u64>,
    news_arrived: Condvar,
}

impl Shared {
    /// Wake every waiter: the state changed, or a hold came.
    fn announce(&self) {
        *self.news.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.news_arrived.notify_all();
    }

    fn send(&self, message: &MavMessage) -> io::Result<()> {
        let header = MavHeader {
            system_id: u32::from(self.settings.gcs_system_id),
            component_id: self.settings.gcs_component_id,
            sequence: self.sequence.fetch_add(1, Ordering::Relaxed),
        };
        let bytes = match &self.signing {
            Some(signing) => {
                let mut raw = mavlink::MAVLinkV2MessageRaw::new();
                raw.serialize_message_for_signing(header, message);
                signing.sign_message(&mut raw);
                raw.raw_bytes().to_vec()
            }
            None => encode_v2(header, message),
        };
        self.transport.send(&bytes)?;
        self.record(&bytes);
        Ok(())
    }

    fn record(&self, bytes: &[u8]) {
        if let Some(tlog) = self.tlog.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            // A full disk must not stop the link; the count shows the loss.
            let _ = tlog.write_frame(bytes);
        }
    }
}

/// A running session.
pub struct Session {
    shared: Arc<Shared>,
    events: Receiver<LinkEvent>,
    threads: Vec<JoinHandle<()>>,
}

impl Session {
    /// Open the link, start the reader and the heartbeat.
    pub fn open(settings: SessionSettings) -> io::Result<Session> {
        let transport = settings.url.open()?;
        let tlog = match (&settings.tlog_path, &settings.tlog_dir) {
            (Some(path), _) => Some(TlogWriter::create(path)?),
            (None, Some(dir)) => Some(TlogWriter::create_in(dir)?),
            (None, None) => None,
        };
        // Bounded: an event nobody reads is dropped, never piled up for the whole session.
        let (sender, events) = crossbeam_channel::bounded(EVENTS_KEPT);
        let signing = settings.signing.as_ref().map(Signing::data);
        let shared = Arc::new(Shared {
            signing,
            signing_counts: ArcSwap::from_pointee(SigningCounts::default()),
            settings,
            transport,
            sequence: AtomicU8::new(0),
            tlog: Mutex::new(tlog),
            state: ArcSwap::from_pointee(VehicleState::default()),
            stats: ArcSwap::from_pointee(LinkStats::default()),
            stop: AtomicBool::new(false),
            events: sender,
            started: Instant::now(),
            holds: AtomicU64::new(0),
            action_gate: Mutex::new(()),
            news: Mutex::new(0),
            news_arrived: Condvar::new(),
        });
        let reader = {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("link-reader".into())
                .spawn(move || read_loop(&shared))?
        };
        let heartbeat = {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("link-heartbeat".into())
                .spawn(move || heartbeat_loop(&shared))?
        };
        Ok(Session {
            shared,
            events,
            threads: vec![reader, heartbeat],
        })
    }

    /// The latest vehicle state (wait-free).
    pub fn state(&self) -> Arc<VehicleState> {
        self.shared.state.load_full()
    }

    pub fn stats(&self) -> Arc<LinkStats> {
        self.shared.stats.load_full()
    }

    pub fn signing_counts(&self) -> SigningCounts {
        **self.shared.signing_counts.load()
    }

    pub fn events(&self) -> &Receiver<LinkEvent> {
        &self.events
    }

    /// The `.tlog` being written, if any.
    pub fn tlog_path(&self) -> Option<PathBuf> {
        let tlog = self.shared.tlog.lock().unwrap_or_else(|e| e.into_inner());
        tlog.as_ref().map(|t| t.path().to_owned())
    }

    /// The link's local address (for a `udpin:127.0.0.1:0` link, the port it got).
    pub fn local_addr(&self) -> Option<std::net::SocketAddr> {
        self.shared.transport.local_addr()
    }

    pub fn vehicle(&self) -> Target {
        self.shared.settings.vehicle
    }

    /// Milliseconds since the session started (setpoints' `time_boot_ms`).
    pub fn uptime_ms(&self) -> u32 {
        self.shared.started.elapsed().as_millis() as u32
    }

    /// Send a message now.
    pub fn send(&self, message: &MavMessage) -> io::Result<()> {
        self.shared.send(message)
    }

    /// Wait until the vehicle's heartbeat has been heard.
    pub fn wait_for_heartbeat(&self, timeout: Duration) -> Result<(), LinkError> {
        self.wait_until(None, "waiting for the vehicle's heartbeat", timeout, || {
            self.state().heartbeat.is_some()
        })
    }

    /// Sleep until the reader brings news (or a hold comes), at most `timeout`.
    pub fn wait_for_news(&self, timeout: Duration) {
        let seen = self.shared.news.lock().unwrap_or_else(|e| e.into_inner());
        let start = *seen;
        let _ = self
            .shared
            .news_arrived
            .wait_timeout_while(seen, timeout, |n| *n == start);
    }

    /// The vehicle's warnings since `since`; when there are none, what comes within
    /// [`REASONS_GRACE`].
    fn reasons_since(&self, since: Instant) -> Vec<String> {
        let until = Instant::now() + REASONS_GRACE;
        loop {
            let said = self.state().warnings_since(since);
            let now = Instant::now();
            if !said.is_empty() || now >= until {
                return said;
            }
            self.wait_for_news(until - now);
        }
    }

    /// The holds so far: an action remembers it when it begins.
    pub(crate) fn holds(&self) -> u64 {
        self.shared.holds.load(Ordering::SeqCst)
    }

    /// An action begun at `epoch` goes on only while no hold has come since.
    pub(super) fn still_wanted(&self, epoch: Option<u64>, what: &str) -> Result<(), LinkError> {
        match epoch {
            Some(e) if e != self.holds() => Err(LinkError::Held {
                what: what.to_string(),
            }),
            _ => Ok(()),
        }
    }

    /// Send for an action begun at `epoch` (`None`: whatever holds came), unless a hold came
    /// since: checked and sent under the gate a hold counts itself under.
    pub(crate) fn send_for(
        &self,
        epoch: Option<u64>,
        what: &str,
        message: &MavMessage,
    ) -> Result<(), LinkError> {
        let _gate = self
            .shared
            .action_gate
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        self.still_wanted(epoch, what)?;
        Ok(self.shared.send(message)?)
    }

    pub(super) fn wait_until(
        &self,
        epoch: Option<u64>,
        what: &str,
        timeout: Duration,
        mut done: impl FnMut() -> bool,
    ) -> Result<(), LinkError> {
        let started = Instant::now();
        let until = started + timeout;
        while Instant::now() < until {
            self.still_wanted(epoch, what)?;
            if done() {
                return Ok(());
            }
            self.wait_for_news(until.saturating_duration_since(Instant::now()));
        }
        Err(LinkError::Timeout {
            what: what.to_string(),
            timeout_s: timeout.as_secs_f64(),
            said: self.state().warnings_since(started),
        })
    }

    /// A COMMAND_LONG to the vehicle.
    pub(crate) fn command_message(
        &self,
        command: MavCmd,
        params: [f32; 7],
        confirmation: u8,
    ) -> MavMessage {
        let target = self.vehicle();
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            param5: params[4],
            param6: params[5],
            param7: params[6],
            command,
            target_system: target.system_id,
            target_component: target.component_id,
            confirmation,
        })
    }

    /// Send a COMMAND_LONG, re-sent until its COMMAND_ACK arrives; the vehicle's answer. A
    /// hold (abort-and-hold) while it is under way ends it.
    pub fn command(
        &self,
        what: &str,
        command: MavCmd,
        params: [f32; 7],
        timeout: Duration,
    ) -> Result<(), LinkError> {
        self.command_for(self.holds(), what, command, params, timeout)
    }

    pub(super) fn command_for(
        &self,
        epoch: u64,
        what: &str,
        command: MavCmd,
        params: [f32; 7],
        timeout: Duration,
    ) -> Result<(), LinkError> {
        let sent_at = Instant::now();
        let until = sent_at + timeout;
        let mut confirmation = 0u8;
        while Instant::now() < until {
            self.send_for(
                Some(epoch),
                what,
                &self.command_message(command, params, confirmation),
            )?;
            confirmation = confirmation.saturating_add(1);
            let retry_at = Instant::now() + RETRY_EVERY;
            while Instant::now() < retry_at.min(until) {
                self.still_wanted(Some(epoch), what)?;
                if let Some(ack) = self.state().last_ack
                    && ack.at >= sent_at
                    && ack.value.command == command
                {
                    return match ack.value.result {
                        MavResult::MAV_RESULT_ACCEPTED | MavResult::MAV_RESULT_IN_PROGRESS => {
                            Ok(())
                        }
                        result => Err(LinkError::Refused {
                            what: what.to_string(),
                            result,
                            said: self.reasons_since(sent_at),
                        }),
                    };
                }
                self.wait_for_news(
                    retry_at
                        .min(until)
                        .saturating_duration_since(Instant::now()),
                );
            }
        }
        Err(LinkError::Timeout {
            what: what.to_string(),
            timeout_s: timeout.as_secs_f64(),
            said: self.state().warnings_since(sent_at),
        })
    }

    /// Change the flight mode, re-sent until the heartbeat shows it; how long that took.
    pub fn set_mode(&self, mode: CopterMode, timeout: Duration) -> Result<Duration, LinkError> {
        self.mode_until_confirmed(Some(self.holds()), mode, timeout, RETRY_EVERY)
    }

    /// The mode change for an action begun at `epoch` (`None`: the hold itself, which no
    /// later hold ends).
    pub(super) fn mode_until_confirmed(
        &self,
        epoch: Option<u64>,
        mode: CopterMode,
        timeout: Duration,
        every: Duration,
    ) -> Result<Duration, LinkError> {
        let started = Instant::now();
        let until = started + timeout;
        let what = format!("switching to {mode:?}");
        while Instant::now() < until {
            // MAV_CMD_DO_SET_MODE, param1 = custom mode enabled, param2 = the ArduCopter mode
            // (the SET_MODE message is deprecated in MAVLink).
            self.send_for(
                epoch,
                &what,
                &self.command_message(
                    MavCmd::MAV_CMD_DO_SET_MODE,
                    [1.0, mode.custom() as f32, 0.0, 0.0, 0.0, 0.0, 0.0],
                    0,
                ),
            )?;
            let retry_at = Instant::now() + every;
            while Instant::now() < retry_at.min(until) {
                self.still_wanted(epoch, &what)?;
                if let Some(h) = self.state().heartbeat
                    && h.at >= started
                    && h.value.mode == mode
                {
                    return Ok(started.elapsed());
                }
                self.wait_for_news(
                    retry_at
                        .min(until)
                        .saturating_duration_since(Instant::now()),
                );
            }
        }
        Err(LinkError::Timeout {
            what,
            timeout_s: timeout.as_secs_f64(),
            said: self.state().warnings_since(started),
        })
    }

    /// Abort-and-hold's vehicle half: BRAKE, re-sent until the heartbeat confirms it. Every
    /// action under way (a streaming transition, a mode change, arming, a take-off, a command)
    /// stops sending first, so nothing it sends can follow the BRAKE. Returns the time to the
    /// confirmation.
    pub fn brake(&self, timeout: Duration) -> Result<Duration, LinkError> {
        {
            let _gate = self
                .shared
                .action_gate
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            self.shared.holds.fetch_add(1, Ordering::SeqCst);
        }
        self.shared.announce();
        self.mode_until_confirmed(None, CopterMode::Brake, timeout, ABORT_RETRY_EVERY)
    }

    /// Read a parameter (PARAM_REQUEST_READ by name, re-sent until its PARAM_VALUE arrives).
    pub fn read_param(&self, name: &str, timeout: Duration) -> Result<f32, LinkError> {
        let target = self.vehicle();
        let request = MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: -1,
            target_system: target.system_id,
            target_component: target.component_id,
            param_id: param_id(name).into(),
        });
        self.param_until(&format!("reading {name}"), name, &request, timeout, |_| {
            true
        })
    }

    /// Set a parameter, confirmed by its PARAM_VALUE.
    pub fn set_param(&self, name: &str, value: f32, timeout: Duration) -> Result<(), LinkError> {
        let target = self.vehicle();
        let request = MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: target.system_id,
            target_component: target.component_id,
            param_id: param_id(name).into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        });
        let what = format!("setting {name} to {value}");
        self.param_until(&what, name, &request, timeout, |v| {
            (v - value).abs() <= 1e-6 * value.abs().max(1.0)
        })
        .map(|_| ())
    }

    /// Send `request`, re-sent until a PARAM_VALUE of `name` that `accept`s arrives: its value.
    fn param_until(
        &self,
        what: &str,
        name: &str,
        request: &MavMessage,
        timeout: Duration,
        accept: impl Fn(f32) -> bool,
    ) -> Result<f32, LinkError> {
        let started = Instant::now();
        let until = started + timeout;
        while Instant::now() < until {
            self.send(request)?;
            let retry_at = Instant::now() + RETRY_EVERY;
            while Instant::now() < retry_at.min(until) {
                if let Some(p) = &self.state().last_param
                    && p.at >= started
                    && p.value.0 == name
                    && accept(p.value.1)
                {
                    return Ok(p.value.1);
                }
                self.wait_for_news(
                    retry_at
                        .min(until)
                        .saturating_duration_since(Instant::now()),
                );
            }
        }
        Err(LinkError::Timeout {
            what: what.to_string(),
            timeout_s: timeout.as_secs_f64(),
            said: self.state().warnings_since(started),
        })
    }

    /// Write what the `.tlog` holds to disk now (as before an exit that runs no destructors).
    pub fn flush_tlog(&self) {
        if let Some(tlog) = self
            .shared
            .tlog
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .as_mut()
        {
            let _ = tlog.flush();
        }
    }

    /// Stop the threads and flush the `.tlog`.
    pub fn close(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        self.flush_tlog();
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.close();
    }
}

fn read_loop(shared: &Shared) {
    let mut framer = MavFramer::new();
    let mut buffer = vec![0u8; 4096];
    let mut lost = true;
    let vehicle = shared.settings.vehicle;
    let mut retry_in = RECONNECT_MIN;
    while !shared.stop.load(Ordering::SeqCst) {
        let dropped = match shared.transport.recv(&mut buffer) {
            Ok(0) => shared.transport.is_stream(),
            Ok(n) if shared.transport.is_datagram() => {
                framer.push_datagram(&buffer[..n]);
                false
            }
            Ok(n) => {
                framer.push(&buffer[..n]);
                false
            }
            Err(e) if is_timeout(&e) => false,
            Err(_) => true,
        };
        if dropped {
            // A TCP link that closed is reopened with back-off (0.1 s doubling to 2 s); the
            // watchdog shows the loss meanwhile.
            std::thread::sleep(retry_in);
            if shared.transport.reconnect(&shared.settings.url).is_ok() {
                retry_in = RECONNECT_MIN;
                // Half a frame from the old connection must not join the new one's bytes.
                let stats = std::mem::take(&mut framer.stats);
                framer = MavFramer::new();
                framer.stats = stats;
            } else {
                retry_in = (retry_in * 2).min(RECONNECT_MAX);
            }
        }
        let mut changed = false;
        let mut state = (*shared.state.load_full()).clone();
        while let Some(frame) = framer.next_frame() {
            shared.record(&frame.bytes);
            if !signature_accepted(shared, &frame) {
                continue;
            }
            let from_vehicle = frame.header.system_id == u32::from(vehicle.system_id);
            // Only the autopilot's heartbeat says the mode and arming: a gimbal's or a
            // companion computer's (custom_mode 0) must not overwrite them, nor keep the
            // link alive once the autopilot has gone quiet.
            let other_heartbeat = matches!(frame.message, MavMessage::HEARTBEAT(_))
                && frame.header.component_id != vehicle.component_id;
            if !from_vehicle || other_heartbeat {
                continue;
            }
            let before = state.mode();
            let now = Instant::now();
            state.update(&frame.message, now);
            if frame.header.component_id == vehicle.component_id {
                state.heard_at = Some(now);
            }
            changed = true;
            match &frame.message {
                MavMessage::HEARTBEAT(_) => {
                    if lost {
                        lost = false;
                        let _ = shared.events.try_send(LinkEvent::Connected);
                    }
                    if let Some(to) = state.mode()
                        && before != Some(to)
                    {
                        let _ = shared
                            .events
                            .try_send(LinkEvent::ModeChanged { from: before, to });
                    }
                }
                MavMessage::STATUSTEXT(_) => {
                    if let Some(t) = state.status_texts.last() {
                        let _ = shared
                            .events
                            .try_send(LinkEvent::StatusText(t.value.text.clone()));
                    }
                }
                MavMessage::COMMAND_ACK(a) => {
                    let _ = shared.events.try_send(LinkEvent::Ack {
                        command: a.command,
                        result: a.result,
                    });
                }
                _ => {}
            }
        }
        if changed {
            shared.state.store(Arc::new(state));
            shared.announce();
        }
        shared.stats.store(Arc::new(framer.stats.clone()));
        let silent = shared.state.load().heard_at.map(|at| at.elapsed());
        if !lost && silent.is_some_and(|a| a > LINK_LOST_AFTER) {
            lost = true;
            let _ = shared.events.try_send(LinkEvent::Lost);
        }
    }
}

/// A parameter's name as MAVLink's 16-byte, zero-padded id.
fn param_id(name: &str) -> [u8; 16] {
    let mut id = [0u8; 16];
    let n = name.len().min(16);
    id[..n].copy_from_slice(&name.as_bytes()[..n]);
    id
}

/// Whether a frame passes the signing policy (always, when signing is off).
fn signature_accepted(shared: &Shared, frame: &crate::link::frame::Frame) -> bool {
    let Some(signing) = &shared.signing else {
        return true;
    };
    let mut counts = **shared.signing_counts.load();
    let accepted = if frame.signed {
        let ok = signing.verify_signature(&raw_of(&frame.bytes));
        if ok {
            counts.verified += 1;
        } else {
            counts.rejected += 1;
        }
        ok
    } else {
        counts.unsigned += 1;
        !shared
            .settings
            .signing
            .as_ref()
            .is_some_and(|s| s.require_signed)
    };
    shared.signing_counts.store(Arc::new(counts));
    accepted
}

fn heartbeat_loop(shared: &Shared) {
    let heartbeat = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    });
    let mut next = Instant::now();
    while !shared.stop.load(Ordering::SeqCst) {
        if Instant::now() >= next {
            // A udpin link cannot send before the vehicle has been heard: not an error.
            let _ = shared.send(&heartbeat);
            if let Some(tlog) = shared
                .tlog
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .as_mut()
            {
                let _ = tlog.tick();
            }
            next += Duration::from_secs(1);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
