//! The vehicle link's inbound path on arbitrary bytes: a `MavFramer` fed in chunks of every
//! size the first byte picks, and the same bytes read as a `.tlog`. Nothing may panic; every
//! frame returned must re-check as good from its own bytes; chunking must not change the frames.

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
    // The good frames and their counts do not depend on chunking. (How junk is classified can:
    // a false magic still incomplete when a good frame is already complete behind it is skipped
    // as junk, while the whole stream at once checks it as a complete unknown or bad frame.)
    assert_eq!(stats.frames, whole_stats.frames);
    assert_eq!(stats.by_name, whole_stats.by_name);
    assert_eq!(stats.frames, chunked.len() as u64);
    assert_eq!(stats.by_name.values().sum::<u64>(), stats.frames);
    for bytes in &chunked {
        assert!(matches!(check(bytes), Checked::Good(_)));
    }
    let (records, counts) = read_tlog(stream);
    assert_eq!(records.len() as u64, counts.messages);
});
