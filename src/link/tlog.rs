//! Telemetry logs (`.tlog`): every MAVLink frame in and out, each preceded by an 8-byte
//! big-endian timestamp in microseconds since the Unix epoch, the format MAVProxy, Mission
//! Planner and QGroundControl read and write.
//!
//! The writer makes one file per session named by its UTC start time and flushes at least once
//! a second (on a write a second after the last flush, and on [`TlogWriter::tick`]), so a crash
//! loses at most a second. The reader walks a log frame by frame as pymavlink does: a frame whose
//! CRC fails is counted as bad and skipped whole; bytes where no frame starts are skipped until
//! the next timestamped frame.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use crate::link::frame::{Checked, Frame, check};

const TIMESTAMP_LEN: usize = 8;
const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// Appends frames to a session's `.tlog`.
pub struct TlogWriter {
    path: PathBuf,
    out: BufWriter<File>,
    last_flush: Instant,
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
            path: path.to_owned(),
            out: BufWriter::new(File::create(path)?),
            last_flush: Instant::now(),
            frames: 0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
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
        self.out.write_all(&unix_us.to_be_bytes())?;
        self.out.write_all(frame_bytes)?;
        self.frames += 1;
        self.tick()
    }

    /// Flush if a second has passed since the last flush.
    pub fn tick(&mut self) -> io::Result<()> {
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.last_flush = Instant::now();
        self.out.flush()
    }
}

impl Drop for TlogWriter {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}

/// `YYYYMMDD-HHMMSS` of a Unix time, UTC (civil-from-days, Howard Hinnant's algorithm).
pub fn utc_stamp(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_stamps_are_civil_dates() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-14 21:06:23 UTC.
        assert_eq!(utc_stamp(1_797_282_383), "20261214-210623");
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }
}
