//! Running the real `cinepilot` binary from the source tree, for the binary tests (shared with
//! `#[path]`).

#![allow(dead_code)]

use std::process::{Child, Command, Output, Stdio};

/// Run the binary with `args` in the source tree, with the bundled assets.
pub fn cinepilot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cinepilot"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("CINEPILOT_ASSETS")
        .output()
        .expect("the cinepilot binary runs")
}

/// Start the binary with `args` in the source tree, stdout and stderr piped.
pub fn spawn<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_cinepilot"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("CINEPILOT_ASSETS")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the cinepilot binary starts")
}

pub fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("output is UTF-8")
}

/// Run with `args`, expect exit 2, nothing on stdout, and return the one error line.
pub fn bad_input(args: &[&str]) -> String {
    let out = cinepilot(args);
    let stderr = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: stdout {} stderr {stderr}",
        text(&out.stdout)
    );
    assert!(
        out.stdout.is_empty(),
        "{args:?}: stdout {}",
        text(&out.stdout)
    );
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(
        errors.len(),
        1,
        "{args:?}: expected one error message, got {stderr}"
    );
    errors[0].to_owned()
}

pub fn assert_mentions(message: &str, needles: &[&str]) {
    for n in needles {
        assert!(message.contains(n), "{n:?} missing from {message:?}");
    }
}
