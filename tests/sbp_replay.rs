//! Replaying the real Piksi recordings in `tests/data/sbp` (see its README for their provenance
//! and the reference decoder's counts): frames per type and CRC failures per file.

use std::fs::File;
use std::path::PathBuf;

use cinepilot::tracking::{StreamStats, decode_all};

fn recording(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/sbp")
        .join(name)
}

fn stats(name: &str) -> StreamStats {
    let file = File::open(recording(name)).expect("the recording is in tests/data/sbp");
    decode_all(std::io::BufReader::new(file)).1
}

fn of_type(stats: &StreamStats, name: &str) -> u64 {
    stats.by_type.get(name).copied().unwrap_or(0)
}

#[test]
fn the_fixed_rtk_relay_has_661_epochs_and_no_crc_errors() {
    let s = stats("swift-toolbox__piksi-relay-1min.sbp");
    assert_eq!(s.frames, 9_739);
    assert_eq!(s.crc_errors, 0);
    for name in ["MsgBaselineNed", "MsgPosLlh", "MsgVelNed"] {
        assert_eq!(of_type(&s, name), 661, "{name}");
    }
}

#[test]
fn the_imu_recording_has_its_imu_and_navigation_messages() {
    let s = stats("libsbp__filter.sbp");
    assert_eq!(of_type(&s, "MsgImuRaw"), 1_622);
    for name in ["MsgPosLlhCov", "MsgVelNedCov"] {
        assert_eq!(of_type(&s, name), 160, "{name}");
    }
    assert!(of_type(&s, "MsgImuAux") > 0 && of_type(&s, "MsgMagRaw") > 0);
}

#[test]
fn the_short_recording_resyncs_over_its_junk_and_counts_six_crc_failures() {
    let s = stats("libsbp__short.sbp");
    assert_eq!(s.crc_errors, 6, "{s:?}");
    // 1.4 kB of zero bytes lead the file; everything else is frames or false preambles.
    assert!(s.skipped_bytes >= 1_400, "{s:?}");
    // The `sbp` crate's own framer skips a whole false frame after a CRC failure and so loses
    // the real frames it overlaps; resuming one byte on keeps every one of them.
    let file = File::open(recording("libsbp__short.sbp")).expect("the recording");
    let crate_frames = sbp::iter_messages(std::io::BufReader::new(file))
        .filter(|r| r.is_ok())
        .count() as u64;
    assert!(s.frames > crate_frames, "{} vs {crate_frames}", s.frames);
}
