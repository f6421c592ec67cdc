//! `cinepilot track` through the real binary: the DESIGN section 7 line format on the real
//! recordings, the summary against the `sbp` crate's own decoder, a field configuration, and
//! bad input.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::collections::BTreeMap;

use binary::{bad_input, cinepilot, text};
use serde_json::Value;

fn recording(name: &str) -> String {
    format!("file://tests/data/sbp/{name}")
}

/// Run `track` and split its output into state lines and the summary.
fn track(args: &[&str]) -> (Vec<Value>, Value) {
    let mut all = vec!["track"];
    all.extend_from_slice(args);
    let out = cinepilot(&all);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    let mut lines: Vec<Value> = text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every line is JSON"))
        .collect();
    let summary = lines.pop().expect("a summary line");
    (lines, summary["summary"].clone())
}

/// Message counts per type by the `sbp` crate's own framer and parser.
fn reference_counts(name: &str) -> (u64, BTreeMap<String, u64>) {
    let file = std::fs::File::open(format!("tests/data/sbp/{name}")).expect("recording");
    let mut counts = BTreeMap::new();
    let mut frames = 0;
    for msg in sbp::iter_messages(std::io::BufReader::new(file)).flatten() {
        frames += 1;
        *counts
            .entry(cinepilot::tracking::type_name(&msg))
            .or_default() += 1;
    }
    (frames, counts)
}

#[test]
fn the_relay_prints_one_fixed_state_per_epoch_and_a_summary_the_sbp_crate_agrees_with() {
    let name = "swift-toolbox__piksi-relay-1min.sbp";
    let (states, summary) = track(&["--source", &recording(name), "--fast"]);
    assert_eq!(states.len(), 661);
    let keys = [
        "fix", "gaze", "position", "sigma_m", "stale", "t", "tracker", "velocity",
    ];
    for state in &states {
        let object = state.as_object().expect("an object");
        let mut have: Vec<&str> = object.keys().map(String::as_str).collect();
        have.sort();
        assert_eq!(have, keys);
        assert_eq!(state["fix"], "fixed");
        assert_eq!(state["tracker"], "tracker");
        assert_eq!(state["stale"], false);
        assert!(state["gaze"].is_null());
        assert_eq!(state["position"].as_array().map(Vec::len), Some(3));
        // The origin is the first fix: a static receiver stays within centimetres of it.
        let p: Vec<f64> = serde_json::from_value(state["position"].clone()).expect("numbers");
        assert!(p.iter().map(|v| v * v).sum::<f64>().sqrt() < 0.15, "{p:?}");
    }
    let times: Vec<f64> = states.iter().map(|s| s["t"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| (w[1] - w[0] - 0.1).abs() < 1e-6));
    assert_eq!(summary["frames"], 9_739);
    assert_eq!(summary["crc_errors"], 0);
    let (frames, counts) = reference_counts(name);
    assert_eq!(summary["frames"].as_u64(), Some(frames));
    let by_type: BTreeMap<String, u64> =
        serde_json::from_value(summary["by_type"].clone()).expect("counts");
    assert_eq!(by_type, counts);
}

#[test]
fn the_imu_recording_agrees_with_the_sbp_crate_and_its_sbas_fix_is_stale() {
    let name = "libsbp__filter.sbp";
    let (states, summary) = track(&["--source", &recording(name), "--fast"]);
    assert_eq!(states.len(), 160);
    assert!(
        states
            .iter()
            .all(|s| s["fix"] == "sbas" && s["stale"] == true)
    );
    let (frames, counts) = reference_counts(name);
    assert_eq!(summary["frames"].as_u64(), Some(frames));
    let by_type: BTreeMap<String, u64> =
        serde_json::from_value(summary["by_type"].clone()).expect("counts");
    assert_eq!(by_type, counts);
    assert_eq!(by_type["MsgImuRaw"], 1_622);
}

#[test]
fn the_short_recording_reports_the_reference_decoder_s_nine_crc_failures() {
    let (_, summary) = track(&[
        "--source",
        &recording("libsbp__short.sbp"),
        "--fast",
        "--name",
        "cold",
    ]);
    // libsbp's Python framer (sbp 6.5.2) counts 2,382 frames and 9 CRC mismatches.
    assert_eq!(summary["crc_errors"], 9);
    assert_eq!(summary["frames"], 2_382);
    let (frames, counts) = reference_counts("libsbp__short.sbp");
    assert_eq!(summary["frames"].as_u64(), Some(frames));
    let by_type: BTreeMap<String, u64> =
        serde_json::from_value(summary["by_type"].clone()).expect("counts");
    assert_eq!(by_type, counts);
}

#[test]
fn a_field_configuration_names_the_tracker_and_sets_the_origin() {
    let dir = temp_dir::TempDir::new("cli_track", "config");
    let root = env!("CARGO_MANIFEST_DIR");
    // The relay's base station is 99.7 km away; a configured origin at the rover's first fix
    // (37.8312312410372, -122.28650360657612, -17.418...) makes the positions small again.
    let config = dir.write(
        "field.toml",
        &format!(
            r#"
[base]
lat_deg = 37.8312312410372
lon_deg = -122.28650360657612
alt_m = -17.418076930735563

[[trackers]]
role = "Ana"
source = "file://{root}/tests/data/sbp/swift-toolbox__piksi-relay-1min.sbp"
sender_id = 31183
lever_arm_m = [0.0, 0.0, 0.25]
"#
        ),
    );
    let (states, summary) = track(&["--config", config.to_str().unwrap(), "--fast"]);
    assert_eq!(states.len(), 661);
    assert!(states.iter().all(|s| s["tracker"] == "Ana"));
    // The head centre is 25 cm below the antenna (body z is down).
    let up: f64 = states
        .iter()
        .map(|s| s["position"][2].as_f64().unwrap())
        .sum::<f64>()
        / states.len() as f64;
    assert!((up + 0.25).abs() < 0.05, "mean up {up} m");
    assert_eq!(summary["frames"], 9_739);
}

#[test]
fn bad_sources_and_configurations_exit_2_naming_the_problem() {
    let e = bad_input(&["track", "--source", "tcp://nowhere"]);
    assert!(e.contains("--source") && e.contains("HOST:PORT"), "{e}");
    let e = bad_input(&["track", "--source", "file://tests/data/sbp/missing.sbp"]);
    assert!(e.contains("missing.sbp"), "{e}");
    let dir = temp_dir::TempDir::new("cli_track", "bad");
    let config = dir.write("field.toml", "[base]\nlat_deg = 37.0\nlon_deg = -122.0\n");
    let e = bad_input(&["track", "--config", config.to_str().unwrap()]);
    assert!(e.contains("field.toml") && e.contains("base.alt_m"), "{e}");
}
