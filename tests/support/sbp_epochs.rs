//! Hand-built SBP navigation epochs (MSG_GPS_TIME, MSG_POS_LLH, MSG_VEL_NED, MSG_BASELINE_NED,
//! in a Piksi's order) as framed bytes, for tests that need a stream without the simulator.

#![allow(dead_code)]

use sbp::Sbp;
use sbp::messages::navigation::{MsgBaselineNed, MsgGpsTime, MsgPosLlh, MsgVelNed};

pub const SENDER: u16 = 4242;
/// Where the hand-built receiver stands (WGS84 degrees and metres).
pub const LAT_DEG: f64 = 37.4275;
pub const LON_DEG: f64 = -122.1697;
pub const HEIGHT_M: f64 = 30.0;

/// The messages of one fixed-RTK epoch at `tow_ms`, standing at the base station plus
/// `north_mm` north.
pub fn epoch(tow_ms: u32, north_mm: i32) -> Vec<Sbp> {
    epoch_in_mode(tow_ms, north_mm, 4)
}

/// An epoch whose MSG_POS_LLH has fix mode `llh_mode` (1 SPP, 3 float, 4 fixed, ...); the
/// baseline is valid in the RTK modes only.
pub fn epoch_in_mode(tow_ms: u32, north_mm: i32, llh_mode: u8) -> Vec<Sbp> {
    let baseline_flags = if matches!(llh_mode, 3 | 4) {
        llh_mode
    } else {
        0
    };
    let sender_id = Some(SENDER);
    vec![
        Sbp::MsgGpsTime(MsgGpsTime {
            sender_id,
            wn: 2300,
            tow: tow_ms,
            ns_residual: 0,
            flags: 1,
        }),
        Sbp::MsgPosLlh(MsgPosLlh {
            sender_id,
            tow: tow_ms,
            lat: LAT_DEG + f64::from(north_mm) / 1000.0 / 111_000.0,
            lon: LON_DEG,
            height: HEIGHT_M,
            h_accuracy: 10,
            v_accuracy: 20,
            n_sats: 14,
            flags: llh_mode,
        }),
        Sbp::MsgVelNed(MsgVelNed {
            sender_id,
            tow: tow_ms,
            n: 0,
            e: 0,
            d: 0,
            h_accuracy: 20,
            v_accuracy: 30,
            n_sats: 14,
            flags: 1,
        }),
        Sbp::MsgBaselineNed(MsgBaselineNed {
            sender_id,
            tow: tow_ms,
            n: north_mm,
            e: 0,
            d: 0,
            h_accuracy: 10,
            v_accuracy: 20,
            n_sats: 14,
            flags: baseline_flags,
        }),
    ]
}

/// The frames of `epoch(tow_ms, north_mm)`, concatenated.
pub fn epoch_bytes(tow_ms: u32, north_mm: i32) -> Vec<u8> {
    frames(&epoch(tow_ms, north_mm))
}

/// Messages as concatenated frames.
pub fn frames(messages: &[Sbp]) -> Vec<u8> {
    messages
        .iter()
        .flat_map(|m| sbp::to_vec(m).expect("encodes"))
        .collect()
}
