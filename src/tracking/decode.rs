//! SBP framing and decoding with counts.
//!
//! The framing is ours so that bytes can be pushed in as sockets deliver them and every count is
//! kept. Its policy is the reference decoder's (libsbp's Python framer, which the `sbp` crate's
//! own framer agrees with): find the preamble 0x55, read the header (type, sender, length), the
//! payload and the CRC-16/XMODEM; on a CRC failure count it and go on after the whole frame.
//! Counts therefore match the reference exactly (`libsbp__short.sbp`: 2,382 frames, 9 CRC
//! failures). Resuming one byte after a failed preamble would recover 13 more frames of that
//! file, whose junk holds false preambles, but would disagree with every reference decoder; a
//! genuinely corrupted frame is skipped correctly either way. Payloads are parsed by the `sbp`
//! crate (`Sbp::from_parts`); a type the crate does not know is passed on as `Sbp::Unknown`.
//! Every decoded frame is counted by its message type, named as the crate spells the type
//! (`MsgBaselineNed`).

use std::collections::BTreeMap;
use std::fmt;
use std::io::Read;

use sbp::Sbp;

const PREAMBLE: u8 = 0x55;
/// Preamble, type (2), sender (2), length (1).
const HEADER_LEN: usize = 6;
const CRC_LEN: usize = 2;

/// What a stream held.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StreamStats {
    /// Frames with a good CRC, as the reference decoders count them (decoded messages plus
    /// parse errors).
    pub frames: u64,
    pub crc_errors: u64,
    /// Frames with a good CRC whose payload did not parse as its message type.
    pub parse_errors: u64,
    /// Bytes that belonged to no decoded frame (junk, failed frames, a truncated tail).
    pub skipped_bytes: u64,
    /// Decoded messages per message type (parse errors are not in it).
    pub by_type: BTreeMap<String, u64>,
    /// Bytes of the decoded frames per message type (header and CRC included).
    pub bytes_by_type: BTreeMap<String, u64>,
}

/// The message's type as the `sbp` crate names it (`MsgBaselineNed`, `MsgPosLlh`, `Unknown`...):
/// the variant of [`Sbp`] it came in.
///
/// That is the leading alphanumeric run of the message's `Debug` text (the derived `Debug` writes
/// the variant name first); the formatting is stopped right after it, so that a large message
/// (MSG_OBS, 230 bytes, ~14 observations) is not formatted whole for its name: formatting it
/// whole cost about 70% of the decoding time.
pub fn type_name(msg: &Sbp) -> String {
    /// Keeps the leading alphanumeric run of what is written, then stops the formatting.
    struct Leading(String);
    impl fmt::Write for Leading {
        fn write_str(&mut self, s: &str) -> fmt::Result {
            match s.find(|c: char| !c.is_alphanumeric()) {
                Some(end) => {
                    self.0.push_str(&s[..end]);
                    Err(fmt::Error)
                }
                None => {
                    self.0.push_str(s);
                    Ok(())
                }
            }
        }
    }
    let mut name = Leading(String::new());
    // The error is ours: it only says that the name is complete.
    let _ = fmt::Write::write_fmt(&mut name, format_args!("{msg:?}"));
    name.0
}

/// Frames SBP from bytes pushed in as they arrive (a socket read, a datagram), counting as it
/// goes. Bytes of an incomplete frame wait for the next push.
#[derive(Debug, Default)]
pub struct Framer {
    buffer: Vec<u8>,
    start: usize,
    pub stats: StreamStats,
    /// Bytes pushed in.
    pub bytes: u64,
    /// No more bytes will come: an incomplete frame is junk, and the search goes on past it.
    ended: bool,
}

/// What the framer found at the head of its buffer.
enum Head {
    Message(Sbp),
    /// Not enough bytes for the frame yet.
    Incomplete,
    /// A byte skipped or a frame dropped: look again.
    Skipped,
}

impl Framer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add bytes to the buffer.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start == self.buffer.len() {
            self.buffer.clear();
            self.start = 0;
        } else if self.start > 4096 {
            self.buffer.drain(..self.start);
            self.start = 0;
        }
        self.buffer.extend_from_slice(bytes);
        self.bytes += bytes.len() as u64;
    }

    /// The next complete message in the buffer, if any.
    pub fn next_message(&mut self) -> Option<Sbp> {
        loop {
            match self.head() {
                Head::Message(msg) => return Some(msg),
                Head::Incomplete => return None,
                Head::Skipped => {}
            }
        }
    }

    /// The stream ended: an incomplete frame left in the buffer is a truncated frame or a false
    /// preamble, and the messages after it are still decoded by [`Framer::next_message`].
    pub fn finish(&mut self) {
        self.ended = true;
    }

    /// An incomplete frame at the head: wait for more bytes, or after the end skip its preamble.
    fn incomplete(&mut self) -> Head {
        if self.ended && self.start < self.buffer.len() {
            self.skip(1);
            Head::Skipped
        } else {
            Head::Incomplete
        }
    }

    fn skip(&mut self, n: usize) {
        self.start += n;
        self.stats.skipped_bytes += n as u64;
    }

    fn head(&mut self) -> Head {
        let available = &self.buffer[self.start..];
        let Some(&first) = available.first() else {
            return Head::Incomplete;
        };
        if first != PREAMBLE {
            // Skip the whole run of junk up to the next preamble at once.
            let run = available
                .iter()
                .position(|&b| b == PREAMBLE)
                .unwrap_or(available.len());
            self.skip(run);
            return Head::Skipped;
        }
        if available.len() < HEADER_LEN {
            return self.incomplete();
        }
        let msg_type = u16::from_le_bytes([available[1], available[2]]);
        let sender_id = u16::from_le_bytes([available[3], available[4]]);
        let length = usize::from(available[5]);
        let total = HEADER_LEN + length + CRC_LEN;
        if available.len() < total {
            return self.incomplete();
        }
        let frame = &available[..total];
        let crc = crc16::State::<crc16::XMODEM>::calculate(&frame[1..HEADER_LEN + length]);
        let stated = u16::from_le_bytes([frame[total - 2], frame[total - 1]]);
        if crc != stated {
            self.stats.crc_errors += 1;
            self.skip(total);
            return Head::Skipped;
        }
        // The payload is parsed straight from the buffer (`&[u8]` is a `Buf`): no copy.
        let payload = &frame[HEADER_LEN..HEADER_LEN + length];
        let parsed = Sbp::from_parts(msg_type, sender_id, payload).or_else(|e| {
            if is_known_type(msg_type) {
                Err(e)
            } else {
                // The crate parses an unknown type only from 32 bytes on; it is still a frame.
                Ok(Sbp::Unknown(sbp::messages::unknown::Unknown {
                    msg_id: Some(msg_type),
                    sender_id: Some(sender_id),
                    payload: payload.to_vec(),
                }))
            }
        });
        self.start += total;
        self.stats.frames += 1;
        match parsed {
            Ok(msg) => {
                let name = type_name(&msg);
                match self.stats.bytes_by_type.get_mut(&name) {
                    Some(bytes) => *bytes += total as u64,
                    None => {
                        self.stats.bytes_by_type.insert(name.clone(), total as u64);
                    }
                }
                match self.stats.by_type.get_mut(&name) {
                    Some(count) => *count += 1,
                    None => {
                        self.stats.by_type.insert(name, 1);
                    }
                }
                Head::Message(msg)
            }
            Err(_) => {
                self.stats.parse_errors += 1;
                self.stats.skipped_bytes += total as u64;
                Head::Skipped
            }
        }
    }
}

/// Whether the `sbp` crate has a message type for this id (a long enough payload of an unknown
/// type parses as `Sbp::Unknown`).
fn is_known_type(msg_type: u16) -> bool {
    !matches!(
        Sbp::from_parts(msg_type, 0, &[0u8; 255][..]),
        Ok(Sbp::Unknown(_))
    )
}

/// Decodes SBP frames from a reader (a file, a blocking socket), counting as it goes. A read
/// error ends the stream like its end does.
pub struct Decoder<R> {
    reader: R,
    framer: Framer,
    at_end: bool,
}

impl<R: Read> Decoder<R> {
    pub fn new(reader: R) -> Self {
        Self {
            reader,
            framer: Framer::new(),
            at_end: false,
        }
    }

    pub fn stats(&self) -> &StreamStats {
        &self.framer.stats
    }
}

impl<R: Read> Iterator for Decoder<R> {
    type Item = Sbp;

    fn next(&mut self) -> Option<Sbp> {
        loop {
            if let Some(msg) = self.framer.next_message() {
                return Some(msg);
            }
            if self.at_end {
                return None;
            }
            // An empty buffer or an incomplete frame: read on.
            let mut chunk = [0u8; 4096];
            match self.reader.read(&mut chunk) {
                Ok(0) => {
                    self.at_end = true;
                    self.framer.finish();
                }
                Ok(got) => self.framer.push(&chunk[..got]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => {
                    self.at_end = true;
                    self.framer.finish();
                }
            }
        }
    }
}

/// Decode a whole stream, keeping every message and the counts.
pub fn decode_all(reader: impl Read) -> (Vec<Sbp>, StreamStats) {
    let mut decoder = Decoder::new(reader);
    let messages = decoder.by_ref().collect();
    (messages, decoder.framer.stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn junk_truncation_and_bit_flips_never_panic_and_are_counted() {
        let good = sbp::to_vec(&sbp::messages::logging::MsgLog {
            sender_id: Some(7),
            level: 3,
            text: sbp::SbpString::from("hello".to_string()),
        })
        .expect("encodes");
        let mut stream = vec![0u8, 1, 2];
        stream.extend_from_slice(&good);
        let mut flipped = good.clone();
        flipped[8] ^= 0x10;
        stream.extend_from_slice(&flipped);
        stream.extend_from_slice(&good);
        stream.extend_from_slice(&good[..5]);
        let (messages, stats) = decode_all(&stream[..]);
        assert_eq!(messages.len(), 2);
        assert_eq!((stats.frames, stats.crc_errors), (2, 1), "{stats:?}");
        assert_eq!(stats.by_type.get("MsgLog"), Some(&2));
        // Junk, the flipped frame and the truncated tail are skipped.
        assert_eq!(stats.skipped_bytes, 3 + good.len() as u64 + 5);
        // As in the reference decoders, a false preamble whose frame fails its CRC is skipped
        // whole, with whatever it overlaps.
        let mut false_start = vec![0x55u8, 0x55, 1, 2];
        false_start.extend_from_slice(&good);
        false_start.extend_from_slice(&good);
        let (messages, stats) = decode_all(&false_start[..]);
        assert_eq!((stats.crc_errors, messages.len()), (1, 1), "{stats:?}");
        // Every prefix of the stream decodes without panicking.
        for end in 0..stream.len() {
            let _ = decode_all(&stream[..end]);
        }
    }

    #[test]
    fn type_names_are_the_leading_word_of_the_whole_debug_text() {
        let whole = |msg: &Sbp| {
            format!("{msg:?}")
                .split(|c: char| !c.is_alphanumeric())
                .next()
                .unwrap_or_default()
                .to_string()
        };
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sbp");
        let mut seen = 0;
        for file in [
            "swift-toolbox__piksi-relay-1min.sbp",
            "libsbp__filter.sbp",
            "libsbp__short.sbp",
        ] {
            let bytes = std::fs::read(dir.join(file)).expect("the recording");
            let (messages, stats) = decode_all(&bytes[..]);
            for msg in &messages {
                assert_eq!(type_name(msg), whole(msg));
            }
            assert_eq!(stats.by_type.values().sum::<u64>(), stats.frames, "{file}");
            seen += messages.len();
        }
        assert!(seen > 10_000);
        // (The crate parses an unknown type only if its payload is at least
        // `size_of::<Unknown>()`, 32 bytes, long; shorter ones are parse errors.)
        let unknown = Sbp::from_parts(0x1234, 1, &[7u8; 40][..]).expect("parses");
        assert!(matches!(unknown, Sbp::Unknown(_)), "{unknown:?}");
        assert_eq!(type_name(&unknown), "Unknown");
    }
}
