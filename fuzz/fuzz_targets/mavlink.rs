//! The vehicle link's inbound path on arbitrary bytes: a `MavFramer` fed in chunks of every
//! size the first byte picks, and the same bytes read as a `.tlog`. Nothing may panic; every
//! frame returned must re-check as good from its own bytes; chunking must change nothing.

#![no_main]

use cinepilot::link::frame::{Checked, check};
use cinepilot::link::{MavFramer, read_tlog};
use libfuzzer_sys::fuzz_target;

fn frames(stream: &[u8], chunk: usize) -> (Vec<Vec<u8>>, cinepilot::link::LinkStats) {
    let mut framer = MavFramer::new();
    let mut out = Vec::new();
    for piece in stream.chunks(chunk.max(1)) {
        framer.push(piece);
        while let Some(f) = framer.next_frame() {
            out.push(f.bytes);
        }
    }
    (out, framer.stats)
}

fuzz_target!(|data: &[u8]| {
    let Some((&first, stream)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(first % 64) + 1;
    let (chunked, stats) = frames(stream, chunk);
    let (whole, whole_stats) = frames(stream, stream.len());
    assert_eq!(chunked, whole, "chunking changed the frames");
    assert_eq!(stats, whole_stats, "chunking changed the counts");
    // As one datagram: at least every frame the stream gave that ended before a truncated
    // candidate, and never a panic.
    let mut framer = MavFramer::new();
    framer.push_datagram(stream);
    while let Some(f) = framer.next_frame() {
        assert!(matches!(check(&f.bytes), Checked::Good(_)));
    }
    assert_eq!(stats.frames, chunked.len() as u64);
    assert_eq!(stats.by_name.values().sum::<u64>(), stats.frames);
    for bytes in &chunked {
        assert!(matches!(check(bytes), Checked::Good(_)));
    }
    let (records, counts) = read_tlog(stream);
    assert_eq!(records.len() as u64, counts.messages);
});
