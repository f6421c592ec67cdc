//! Navigation epochs (DESIGN section 8): a Piksi sends one solution per epoch as several messages
//! sharing a GPS time of week (MSG_GPS_TIME, MSG_POS_LLH, MSG_VEL_NED, MSG_BASELINE_NED), in an
//! order that depends on its firmware. This module gathers them and says when an epoch is
//! complete, whatever that order.
//!
//! When an epoch closes (chosen for a live tracker, where every epoch held back is latency):
//! - as soon as every navigation message type this receiver sends in an epoch has arrived, in
//!   any order: no latency. The set waited for starts as all four (what a Piksi sends by
//!   default) and is learnt from the epochs that carry a position: a type missing from
//!   [`FORGET_AFTER_EPOCHS`] such epochs in a row is no longer waited for, and one that arrives
//!   again is waited for again;
//! - otherwise when a message of a later epoch arrives: one epoch of latency (100 ms at 10 Hz);
//! - otherwise when the caller closes it ([`EpochAssembler::finish`]): at the end of a stream, or
//!   when a live source has fallen silent (the tracking service, after a short silence).
//!
//! Closing on one message type instead (as this module once did, on MSG_BASELINE_NED) splits
//! the epoch of a receiver that sends anything after that message.
//!
//! Messages without a solution: firmware 1.1.x sends MSG_BASELINE_NED and MSG_VEL_NED with
//! `tow = 0` and `flags = 0` in epochs without RTK. Such a message carries no time and nothing
//! to use: it never starts or splits an epoch; it only counts as its type's arrival in the epoch
//! that is open, so that epoch need not wait for it.
//!
//! Late messages: a message whose time of week is that of an epoch already closed (or up to
//! [`LATE_WINDOW_MS`] behind the latest one) is dropped and counted. An epoch is never opened
//! twice, so epochs come out in time order, each once.

use sbp::Sbp;
use sbp::messages::navigation::{MsgBaselineNed, MsgPosLlh, MsgVelNed};

/// A message type no longer arrives in an epoch: it stops being waited for after this many
/// epochs with a position in a row (a second at 10 Hz).
pub const FORGET_AFTER_EPOCHS: u32 = 10;
/// A message up to this far behind the latest closed epoch is late, milliseconds; one further
/// behind starts an epoch (a receiver's clock set anew), which the tracker then orders.
pub const LATE_WINDOW_MS: i64 = 60_000;
/// Milliseconds in a GPS week: times of week wrap here.
const WEEK_MS: i64 = 604_800_000;

/// The navigation messages of one time of week.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Epoch {
    /// GPS time of week, milliseconds.
    pub tow_ms: u32,
    /// GPS week number, when an MSG_GPS_TIME of this epoch was seen.
    pub week: Option<u16>,
    pub pos_llh: Option<MsgPosLlh>,
    pub vel_ned: Option<MsgVelNed>,
    pub baseline_ned: Option<MsgBaselineNed>,
}

impl Epoch {
    /// Whether the epoch holds a position message with its time (MSG_POS_LLH or
    /// MSG_BASELINE_NED, whatever its fix): only such an epoch is a solution to publish.
    pub fn has_position(&self) -> bool {
        self.pos_llh.is_some() || self.baseline_ned.is_some()
    }
}

/// What the assembler saw besides complete epochs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct EpochCounts {
    pub epochs: u64,
    /// Messages with `tow = 0` and `flags = 0` (no solution).
    pub no_solution: u64,
    /// Messages of an epoch already closed, dropped.
    pub late: u64,
}

/// The four navigation message types, as bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Kinds(u8);

const KINDS: usize = 4;

impl Kinds {
    const ALL: Kinds = Kinds(0b1111);

    fn insert(&mut self, kind: usize) {
        self.0 |= 1 << kind;
    }

    fn remove(&mut self, kind: usize) {
        self.0 &= !(1 << kind);
    }

    fn contains(self, kind: usize) -> bool {
        self.0 & (1 << kind) != 0
    }

    fn covers(self, other: Kinds) -> bool {
        self.0 & other.0 == other.0
    }
}

/// The epoch being gathered, and which types have arrived in it.
#[derive(Debug)]
struct Open {
    epoch: Epoch,
    arrived: Kinds,
}

/// Gathers epochs from a stream of messages of one receiver.
#[derive(Debug)]
pub struct EpochAssembler {
    open: Option<Open>,
    last_closed_tow_ms: Option<u32>,
    /// The types waited for before an epoch closes.
    expected: Kinds,
    /// Per type, the epochs with a position in a row that lacked it.
    missing_runs: [u32; KINDS],
    pub counts: EpochCounts,
}

impl Default for EpochAssembler {
    fn default() -> Self {
        Self {
            open: None,
            last_closed_tow_ms: None,
            expected: Kinds::ALL,
            missing_runs: [0; KINDS],
            counts: EpochCounts::default(),
        }
    }
}

impl EpochAssembler {
    /// Take one message; returns the epochs it completed (at most two: the open one, when this
    /// message is of a later epoch, and this message's own, when it completes it).
    pub fn push(&mut self, msg: &Sbp) -> Vec<Epoch> {
        let Some((kind, tow_ms, flags)) = navigation(msg) else {
            return Vec::new();
        };
        if tow_ms == 0 && flags == 0 {
            self.counts.no_solution += 1;
            let Some(open) = self.open.as_mut() else {
                return Vec::new();
            };
            open.arrived.insert(kind);
            return self.close_if_complete().into_iter().collect();
        }
        if self.is_late(tow_ms) {
            self.counts.late += 1;
            if self.last_closed_tow_ms == Some(tow_ms) {
                // The receiver sends this type after all: wait for it from now on.
                self.expected.insert(kind);
                self.missing_runs[kind] = 0;
            }
            return Vec::new();
        }
        let mut done = Vec::new();
        if self.open.as_ref().is_some_and(|o| o.epoch.tow_ms != tow_ms) {
            done.extend(self.close());
        }
        let open = self.open.get_or_insert_with(|| Open {
            epoch: Epoch {
                tow_ms,
                ..Epoch::default()
            },
            arrived: Kinds::default(),
        });
        open.arrived.insert(kind);
        match msg {
            Sbp::MsgGpsTime(m) => open.epoch.week = Some(m.wn),
            Sbp::MsgPosLlh(m) => open.epoch.pos_llh = Some(m.clone()),
            Sbp::MsgVelNed(m) => open.epoch.vel_ned = Some(m.clone()),
            Sbp::MsgBaselineNed(m) => open.epoch.baseline_ned = Some(m.clone()),
            _ => {}
        }
        done.extend(self.close_if_complete());
        done
    }

    /// Whether an epoch is being gathered.
    pub fn is_open(&self) -> bool {
        self.open.is_some()
    }

    /// Close the open epoch now: the stream ended, or the source fell silent.
    pub fn finish(&mut self) -> Option<Epoch> {
        self.close()
    }

    /// At or up to [`LATE_WINDOW_MS`] behind the latest closed epoch, or behind the open one.
    fn is_late(&self, tow_ms: u32) -> bool {
        let behind = |reference: u32| {
            (i64::from(reference) - i64::from(tow_ms)).rem_euclid(WEEK_MS) < LATE_WINDOW_MS
        };
        self.last_closed_tow_ms.is_some_and(behind)
            || self
                .open
                .as_ref()
                .is_some_and(|o| o.epoch.tow_ms != tow_ms && behind(o.epoch.tow_ms))
    }

    fn close_if_complete(&mut self) -> Option<Epoch> {
        let complete = self
            .open
            .as_ref()
            .is_some_and(|o| self.expected != Kinds::default() && o.arrived.covers(self.expected));
        if complete { self.close() } else { None }
    }

    fn close(&mut self) -> Option<Epoch> {
        let Open { epoch, arrived } = self.open.take()?;
        if epoch.has_position() {
            for kind in 0..KINDS {
                if arrived.contains(kind) {
                    self.missing_runs[kind] = 0;
                    self.expected.insert(kind);
                } else {
                    self.missing_runs[kind] += 1;
                    if self.missing_runs[kind] >= FORGET_AFTER_EPOCHS {
                        self.expected.remove(kind);
                    }
                }
            }
        }
        self.last_closed_tow_ms = Some(epoch.tow_ms);
        self.counts.epochs += 1;
        Some(epoch)
    }
}

/// The type (as a bit index), time of week and flags of the navigation messages that make up
/// an epoch.
fn navigation(msg: &Sbp) -> Option<(usize, u32, u8)> {
    match msg {
        Sbp::MsgGpsTime(m) => Some((0, m.tow, m.flags)),
        Sbp::MsgPosLlh(m) => Some((1, m.tow, m.flags)),
        Sbp::MsgVelNed(m) => Some((2, m.tow, m.flags)),
        Sbp::MsgBaselineNed(m) => Some((3, m.tow, m.flags)),
        _ => None,
    }
}

/// Whether a message takes part in epochs (a navigation message).
pub fn is_navigation(msg: &Sbp) -> bool {
    navigation(msg).is_some()
}

/// The SBP sender of a message, if it has one.
pub fn sender_of(msg: &Sbp) -> Option<u16> {
    use sbp::SbpMessage;
    msg.sender_id()
}
