//! The field record (issue 16): everything a session of the console or `fly` keeps on disk.
//!
//! Files, one concern each:
//! - `writer`: [`RecordWriter`], an append-only file flushed at least once a second (on a write
//!   a second after the last flush, and on [`RecordWriter::tick`]), so a crash loses at most the
//!   last second; it keeps the first write error for the director to see;
//! - `folder`: [`SessionFolder`], one folder per session named by its UTC start time, and the
//!   paths of what goes in it (the `.tlog`, each tracker's raw `.sbp`, the event log, the log,
//!   the flown plans);
//! - `events`: [`EventLog`], the timestamped JSON-lines log of what happened, shared by threads;
//! - `logging`: the process's `tracing` subscriber (stderr by `RUST_LOG`, the session's log file).
//!
//! An adapter: files and the wall clock, nothing else of the crate.

pub mod events;
pub mod folder;
pub mod logging;
pub mod writer;

pub use events::EventLog;
pub use folder::SessionFolder;
pub use writer::{FLUSH_EVERY, RecordWriter, SharedRecord};

/// An emptied folder for one unit test's files: `$TMP/cinepilot-{name}-{pid}`.
#[cfg(test)]
pub(crate) fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cinepilot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
