//! Whole-vehicle scenarios on the pure core: MAVLink messages in, simulated time advanced by
//! hand, behaviour checked against the truth. (The same over UDP is `tests/sim_solo.rs`.)

#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, MavCmd, MavFrame, MavMessage, MavModeFlag, MavParamType, MavResult,
    PARAM_REQUEST_READ_DATA, PARAM_SET_DATA, PositionTargetTypemask,
    SET_POSITION_TARGET_LOCAL_NED_DATA,
};

use super::config::SoloConfig;
use super::modes::FlightMode;
use super::vehicle::SimSolo;
use super::wind::WindConfig;
use crate::core::geometry::Vec3;

fn command(command: MavCmd, params: [f32; 7]) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        param1: params[0],
        param2: params[1],
        param3: params[2],
        param4: params[3],
        param5: params[4],
        param6: params[5],
        param7: params[6],
        command,
        target_system: 1,
        target_component: 1,
        confirmation: 0,
    })
}

fn ack_of(replies: &[MavMessage], cmd: MavCmd) -> Option<MavResult> {
    replies.iter().find_map(|m| match m {
        MavMessage::COMMAND_ACK(a) if a.command == cmd => Some(a.result),
        _ => None,
    })
}

fn set_mode(sim: &mut SimSolo, mode: FlightMode) -> MavResult {
    let flag = f32::from(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits());
    let replies = sim.handle(&command(
        MavCmd::MAV_CMD_DO_SET_MODE,
        [flag, mode.custom_mode() as f32, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    ack_of(&replies, MavCmd::MAV_CMD_DO_SET_MODE).unwrap()
}

fn arm(sim: &mut SimSolo) -> MavResult {
    let replies = sim.handle(&command(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    ack_of(&replies, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM).unwrap()
}

fn takeoff(sim: &mut SimSolo, height_m: f32) -> MavResult {
    let replies = sim.handle(&command(
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, height_m],
    ));
    ack_of(&replies, MavCmd::MAV_CMD_NAV_TAKEOFF).unwrap()
}

/// A LOCAL_NED setpoint from ENU position, velocity and acceleration (None: ignored).
fn local_setpoint(p: Vec3, v: Vec3, a: Option<Vec3>) -> MavMessage {
    let mut mask = PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
    if a.is_none() {
        mask |= PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AX_IGNORE
            | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AY_IGNORE
            | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AZ_IGNORE;
    }
    let a = a.unwrap_or_else(Vec3::zeros);
    MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms: 0,
        x: p.y as f32,
        y: p.x as f32,
        z: -p.z as f32,
        vx: v.y as f32,
        vy: v.x as f32,
        vz: -v.z as f32,
        afx: a.y as f32,
        afy: a.x as f32,
        afz: -a.z as f32,
        yaw: 0.0,
        yaw_rate: 0.0,
        type_mask: mask,
        target_system: 1,
        target_component: 1,
        coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
    })
}

fn run(sim: &mut SimSolo, seconds: f64) -> Vec<MavMessage> {
    sim.step(seconds)
}

/// Boot, GUIDED, arm, take off to `height_m` and settle.
fn airborne(height_m: f32) -> SimSolo {
    let mut sim = SimSolo::new(SoloConfig::default());
    run(&mut sim, 0.5);
    assert_eq!(
        set_mode(&mut sim, FlightMode::Guided),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert_eq!(arm(&mut sim), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(takeoff(&mut sim, height_m), MavResult::MAV_RESULT_ACCEPTED);
    run(&mut sim, f64::from(height_m) / 2.5 + 6.0);
    sim
}

/// The arc: radius 10 m, 2 m/s, starting east-bound, centred 10 m north of the start.
fn arc(t: f64) -> (Vec3, Vec3, Vec3) {
    let (r, v) = (10.0, 2.0);
    let w = v / r;
    let th = w * t;
    (
        Vec3::new(r * th.sin(), r - r * th.cos(), 0.0),
        Vec3::new(v * th.cos(), v * th.sin(), 0.0),
        Vec3::new(-v * w * th.sin(), v * w * th.cos(), 0.0),
    )
}

/// RMS and peak distance to the arc over 10 m (5 s), after 3 s of settling onto it, with
/// 25 Hz setpoints.
pub(super) fn arc_error(with_accel: bool) -> (f64, f64) {
    let mut sim = airborne(10.0);
    let start = sim.truth().position_m;
    let (mut sum, mut n, mut peak) = (0.0, 0, 0.0f64);
    let dt = 0.04;
    for i in 0..200 {
        let t = f64::from(i) * dt;
        let (p, v, a) = arc(t);
        sim.handle(&local_setpoint(start + p, v, with_accel.then_some(a)));
        for k in 0..16 {
            sim.step(dt / 16.0);
            let ts = t + dt * f64::from(k + 1) / 16.0;
            if ts > 3.0 {
                let (p, _, _) = arc(ts);
                let e = (sim.truth().position_m - (start + p)).norm();
                sum += e * e;
                n += 1;
                peak = peak.max(e);
            }
        }
    }
    ((sum / f64::from(n)).sqrt(), peak)
}

#[test]
fn arc_tracking_errors_are_arducopter_sized() {
    let (pv, pv_peak) = arc_error(false);
    let (pva, pva_peak) = arc_error(true);
    println!(
        "10 m radius arc at 2 m/s: p+v RMS {pv:.3} m (peak {pv_peak:.3}), p+v+a RMS {pva:.3} m (peak {pva_peak:.3})"
    );
    assert!((0.2..0.4).contains(&pv), "p+v {pv}");
    assert!((0.04..0.15).contains(&pva), "p+v+a {pva}");
}

#[test]
fn arming_needs_an_armable_mode_and_takeoff_needs_guided_and_arming() {
    let mut sim = SimSolo::new(SoloConfig::default());
    run(&mut sim, 0.2);
    assert_eq!(arm(&mut sim), MavResult::MAV_RESULT_FAILED);
    assert_eq!(takeoff(&mut sim, 5.0), MavResult::MAV_RESULT_FAILED);
    assert_eq!(
        set_mode(&mut sim, FlightMode::Guided),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert_eq!(takeoff(&mut sim, 5.0), MavResult::MAV_RESULT_FAILED);
    sim.set_position_ok(false);
    assert_eq!(arm(&mut sim), MavResult::MAV_RESULT_FAILED);
    sim.set_position_ok(true);
    assert_eq!(arm(&mut sim), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(takeoff(&mut sim, 0.0), MavResult::MAV_RESULT_FAILED);
    // Unknown arm value, unknown command.
    let r = sim.handle(&command(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    assert_eq!(
        ack_of(&r, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM),
        Some(MavResult::MAV_RESULT_UNSUPPORTED)
    );
    let r = sim.handle(&command(
        MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    assert_eq!(
        ack_of(&r, MavCmd::MAV_CMD_DO_FLIGHTTERMINATION),
        Some(MavResult::MAV_RESULT_UNSUPPORTED)
    );
    // Armed and left on the ground: disarms after DISARM_DELAY (10 s).
    run(&mut sim, 11.0);
    assert!(!sim.armed());
}

#[test]
fn takeoff_climbs_to_the_height_within_the_climb_limit_and_holds() {
    let mut sim = airborne(5.0);
    let t = sim.truth();
    assert!((t.position_m.z - 5.0).abs() < 0.05, "{:?}", t.position_m);
    assert!(t.position_m.xy().norm() < 0.05);
    // Disarm in the air is refused unless forced.
    let r = sim.handle(&command(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, [0.0; 7]));
    assert_eq!(
        ack_of(&r, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM),
        Some(MavResult::MAV_RESULT_FAILED)
    );
    run(&mut sim, 5.0);
    assert!(sim.armed() && (sim.truth().position_m.z - 5.0).abs() < 0.05);
}

#[test]
fn guid_timeout_flies_on_at_the_last_velocity_then_stops() {
    for timeout_s in [1.0f32, 3.0] {
        let mut sim = airborne(10.0);
        let set = sim.handle(&MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: timeout_s,
            target_system: 1,
            target_component: 1,
            param_id: "GUID_TIMEOUT".into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }));
        assert!(matches!(&set[..], [MavMessage::PARAM_VALUE(v)] if v.param_value == timeout_s));
        // Stream 2 m/s east for 3 s, then stop sending.
        let start = sim.truth().position_m;
        for i in 0..75 {
            let t = f64::from(i) * 0.04;
            let p = start + Vec3::new(2.0 * t, 0.0, 0.0);
            sim.handle(&local_setpoint(
                p,
                Vec3::new(2.0, 0.0, 0.0),
                Some(Vec3::zeros()),
            ));
            sim.step(0.04);
        }
        let last = start + Vec3::new(2.0 * 2.96, 0.0, 0.0);
        let timeout = f64::from(timeout_s);
        sim.step(timeout - 0.2);
        let v = sim.truth().velocity_m_s;
        assert!(
            (v.x - 2.0).abs() < 0.1,
            "timeout {timeout}: {v:?} before the timeout"
        );
        sim.step(0.2 + 6.0);
        let t = sim.truth();
        assert!(t.velocity_m_s.norm() < 0.05, "{:?}", t.velocity_m_s);
        // It comes to rest where the target froze: the last setpoint carried on for the timeout.
        let rest = last + Vec3::new(2.0 * timeout, 0.0, 0.0);
        assert!(
            (t.position_m - rest).norm() < 0.3,
            "timeout {timeout}: {:?} vs {rest:?}",
            t.position_m
        );
    }
}

/// Fly north at `speed_m_s` (eased in at 2.5 m/s^2), then BRAKE: the run on from there, the
/// time to below a tenth of the speed, and the largest tilt meanwhile.
fn brake_from(speed_m_s: f64) -> (SimSolo, f64, f64, f64) {
    let mut sim = airborne(10.0);
    let start = sim.truth().position_m;
    let ramp_s = speed_m_s / 2.5;
    for i in 0..((ramp_s + 3.0) / 0.04) as usize {
        let t = i as f64 * 0.04;
        let (y, v) = if t < ramp_s {
            (1.25 * t * t, 2.5 * t)
        } else {
            (1.25 * ramp_s * ramp_s + speed_m_s * (t - ramp_s), speed_m_s)
        };
        sim.handle(&local_setpoint(
            start + Vec3::new(0.0, y, 0.0),
            Vec3::new(0.0, v, 0.0),
            None,
        ));
        sim.step(0.04);
    }
    let from = sim.truth().position_m;
    assert!((sim.truth().velocity_m_s.norm() - speed_m_s).abs() < 0.1 * speed_m_s);
    assert_eq!(
        set_mode(&mut sim, FlightMode::Brake),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let (mut slowed_s, mut tilt_max) = (None, 0.0f64);
    for i in 0..6000 {
        sim.step(0.0025);
        let t = sim.truth();
        tilt_max = tilt_max.max((t.roll_rad.powi(2) + t.pitch_rad.powi(2)).sqrt());
        if slowed_s.is_none() && t.velocity_m_s.norm() < 0.1 * speed_m_s {
            slowed_s = Some(f64::from(i) * 0.0025);
        }
    }
    let run_m = (sim.truth().position_m - from).norm();
    (sim, run_m, slowed_s.expect("stopped"), tilt_max)
}

#[test]
fn brake_runs_on_as_arducopters_shaping_does_then_holds_within_centimetres() {
    // Below the lean limit the speed decays with PSC_JERK_XY / BRAKE_MODE_DECEL_RATE: a 1.5 s
    // time constant, so it runs on 1.5 s times its speed and takes ln 10 of them to a tenth.
    // ArduCopter SITL: 1.17 m on from 0.85 m/s (1.38 s times the speed).
    for speed_m_s in [0.8, 2.0] {
        let (mut sim, run_m, slowed_s, _) = brake_from(speed_m_s);
        let per_speed_s = run_m / speed_m_s;
        assert!(
            (1.25..=1.7).contains(&per_speed_s),
            "{speed_m_s} m/s: {run_m} m"
        );
        assert!(
            (2.9..=4.2).contains(&slowed_s),
            "{speed_m_s} m/s: {slowed_s} s"
        );
        let hold = sim.truth().position_m;
        for _ in 0..30 {
            run(&mut sim, 0.1);
            assert!((sim.truth().position_m - hold).norm() < 0.05);
        }
    }
    // Fast, the lean limit (20 deg) bounds the deceleration: the vehicle lags its stop, never
    // leans past the limit, and still comes to rest.
    let (_, run_m, slowed_s, tilt_max) = brake_from(8.0);
    assert!(tilt_max < 20.5f64.to_radians(), "{}", tilt_max.to_degrees());
    // The planner's bound on it (the bundled profile's link section): 8 x 1.6 + 8^2 / 7.
    assert!(run_m < 8.0 * 1.6 + 64.0 / 7.0, "{run_m} m");
    assert!(slowed_s < 12.0, "{slowed_s} s");
    // ... and the bound holds at every speed.
    for speed_m_s in [3.0, 5.0, 6.5] {
        let (_, run_m, _, _) = brake_from(speed_m_s);
        let bound_m = speed_m_s * 1.6 + speed_m_s * speed_m_s / 7.0;
        assert!(
            run_m < bound_m,
            "{speed_m_s} m/s: {run_m} m over {bound_m} m"
        );
    }
}

#[test]
fn loiter_without_sticks_sinks_lands_and_disarms() {
    let mut sim = airborne(10.0);
    assert_eq!(
        set_mode(&mut sim, FlightMode::Loiter),
        MavResult::MAV_RESULT_ACCEPTED
    );
    run(&mut sim, 3.0);
    let t = sim.truth();
    assert!(t.velocity_m_s.z < -2.0 && t.position_m.z < 8.5, "{t:?}");
    run(&mut sim, 6.0);
    assert!(sim.truth().on_ground && sim.armed());
    run(&mut sim, 12.0);
    assert!(!sim.armed());
}

#[test]
fn land_descends_slowly_near_the_ground_and_disarms() {
    let mut sim = airborne(20.0);
    let replies = sim.handle(&command(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]));
    assert_eq!(
        ack_of(&replies, MavCmd::MAV_CMD_NAV_LAND),
        Some(MavResult::MAV_RESULT_ACCEPTED)
    );
    assert_eq!(sim.mode(), FlightMode::Land);
    run(&mut sim, 4.0);
    let high = sim.truth().velocity_m_s.z;
    assert!((high + 2.0).abs() < 0.1, "{high}");
    while sim.truth().position_m.z > 1.0 {
        run(&mut sim, 0.1);
    }
    let low = sim.truth().velocity_m_s.z;
    assert!((low + 0.5).abs() < 0.05, "{low}");
    run(&mut sim, 5.0);
    assert!(sim.truth().on_ground && !sim.armed());
}

#[test]
fn rtl_climbs_flies_home_and_lands() {
    let mut sim = airborne(5.0);
    // Away from home: 20 m east.
    let start = sim.truth().position_m;
    sim.handle(&local_setpoint(
        start + Vec3::new(20.0, 0.0, 0.0),
        Vec3::zeros(),
        Some(Vec3::zeros()),
    ));
    run(&mut sim, 12.0);
    assert!((sim.truth().position_m.x - 20.0).abs() < 0.1);
    assert_eq!(
        set_mode(&mut sim, FlightMode::Rtl),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let mut top = 0.0f64;
    let mut climbed_first = true;
    for _ in 0..600 {
        run(&mut sim, 0.1);
        let p = sim.truth().position_m;
        top = top.max(p.z);
        if p.z < 14.9 && p.x < 19.0 && top < 14.9 {
            climbed_first = false;
        }
    }
    assert!((top - 15.0).abs() < 0.1, "{top}");
    assert!(climbed_first, "left before climbing");
    let t = sim.truth();
    assert!(
        t.on_ground && !t.armed && t.position_m.xy().norm() < 0.1,
        "{t:?}"
    );
}

#[test]
fn gimbal_follows_mount_control_and_ignores_the_old_message() {
    let mut sim = SimSolo::new(SoloConfig::default());
    let r = sim.handle(&command(
        MavCmd::MAV_CMD_DO_MOUNT_CONTROL,
        [-45.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0],
    ));
    assert_eq!(
        ack_of(&r, MavCmd::MAV_CMD_DO_MOUNT_CONTROL),
        Some(MavResult::MAV_RESULT_ACCEPTED)
    );
    run(&mut sim, 0.25);
    // 90 deg/s: halfway.
    assert!((sim.truth().gimbal_pitch_rad.to_degrees() + 22.5).abs() < 0.5);
    run(&mut sim, 1.0);
    assert!((sim.truth().gimbal_pitch_rad.to_degrees() + 45.0).abs() < 1e-6);
    sim.handle(&MavMessage::MOUNT_CONTROL(
        mavlink::dialects::ardupilotmega::MOUNT_CONTROL_DATA {
            input_a: 0,
            input_b: 0,
            input_c: 0,
            target_system: 1,
            target_component: 1,
            save_position: 0,
        },
    ));
    run(&mut sim, 1.0);
    assert!((sim.truth().gimbal_pitch_rad.to_degrees() + 45.0).abs() < 1e-6);
}

#[test]
fn parameters_read_back_and_unknown_ones_get_no_answer() {
    let mut sim = SimSolo::new(SoloConfig::default());
    run(&mut sim, 0.1);
    let read = |id: &str, index: i16| {
        MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: index,
            target_system: 1,
            target_component: 1,
            param_id: id.into(),
        })
    };
    let r = sim.handle(&read("GUID_TIMEOUT", -1));
    assert!(
        matches!(&r[..], [MavMessage::PARAM_VALUE(v)] if v.param_value == 3.0 && v.param_id.to_str() == Ok("GUID_TIMEOUT"))
    );
    let r = sim.handle(&read("", 0));
    assert!(matches!(&r[..], [MavMessage::PARAM_VALUE(v)] if v.param_index == 0));
    assert!(sim.handle(&read("NO_SUCH_PARAM", -1)).is_empty());
}

#[test]
fn losing_gps_in_flight_lands_and_a_low_battery_returns_home() {
    let mut sim = airborne(5.0);
    sim.set_position_ok(false);
    let out = run(&mut sim, 0.1);
    assert_eq!(sim.mode(), FlightMode::Land);
    assert!(out.iter().any(
        |m| matches!(m, MavMessage::STATUSTEXT(s) if s.text.to_str().unwrap_or("").contains("EKF"))
    ));
    assert_eq!(
        set_mode(&mut sim, FlightMode::Guided),
        MavResult::MAV_RESULT_FAILED
    );

    let mut sim = SimSolo::new(SoloConfig {
        wind: WindConfig::light(),
        ..SoloConfig::default()
    });
    run(&mut sim, 0.2);
    sim.handle(&MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 400.0,
        target_system: 1,
        target_component: 1,
        param_id: "BATT_CAPACITY".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_INT32,
    }));
    set_mode(&mut sim, FlightMode::Guided);
    arm(&mut sim);
    takeoff(&mut sim, 5.0);
    let mut texts = Vec::new();
    for _ in 0..120 {
        for m in run(&mut sim, 1.0) {
            if let MavMessage::STATUSTEXT(s) = m {
                texts.push(s.text.to_str().unwrap_or("").to_string());
            }
        }
        if sim.mode() == FlightMode::Rtl {
            break;
        }
    }
    assert_eq!(sim.mode(), FlightMode::Rtl, "{texts:?}");
    assert!(
        texts.iter().any(|t| t.starts_with("Battery 1 is low")),
        "{texts:?}"
    );
}

/// A LOCAL_NED position-only setpoint with a heading (compass, radians).
fn heading_setpoint(p: Vec3, heading_rad: f32) -> MavMessage {
    let mut m = local_setpoint(p, Vec3::zeros(), None);
    if let MavMessage::SET_POSITION_TARGET_LOCAL_NED(s) = &mut m {
        s.type_mask = PositionTargetTypemask::from_bits_retain(0b1000_1111_1000);
        s.yaw = heading_rad;
    }
    m
}

#[test]
fn a_heading_setpoint_turns_within_the_yaw_rate_limit() {
    let mut sim = airborne(5.0);
    let here = sim.truth().position_m;
    sim.handle(&heading_setpoint(here, std::f32::consts::FRAC_PI_2));
    let mut peak = 0.0f64;
    for _ in 0..1200 {
        sim.step(0.0025);
        peak = peak.max(sim.truth().body_rate_rad_s.z.abs());
    }
    let t = sim.truth();
    assert!(
        (t.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 0.01,
        "{}",
        t.heading_rad
    );
    assert!(peak <= 90f64.to_radians() * 1.01, "{}", peak.to_degrees());
    assert!((t.position_m - here).norm() < 0.05);
}

#[test]
fn guided_setpoints_on_the_ground_do_not_take_off() {
    let mut sim = SimSolo::new(SoloConfig::default());
    run(&mut sim, 0.2);
    set_mode(&mut sim, FlightMode::Guided);
    arm(&mut sim);
    for _ in 0..50 {
        sim.handle(&local_setpoint(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::zeros(),
            Some(Vec3::zeros()),
        ));
        run(&mut sim, 0.04);
    }
    let t = sim.truth();
    assert!(t.on_ground && t.armed && t.position_m.z == 0.0);
}

#[test]
fn stabilize_without_a_throttle_falls_and_crashes() {
    let mut sim = airborne(5.0);
    assert_eq!(
        set_mode(&mut sim, FlightMode::Stabilize),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let mut texts = Vec::new();
    for m in run(&mut sim, 3.0) {
        if let MavMessage::STATUSTEXT(s) = m {
            texts.push(s.text.to_str().unwrap_or("").to_string());
        }
    }
    assert!(texts.iter().any(|t| t.starts_with("Crash")), "{texts:?}");
    assert!(!sim.armed() && sim.truth().on_ground);
}

/// BRAKE stops a climb or a descent as ArduCopter's vertical shaping does: `shape_vel_accel`
/// pulls the desired climb rate to zero with gain PSC_JERK_Z / BRAKE_MODE_DECEL_RATE
/// (5 / 7.5 per second), linear at these speeds, so the climb rate decays with a time constant
/// of 1.5 s and the vehicle goes on about 1.5 s times its climb rate before it holds.
#[test]
fn brake_stops_a_climb_or_a_descent_as_arducopters_vertical_shaping_does() {
    let tau_s = 7.5 / 5.0;
    for climb_m_s in [1.5f64, -1.5] {
        let mut sim = airborne(20.0);
        let start = sim.truth().position_m;
        for i in 0..200 {
            let t = f64::from(i) * 0.04;
            let v = Vec3::new(0.0, 0.0, climb_m_s);
            sim.handle(&local_setpoint(start + v * t, v, None));
            sim.step(0.04);
        }
        let before = sim.truth().velocity_m_s.z;
        assert!((before - climb_m_s).abs() < 0.05, "{before}");
        assert_eq!(
            set_mode(&mut sim, FlightMode::Brake),
            MavResult::MAV_RESULT_ACCEPTED
        );
        let z0 = sim.truth().position_m.z;
        run(&mut sim, tau_s);
        // One time constant on (jerk-limited at first): a little over e^-1 of the rate left.
        let ratio = sim.truth().velocity_m_s.z / climb_m_s;
        assert!((0.35..0.55).contains(&ratio), "{climb_m_s}: {ratio}");
        run(&mut sim, 8.0);
        let t = sim.truth();
        assert!(t.velocity_m_s.norm() < 0.02, "{:?}", t.velocity_m_s);
        // How far it went on, in its direction of travel, against rate times time constant.
        let gone_on_m = (t.position_m.z - z0) * climb_m_s.signum();
        let expected_m = tau_s * climb_m_s.abs();
        assert!(
            (0.9 * expected_m..1.15 * expected_m).contains(&gone_on_m),
            "{climb_m_s}: went on {gone_on_m} m, expected about {expected_m} m"
        );
        let hold = t.position_m;
        run(&mut sim, 3.0);
        assert!((sim.truth().position_m - hold).norm() < 0.05);
    }
}

/// What the messages say of a booting vehicle: GPS fix type, whether the pre-arm checks are
/// healthy, and the STATUSTEXT lines.
fn boot_reports(replies: &[MavMessage]) -> (Option<u8>, Option<bool>, Vec<String>) {
    use mavlink::dialects::ardupilotmega::MavSysStatusSensor;
    let mut fix = None;
    let mut prearm = None;
    let mut texts = Vec::new();
    for m in replies {
        match m {
            MavMessage::GPS_RAW_INT(g) => fix = Some(g.fix_type as u8),
            MavMessage::SYS_STATUS(s) => {
                prearm = Some(
                    s.onboard_control_sensors_health
                        .contains(MavSysStatusSensor::MAV_SYS_STATUS_PREARM_CHECK),
                )
            }
            MavMessage::STATUSTEXT(t) => {
                let end = t.text.iter().position(|&b| b == 0).unwrap_or(t.text.len());
                texts.push(String::from_utf8_lossy(&t.text[..end]).into_owned());
            }
            _ => {}
        }
    }
    (fix, prearm, texts)
}

#[test]
fn booting_as_arducopter_does_arming_waits_for_the_fix_and_the_estimate_and_says_why() {
    let mut config = SoloConfig::default();
    config.boot = super::config::BootTimes {
        gps_fix_after_s: 2.0,
        position_estimate_after_s: 5.0,
    };
    let mut sim = SimSolo::new(config);
    // GUIDED is taken while disarmed (the arming checks decide), as ArduCopter does.
    assert_eq!(
        set_mode(&mut sim, FlightMode::Guided),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let (fix, prearm, _) = boot_reports(&sim.step(1.5));
    assert_eq!(fix, Some(1), "GPS_FIX_TYPE_NO_FIX");
    let home = |sim: &SimSolo| sim.message(super::telemetry::TelemetryKind::HomePosition);
    assert!(home(&sim).is_none(), "no home before the fix");
    assert_eq!(prearm, Some(false));
    let replies = sim.handle(&command(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    assert_eq!(
        ack_of(&replies, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM),
        Some(MavResult::MAV_RESULT_FAILED)
    );
    let (_, _, texts) = boot_reports(&[replies, sim.step(0.01)].concat());
    assert_eq!(texts, vec!["Arm: AHRS: waiting for home"]);
    // The fix (and home): still no estimate.
    let (fix, prearm, _) = boot_reports(&sim.step(1.5));
    assert_eq!(fix, Some(3));
    assert!(home(&sim).is_some(), "home follows the fix");
    assert_eq!(prearm, Some(false));
    let replies = sim.handle(&command(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    let (_, _, texts) = boot_reports(&[replies, sim.step(0.01)].concat());
    assert_eq!(texts, vec!["Arm: Need Position Estimate"]);
    // The estimate: the checks pass and it arms.
    let (_, prearm, _) = boot_reports(&sim.step(2.5));
    assert_eq!(prearm, Some(true));
    assert_eq!(arm(&mut sim), MavResult::MAV_RESULT_ACCEPTED);
}

#[test]
fn a_vehicle_that_cannot_arm_says_why_every_30_s() {
    let mut config = SoloConfig::default();
    config.boot.gps_fix_after_s = 1e9;
    config.boot.position_estimate_after_s = 1e9;
    let mut sim = SimSolo::new(config);
    let (_, _, texts) = boot_reports(&sim.step(65.0));
    let reports = texts
        .iter()
        .filter(|t| *t == "PreArm: AHRS: waiting for home")
        .count();
    assert_eq!(reports, 2, "{texts:?}");
}

fn heartbeat_modes(replies: &[MavMessage]) -> Vec<u32> {
    replies
        .iter()
        .filter_map(|m| match m {
            MavMessage::HEARTBEAT(h) => Some(h.custom_mode),
            _ => None,
        })
        .collect()
}

#[test]
fn a_mode_change_is_told_by_a_heartbeat_at_once_as_arducopter_does() {
    let mut sim = airborne(5.0);
    // Between 1 Hz heartbeats (the last went with the take-off's settling), a command's own
    // replies carry the new mode.
    for mode in [FlightMode::Brake, FlightMode::Guided, FlightMode::Brake] {
        let flag = f32::from(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits());
        let replies = sim.handle(&command(
            MavCmd::MAV_CMD_DO_SET_MODE,
            [flag, mode.custom_mode() as f32, 0.0, 0.0, 0.0, 0.0, 0.0],
        ));
        assert_eq!(
            ack_of(&replies, MavCmd::MAV_CMD_DO_SET_MODE),
            Some(MavResult::MAV_RESULT_ACCEPTED)
        );
        assert_eq!(
            heartbeat_modes(&replies),
            vec![mode.custom_mode()],
            "{mode:?}"
        );
        run(&mut sim, 0.3);
    }
    // A refused change tells nothing new, and nor does a mode set again.
    let replies = sim.handle(&command(
        MavCmd::MAV_CMD_DO_SET_MODE,
        [
            f32::from(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits()),
            FlightMode::Brake.custom_mode() as f32,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
    ));
    assert!(heartbeat_modes(&replies).is_empty());
    // The vehicle's own change (the GPS lost in GUIDED: LAND) is told at once too.
    set_mode(&mut sim, FlightMode::Guided);
    run(&mut sim, 0.3);
    sim.set_position_ok(false);
    let out = run(&mut sim, 0.05);
    assert!(
        heartbeat_modes(&out).contains(&sim.mode().custom_mode())
            && sim.mode() != FlightMode::Guided,
        "{:?}: {:?}",
        sim.mode(),
        heartbeat_modes(&out)
    );
}
