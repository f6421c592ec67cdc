//! A running `cinepilot fly` process for the process tests (shared with `#[path]`): its stderr
//! read line by line as it comes, Ctrl-C, and its JSON lines at the end.

#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

#[path = "binary.rs"]
mod binary;

pub struct Fly {
    pub child: Child,
    stderr: Receiver<String>,
    pub seen: Vec<String>,
}

/// What `fly` printed on stdout: one line per transition, then the summary.
pub struct FlyOutput {
    pub transitions: Vec<serde_json::Value>,
    pub summary: serde_json::Value,
    pub stderr: String,
}

impl Fly {
    /// Start `cinepilot fly ARGS` (the arguments after `fly`) in the source tree.
    pub fn spawn(args: &[String]) -> Fly {
        let mut all = vec!["fly".to_string()];
        all.extend(args.iter().cloned());
        let mut child = binary::spawn(&all);
        let (lines, stderr) = channel();
        let pipe = child.stderr.take().expect("stderr");
        std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                if lines.send(line).is_err() {
                    break;
                }
            }
        });
        Fly {
            child,
            stderr,
            seen: Vec::new(),
        }
    }

    /// Wait for a line of stderr containing `needle`; the line.
    pub fn wait_for(&mut self, needle: &str, within: Duration) -> String {
        let until = Instant::now() + within;
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            match self.stderr.recv_timeout(left) {
                Ok(line) => {
                    let found = line.contains(needle);
                    self.seen.push(line.clone());
                    if found {
                        return line;
                    }
                }
                Err(_) => break,
            }
        }
        panic!(
            "no {needle:?} within {within:?}; stderr so far:\n{}",
            self.seen.join("\n")
        );
    }

    /// Send SIGINT (Ctrl-C).
    pub fn interrupt(&self) {
        let status = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(status.success());
    }

    /// Wait for the exit, which must be a success; its JSON lines.
    pub fn output(mut self) -> FlyOutput {
        let status = self.child.wait().expect("fly exits");
        let mut stdout = String::new();
        self.child
            .stdout
            .take()
            .expect("stdout")
            .read_to_string(&mut stdout)
            .expect("stdout");
        self.seen.extend(self.stderr.try_iter());
        let stderr = self.seen.join("\n");
        assert!(status.success(), "{status}\n{stdout}\n{stderr}");
        // Shown when the test fails.
        println!("stdout:\n{stdout}\nstderr:\n{stderr}");
        let mut lines: Vec<serde_json::Value> = stdout
            .lines()
            .map(|l| serde_json::from_str(l).expect("JSON lines"))
            .collect();
        let summary = lines.pop().expect("a summary line")["summary"].clone();
        assert!(summary.is_object(), "{stdout}");
        FlyOutput {
            transitions: lines,
            summary,
            stderr,
        }
    }

    /// Wait for the exit: success, and the summary line of DESIGN section 7.
    pub fn summary(self) -> serde_json::Value {
        self.output().summary
    }
}
