//! MAVLink framing from bytes as they arrive, with counts (the vehicle link's inbound path).
//!
//! Finds MAVLink 2 (magic 0xFD) and MAVLink 1 (0xFE) frames, checks the X.25 CRC with the
//! message's CRC_EXTRA from the ardupilotmega dialect, and parses the payload with the `mavlink`
//! crate. A frame whose CRC fails is counted and the search resumes one byte after its magic
//! (a live stream has no other framing to trust); a candidate frame of a message id the dialect
//! does not know is counted as unknown and treated the same way, since its CRC cannot be checked
//! and a false magic byte in junk looks just like it; a payload that does not parse is counted
//! and skipped whole; a frame its datagram cuts short is counted as truncated. Framing does not
//! depend on how a stream is cut into reads; a datagram, though, ends every frame begun in it
//! (`push_datagram`), so on UDP a false magic never holds the frames behind it back. Every good
//! frame is returned with its exact bytes, so the caller can record it.

use std::collections::BTreeMap;

use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{MavHeader, MavlinkVersion, Message};

const MAGIC_V2: u8 = 0xFD;
const MAGIC_V1: u8 = 0xFE;
const HEADER_V2: usize = 10;
const HEADER_V1: usize = 6;
const CRC_LEN: usize = 2;
const SIGNATURE_LEN: usize = 13;
/// MAVLink 2 incompatibility flag: the frame is signed.
pub const IFLAG_SIGNED: u8 = 0x01;

/// What an inbound stream held.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Frames with a good CRC that parsed.
    pub frames: u64,
    pub crc_errors: u64,
    /// Frames of message ids the dialect does not know.
    pub unknown: u64,
    /// Frames with a good CRC whose payload did not parse.
    pub parse_errors: u64,
    /// Frames begun in a datagram that ended before them (cut short on the way, or a false
    /// magic byte near a datagram's end).
    pub truncated: u64,
    /// Bytes outside any good frame.
    pub skipped_bytes: u64,
    /// Good frames per message name.
    pub by_name: BTreeMap<&'static str, u64>,
}

/// One good frame: its header, message, exact bytes, and whether it was signed.
#[derive(Clone, Debug)]
pub struct Frame {
    pub header: MavHeader,
    pub message: MavMessage,
    pub version: MavlinkVersion,
    pub signed: bool,
    pub bytes: Vec<u8>,
}

/// Where a candidate frame ends, or why there is none at the head of the buffer.
enum Candidate {
    Incomplete,
    NotMagic,
    /// A complete frame of `len` bytes.
    Complete {
        len: usize,
    },
}

/// The length of the frame starting at `bytes[0]`, if its header is there.
fn candidate(bytes: &[u8]) -> Candidate {
    match bytes.first() {
        Some(&MAGIC_V2) => {
            if bytes.len() < HEADER_V2 {
                return Candidate::Incomplete;
            }
            let signed = bytes[2] & IFLAG_SIGNED != 0;
            let len = HEADER_V2
                + usize::from(bytes[1])
                + CRC_LEN
                + if signed { SIGNATURE_LEN } else { 0 };
            if bytes.len() < len {
                Candidate::Incomplete
            } else {
                Candidate::Complete { len }
            }
        }
        Some(&MAGIC_V1) => {
            if bytes.len() < HEADER_V1 {
                return Candidate::Incomplete;
            }
            let len = HEADER_V1 + usize::from(bytes[1]) + CRC_LEN;
            if bytes.len() < len {
                Candidate::Incomplete
            } else {
                Candidate::Complete { len }
            }
        }
        Some(_) => Candidate::NotMagic,
        None => Candidate::Incomplete,
    }
}

/// What checking a complete candidate found.
pub enum Checked {
    Good(Box<Frame>),
    BadCrc,
    Unknown,
    ParseError,
}

/// Check a complete frame (`bytes` is exactly one frame).
pub fn check(bytes: &[u8]) -> Checked {
    let (version, header_len, msg_id, header) = if bytes[0] == MAGIC_V2 {
        let id = u32::from(bytes[7]) | u32::from(bytes[8]) << 8 | u32::from(bytes[9]) << 16;
        let header = MavHeader {
            sequence: bytes[4],
            system_id: u32::from(bytes[5]),
            component_id: bytes[6],
        };
        (MavlinkVersion::V2, HEADER_V2, id, header)
    } else {
        let header = MavHeader {
            sequence: bytes[2],
            system_id: u32::from(bytes[3]),
            component_id: bytes[4],
        };
        (MavlinkVersion::V1, HEADER_V1, u32::from(bytes[5]), header)
    };
    if MavMessage::default_message_from_id(msg_id).is_none() {
        return Checked::Unknown;
    }
    let payload_len = usize::from(bytes[1]);
    let crc_at = header_len + payload_len;
    let computed = mavlink::calculate_crc(&bytes[1..crc_at], MavMessage::extra_crc(msg_id));
    let stated = u16::from_le_bytes([bytes[crc_at], bytes[crc_at + 1]]);
    if computed != stated {
        return Checked::BadCrc;
    }
    match MavMessage::parse(version, msg_id, &bytes[header_len..crc_at]) {
        Ok(message) => Checked::Good(Box::new(Frame {
            header,
            message,
            version,
            signed: version == MavlinkVersion::V2 && bytes[2] & IFLAG_SIGNED != 0,
            bytes: bytes.to_vec(),
        })),
        Err(_) => Checked::ParseError,
    }
}

/// Frames MAVLink from bytes pushed in as they arrive.
#[derive(Debug, Default)]
pub struct MavFramer {
    buffer: Vec<u8>,
    start: usize,
    pub stats: LinkStats,
    /// The bytes so far end a datagram: nothing more belongs to a frame begun in them.
    at_boundary: bool,
}

impl MavFramer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add bytes of a stream (TCP, serial): a frame may continue in the next push.
    pub fn push(&mut self, bytes: &[u8]) {
        self.at_boundary = false;
        self.append(bytes);
    }

    /// Add one whole datagram: MAVLink over UDP never splits a frame across datagrams, so a
    /// candidate still incomplete at its end is junk, and the frames after it are not held
    /// back.
    pub fn push_datagram(&mut self, bytes: &[u8]) {
        self.append(bytes);
        self.at_boundary = true;
    }

    fn append(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start == self.buffer.len() {
            self.buffer.clear();
            self.start = 0;
        } else if self.start > 4096 {
            self.buffer.drain(..self.start);
            self.start = 0;
        }
        self.buffer.extend_from_slice(bytes);
    }

    fn skip(&mut self, n: usize) {
        self.start += n;
        self.stats.skipped_bytes += n as u64;
    }

    /// The next good frame in the buffer, if any.
    pub fn next_frame(&mut self) -> Option<Frame> {
        loop {
            let available = &self.buffer[self.start..];
            match candidate(available) {
                Candidate::Incomplete if self.at_boundary && !available.is_empty() => {
                    // The datagram ended inside this candidate: cut short, or a false magic.
                    self.stats.truncated += 1;
                    self.skip(1);
                }
                Candidate::Incomplete => return None,
                Candidate::NotMagic => {
                    let run = available
                        .iter()
                        .position(|&b| b == MAGIC_V2 || b == MAGIC_V1)
                        .unwrap_or(available.len());
                    self.skip(run);
                }
                Candidate::Complete { len } => match check(&available[..len]) {
                    Checked::Good(frame) => {
                        self.start += len;
                        self.stats.frames += 1;
                        *self
                            .stats
                            .by_name
                            .entry(frame.message.message_name())
                            .or_default() += 1;
                        return Some(*frame);
                    }
                    Checked::BadCrc => {
                        self.stats.crc_errors += 1;
                        self.skip(1);
                    }
                    Checked::Unknown => {
                        self.stats.unknown += 1;
                        self.skip(1);
                    }
                    Checked::ParseError => {
                        self.stats.parse_errors += 1;
                        self.skip(len);
                    }
                },
            }
        }
    }
}

/// Serialise one message as a MAVLink 2 frame (unsigned).
pub fn encode_v2(header: MavHeader, message: &MavMessage) -> Vec<u8> {
    let mut raw = mavlink::MAVLinkV2MessageRaw::new();
    raw.serialize_message(header, message);
    raw.raw_bytes().to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::ardupilotmega::{
        HEARTBEAT_DATA, MavAutopilot, MavModeFlag, MavState, MavType,
    };

    fn heartbeat() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 4,
            mavtype: MavType::MAV_TYPE_QUADROTOR,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    #[test]
    fn frames_survive_junk_bit_flips_and_any_chunking() {
        let header = MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: 7,
        };
        let good = encode_v2(header, &heartbeat());
        let mut flipped = good.clone();
        flipped[12] ^= 0x40;
        let mut stream = vec![0x00, 0x01];
        stream.extend_from_slice(&good);
        stream.extend_from_slice(&flipped);
        stream.extend_from_slice(&good);
        stream.extend_from_slice(&good[..7]);
        for chunk in 1..stream.len() {
            let mut framer = MavFramer::new();
            let mut frames = Vec::new();
            for piece in stream.chunks(chunk) {
                framer.push(piece);
                while let Some(f) = framer.next_frame() {
                    frames.push(f);
                }
            }
            assert_eq!(frames.len(), 2, "chunk {chunk}");
            assert_eq!(frames[0].bytes, good);
            assert_eq!(frames[0].header.sequence, 7);
            assert!(framer.stats.crc_errors >= 1);
        }
    }

    #[test]
    fn a_false_magic_ends_with_its_datagram() {
        let good = encode_v2(MavHeader::default(), &heartbeat());
        // 0xFE claims a 253-byte MAVLink 1 frame that never comes.
        let mut datagram = vec![0xFE, 0xFD, 0x00];
        datagram.extend_from_slice(&good);
        let mut framer = MavFramer::new();
        framer.push(&datagram);
        assert!(framer.next_frame().is_none(), "a stream waits for the rest");
        let mut framer = MavFramer::new();
        framer.push_datagram(&datagram);
        assert_eq!(framer.next_frame().map(|f| f.bytes), Some(good));
    }
}
