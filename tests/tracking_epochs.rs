//! Epoch assembly through the tracker, on streams shaped as firmware sends them (issue 14,
//! point 3): every order of an epoch's four navigation messages, with and without the messages
//! firmware 1.1.x sends without a solution (`tow = 0`, `flags = 0`), across fixed, single-point
//! and no-fix stretches. Each epoch with a position gives one state, in time order, with the
//! fix the receiver reported (no phantom `invalid` state, no flapping), as soon as its messages
//! are in; an epoch of MSG_GPS_TIME alone gives none; late messages are dropped. And the
//! assembler alone: a type the receiver stops sending is forgotten, one that comes back is
//! waited for again, and times of week wrap at the end of the week.

#[path = "support/firmware_streams.rs"]
mod firmware_streams;
#[path = "support/sbp_epochs.rs"]
mod sbp_epochs;

use cinepilot::sim::piksi::EpochStyle;
use cinepilot::tracking::epoch::{EpochAssembler, FORGET_AFTER_EPOCHS};
use cinepilot::tracking::{FixMode, TrackedState, Tracker, TrackerSettings};
use firmware_streams::{SCHEDULE, every_order, expected, stream, unsolved};
use sbp::Sbp;

/// Feed every message; each state with the index of the message that brought it out (the
/// stream's length for the one the end of the stream closes).
fn run(messages: &[Sbp]) -> (Vec<(usize, TrackedState)>, Tracker) {
    let mut tracker = Tracker::new(TrackerSettings::named("Ana"));
    let mut states = Vec::new();
    for (i, m) in messages.iter().enumerate() {
        states.extend(tracker.ingest(m).into_iter().map(|s| (i, s)));
    }
    states.extend(tracker.finish().map(|s| (messages.len(), s)));
    (states, tracker)
}

fn tow_ms(state: &TrackedState) -> u32 {
    (state.t_s * 1000.0).round() as u32
}

#[test]
fn every_order_with_and_without_unsolved_messages_gives_each_epoch_once_in_time() {
    let mut checked = 0;
    for unsolved_at_tow_zero in [false, true] {
        for order in every_order() {
            let style = EpochStyle {
                order,
                unsolved_at_tow_zero,
            };
            let messages = stream(style, &SCHEDULE, 5.0);
            let epochs = expected(&messages);
            assert_eq!(epochs.len(), 51, "{style:?}");
            // Firmware 1.1.x: baseline and velocity in the single-point second, and all three
            // in the no-fix second, at tow 0.
            let at_tow_zero = messages.iter().filter(|m| unsolved(m)).count();
            assert_eq!(at_tow_zero, if unsolved_at_tow_zero { 50 } else { 0 });
            let published: Vec<_> = epochs.iter().filter(|e| e.fix.is_some()).collect();
            let (states, tracker) = run(&messages);
            let what = format!("{style:?}");
            assert_eq!(states.len(), published.len(), "{what}");
            for ((at, state), epoch) in states.iter().zip(&published) {
                assert_eq!(tow_ms(state), epoch.tow_ms, "{what}");
                assert_eq!(Some(state.fix), epoch.fix, "{what}: {state:?}");
                // Out with its own last message, or the next epoch's first where a message
                // without a solution leads this one's.
                assert!(
                    *at <= epoch.due,
                    "{what}: epoch {} out at message {at}, due by {}",
                    epoch.tow_ms,
                    epoch.due
                );
            }
            // Monotone: 100 ms steps, never backwards, never twice.
            assert!(states.windows(2).all(|w| w[1].1.t_s > w[0].1.t_s), "{what}");
            assert_eq!(tracker.counts.out_of_order, 0, "{what}");
            assert_eq!(tracker.epoch_counts().late, 0, "{what}");
            // The fix changes only where the receiver's did: fixed, spp, fixed, (no fix), fixed.
            let mut fixes: Vec<FixMode> = states.iter().map(|(_, s)| s.fix).collect();
            fixes.dedup();
            let mut wanted = vec![FixMode::Fixed, FixMode::Spp, FixMode::Fixed];
            if !unsolved_at_tow_zero {
                // A Piksi Multi keeps sending its position message, flagged invalid.
                wanted.push(FixMode::Invalid);
            }
            wanted.push(FixMode::Fixed);
            wanted.dedup();
            assert_eq!(fixes, wanted, "{what}");
            checked += 1;
        }
    }
    assert_eq!(checked, 48);
}

#[test]
fn firmware_1_1_without_a_fix_sends_gps_time_alone_and_publishes_nothing() {
    let messages = stream(EpochStyle::FIRMWARE_1_1, &SCHEDULE, 5.0);
    let epochs = expected(&messages);
    // The no-fix second: ten epochs with nothing but a timed MSG_GPS_TIME.
    let silent: Vec<_> = epochs.iter().filter(|e| e.fix.is_none()).collect();
    assert_eq!(silent.len(), 10);
    let (states, _) = run(&messages);
    assert_eq!(states.len(), epochs.len() - 10);
    assert!(states.iter().all(|(_, s)| s.fix != FixMode::Invalid));
    for epoch in silent {
        assert!(states.iter().all(|(_, s)| tow_ms(s) != epoch.tow_ms));
    }
}

#[test]
fn epochs_of_gps_time_alone_publish_nothing_and_hold_nothing_up() {
    let gps_time = |tow| sbp_epochs::epoch(tow, 0).remove(0);
    let mut messages = sbp_epochs::epoch(100_000, 0);
    for k in 1..=5 {
        messages.push(gps_time(100_000 + 100 * k));
    }
    messages.extend(sbp_epochs::epoch(100_600, 0));
    let (states, tracker) = run(&messages);
    let times: Vec<u32> = states.iter().map(|(_, s)| tow_ms(s)).collect();
    assert_eq!(times, [100_000, 100_600]);
    // The second state is out with its epoch's last message, not at the end of the stream.
    assert_eq!(states[1].0, messages.len() - 1);
    assert_eq!(tracker.counts.epochs, 2);
}

#[test]
fn late_and_repeated_messages_are_dropped_and_counted() {
    let mut messages = sbp_epochs::epoch(200_000, 0);
    messages.extend(sbp_epochs::epoch(200_100, 10));
    // The first epoch's baseline again, and its whole epoch again, after the second.
    messages.push(sbp_epochs::epoch(200_000, 0).remove(3));
    messages.extend(sbp_epochs::epoch(200_000, 0));
    messages.extend(sbp_epochs::epoch(200_200, 20));
    let (states, tracker) = run(&messages);
    let times: Vec<u32> = states.iter().map(|(_, s)| tow_ms(s)).collect();
    assert_eq!(times, [200_000, 200_100, 200_200]);
    assert_eq!(tracker.epoch_counts().late, 5);
}

/// Message `which` (0 GPS_TIME, 1 POS_LLH, 2 VEL_NED, 3 BASELINE_NED) of a fixed epoch at `tow`.
fn message(tow: u32, which: usize) -> Sbp {
    sbp_epochs::epoch(tow, 0).swap_remove(which)
}

/// The closed epochs' times of week.
fn push_all(a: &mut EpochAssembler, messages: &[Sbp]) -> Vec<u32> {
    messages
        .iter()
        .flat_map(|m| a.push(m))
        .map(|e| e.tow_ms)
        .collect()
}

#[test]
fn a_type_the_receiver_stops_sending_is_forgotten_and_one_that_returns_is_awaited() {
    let mut a = EpochAssembler::default();
    let without_baseline = |tow| [message(tow, 0), message(tow, 1), message(tow, 2)];
    let forgotten = FORGET_AFTER_EPOCHS as usize;
    let mut closed_on_own_messages = Vec::new();
    for k in 1..=forgotten + 3 {
        let tow = 300_000 + 100 * k as u32;
        closed_on_own_messages.push(push_all(&mut a, &without_baseline(tow)).contains(&tow));
    }
    // The first epochs wait for the next one's first message; once the baseline is forgotten,
    // each closes on its own last message.
    assert!(closed_on_own_messages[..forgotten].iter().all(|c| !c));
    assert!(closed_on_own_messages[forgotten..].iter().all(|c| *c));
    // A baseline after the velocity again: late once, then waited for.
    let tow = 300_000 + 100 * (forgotten as u32 + 4);
    assert_eq!(push_all(&mut a, &without_baseline(tow)), [tow]);
    assert!(push_all(&mut a, &[message(tow, 3)]).is_empty());
    assert_eq!(a.counts.late, 1);
    let next = tow + 100;
    assert!(push_all(&mut a, &without_baseline(next)).is_empty());
    assert_eq!(push_all(&mut a, &[message(next, 3)]), [next]);
}

#[test]
fn unsolved_messages_start_no_epoch_and_times_wrap_at_the_end_of_the_week() {
    let mut a = EpochAssembler::default();
    let mut baseline = sbp_epochs::epoch_in_mode(0, 0, 1).swap_remove(3);
    if let Sbp::MsgBaselineNed(b) = &mut baseline {
        assert_eq!((b.tow, b.flags), (0, 0));
    }
    assert!(push_all(&mut a, &[baseline.clone()]).is_empty());
    assert!(!a.is_open());
    assert_eq!(a.counts.no_solution, 1);
    // In an open epoch it stands for that epoch's baseline.
    let tow = 604_799_900;
    let messages = [message(tow, 0), message(tow, 1), message(tow, 2), baseline];
    assert_eq!(push_all(&mut a, &messages), [tow]);
    // 100 ms later, across the end of the GPS week: later, not late.
    let all = |tow| (0..4).map(|i| message(tow, i)).collect::<Vec<_>>();
    assert_eq!(push_all(&mut a, &all(0)), [0]);
    assert_eq!(a.counts.late, 0);
}
