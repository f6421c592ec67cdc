//! `fly --session-dir DIR`: the session's record (issue 16) kept in DIR: the `.tlog` (as
//! `vehicle.tlog`, unless `--tlog-dir` says otherwise), each tracker's bytes as received, and the
//! event log, into which every line `fly` prints on stdout (the per-transition lines, the live
//! line and the summary of DESIGN sections 7 and 10) goes as an `output` event, parsed.

use std::io::{self, Write};

use serde_json::{Value, json};

use crate::record::{EventLog, SessionFolder};

/// The folder and its event log.
pub struct FlyRecord {
    pub folder: SessionFolder,
    pub events: EventLog,
}

impl FlyRecord {
    pub fn open(folder: SessionFolder) -> io::Result<Self> {
        let events = EventLog::create(&folder.events_path())?;
        Ok(Self { folder, events })
    }
}

/// Stdout, with each complete line also logged as an `output` event.
pub struct Teed<'a, W: Write> {
    out: &'a mut W,
    events: Option<EventLog>,
    pending: Vec<u8>,
}

impl<'a, W: Write> Teed<'a, W> {
    pub fn new(out: &'a mut W, events: Option<EventLog>) -> Self {
        Self {
            out,
            events,
            pending: Vec::new(),
        }
    }
}

impl<W: Write> Write for Teed<'_, W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.write_all(buf)?;
        if let Some(events) = &self.events {
            self.pending.extend_from_slice(buf);
            while let Some(end) = self.pending.iter().position(|&b| b == b'\n') {
                let line: Vec<u8> = self.pending.drain(..=end).collect();
                let text = String::from_utf8_lossy(&line[..end]).to_string();
                let parsed = serde_json::from_str::<Value>(&text).unwrap_or(Value::String(text));
                // A record that cannot be written is said once by its writer's error; the
                // flight goes on.
                let _ = events.log("output", json!({ "line": parsed }));
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_printed_line_is_logged_parsed() {
        let dir = crate::record::scratch_dir("teed");
        let record = FlyRecord::open(SessionFolder::at(&dir).unwrap()).unwrap();
        let mut stdout = Vec::new();
        {
            let mut teed = Teed::new(&mut stdout, Some(record.events.clone()));
            write!(teed, "{{\"transition\": 1,").unwrap();
            writeln!(teed, " \"ok\": true}}").unwrap();
            writeln!(teed, "not json").unwrap();
        }
        record.events.flush().unwrap();
        assert_eq!(
            String::from_utf8(stdout).unwrap(),
            "{\"transition\": 1, \"ok\": true}\nnot json\n"
        );
        let text = std::fs::read_to_string(record.folder.events_path()).unwrap();
        let lines: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines[0]["event"], "output");
        assert_eq!(lines[0]["line"]["transition"], 1);
        assert_eq!(lines[1]["line"], "not json");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
