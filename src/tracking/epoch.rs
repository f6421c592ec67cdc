//! Navigation epochs: a Piksi sends one solution per epoch as several messages sharing a time
//! of week (MSG_GPS_TIME, MSG_POS_LLH, MSG_VEL_NED, ..., MSG_BASELINE_NED last, as in the
//! recordings). This module gathers them and says when an epoch is complete: at its
//! MSG_BASELINE_NED once a position has arrived, or when a message of a later epoch arrives.

use sbp::Sbp;
use sbp::messages::navigation::{MsgBaselineNed, MsgPosLlh, MsgVelNed};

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

/// Gathers epochs from a stream of messages of one receiver.
#[derive(Debug, Default)]
pub struct EpochAssembler {
    pending: Option<Epoch>,
}

impl EpochAssembler {
    /// Take one message; returns the epochs it completed (at most two: the previous one, when
    /// this message starts a new epoch, and this one, when it closes it).
    pub fn push(&mut self, msg: &Sbp) -> Vec<Epoch> {
        let Some(tow_ms) = navigation_tow_ms(msg) else {
            return Vec::new();
        };
        let mut done = Vec::new();
        if self.pending.as_ref().is_some_and(|e| e.tow_ms != tow_ms) {
            done.extend(self.pending.take());
        }
        let epoch = self.pending.get_or_insert_with(|| Epoch {
            tow_ms,
            ..Epoch::default()
        });
        let mut closes = false;
        match msg {
            Sbp::MsgGpsTime(m) => epoch.week = Some(m.wn),
            Sbp::MsgPosLlh(m) => epoch.pos_llh = Some(m.clone()),
            Sbp::MsgVelNed(m) => epoch.vel_ned = Some(m.clone()),
            Sbp::MsgBaselineNed(m) => {
                epoch.baseline_ned = Some(m.clone());
                closes = epoch.pos_llh.is_some();
            }
            _ => {}
        }
        if closes {
            done.extend(self.pending.take());
        }
        done
    }

    /// The epoch still open at the end of a stream.
    pub fn finish(&mut self) -> Option<Epoch> {
        self.pending.take()
    }
}

/// The time of week of the navigation messages that make up an epoch.
fn navigation_tow_ms(msg: &Sbp) -> Option<u32> {
    match msg {
        Sbp::MsgGpsTime(m) => Some(m.tow),
        Sbp::MsgPosLlh(m) => Some(m.tow),
        Sbp::MsgVelNed(m) => Some(m.tow),
        Sbp::MsgBaselineNed(m) => Some(m.tow),
        _ => None,
    }
}

/// The SBP sender of a message, if it has one.
pub fn sender_of(msg: &Sbp) -> Option<u16> {
    use sbp::SbpMessage;
    msg.sender_id()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn llh(tow: u32) -> Sbp {
        Sbp::MsgPosLlh(MsgPosLlh {
            sender_id: Some(1),
            tow,
            lat: 0.0,
            lon: 0.0,
            height: 0.0,
            h_accuracy: 0,
            v_accuracy: 0,
            n_sats: 0,
            flags: 1,
        })
    }

    fn baseline(tow: u32) -> Sbp {
        Sbp::MsgBaselineNed(MsgBaselineNed {
            sender_id: Some(1),
            tow,
            n: 0,
            e: 0,
            d: 0,
            h_accuracy: 0,
            v_accuracy: 0,
            n_sats: 0,
            flags: 0,
        })
    }

    #[test]
    fn a_baseline_closes_its_epoch_and_a_new_time_closes_an_open_one() {
        let mut a = EpochAssembler::default();
        assert!(a.push(&llh(100)).is_empty());
        let done = a.push(&baseline(100));
        assert_eq!(done.len(), 1);
        assert!(done[0].pos_llh.is_some() && done[0].baseline_ned.is_some());
        // No baseline this time: the next epoch's first message closes it.
        assert!(a.push(&llh(200)).is_empty());
        let done = a.push(&llh(300));
        assert_eq!(done.len(), 1);
        assert_eq!(done[0].tow_ms, 200);
        assert_eq!(a.finish().map(|e| e.tow_ms), Some(300));
    }
}
