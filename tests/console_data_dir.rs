//! Where the console and `fly` keep their `.tlog`s by default: in the platform's data directory
//! (`$XDG_DATA_HOME/cinepilot/tlogs` on Linux), not in the folder they are started from. Each
//! run gets a temporary home and data directory of its own, so no test writes into the user's.

#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The `.tlog`s in `dir`, if it exists.
fn tlogs_in(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "tlog"))
                .collect()
        })
        .unwrap_or_default()
}

/// The binary with `args`, started in `dir/work` with `dir/home` as its home and `dir/data` as
/// its data directory, and no display.
fn command(dir: &temp_dir::TempDir, args: &[&str]) -> Command {
    for sub in ["work", "home", "data"] {
        std::fs::create_dir_all(dir.0.join(sub)).expect("a test folder");
    }
    let mut command = Command::new(env!("CARGO_BIN_EXE_cinepilot"));
    command
        .args(args)
        .current_dir(dir.0.join("work"))
        .env("HOME", dir.0.join("home"))
        .env("XDG_DATA_HOME", dir.0.join("data"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("CINEPILOT_ASSETS")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    command
}

/// Run `args` until a `.tlog` shows up in the data directory (then stop it), or it exits; the
/// tlogs found there, and none in the working directory.
fn tlogs_of(name: &str, args: &[&str]) -> Vec<PathBuf> {
    let dir = temp_dir::TempDir::new("console-data-dir", name);
    let mut child = command(&dir, args).spawn().expect("the binary starts");
    let tlogs = dir.0.join("data").join("cinepilot").join("tlogs");
    let started = Instant::now();
    while tlogs_in(&tlogs).is_empty() && started.elapsed() < Duration::from_secs(20) {
        if child.try_wait().expect("waits").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let out = child.wait_with_output().expect("its output");
    let found = tlogs_in(&tlogs);
    assert!(
        !found.is_empty(),
        "{args:?}: no tlog in {}; stderr {}",
        tlogs.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let work = dir.0.join("work");
    let left: Vec<_> = std::fs::read_dir(&work)
        .expect("the working folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    assert!(
        left.is_empty(),
        "{args:?} wrote {left:?} into its working directory"
    );
    found
}

#[test]
fn the_console_keeps_its_tlogs_in_the_data_directory_not_the_working_one() {
    // With no display the window cannot open, after the session (and its tlog) has started.
    let found = tlogs_of("console", &["console"]);
    assert_eq!(found.len(), 1, "{found:?}");
}

#[test]
fn fly_keeps_its_tlogs_in_the_data_directory_not_the_working_one() {
    // A vehicle that never answers: the tlog opens with the link, before the heartbeat wait.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/dance-duet.toml");
    let found = tlogs_of(
        "fly",
        &[
            "fly",
            "--scene",
            scene.to_str().expect("a UTF-8 path"),
            "--to",
            "apex",
            "--vehicle",
            "udpout:127.0.0.1:9",
        ],
    );
    assert_eq!(found.len(), 1, "{found:?}");
}

#[test]
fn an_empty_tlog_dir_is_refused_by_name() {
    let dir = temp_dir::TempDir::new("console-data-dir", "empty");
    let out = command(&dir, &["console", "--tlog-dir", ""])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--tlog-dir"), "{stderr}");
}
