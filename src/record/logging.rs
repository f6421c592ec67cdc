//! Logging through `tracing`: the crate's own events and the dependencies' (eframe's, wgpu's,
//! the `log` records of any crate, bridged by tracing-log) go to stderr, filtered by `RUST_LOG`
//! (default: warnings and errors), and, for a session with a record, to its `cinepilot.log`
//! (info and above of ours, warnings and above of the dependencies'), flushed as the record's
//! other files are.

use std::io;
use std::path::Path;

use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::{EnvFilter, Layer};

use super::writer::SharedRecord;

/// What the session's log file keeps.
const FILE_FILTER: &str = "warn,cinepilot=info";

/// Install the process's logger: stderr by `RUST_LOG`, and `log_file` when given. Once per
/// process; a second call changes nothing and says so.
pub fn init(log_file: Option<&Path>) -> io::Result<()> {
    let stderr = tracing_subscriber::fmt::layer()
        .with_writer(io::stderr)
        .with_ansi(io::IsTerminal::is_terminal(&io::stderr()))
        .with_target(true)
        .with_filter(EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn")));
    let file = match log_file {
        Some(path) => Some(
            tracing_subscriber::fmt::layer()
                .with_ansi(false)
                .with_writer(SharedRecord::create(path)?)
                .with_filter(EnvFilter::new(FILE_FILTER)),
        ),
        None => None,
    };
    tracing_subscriber::registry()
        .with(stderr)
        .with(file)
        .try_init()
        .map_err(|e| io::Error::other(format!("the logger is already installed: {e}")))
}

/// One write of the log file: appended to the record (its errors are the record's).
pub struct LogLine<'a>(std::sync::MutexGuard<'a, super::RecordWriter>);

impl io::Write for LogLine<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.write(buf)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.0.flush()
    }
}

impl<'a> MakeWriter<'a> for SharedRecord {
    type Writer = LogLine<'a>;

    fn make_writer(&'a self) -> Self::Writer {
        LogLine(self.lock())
    }
}
