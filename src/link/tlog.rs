//! Telemetry logs (`.tlog`): every MAVLink frame in and out, each preceded by an 8-byte
//! big-endian timestamp in microseconds since the Unix epoch, the format MAVProxy, Mission
//! Planner and QGroundControl read and write.
//!
//! The writer makes one file per session named by its UTC start time and flushes at least once
//! a second (on a write a second after the last flush, and on [`TlogWriter::tick`]), so a crash
//! loses at most a second. The reader walks a log frame by frame as pymavlink does: a frame whose
//! CRC fails is counted as bad and skipped whole; bytes where no frame starts are skipped until
//! the next timestamped frame.

use std::io;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use crate::link::frame::{Checked, Frame, check};
use crate::record::RecordWriter;
use crate::record::folder::utc_stamp;

const TIMESTAMP_LEN: usize = 8;

/// Appends frames to a session's `.tlog` (a [`RecordWriter`]: flushed at least once a second).
pub struct TlogWriter {
    out: RecordWriter,
    pub frames: u64,
}

impl TlogWriter {
    /// Create `DIR/cinepilot-YYYYMMDD-HHMMSS.tlog` (UTC), making the folder if needed.
    pub fn create_in(dir: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default();
        let mut path = dir.join(format!("cinepilot-{}.tlog", utc_stamp(now.as_secs())));
        let mut n = 1;
        while path.exists() {
            n += 1;
            path = dir.join(format!("cinepilot-{}-{n}.tlog", utc_stamp(now.as_secs())));
        }
        Self::create(&path)
    }

    pub fn create(path: &Path) -> io::Result<Self> {
        Ok(Self {
            out: RecordWriter::create(path)?,
            frames: 0,
        })
    }

    pub fn path(&self) -> &Path {
        self.out.path()
    }

    /// Record one frame with the current time.
    pub fn write_frame(&mut self, frame_bytes: &[u8]) -> io::Result<()> {
        let us = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default()
            .as_micros() as u64;
        self.write_frame_at(us, frame_bytes)
    }

    pub fn write_frame_at(&mut self, unix_us: u64, frame_bytes: &[u8]) -> io::Result<()> {
        self.out.write(&unix_us.to_be_bytes())?;
        self.out.write(frame_bytes)?;
        self.frames += 1;
        Ok(())
    }

    /// Flush if a second has passed since the last flush.
    pub fn tick(&mut self) -> io::Result<()> {
        self.out.tick()
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// The first write error the log met, naming it.
    pub fn error(&self) -> Option<&str> {
        self.out.error()
    }
}

/// One record of a log.
#[derive(Debug)]
pub struct TlogRecord {
    pub unix_us: u64,
    pub frame: Frame,
}

/// What reading a log found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TlogCounts {
    pub messages: u64,
    /// Frames whose CRC failed (pymavlink's BAD_DATA).
    pub bad: u64,
    /// Frames of message ids the dialect does not know, or whose payload did not parse.
    pub unknown: u64,
    /// Bytes where no timestamped frame started.
    pub skipped_bytes: u64,
}

/// Read a whole log.
pub fn read_tlog(bytes: &[u8]) -> (Vec<TlogRecord>, TlogCounts) {
    let mut records = Vec::new();
    let mut counts = TlogCounts::default();
    let mut pos = 0;
    while pos + TIMESTAMP_LEN < bytes.len() {
        let frame_at = pos + TIMESTAMP_LEN;
        let Some(len) = frame_len(&bytes[frame_at..]) else {
            pos += 1;
            counts.skipped_bytes += 1;
            continue;
        };
        let unix_us = u64::from_be_bytes(bytes[pos..frame_at].try_into().expect("8 bytes"));
        match check(&bytes[frame_at..frame_at + len]) {
            Checked::Good(frame) => {
                counts.messages += 1;
                records.push(TlogRecord {
                    unix_us,
                    frame: *frame,
                });
            }
            Checked::BadCrc => counts.bad += 1,
            Checked::Unknown | Checked::ParseError => counts.unknown += 1,
        }
        pos = frame_at + len;
    }
    counts.skipped_bytes += (bytes.len() - pos) as u64;
    (records, counts)
}

/// The length of a complete frame at the start of `bytes`.
fn frame_len(bytes: &[u8]) -> Option<usize> {
    let len = match bytes.first()? {
        0xFD => {
            let header = bytes.get(..10)?;
            10 + usize::from(header[1]) + 2 + if header[2] & 1 != 0 { 13 } else { 0 }
        }
        0xFE => 6 + usize::from(*bytes.get(1)?) + 2,
        _ => return None,
    };
    (bytes.len() >= len).then_some(len)
}
