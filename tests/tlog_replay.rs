//! Telemetry logs: the real ArduSub recording in `tests/data/mavlink` read frame by frame with
//! pymavlink's counts, and a log written by the writer read back exactly.

#[path = "support/temp_dir.rs"]
mod temp_dir;

use std::collections::BTreeMap;

use cinepilot::link::{TlogWriter, encode_v2, read_tlog};
use mavlink::MavHeader;
use mavlink::Message;
use mavlink::dialects::ardupilotmega::{ATTITUDE_DATA, MavMessage};

#[test]
fn the_real_ardusub_log_reads_with_pymavlink_s_counts() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/mavlink/ardusub_log_tools__small_ardusub.tlog"
    );
    let bytes = std::fs::read(path).expect("the recording");
    let (records, counts) = read_tlog(&bytes);
    // pymavlink 2.4.50 (ardupilotmega): 35,912 messages and 4 BAD_DATA (CRC mismatches in
    // messages 259, 269, 260 and 262).
    assert_eq!(counts.messages, 35_912, "{counts:?}");
    assert_eq!(counts.bad, 4, "{counts:?}");
    let mut by_name: BTreeMap<&str, u64> = BTreeMap::new();
    for r in &records {
        *by_name.entry(r.frame.message.message_name()).or_default() += 1;
    }
    assert_eq!(by_name["ATTITUDE"], 5_245);
    assert_eq!(by_name["HEARTBEAT"], 1_056);
    assert_eq!(by_name["GLOBAL_POSITION_INT"], 792);
    assert_eq!(by_name.len(), 46);
    // Timestamps never run backwards by more than a moment, and span the recording's 263 s.
    let first = records.first().expect("records").unix_us;
    let last = records.last().expect("records").unix_us;
    assert!(
        (260e6..270e6).contains(&((last - first) as f64)),
        "{first} {last}"
    );
}

#[test]
fn a_written_log_parses_back_frame_by_frame() {
    let dir = temp_dir::TempDir::new("tlog_replay", "roundtrip");
    let mut writer = TlogWriter::create_in(&dir.0).expect("create");
    let name = writer
        .path()
        .file_name()
        .unwrap()
        .to_string_lossy()
        .to_string();
    assert!(
        name.starts_with("cinepilot-") && name.ends_with(".tlog"),
        "{name}"
    );
    let mut sent = Vec::new();
    for k in 0..50u8 {
        let msg = MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: u32::from(k) * 100,
            roll: 0.01 * f32::from(k),
            pitch: 0.0,
            yaw: 1.0,
            rollspeed: 0.0,
            pitchspeed: 0.0,
            yawspeed: 0.0,
        });
        let header = MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: k,
        };
        let bytes = encode_v2(header, &msg);
        writer
            .write_frame_at(1_000_000 + u64::from(k), &bytes)
            .expect("write");
        sent.push(bytes);
    }
    let path = writer.path().to_owned();
    drop(writer);
    let (records, counts) = read_tlog(&std::fs::read(path).expect("read"));
    assert_eq!(
        (counts.messages, counts.bad, counts.skipped_bytes),
        (50, 0, 0)
    );
    for (k, (r, bytes)) in records.iter().zip(&sent).enumerate() {
        assert_eq!(r.unix_us, 1_000_000 + k as u64);
        assert_eq!(&r.frame.bytes, bytes);
    }
}
