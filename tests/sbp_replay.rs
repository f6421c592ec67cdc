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

/// Every MSG_POS_LLH and MSG_BASELINE_NED of a recording, in order, by time of week (ms).
fn navigation(
    name: &str,
) -> (
    Vec<sbp::messages::navigation::MsgPosLlh>,
    Vec<sbp::messages::navigation::MsgBaselineNed>,
) {
    let file = File::open(recording(name)).expect("the recording");
    let (messages, _) = decode_all(std::io::BufReader::new(file));
    let mut llh = Vec::new();
    let mut baselines = Vec::new();
    for m in messages {
        match m {
            sbp::Sbp::MsgPosLlh(p) => llh.push(p),
            sbp::Sbp::MsgBaselineNed(b) => baselines.push(b),
            _ => {}
        }
    }
    (llh, baselines)
}

#[test]
fn the_static_relay_is_fixed_rtk_throughout_and_both_position_messages_agree() {
    use cinepilot::tracking::{FixMode, GeodeticOrigin, ned_to_enu};
    let (llh, baselines) = navigation("swift-toolbox__piksi-relay-1min.sbp");
    assert_eq!(llh.len(), 661);
    assert!(
        llh.iter()
            .all(|p| FixMode::of_pos_llh(p.flags) == FixMode::Fixed)
    );
    assert!(
        baselines
            .iter()
            .all(|b| FixMode::of_baseline(b.flags) == FixMode::Fixed)
    );
    let first = &llh[0];
    let origin = GeodeticOrigin {
        lat_deg: first.lat,
        lon_deg: first.lon,
        height_m: first.height,
    };
    let enu: Vec<_> = llh
        .iter()
        .map(|p| origin.enu_m(p.lat, p.lon, p.height))
        .collect();
    // A static receiver in fixed RTK: every epoch within centimetres of the first (RTK error
    // grows about 1 ppm of the baseline, so ~10 cm here; measured 8 cm).
    let spread = enu.iter().map(|p| p.norm()).fold(0.0, f64::max);
    assert!(spread < 0.15, "spread {spread} m");
    // The baseline is ~99.7 km long (a far reference station), and moves with the position:
    // epoch to epoch, both messages see the same centimetre-level motion, to 5 mm (a wrong axis
    // or sign in NED to ENU breaks that: the vertical moves 2.5 cm in some epochs).
    let metres = |b: &sbp::messages::navigation::MsgBaselineNed| {
        ned_to_enu(f64::from(b.n), f64::from(b.e), f64::from(b.d)) / 1000.0
    };
    let length = metres(&baselines[0]).norm();
    assert!(
        (99_000.0..100_500.0).contains(&length),
        "baseline {length} m"
    );
    let by_tow: std::collections::HashMap<u32, usize> =
        llh.iter().enumerate().map(|(i, p)| (p.tow, i)).collect();
    let mut compared = 0;
    for pair in baselines.windows(2) {
        let (Some(&i), Some(&j)) = (by_tow.get(&pair[0].tow), by_tow.get(&pair[1].tow)) else {
            continue;
        };
        let from_baseline = metres(&pair[1]) - metres(&pair[0]);
        let from_llh = enu[j] - enu[i];
        assert!(
            (from_baseline - from_llh).norm() < 0.005,
            "tow {}: {from_baseline:?} vs {from_llh:?}",
            pair[1].tow
        );
        compared += 1;
    }
    assert!(compared > 600, "{compared} epochs compared");
}
