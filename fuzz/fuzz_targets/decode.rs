//! The decode path on arbitrary bytes: a `Framer` fed in arbitrary chunks, every message into a
//! `Tracker`, then the end of the stream. Nothing may panic, and the counts must agree with what
//! came out.
//!
//! Input: byte 0 seeds the chunk sizes, byte 1 picks their largest size (1 byte up to the whole
//! stream at once), the rest is the stream.

#![no_main]

use std::collections::BTreeMap;

use cinepilot::tracking::decode::Framer;
use cinepilot::tracking::{Tracker, TrackerSettings, decode_all, type_name};
use libfuzzer_sys::fuzz_target;
use sbp::Sbp;

/// Largest chunk, by byte 1 (`usize::MAX`: the whole rest in one push).
const LIMITS: [usize; 8] = [1, 2, 3, 8, 64, 255, 4096, usize::MAX];
/// The shortest frame: preamble, type, sender, length, CRC.
const MIN_FRAME: usize = 8;
const PREAMBLE: u8 = 0x55;

/// Chunk sizes from a seed (a 32-bit LCG), each 1..=limit.
struct Chunks {
    state: u32,
    limit: usize,
}

impl Chunks {
    fn next(&mut self, left: usize) -> usize {
        self.state = self.state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        let size = match self.limit {
            usize::MAX => left,
            limit => 1 + (self.state >> 8) as usize % limit,
        };
        size.min(left)
    }
}

fuzz_target!(|data: &[u8]| {
    let (control, stream) = data.split_at(data.len().min(2));
    let mut chunks = Chunks {
        state: u32::from(control.first().copied().unwrap_or(0)),
        limit: LIMITS[usize::from(control.get(1).copied().unwrap_or(0)) % LIMITS.len()],
    };

    let mut framer = Framer::new();
    let mut tracker = Tracker::new(TrackerSettings::named("fuzz"));
    let mut messages = Vec::new();
    let mut states = 0u64;
    let mut feed = |framer: &mut Framer, messages: &mut Vec<_>| {
        while let Some(msg) = framer.next_message() {
            for state in tracker.ingest(&msg) {
                assert_eq!(state.tracker, "fuzz");
                states += 1;
            }
            let _ = tracker.take_notes();
            messages.push(msg);
        }
    };
    let mut rest = stream;
    while !rest.is_empty() {
        let (chunk, after) = rest.split_at(chunks.next(rest.len()));
        framer.push(chunk);
        feed(&mut framer, &mut messages);
        rest = after;
    }
    let before_end = messages.len();
    framer.finish();
    feed(&mut framer, &mut messages);
    states += u64::from(tracker.finish().is_some());
    assert!(framer.next_message().is_none(), "a message after the drain");

    // Counts against what came out.
    let stats = &framer.stats;
    assert_eq!(framer.bytes, stream.len() as u64);
    // Frames are every good-CRC frame: the messages returned and those whose payload failed.
    assert_eq!(
        stats.frames,
        messages.len() as u64 + stats.parse_errors,
        "{stats:?}"
    );
    assert_eq!(
        stats.by_type.values().sum::<u64>(),
        messages.len() as u64,
        "{stats:?}"
    );
    let mut by_type = BTreeMap::<String, u64>::new();
    for msg in &messages {
        *by_type.entry(type_name(msg)).or_default() += 1;
    }
    assert_eq!(by_type, stats.by_type);
    // Every frame and CRC failure starts at its own preamble byte.
    let preambles = stream.iter().filter(|&&b| b == PREAMBLE).count() as u64;
    assert!(
        stats.frames + stats.crc_errors <= preambles,
        "{stats:?}, {preambles} preambles"
    );
    // A decoded frame's bytes are never also counted as skipped.
    assert!(
        stats.skipped_bytes + MIN_FRAME as u64 * messages.len() as u64 <= stream.len() as u64,
        "{stats:?} of {} bytes",
        stream.len()
    );
    let epochs = tracker.counts.epochs;
    assert!(states <= epochs, "{states} states of {epochs} epochs");
    assert!(tracker.counts.position_fixes <= epochs);

    // The chunking changes nothing: one push of everything, and the reader path (4 KiB reads),
    // give the same messages and counts. (Compared by their Debug text: a NaN in a payload is
    // not equal to itself.)
    let text = |msgs: &[Sbp]| format!("{msgs:?}");
    let mut whole = Framer::new();
    whole.push(stream);
    let mut reference = Vec::new();
    while let Some(msg) = whole.next_message() {
        reference.push(msg);
    }
    assert_eq!(
        text(&reference),
        text(&messages[..before_end]),
        "before the end"
    );
    whole.finish();
    while let Some(msg) = whole.next_message() {
        reference.push(msg);
    }
    assert_eq!(text(&reference), text(&messages));
    assert_eq!(&whole.stats, stats);
    let (read, read_stats) = decode_all(stream);
    assert_eq!(text(&read), text(&messages));
    assert_eq!(&read_stats, stats);
});
