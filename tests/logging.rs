//! Logging through `tracing` (issue 16): the crate's events and a dependency's `log` records
//! reach the session's log file, flushed without anyone asking.

use std::time::Duration;

#[test]
fn ours_and_the_dependencies_records_reach_the_log_file() {
    let dir = std::env::temp_dir().join(format!("cinepilot-logging-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("cinepilot.log");
    cinepilot::record::logging::init(Some(&path)).expect("the first logger of the process");
    tracing::info!(target: "cinepilot::test", "our info line");
    tracing::debug!(target: "cinepilot::test", "our debug line, below the file's filter");
    // A dependency logging through the `log` crate (as eframe and wgpu do).
    log::warn!(target: "wgpu_core::device", "a dependency's warning");
    log::info!(target: "wgpu_core::device", "a dependency's info, below the file's filter");
    assert!(
        cinepilot::record::logging::init(None).is_err(),
        "a second logger is refused"
    );
    // The record's ticker flushes within half a second.
    std::thread::sleep(Duration::from_millis(1500));
    let text = std::fs::read_to_string(&path).expect("the log file");
    assert!(text.contains("our info line"), "{text}");
    assert!(text.contains("a dependency's warning"), "{text}");
    assert!(
        !text.contains("debug line") && !text.contains("dependency's info"),
        "{text}"
    );
    assert!(
        !text.contains('\u{1b}'),
        "no colour codes in the file: {text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
