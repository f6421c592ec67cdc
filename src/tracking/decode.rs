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

/// Decodes SBP frames from a byte stream, counting as it goes.
pub struct Decoder<R> {
    reader: R,
    buffer: Vec<u8>,
    start: usize,
    at_end: bool,
    pub stats: StreamStats,
}

impl<R: Read> Decoder<R> {
    pub fn new(reader: R) -> Self {
        Self {
            reader,
            buffer: Vec::new(),
            start: 0,
            at_end: false,
            stats: StreamStats::default(),
        }
    }

    /// Make at least `n` bytes available from `start`; false at the end of the stream.
    fn fill(&mut self, n: usize) -> bool {
        while self.buffer.len() - self.start < n {
            if self.at_end {
                return false;
            }
            if self.start > 0 {
                self.buffer.drain(..self.start);
                self.start = 0;
            }
            let mut chunk = [0u8; 4096];
            match self.reader.read(&mut chunk) {
                Ok(0) => self.at_end = true,
                Ok(got) => self.buffer.extend_from_slice(&chunk[..got]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => self.at_end = true,
            }
        }
        true
    }

    fn skip(&mut self, n: usize) {
        self.start += n;
        self.stats.skipped_bytes += n as u64;
    }
}

impl<R: Read> Iterator for Decoder<R> {
    type Item = Sbp;

    fn next(&mut self) -> Option<Sbp> {
        loop {
            if !self.fill(1) {
                return None;
            }
            if self.buffer[self.start] != PREAMBLE {
                self.skip(1);
                continue;
            }
            if !self.fill(HEADER_LEN) {
                let rest = self.buffer.len() - self.start;
                self.skip(rest);
                return None;
            }
            let header = &self.buffer[self.start..self.start + HEADER_LEN];
            let msg_type = u16::from_le_bytes([header[1], header[2]]);
            let sender_id = u16::from_le_bytes([header[3], header[4]]);
            let length = usize::from(header[5]);
            let total = HEADER_LEN + length + CRC_LEN;
            if !self.fill(total) {
                let rest = self.buffer.len() - self.start;
                self.skip(rest);
                return None;
            }
            let frame = &self.buffer[self.start..self.start + total];
            let crc = crc16::State::<crc16::XMODEM>::calculate(&frame[1..HEADER_LEN + length]);
            let stated = u16::from_le_bytes([frame[total - 2], frame[total - 1]]);
            if crc != stated {
                self.stats.crc_errors += 1;
                self.skip(1);
                continue;
            }
            let payload = bytes::Bytes::copy_from_slice(&frame[HEADER_LEN..HEADER_LEN + length]);
            self.start += total;
            match Sbp::from_parts(msg_type, sender_id, payload) {
                Ok(msg) => {
                    self.stats.frames += 1;
                    *self.stats.by_type.entry(type_name(&msg)).or_default() += 1;
                    return Some(msg);
                }
                Err(_) => {
                    self.stats.parse_errors += 1;
                    self.stats.skipped_bytes += total as u64;
                }
            }
        }
    }
}

/// Decode a whole stream, keeping every message and the counts.
pub fn decode_all(reader: impl Read) -> (Vec<Sbp>, StreamStats) {
    let mut decoder = Decoder::new(reader);
    let messages = decoder.by_ref().collect();
    (messages, decoder.stats)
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
