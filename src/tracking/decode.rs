//! SBP framing and decoding with counts.
//!
//! The framing is ours, so that the resync policy is the one the reference decoder (libsbp's
//! Python) uses and nothing recorded is lost: find the preamble 0x55, read the header (type,
//! sender, length), the payload and the CRC-16/XMODEM; on a CRC failure count it and resume one
//! byte after that preamble (a false preamble inside junk must not swallow the real frame that
//! follows; the `sbp` crate's own framer skips the whole false frame and lost 13 good frames of
//! `libsbp__short.sbp`). Payloads are parsed by the `sbp` crate (`Sbp::from_parts`). Every
//! decoded frame is counted by its message type, named as the crate spells the type
//! (`MsgBaselineNed`).

use std::collections::BTreeMap;
use std::io::Read;

use sbp::Sbp;

const PREAMBLE: u8 = 0x55;
/// Preamble, type (2), sender (2), length (1).
const HEADER_LEN: usize = 6;
const CRC_LEN: usize = 2;

/// What a stream held.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StreamStats {
    /// Frames decoded (CRC and parse failures not included).
    pub frames: u64,
    pub crc_errors: u64,
    /// Frames with a good CRC whose payload did not parse as its message type.
    pub parse_errors: u64,
    /// Bytes that belonged to no decoded frame (junk, failed frames, a truncated tail).
    pub skipped_bytes: u64,
    /// Decoded frames per message type.
    pub by_type: BTreeMap<String, u64>,
}

/// The message's type as the `sbp` crate names it (`MsgBaselineNed`, `MsgPosLlh`, `Unknown`...):
/// the variant of [`Sbp`] it came in.
pub fn type_name(msg: &Sbp) -> String {
    let debug = format!("{msg:?}");
    debug
        .split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or_default()
        .to_string()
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
            self.skip(1);
            return Head::Skipped;
        }
        let payload = bytes::Bytes::copy_from_slice(&frame[HEADER_LEN..HEADER_LEN + length]);
        self.start += total;
        match Sbp::from_parts(msg_type, sender_id, payload) {
            Ok(msg) => {
                self.stats.frames += 1;
                *self.stats.by_type.entry(type_name(&msg)).or_default() += 1;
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
        let mut stream = vec![0u8, 0x55, 0x55, 1, 2];
        stream.extend_from_slice(&good);
        let mut flipped = good.clone();
        flipped[8] ^= 0x10;
        stream.extend_from_slice(&flipped);
        stream.extend_from_slice(&good);
        stream.extend_from_slice(&good[..5]);
        let (messages, stats) = decode_all(&stream[..]);
        assert_eq!(messages.len(), 2);
        assert_eq!(stats.frames, 2);
        assert!(stats.crc_errors >= 1, "{stats:?}");
        assert_eq!(stats.by_type.get("MsgLog"), Some(&2));
        // Every prefix of the stream decodes without panicking.
        for end in 0..stream.len() {
            let _ = decode_all(&stream[..end]);
        }
    }
}
