//! Streams of a simulated Piksi shaped as a firmware sends them (the order of an epoch's four
//! navigation messages; messages without a solution at `tow = 0`, as firmware 1.1.x sends
//! them), and what the tracker should make of each epoch, read off the stream itself: the
//! simulator sends an epoch's messages back to back, so each run of navigation messages is one
//! epoch. Shared by the epoch tests with `#[path]`.

#![allow(dead_code)]

use cinepilot::core::geometry::Vec3;
use cinepilot::sim::piksi::{
    EpochStyle, FixRequest, Motion, MotionScript, NavMessage, NoiseProfile, PiksiConfig, SimPiksi,
};
use cinepilot::tracking::{FixMode, GeodeticOrigin};
use sbp::Sbp;

pub const SENDER: u16 = 3131;

pub fn origin() -> GeodeticOrigin {
    GeodeticOrigin {
        lat_deg: 37.4275,
        lon_deg: -122.1697,
        height_m: 30.0,
    }
}

/// Every order of the four navigation messages (24).
pub fn every_order() -> Vec<[NavMessage; 4]> {
    let all = [
        NavMessage::GpsTime,
        NavMessage::PosLlh,
        NavMessage::VelNed,
        NavMessage::BaselineNed,
    ];
    let mut orders = Vec::new();
    for a in 0..4 {
        for b in (0..4).filter(|&b| b != a) {
            for c in (0..4).filter(|&c| c != a && c != b) {
                let d = 6 - a - b - c;
                orders.push([all[a], all[b], all[c], all[d]]);
            }
        }
    }
    orders
}

/// Fixed RTK, then single point from 1 s, fixed again from 2 s, no fix from 3 s, fixed from
/// 4 s (the forced modes of the simulator).
pub const SCHEDULE: [(f64, FixRequest); 4] = [
    (1.0, FixRequest::Spp),
    (2.0, FixRequest::Fixed),
    (3.0, FixRequest::NoFix),
    (4.0, FixRequest::Fixed),
];

/// The messages of a standing RTK receiver whose firmware sends `style`, fixed at first and
/// forced to each mode of `schedule` from its time on, over `duration_s`.
pub fn stream(style: EpochStyle, schedule: &[(f64, FixRequest)], duration_s: f64) -> Vec<Sbp> {
    let mut config = PiksiConfig::new(
        SENDER,
        NoiseProfile::rtk(),
        Motion::new(MotionScript::Standing, Vec3::new(2.0, 1.0, 0.0), 0.0),
        origin(),
        11,
    );
    config.epoch_style = style;
    let mut sim = SimPiksi::new(config);
    sim.set_fix(FixRequest::Fixed);
    let mut out = Vec::new();
    for (from_s, request) in schedule {
        out.extend(sim.advance_to(from_s - 1e-3));
        sim.set_fix(*request);
    }
    out.extend(sim.advance_to(duration_s));
    out.into_iter().map(|(_, m)| m).collect()
}

/// Messages as concatenated frames.
pub fn frames(messages: &[Sbp]) -> Vec<u8> {
    messages
        .iter()
        .flat_map(|m| sbp::to_vec(m).expect("encodes"))
        .collect()
}

/// One epoch of a stream, and what the tracker should publish for it.
#[derive(Clone, Debug, PartialEq)]
pub struct Expected {
    pub tow_ms: u32,
    /// The fix of its state, or `None` where it has no position message with its time (and
    /// publishes nothing).
    pub fix: Option<FixMode>,
    /// The index of its last message in the stream.
    pub last: usize,
    /// The index by which its state must be out: its own last message, unless a message without
    /// a solution comes before its first timed one (that message then looks like the previous
    /// epoch's last), when it is the next epoch's first timed message.
    pub due: usize,
}

/// `(time of week, flags)` of a navigation message.
fn nav(msg: &Sbp) -> Option<(u32, u8)> {
    match msg {
        Sbp::MsgGpsTime(m) => Some((m.tow, m.flags)),
        Sbp::MsgPosLlh(m) => Some((m.tow, m.flags)),
        Sbp::MsgVelNed(m) => Some((m.tow, m.flags)),
        Sbp::MsgBaselineNed(m) => Some((m.tow, m.flags)),
        _ => None,
    }
}

/// A message without a solution: `tow = 0`, `flags = 0`.
pub fn unsolved(msg: &Sbp) -> bool {
    nav(msg) == Some((0, 0))
}

/// The epochs of a simulated stream, each a run of navigation messages.
pub fn expected(messages: &[Sbp]) -> Vec<Expected> {
    let mut runs: Vec<Vec<usize>> = Vec::new();
    let mut in_run = false;
    for (i, m) in messages.iter().enumerate() {
        match (nav(m).is_some(), in_run) {
            (true, true) => runs.last_mut().expect("a run").push(i),
            (true, false) => runs.push(vec![i]),
            _ => {}
        }
        in_run = nav(m).is_some();
    }
    let first_timed = |run: &[usize]| run.iter().copied().find(|&i| !unsolved(&messages[i]));
    let mut out = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        let first = first_timed(run).expect("GPS_TIME always has its time");
        let tow_ms = nav(&messages[first]).expect("navigation").0;
        let position = run.iter().find_map(|&i| match &messages[i] {
            Sbp::MsgPosLlh(m) if !unsolved(&messages[i]) => Some(FixMode::of_pos_llh(m.flags)),
            _ => None,
        });
        let leads_unsolved = run
            .iter()
            .take_while(|&&i| i != first)
            .any(|&i| unsolved(&messages[i]));
        let last = *run.last().expect("non-empty");
        let due = if leads_unsolved {
            runs.get(k + 1)
                .and_then(|next| first_timed(next))
                .unwrap_or(messages.len())
        } else {
            last
        };
        out.push(Expected {
            tow_ms,
            fix: position,
            last,
            due,
        });
    }
    out
}
