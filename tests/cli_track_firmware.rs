//! `cinepilot track` through the real binary on recordings from older firmware and on bad
//! recordings (issue 14, point 3): a firmware 1.1.x recording (messages without a solution at
//! `tow = 0`) gives one state per epoch with a position, in time order, with no phantom
//! `invalid` state and a fix change only where the receiver's fix changed, in the Piksi's order
//! and with MSG_VEL_NED after MSG_BASELINE_NED; a directory is an error (exit 2); an empty or
//! all-junk recording says so on stderr and still prints the summary.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/firmware_streams.rs"]
mod firmware_streams;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use binary::{bad_input, cinepilot, text};
use cinepilot::sim::piksi::{EpochStyle, FixRequest, NavMessage};
use firmware_streams::{expected, frames, stream};
use serde_json::Value;

/// Run `track --fast` on `path`: (states, summary, stderr).
fn track(path: &std::path::Path) -> (Vec<Value>, Value, String) {
    let url = format!("file://{}", path.display());
    let out = cinepilot(&["track", "--source", &url, "--fast"]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let mut lines: Vec<Value> = text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every line is JSON"))
        .collect();
    let summary = lines.pop().expect("a summary line");
    (lines, summary["summary"].clone(), stderr)
}

#[test]
fn a_firmware_1_1_recording_gives_one_state_per_epoch_in_time_order_in_either_order() {
    let dir = temp_dir::TempDir::new("cli_track_firmware", "legacy");
    // Fixed RTK, a second of single point (baseline and velocity at tow 0), fixed again.
    let schedule = [(1.0, FixRequest::Spp), (2.0, FixRequest::Fixed)];
    let velocity_last = [
        NavMessage::GpsTime,
        NavMessage::PosLlh,
        NavMessage::BaselineNed,
        NavMessage::VelNed,
    ];
    for (name, order) in [
        ("piksi-order", EpochStyle::FIRMWARE_1_1.order),
        ("velocity-last", velocity_last),
    ] {
        let style = EpochStyle {
            order,
            ..EpochStyle::FIRMWARE_1_1
        };
        let messages = stream(style, &schedule, 3.0);
        let epochs = expected(&messages);
        let path = dir.0.join(format!("{name}.sbp"));
        std::fs::write(&path, frames(&messages)).expect("write");
        let (states, summary, stderr) = track(&path);
        assert_eq!(states.len(), epochs.len(), "{name}: {stderr}");
        assert_eq!(states.len(), 31);
        let times: Vec<f64> = states.iter().map(|s| s["t"].as_f64().unwrap()).collect();
        assert!(
            times.windows(2).all(|w| (w[1] - w[0] - 0.1).abs() < 1e-6),
            "{name}: {times:?}"
        );
        assert!(states.iter().all(|s| s["fix"] != "invalid"), "{name}");
        let spp = states.iter().filter(|s| s["fix"] == "spp").count();
        assert_eq!(spp, 10, "{name}");
        let fix_lines: Vec<&str> = stderr.lines().filter(|l| l.contains(": fix ")).collect();
        assert_eq!(
            fix_lines,
            ["tracker: fix fixed -> spp", "tracker: fix spp -> fixed"],
            "{name}: {stderr}"
        );
        assert_eq!(summary["by_type"]["MsgBaselineNed"], 31);
    }
}

#[test]
fn a_directory_as_a_recording_exits_2_naming_it() {
    let dir = temp_dir::TempDir::new("cli_track_firmware", "directory");
    let url = format!("file://{}", dir.0.display());
    let e = bad_input(&["track", "--source", &url]);
    assert!(
        e.contains(&dir.0.display().to_string()) && e.contains("directory"),
        "{e}"
    );
}

#[test]
fn empty_and_all_junk_recordings_say_so_and_still_print_the_summary() {
    let dir = temp_dir::TempDir::new("cli_track_firmware", "junk");
    let empty = dir.0.join("empty.sbp");
    std::fs::write(&empty, b"").expect("write");
    let (states, summary, stderr) = track(&empty);
    assert!(states.is_empty());
    assert_eq!(summary["frames"], 0);
    assert!(
        stderr.contains("empty.sbp") && stderr.contains("is empty"),
        "{stderr}"
    );
    // Text (no 0x55 preamble in it), and a frame whose CRC does not match.
    let junk = dir.0.join("junk.sbp");
    let mut bytes = b"not an SBP recording\n".repeat(50);
    let mut frame = frames(&stream(EpochStyle::PIKSI_MULTI, &[], 0.0)[..1]);
    frame[8] ^= 0x10;
    bytes.extend_from_slice(&frame);
    std::fs::write(&junk, &bytes).expect("write");
    let (states, summary, stderr) = track(&junk);
    assert!(states.is_empty());
    assert_eq!(
        (summary["frames"].as_u64(), summary["crc_errors"].as_u64()),
        (Some(0), Some(1))
    );
    assert!(
        stderr.contains("junk.sbp") && stderr.contains("no SBP frame") && stderr.contains("junk"),
        "{stderr}"
    );
}
