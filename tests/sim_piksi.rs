//! The simulated Piksi (issue 4): its frames decode with the project's own decoder in the real
//! receiver's schedule; its errors, pooled over many short seeded runs, reproduce the paper's
//! Table 1; its IMU agrees with the truth; fix loss and recovery follow the controls; and its
//! UDP emitter delivers to loopback and nowhere else.

use std::collections::BTreeMap;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

use cinepilot::core::geometry::Vec3;
use cinepilot::sim::piksi::{
    FixRequest, LinkImpairment, Motion, MotionScript, MotionTarget, NoiseProfile, PiksiConfig,
    PiksiEmitter, SimError, SimPiksi,
};
use cinepilot::tracking::{GeodeticOrigin, decode_all, type_name};
use sbp::Sbp;

const SENDER: u16 = 31183;

fn origin() -> GeodeticOrigin {
    GeodeticOrigin {
        lat_deg: 37.831_231,
        lon_deg: -122.286_503,
        height_m: -17.4,
    }
}

fn sim(profile: NoiseProfile, script: MotionScript, seed: u64) -> SimPiksi {
    let motion = Motion::new(script, Vec3::new(3.0, -4.0, 0.0), 0.6);
    SimPiksi::new(PiksiConfig::new(SENDER, profile, motion, origin(), seed))
}

fn bytes_of(messages: impl IntoIterator<Item = Sbp>) -> Vec<u8> {
    messages
        .into_iter()
        .flat_map(|m| sbp::to_vec(&m).expect("encodes"))
        .collect()
}

/// Seconds since the start of the run from a navigation message's time of week.
fn run_time_s(sim: &SimPiksi, tow_ms: u32) -> f64 {
    f64::from(tow_ms - sim.config().start_tow_ms) / 1000.0
}

#[test]
fn frames_decode_in_the_receivers_schedule_and_order() {
    let mut sim = sim(NoiseProfile::rtk(), MotionScript::walking(), 1);
    let generated = sim.advance_to(2.995);
    let (due_s, originals): (Vec<f64>, Vec<Sbp>) = generated.into_iter().unzip();
    let (decoded, stats) = decode_all(&bytes_of(originals.clone())[..]);
    assert_eq!(decoded, originals);
    assert_eq!(
        (stats.crc_errors, stats.parse_errors, stats.skipped_bytes),
        (0, 0, 0)
    );
    let expected = [
        ("MsgImuRaw", 300),
        ("MsgGpsTime", 30),
        ("MsgPosLlh", 30),
        ("MsgVelNed", 30),
        ("MsgBaselineNed", 30),
        ("MsgImuAux", 3),
        ("MsgHeartbeat", 3),
    ];
    let by_type: Vec<(&str, u64)> = expected
        .iter()
        .map(|(name, _)| (*name, stats.by_type.get(*name).copied().unwrap_or(0)))
        .collect();
    assert_eq!(by_type, expected.to_vec());
    assert_eq!(stats.frames, 426);
    // Every second alike.
    for second in 0..3 {
        let mut counts: BTreeMap<String, u32> = BTreeMap::new();
        for (t_s, m) in due_s.iter().zip(&decoded) {
            if t_s.floor() as i32 == second {
                *counts.entry(type_name(m)).or_default() += 1;
            }
        }
        assert_eq!(counts["MsgImuRaw"], 100, "second {second}");
        assert_eq!(counts["MsgPosLlh"], 10);
        assert_eq!((counts["MsgImuAux"], counts["MsgHeartbeat"]), (1, 1));
    }
    // Each epoch: GPS_TIME, POS_LLH, VEL_NED, BASELINE_NED back to back, one time of week,
    // 100 ms apart; IMU_RAW 10 ms apart on GNSS time; one sender throughout.
    let start_tow = sim.config().start_tow_ms;
    let mut epochs = 0;
    let mut imu_tows = Vec::new();
    for (i, m) in decoded.iter().enumerate() {
        assert_eq!(sbp::SbpMessage::sender_id(m), Some(SENDER));
        match m {
            Sbp::MsgGpsTime(time) => {
                let Sbp::MsgPosLlh(llh) = &decoded[i + 1] else {
                    panic!("POS_LLH after GPS_TIME")
                };
                let Sbp::MsgVelNed(vel) = &decoded[i + 2] else {
                    panic!("VEL_NED next")
                };
                let Sbp::MsgBaselineNed(baseline) = &decoded[i + 3] else {
                    panic!("BASELINE_NED last")
                };
                assert_eq!(time.tow, start_tow + 100 * epochs);
                assert_eq!((time.wn, time.flags), (2259, 1));
                assert!(llh.tow == time.tow && vel.tow == time.tow && baseline.tow == time.tow);
                assert_eq!((llh.flags, baseline.flags, vel.flags), (4, 4, 1));
                assert_eq!((llh.h_accuracy, llh.v_accuracy, llh.n_sats), (7, 20, 15));
                epochs += 1;
            }
            Sbp::MsgImuRaw(raw) => imu_tows.push((raw.tow, raw.tow_f)),
            _ => {}
        }
    }
    assert_eq!(epochs, 30);
    for (k, (tow, tow_f)) in imu_tows.iter().enumerate() {
        assert_eq!((*tow, *tow_f), (start_tow + 10 * k as u32, 0));
    }
}

/// Measured minus true antenna at every POS_LLH of `runs` seeded runs of `duration_s`:
/// `(CEP95 of the horizontal error, standard deviation of the vertical error, samples)`.
fn pooled_errors(profile: fn() -> NoiseProfile, runs: u64, duration_s: f64) -> (f64, f64, usize) {
    let mut horizontal = Vec::new();
    let mut vertical = Vec::new();
    for seed in 0..runs {
        let mut sim = sim(profile(), MotionScript::walking(), 1000 + seed);
        let nav: Vec<Sbp> = sim
            .advance_to(duration_s)
            .into_iter()
            .map(|(_, m)| m)
            .filter(|m| matches!(m, Sbp::MsgPosLlh(_)))
            .collect();
        let (decoded, _) = decode_all(&bytes_of(nav)[..]);
        for m in decoded {
            let Sbp::MsgPosLlh(p) = m else { continue };
            let truth = sim.truth(run_time_s(&sim, p.tow));
            let error = origin().enu_m(p.lat, p.lon, p.height) - truth.antenna_m;
            horizontal.push(error.x.hypot(error.y));
            vertical.push(error.z);
        }
    }
    horizontal.sort_by(f64::total_cmp);
    let n = horizontal.len();
    let cep95 = horizontal[(0.95 * n as f64).ceil() as usize - 1];
    let mean = vertical.iter().sum::<f64>() / n as f64;
    let variance = vertical.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (cep95, variance.sqrt(), n)
}

#[test]
fn rtk_errors_pooled_over_short_runs_reproduce_table_1() {
    let (cep95, altitude_sigma, n) = pooled_errors(NoiseProfile::rtk, 1000, 2.95);
    eprintln!("rtk: CEP95 {cep95:.4} m, altitude sigma {altitude_sigma:.4} m, {n} fixes");
    assert!((cep95 / 0.017 - 1.0).abs() < 0.10, "CEP95 {cep95}");
    assert!(
        (altitude_sigma / 0.020 - 1.0).abs() < 0.10,
        "sigma {altitude_sigma}"
    );
}

#[test]
fn conventional_errors_pooled_over_short_runs_reproduce_table_1() {
    let (cep95, altitude_sigma, n) = pooled_errors(NoiseProfile::conventional, 1000, 2.95);
    eprintln!("conventional: CEP95 {cep95:.4} m, altitude sigma {altitude_sigma:.4} m, {n} fixes");
    assert!((cep95 / 1.68 - 1.0).abs() < 0.10, "CEP95 {cep95}");
    assert!(
        (altitude_sigma / 0.108 - 1.0).abs() < 0.10,
        "sigma {altitude_sigma}"
    );
}

#[test]
fn conventional_reports_single_point_and_no_baseline_even_when_forced_to_fix() {
    let mut sim = sim(NoiseProfile::conventional(), MotionScript::Standing, 5);
    sim.set_fix(FixRequest::Fixed);
    for (_, m) in sim.advance_to(1.0) {
        match m {
            Sbp::MsgPosLlh(p) => {
                assert_eq!((p.flags, p.h_accuracy, p.v_accuracy), (1, 686, 108));
            }
            Sbp::MsgBaselineNed(b) => {
                assert_eq!((b.flags, b.n, b.e, b.d, b.n_sats), (0, 0, 0, 0, 0))
            }
            _ => {}
        }
    }
}

/// `(acc, gyr)` of every IMU_RAW in SI units, and the imu_conf of the IMU_AUX.
fn imu_samples(messages: &[(f64, Sbp)]) -> (Vec<(f64, Vec3, Vec3)>, u8) {
    let conf = messages
        .iter()
        .find_map(|(_, m)| match m {
            Sbp::MsgImuAux(aux) => Some(aux.imu_conf),
            _ => None,
        })
        .expect("an IMU_AUX");
    assert_eq!(conf, 66, "±8 g, ±125 °/s as the recording");
    let accel_per_count = 8.0 * 9.80665 / 32768.0;
    let gyro_per_count = 125f64.to_radians() / 32768.0;
    let samples = messages
        .iter()
        .filter_map(|(t_s, m)| match m {
            Sbp::MsgImuRaw(r) => Some((
                *t_s,
                Vec3::new(r.acc_x.into(), r.acc_y.into(), r.acc_z.into()) * accel_per_count,
                Vec3::new(r.gyr_x.into(), r.gyr_y.into(), r.gyr_z.into()) * gyro_per_count,
            )),
            _ => None,
        })
        .collect();
    (samples, conf)
}

#[test]
fn at_rest_the_imu_reads_one_g_up_and_no_rotation() {
    let mut sim = sim(NoiseProfile::rtk(), MotionScript::Standing, 2);
    let (samples, _) = imu_samples(&sim.advance_to(2.0));
    let n = samples.len() as f64;
    let accel = samples.iter().map(|s| s.1).sum::<Vec3>() / n;
    let gyro = samples.iter().map(|s| s.2).sum::<Vec3>() / n;
    // Specific force: -1 g on body z (down), as the real recording's -4169 counts at ±8 g.
    assert!((accel.norm() / 9.80665 - 1.0).abs() < 0.03, "{accel:?}");
    assert!(
        accel.z < -9.5 && accel.x.abs() < 0.2 && accel.y.abs() < 0.2,
        "{accel:?}"
    );
    // Only the turn-on bias (0.3 °/s one sigma per axis) remains: within 5 sigma.
    assert!(gyro.amax() < 5.0 * 0.3f64.to_radians(), "{gyro:?}");
}

#[test]
fn the_gyro_integrates_to_the_true_heading_change_of_a_head_turn() {
    let mut sim = sim(NoiseProfile::rtk(), MotionScript::head_turn(), 3);
    let (samples, _) = imu_samples(&sim.advance_to(5.0));
    // Trapezoids over each quarter period of the 5 s sweep (heading 0.6 rad ± 60°).
    for (from_s, to_s) in [(0.0, 1.25), (1.25, 3.75), (3.75, 5.0)] {
        let window: Vec<_> = samples
            .iter()
            .filter(|s| s.0 >= from_s - 1e-9 && s.0 <= to_s + 1e-9)
            .collect();
        let integrated: f64 = window
            .windows(2)
            .map(|w| 0.5 * (w[0].2.z + w[1].2.z) * (w[1].0 - w[0].0))
            .sum();
        let truth = sim.truth(to_s).heading_rad - sim.truth(from_s).heading_rad;
        assert!(
            (integrated - truth).abs() < 1.5f64.to_radians(),
            "{from_s}..{to_s}: gyro {integrated} rad, truth {truth} rad"
        );
        assert!(truth.abs() > 1.0);
    }
}

/// `(due, POS_LLH flags, BASELINE_NED flags)` of each epoch.
fn epoch_flags(messages: &[(f64, Sbp)]) -> Vec<(f64, u8, u8)> {
    let mut out = Vec::new();
    for (t_s, m) in messages {
        match m {
            Sbp::MsgPosLlh(p) => out.push((*t_s, p.flags, 0)),
            Sbp::MsgBaselineNed(b) => out.last_mut().expect("POS_LLH first").2 = b.flags,
            _ => {}
        }
    }
    out
}

#[test]
fn forced_fix_loss_sends_flags_zero_and_recovery_goes_float_then_fixed() {
    let mut sim = sim(NoiseProfile::rtk(), MotionScript::Swaying, 4);
    let before = sim.advance_to(1.0);
    assert!(epoch_flags(&before).iter().all(|e| (e.1, e.2) == (4, 4)));
    sim.set_fix(FixRequest::NoFix);
    let outage = sim.advance_to(2.0);
    assert_eq!(epoch_flags(&outage).len(), 10);
    for (_, m) in &outage {
        match m {
            Sbp::MsgGpsTime(t) => assert_eq!(t.flags, 2, "time propagated"),
            Sbp::MsgPosLlh(p) => {
                assert_eq!(
                    (p.flags, p.n_sats, p.lat, p.lon, p.height),
                    (0, 0, 0.0, 0.0, 0.0)
                );
            }
            Sbp::MsgVelNed(v) => assert_eq!((v.flags, v.n, v.e, v.d), (0, 0, 0, 0)),
            Sbp::MsgBaselineNed(b) => assert_eq!((b.flags, b.n, b.e, b.d), (0, 0, 0, 0)),
            _ => {}
        }
    }
    sim.set_fix(FixRequest::Auto);
    let recovery = epoch_flags(&sim.advance_to(6.0));
    // Float for 2 s (ambiguity resolution), then fixed again.
    for (t_s, llh, baseline) in recovery {
        let expected = if t_s < 4.1 - 1e-9 { 3 } else { 4 };
        assert_eq!((llh, baseline), (expected, expected), "t {t_s}");
    }
    sim.set_fix(FixRequest::Spp);
    let spp = epoch_flags(&sim.advance_to(7.0));
    assert!(spp.iter().all(|e| (e.1, e.2) == (1, 0)), "{spp:?}");
    sim.set_fix(FixRequest::Float);
    let float = epoch_flags(&sim.advance_to(8.0));
    assert!(float.iter().all(|e| (e.1, e.2) == (3, 3)), "{float:?}");
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_does_not() {
    let run = |seed| {
        let mut s = sim(NoiseProfile::rtk(), MotionScript::Swaying, seed);
        bytes_of(s.advance_to(3.0).into_iter().map(|(_, m)| m))
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn the_interactive_subject_walks_to_its_target_and_the_fixes_follow() {
    let mut sim = sim(NoiseProfile::rtk(), MotionScript::interactive(), 6);
    sim.advance_to(1.0);
    let target = MotionTarget {
        ground_m: Vec3::new(8.0, 2.0, 0.0),
        heading_rad: -1.0,
    };
    sim.set_target(target).expect("interactive");
    let messages = sim.advance_to(20.0);
    let end = sim.truth(20.0);
    assert!((end.head_m - Vec3::new(8.0, 2.0, 1.65)).norm() < 1e-9);
    assert!((end.heading_rad + 1.0).abs() < 1e-9);
    let mut peak_speed_m_s: f64 = 0.0;
    for (t_s, m) in &messages {
        let truth = sim.truth(*t_s);
        match m {
            Sbp::MsgPosLlh(p) => {
                let measured = origin().enu_m(p.lat, p.lon, p.height);
                assert!((measured - truth.antenna_m).norm() < 0.06, "t {t_s}");
            }
            Sbp::MsgVelNed(v) => {
                let ned = Vec3::new(v.e.into(), v.n.into(), f64::from(-v.d)) / 1000.0;
                assert!((ned - truth.antenna_velocity_m_s).norm() < 0.15, "t {t_s}");
                peak_speed_m_s = peak_speed_m_s.max(truth.head_velocity_m_s.norm());
            }
            _ => {}
        }
    }
    assert!(
        (1.0..1.3).contains(&peak_speed_m_s),
        "peak {peak_speed_m_s} m/s"
    );
    let mut standing = self::sim(NoiseProfile::rtk(), MotionScript::Standing, 6);
    assert!(matches!(
        standing.set_target(target),
        Err(SimError::NotInteractive)
    ));
}

/// Every datagram that arrives within `for_s`, each decoded on its own.
fn receive(socket: &UdpSocket, for_s: f64) -> Vec<(Instant, Vec<Sbp>)> {
    let end = Instant::now() + Duration::from_secs_f64(for_s);
    let mut buf = [0u8; 512];
    let mut out = Vec::new();
    while Instant::now() < end {
        if let Ok(n) = socket.recv(&mut buf) {
            out.push((Instant::now(), decode_all(&buf[..n]).0));
        }
    }
    out
}

fn loopback_receiver() -> UdpSocket {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    socket
        .set_read_timeout(Some(Duration::from_millis(20)))
        .expect("a timeout");
    socket
}

#[test]
fn the_emitter_delivers_one_frame_per_datagram_and_obeys_its_controls() {
    let receiver = loopback_receiver();
    let sim = sim(NoiseProfile::rtk(), MotionScript::Standing, 8);
    let emitter = PiksiEmitter::spawn(
        "helmet-a",
        sim,
        receiver.local_addr().expect("bound"),
        LinkImpairment::default(),
    )
    .expect("loopback is fine");
    let control = emitter.control();
    let got = receive(&receiver, 1.25);
    assert!(got.iter().all(|(_, frames)| frames.len() == 1));
    let count = |name: &str| got.iter().filter(|(_, f)| type_name(&f[0]) == name).count();
    assert!(count("MsgImuRaw") >= 100, "{} IMU_RAW", count("MsgImuRaw"));
    assert!(count("MsgPosLlh") >= 10 && count("MsgHeartbeat") >= 1);
    // Fix loss through the control handle.
    control.set_fix(FixRequest::NoFix);
    std::thread::sleep(Duration::from_millis(150));
    // Whatever was generated before the change is in the socket's buffer by now: drain it.
    let _ = receive(&receiver, 0.05);
    let lost_fix = receive(&receiver, 0.3);
    let flags: Vec<u8> = lost_fix
        .iter()
        .filter_map(|(_, f)| match &f[0] {
            Sbp::MsgPosLlh(p) => Some(p.flags),
            _ => None,
        })
        .collect();
    assert!(
        !flags.is_empty() && flags.iter().all(|&f| f == 0),
        "{flags:?}"
    );
    // Total loss: nothing arrives.
    control.set_loss_probability(1.0);
    std::thread::sleep(Duration::from_millis(100));
    let _ = receive(&receiver, 0.05);
    assert!(receive(&receiver, 0.3).is_empty());
    assert!(matches!(
        control.set_target(MotionTarget {
            ground_m: Vec3::zeros(),
            heading_rad: 0.0,
        }),
        Err(SimError::NotInteractive)
    ));
    assert!(control.now_s() > 1.5);
    let stats = emitter.stop();
    assert!(
        stats.dropped > 0 && stats.sent >= got.len() as u64,
        "{stats:?}"
    );
    assert_eq!(stats.generated, stats.sent + stats.dropped, "{stats:?}");
}

#[test]
fn extra_delay_holds_every_frame_back() {
    let receiver = loopback_receiver();
    let sim = sim(NoiseProfile::rtk(), MotionScript::Standing, 9);
    let started = Instant::now();
    let emitter = PiksiEmitter::spawn(
        "delayed",
        sim,
        receiver.local_addr().expect("bound"),
        LinkImpairment {
            loss_probability: 0.0,
            extra_delay_s: 0.3,
        },
    )
    .expect("loopback is fine");
    let got = receive(&receiver, 0.6);
    let first = got.first().expect("frames arrive").0;
    assert!(
        first - started >= Duration::from_millis(290),
        "{:?}",
        first - started
    );
    emitter.stop();
}

#[test]
fn a_target_off_loopback_is_refused() {
    let sim = sim(NoiseProfile::rtk(), MotionScript::Standing, 10);
    for target in ["192.0.2.10:55555", "0.0.0.0:55555", "[2001:db8::1]:55555"] {
        let err = PiksiEmitter::spawn(
            "x",
            sim.clone(),
            target.parse().expect("an address"),
            LinkImpairment::default(),
        )
        .err()
        .expect("refused");
        assert!(matches!(err, SimError::NotLoopback(_)), "{err}");
        assert!(err.to_string().contains("loopback"), "{err}");
    }
}
