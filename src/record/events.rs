//! [`EventLog`]: the session's event log, one JSON object per line (`events.jsonl`), written by
//! any thread: `{"t_unix_s": 1798000000.123, "t_s": 12.5, "event": "KIND", ...fields}` with
//! `t_s` the seconds since the log was opened. Kinds name what happened (`connected`,
//! `preview`, `fly`, `abort`, `guard`, `warning`, `tracker_fix`, `link_lost`, ...); the fields are
//! the event's own. A ticker thread flushes what was written within half a second, so a crash
//! loses at most the last second; the first write error is kept for the director to see.

use std::io;
use std::path::Path;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde_json::{Map, Value};

use super::writer::{RecordWriter, SharedRecord};

/// A shared handle on one session's event log.
#[derive(Clone, Debug)]
pub struct EventLog {
    inner: SharedRecord,
    opened: Instant,
}

impl EventLog {
    /// Create the log at `path`, flushed by its ticker (which ends when the last handle drops).
    pub fn create(path: &Path) -> io::Result<Self> {
        Ok(Self {
            inner: SharedRecord::create(path)?,
            opened: Instant::now(),
        })
    }

    /// Log `event` with `fields` (an object's members; anything else goes under `"value"`).
    /// A write error is kept (see [`EventLog::error`]) and returned.
    pub fn log(&self, event: &str, fields: Value) -> io::Result<()> {
        let unix_s = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default()
            .as_secs_f64();
        let mut line = Map::new();
        line.insert("t_unix_s".into(), Value::from(round_ms(unix_s)));
        line.insert(
            "t_s".into(),
            Value::from(round_ms(self.opened.elapsed().as_secs_f64())),
        );
        line.insert("event".into(), Value::from(event));
        match fields {
            Value::Object(members) => line.extend(members),
            Value::Null => {}
            other => {
                line.insert("value".into(), other);
            }
        }
        let mut text = Value::Object(line).to_string();
        text.push('\n');
        self.writer().write(text.as_bytes())
    }

    /// The log's first event, `session`: the `command`, this process's arguments and version,
    /// and `fields` (an object's members).
    pub fn log_session(&self, command: &str, fields: Value) -> io::Result<()> {
        let mut members = Map::new();
        members.insert("command".into(), Value::from(command));
        members.insert(
            "args".into(),
            Value::from(std::env::args().skip(1).collect::<Vec<_>>()),
        );
        members.insert("version".into(), Value::from(env!("CARGO_PKG_VERSION")));
        if let Value::Object(more) = fields {
            members.extend(more);
        }
        self.log("session", Value::Object(members))
    }

    /// The first write error of the log, naming its file.
    pub fn error(&self) -> Option<String> {
        self.writer().error().map(str::to_owned)
    }

    pub fn flush(&self) -> io::Result<()> {
        self.writer().flush()
    }

    fn writer(&self) -> std::sync::MutexGuard<'_, RecordWriter> {
        self.inner.lock()
    }
}

fn round_ms(s: f64) -> f64 {
    (s * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn lines_are_json_objects_with_their_times_and_reach_the_disk_unflushed() {
        let dir = crate::record::scratch_dir("events");
        let path = dir.join("events.jsonl");
        let log = EventLog::create(&path).unwrap();
        log.log("preview", json!({"shot": "apex", "duration_s": 6.5}))
            .unwrap();
        let other = log.clone();
        std::thread::spawn(move || other.log("abort", json!(null)).unwrap())
            .join()
            .unwrap();
        // Nobody flushes: the ticker does, within half a second.
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert_eq!(lines[0]["event"], "preview");
        assert_eq!(lines[0]["shot"], "apex");
        assert_eq!(lines[1]["event"], "abort");
        assert!(lines[0]["t_unix_s"].as_f64().unwrap() > 1.7e9);
        assert!(lines[1]["t_s"].as_f64().unwrap() >= lines[0]["t_s"].as_f64().unwrap());
        drop(log);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
