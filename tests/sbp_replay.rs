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
fn the_short_recording_resyncs_over_its_junk_with_the_reference_decoder_s_counts() {
    let s = stats("libsbp__short.sbp");
    // libsbp's Python framer (sbp 6.5.2) reads 2,382 frames and 9 CRC mismatches, and skips
    // 1,608 bytes outside any frame; the `sbp` crate's framer agrees.
    assert_eq!((s.frames, s.crc_errors), (2_382, 9), "{s:?}");
    // 1.4 kB of zero bytes lead the file; the rest is frames or failed frames.
    assert!(s.skipped_bytes >= 1_400, "{s:?}");
    let file = File::open(recording("libsbp__short.sbp")).expect("the recording");
    let mut crate_frames = 0;
    let mut crate_crc_errors = 0;
    for r in sbp::iter_messages(std::io::BufReader::new(file)) {
        match r {
            Ok(_) => crate_frames += 1,
            Err(sbp::DeserializeError::CrcError { .. }) => crate_crc_errors += 1,
            Err(_) => {}
        }
    }
    assert_eq!((s.frames, s.crc_errors), (crate_frames, crate_crc_errors));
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

/// Every state the tracker makes of a recording, with the tracker's counts.
fn tracked(
    name: &str,
) -> (
    Vec<cinepilot::tracking::TrackedState>,
    cinepilot::tracking::tracker::TrackerCounts,
) {
    use cinepilot::tracking::{Tracker, TrackerSettings};
    let file = File::open(recording(name)).expect("the recording");
    let (messages, _) = decode_all(std::io::BufReader::new(file));
    let mut tracker = Tracker::new(TrackerSettings::named("piksi"));
    let mut states: Vec<_> = messages.iter().flat_map(|m| tracker.ingest(m)).collect();
    states.extend(tracker.finish());
    (states, tracker.counts)
}

#[test]
fn the_tracker_follows_the_relay_in_fixed_rtk_from_its_99_km_baseline() {
    use cinepilot::tracking::{FixMode, GeodeticOrigin};
    let (states, counts) = tracked("swift-toolbox__piksi-relay-1min.sbp");
    assert_eq!(states.len(), 661);
    assert_eq!(counts.position_fixes, 661);
    // The base station's own messages (sender 0) are not the rover's.
    assert!(counts.other_sender > 0);
    assert!(states.iter().all(|s| s.fix == FixMode::Fixed && !s.stale));
    assert!(
        states.iter().all(|s| s.gaze.is_none()),
        "no IMU, no heading"
    );
    // The filtered positions, from the baseline, stay with the receiver's own LLH positions in
    // the frame of the first fix (the default origin).
    let (llh, _) = navigation("swift-toolbox__piksi-relay-1min.sbp");
    let origin = GeodeticOrigin {
        lat_deg: llh[0].lat,
        lon_deg: llh[0].lon,
        height_m: llh[0].height,
    };
    let mut worst = 0.0f64;
    let mut sum_sq = 0.0;
    for (state, fix) in states.iter().zip(&llh) {
        assert!((state.t_s - f64::from(fix.tow) / 1000.0).abs() < 1e-9);
        let raw = origin.enu_m(fix.lat, fix.lon, fix.height);
        let d = (state.position_m - raw).norm();
        worst = worst.max(d);
        sum_sq += d * d;
    }
    // The filter smooths the raw fixes' centimetre noise (the receiver reports 13 cm horizontal
    // and 29 cm vertical one-sigma accuracy over this long baseline) and strays no further.
    let rms = (sum_sq / states.len() as f64).sqrt();
    assert!(
        rms < 0.03 && worst < 0.1,
        "filtered vs raw: rms {rms} m, worst {worst} m"
    );
    let last = states.last().expect("states");
    // The published uncertainty is never below the receiver's own figure (29 cm vertical here:
    // its errors are correlated, so the filter cannot average them away).
    let (_, baselines) = navigation("swift-toolbox__piksi-relay-1min.sbp");
    let reported_m = f64::from(baselines.last().expect("baselines").v_accuracy) / 1000.0;
    assert!(
        last.sigma_m >= reported_m && last.sigma_m < reported_m + 0.01,
        "{last:?}"
    );
    assert!(last.velocity_m_s.norm() < 0.05, "{last:?}");
}

#[test]
fn the_imu_recording_gives_a_stable_orientation_at_rest() {
    let (states, counts) = tracked("libsbp__filter.sbp");
    assert_eq!(states.len(), 160);
    assert!(counts.imu_samples > 1_500, "{counts:?}");
    // SBAS is below RTK float: every state is marked stale.
    assert!(states.iter().all(|s| s.stale));
    let attitudes: Vec<_> = states.iter().filter_map(|s| s.orientation).collect();
    assert!(
        attitudes.len() > 140,
        "{} states with an attitude",
        attitudes.len()
    );
    // After a second of settling, the attitude at rest moves less than half a degree (the gyro
    // bias of ~0.2 deg/s is learnt at rest, so the heading does not wander either).
    let settled = &attitudes[10..];
    let reference = settled[0];
    let worst_deg = settled
        .iter()
        .map(|q| (reference.inverse() * q).angle().to_degrees())
        .fold(0.0, f64::max);
    assert!(worst_deg < 0.5, "attitude wanders {worst_deg} deg");
    // Body z points down within a few degrees of the vertical (the unit sits nearly level).
    let down = reference * nalgebra::Vector3::z();
    assert!(down.z < -0.99, "{down:?}");
    // Static and no heading reference: no gaze is claimed.
    assert!(states.iter().all(|s| s.gaze.is_none()));
}

#[test]
fn bytes_per_type_add_up_to_the_file_with_the_skipped_bytes() {
    for name in [
        "swift-toolbox__piksi-relay-1min.sbp",
        "libsbp__filter.sbp",
        "libsbp__short.sbp",
    ] {
        let s = stats(name);
        let size = std::fs::metadata(recording(name))
            .expect("the recording")
            .len();
        let framed: u64 = s.bytes_by_type.values().sum();
        assert_eq!(framed + s.skipped_bytes, size, "{name}: {s:?}");
        assert_eq!(s.bytes_by_type.len(), s.by_type.len());
    }
}
