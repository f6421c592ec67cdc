//! [`RecordWriter`]: an append-only record file that a crash cannot empty: buffered, flushed at
//! least once a second when written or ticked, flushed on drop, and holding on to the first write
//! error (a full disk, a removed drive) so that it is shown, never silent.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, Weak};
use std::time::{Duration, Instant};

/// The longest a written byte waits in the buffer while the writer is written or ticked.
pub const FLUSH_EVERY: Duration = Duration::from_secs(1);
/// How often a shared writer's ticker flushes what was written.
const TICK: Duration = Duration::from_millis(500);

/// A record file written by several threads, whose own ticker thread flushes what was written
/// within half a second even while nobody writes (it ends when the last handle drops).
#[derive(Clone, Debug)]
pub struct SharedRecord(Arc<Mutex<RecordWriter>>);

impl SharedRecord {
    pub fn create(path: &Path) -> io::Result<Self> {
        let inner = Arc::new(Mutex::new(RecordWriter::create(path)?));
        let weak: Weak<Mutex<RecordWriter>> = Arc::downgrade(&inner);
        std::thread::Builder::new()
            .name("record-flush".into())
            .spawn(move || {
                while let Some(writer) = weak.upgrade() {
                    if let Ok(mut w) = writer.lock() {
                        let _ = w.flush_pending();
                    }
                    drop(writer);
                    std::thread::sleep(TICK);
                }
            })?;
        Ok(Self(inner))
    }

    /// The writer, for one write (a thread that panicked while writing leaves it usable).
    pub fn lock(&self) -> MutexGuard<'_, RecordWriter> {
        self.0
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// One record file.
#[derive(Debug)]
pub struct RecordWriter {
    path: PathBuf,
    out: BufWriter<File>,
    last_flush: Instant,
    /// Bytes accepted so far.
    pub bytes: u64,
    /// Bytes were written since the last flush.
    dirty: bool,
    /// The first write or flush error, with the file's path.
    error: Option<String>,
}

impl RecordWriter {
    /// Create `path` (truncating an existing file), its folder first.
    pub fn create(path: &Path) -> io::Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(path)?;
        Ok(Self {
            path: path.to_owned(),
            out: BufWriter::new(file),
            last_flush: Instant::now(),
            bytes: 0,
            dirty: false,
            error: None,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Append `bytes`, then flush if a second has passed since the last flush.
    pub fn write(&mut self, bytes: &[u8]) -> io::Result<()> {
        let written = self.out.write_all(bytes);
        self.keep(written)?;
        self.bytes += bytes.len() as u64;
        self.dirty = true;
        self.tick()
    }

    /// Flush if a second has passed since the last flush.
    pub fn tick(&mut self) -> io::Result<()> {
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    /// Flush whatever was written since the last flush (a ticker thread's call).
    pub fn flush_pending(&mut self) -> io::Result<()> {
        if self.dirty { self.flush() } else { Ok(()) }
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.last_flush = Instant::now();
        self.dirty = false;
        let flushed = self.out.flush();
        self.keep(flushed)
    }

    /// The first error this file met, as a sentence naming it.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    fn keep(&mut self, result: io::Result<()>) -> io::Result<()> {
        if let Err(e) = &result
            && self.error.is_none()
        {
            self.error = Some(format!("cannot write {}: {e}", self.path.display()));
        }
        result
    }
}

impl Drop for RecordWriter {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        crate::record::scratch_dir(&format!("writer-{name}"))
            .join("sub")
            .join("file.bin")
    }

    #[test]
    fn bytes_reach_the_file_within_a_second_and_on_drop() {
        let path = scratch("flush");
        let mut w = RecordWriter::create(&path).expect("created with its folder");
        w.write(b"abc").unwrap();
        // Buffered: not yet on disk.
        assert_eq!(std::fs::read(&path).unwrap(), b"");
        w.last_flush -= FLUSH_EVERY;
        w.tick().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"abc");
        w.write(b"def").unwrap();
        drop(w);
        assert_eq!(std::fs::read(&path).unwrap(), b"abcdef");
        let _ = std::fs::remove_dir_all(path.parent().unwrap().parent().unwrap());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_full_disk_is_kept_as_an_error_naming_the_file() {
        // /dev/full accepts an open and fails every write with ENOSPC.
        let mut w = RecordWriter {
            path: PathBuf::from("/dev/full"),
            out: BufWriter::with_capacity(
                4,
                OpenOptions::new().write(true).open("/dev/full").unwrap(),
            ),
            last_flush: Instant::now(),
            bytes: 0,
            dirty: false,
            error: None,
        };
        assert!(w.write(b"more than four bytes").is_err());
        let error = w.error().expect("kept");
        assert!(
            error.contains("/dev/full") && error.contains("No space"),
            "{error}"
        );
    }
}
