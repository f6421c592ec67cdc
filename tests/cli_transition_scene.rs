//! End-to-end checks of `cinepilot transition --scene FILE --from SHOT --to SHOT` (DESIGN
//! section 7) through the real binary: the planned trajectory's JSON, its ends against what
//! `cinepilot shot` prints, the vehicle limits recomputed from the printed samples with the
//! bundled Solo profile's numbers (read from its file here, not through the product), `--pace`,
//! `--rate`, `--primary` / `--to-primary`, `--side`, the bad inputs that exit 2 naming what is
//! wrong, and the transitions with no safe or flyable plan, which exit 3 with a JSON status and
//! a reason.

use std::path::Path;
use std::process::Output;

use serde_json::Value;

#[path = "support/binary.rs"]
mod binary;
use binary::{assert_mentions, cinepilot, text};

/// Run `transition` with `args`, expect exit 2, nothing on stdout, and return the one error line.
fn bad_input(args: &[&str]) -> String {
    binary::bad_input(&[&["transition"], args].concat())
}

#[path = "support/temp_dir.rs"]
mod temp_dir;
use temp_dir::{TempDir, path_str};

const DUET: &str = "assets/scenes/dance-duet.toml";
const CATCH: &str = "assets/scenes/playing-catch.toml";
const SOLO: &str = "assets/vehicles/solo.toml";
/// Two people 1 m apart in 4 m spheres: apex to apex-above has no safe blend.
const OVERLAPPING: &str = "tests/fixtures/timing/overlapping-spheres.toml";

/// DESIGN section 6's limits, section 9's link-loss rule and the fence kept where the vehicle
/// would stop, by the names the output uses.
const LIMITS: [&str; 19] = [
    "horizontal_speed",
    "climb_rate",
    "descent_rate",
    "acceleration",
    "tilt",
    "thrust_to_weight_max",
    "thrust_to_weight_min",
    "body_rate",
    "yaw_rate",
    "gimbal_pitch_min",
    "gimbal_pitch_max",
    "gimbal_rate",
    "cinematic_yaw_rate",
    "cinematic_gimbal_rate",
    "min_altitude",
    "max_altitude",
    "max_distance",
    "link_loss_rest_point",
    "stop_inside_fence",
];

/// The duet's subjects and safety radius (checked against the file by `cli_shot`).
const ANA: [f64; 3] = [0.0, 0.0, 1.56];
const LEO: [f64; 3] = [1.3, 0.0, 1.71];
const D_MIN: f64 = 2.5;
const G: f64 = 9.80665;

// ---- running the binary ---------------------------------------------------------------------

/// The one JSON object of a run's stdout.
fn one_object(args: &[&str], out: &Output) -> Value {
    let stdout = text(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got {stdout}");
    let v: Value = serde_json::from_str(lines[0]).expect("stdout is JSON");
    assert!(v.is_object(), "{v}");
    v
}

/// Run `transition` with `args`, expect exit 0 and one JSON object.
fn planned(args: &[&str]) -> Value {
    let args = [&["transition"], args].concat();
    let out = cinepilot(&args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: stdout {} stderr {}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let v = one_object(&args, &out);
    assert_eq!(v["status"], "planned", "{v}");
    v
}

/// Run `shot` with `args`, expect exit 0 and one JSON object.
fn shot(args: &[&str]) -> Value {
    let args = [&["shot"], args].concat();
    let out = cinepilot(&args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        text(&out.stderr)
    );
    one_object(&args, &out)
}

/// Run `transition` with `args`, expect exit 3 with one JSON object whose status is not
/// "planned" and which gives a reason, and one error line on stderr.
fn no_plan(args: &[&str]) -> Value {
    let args = [&["transition"], args].concat();
    let out = cinepilot(&args);
    let stderr = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(3),
        "{args:?}: stdout {} stderr {stderr}",
        text(&out.stdout)
    );
    let v = one_object(&args, &out);
    let status = v["status"].as_str().expect("a status string");
    assert_ne!(status, "planned", "{v}");
    let reason = v["reason"].as_str().expect("a reason string");
    assert!(!reason.trim().is_empty(), "{v}");
    assert!(
        v.get("samples").is_none(),
        "no trajectory with a failure: {v}"
    );
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{args:?}: {stderr}");
    v
}

fn solo_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(SOLO))
        .expect("the bundled vehicle file")
}

/// The bundled vehicle file with the line starting `from` replaced by `to`.
fn solo_with(from: &str, to: &str) -> String {
    let text = solo_text();
    let mut found = false;
    let edited: Vec<String> = text
        .lines()
        .map(|l| {
            if !found && l.starts_with(from) {
                found = true;
                to.to_owned()
            } else {
                l.to_owned()
            }
        })
        .collect();
    assert!(found, "{from:?} not in {SOLO}");
    edited.join("\n") + "\n"
}

// ---- reading the output ---------------------------------------------------------------------

fn num(v: &Value, key: &str) -> f64 {
    let x = v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number: {v}"));
    assert!(x.is_finite(), "{key}: {v}");
    x
}

fn vec3(v: &Value, key: &str) -> [f64; 3] {
    let a = v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not an array: {v}"));
    assert_eq!(a.len(), 3, "{key}: {v}");
    let c: Vec<f64> = a
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("{key}: {v}")))
        .collect();
    assert!(c.iter().all(|x| x.is_finite()), "{key}: {v}");
    [c[0], c[1], c[2]]
}

fn samples(v: &Value) -> &Vec<Value> {
    v["samples"].as_array().expect("samples is an array")
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn close(a: [f64; 3], b: [f64; 3], tolerance: f64) -> bool {
    norm(sub(a, b)) <= tolerance
}

/// The bundled Solo's limits, read from its file (degrees as written).
struct Solo {
    speed: f64,
    climb: f64,
    descent: f64,
    accel: f64,
    tilt_deg: f64,
    twr: (f64, f64),
    yaw_deg_s: f64,
    gimbal_deg: (f64, f64),
    gimbal_deg_s: f64,
    drag: f64,
    pace: f64,
    altitude: (f64, f64),
    distance: f64,
    cine_yaw_deg_s: f64,
    cine_gimbal_deg_s: f64,
}

fn solo() -> Solo {
    let doc: toml::Table = solo_text().parse().expect("the vehicle file is TOML");
    let n = |t: &toml::Table, k: &str| {
        let v = &t[k];
        v.as_float()
            .or(v.as_integer().map(|i| i as f64))
            .unwrap_or_else(|| panic!("{k}"))
    };
    let fence = doc["geofence"].as_table().expect("geofence");
    let cine = doc["cinematic"].as_table().expect("cinematic");
    Solo {
        speed: n(&doc, "max_horizontal_speed_m_s"),
        climb: n(&doc, "max_climb_rate_m_s"),
        descent: n(&doc, "max_descent_rate_m_s"),
        accel: n(&doc, "max_acceleration_m_s2"),
        tilt_deg: n(&doc, "max_tilt_deg"),
        twr: (
            n(&doc, "thrust_to_weight_min"),
            n(&doc, "thrust_to_weight_max"),
        ),
        yaw_deg_s: n(&doc, "max_yaw_rate_deg_s"),
        gimbal_deg: (
            n(&doc, "gimbal_pitch_min_deg"),
            n(&doc, "gimbal_pitch_max_deg"),
        ),
        gimbal_deg_s: n(&doc, "max_gimbal_rate_deg_s"),
        drag: n(&doc, "drag_per_s"),
        pace: n(&doc, "pace_factor"),
        altitude: (n(fence, "min_altitude_m"), n(fence, "max_altitude_m")),
        distance: n(fence, "max_distance_m"),
        cine_yaw_deg_s: n(cine, "max_camera_yaw_rate_deg_s"),
        cine_gimbal_deg_s: n(cine, "max_gimbal_rate_deg_s"),
    }
}

/// Check a planned transition's object: every documented field, the samples' times, the ends
/// against the shots `from` and `to` (as `cinepilot shot` prints them), and every limit of the
/// bundled Solo recomputed from the printed samples (relative slack 1e-9 for the printing).
fn check_planned(v: &Value, from: &Value, to: &Value, rate_hz: f64) {
    let solo = solo();
    let duration = num(v, "duration_s");
    let shortest = num(v, "shortest_duration_s");
    let pace = num(v, "pace_factor");
    assert!(duration > 0.0 && shortest > 0.0, "{duration} {shortest}");
    assert!(pace >= 1.0, "pace {pace}");
    assert!(
        (duration - shortest * pace).abs() <= 1e-12 * duration,
        "duration {duration} vs {shortest} x {pace}"
    );
    let binding = v["binding_limit"]
        .as_str()
        .expect("binding_limit is a string");
    assert!(LIMITS.contains(&binding), "binding limit {binding}");
    assert!(num(v, "min_clearance_m") >= 0.0, "{}", v["min_clearance_m"]);
    assert_eq!(num(v, "rate_hz"), rate_hz);
    let peak = v["peak_usage"]
        .as_object()
        .expect("peak_usage is an object");
    assert_eq!(peak.len(), LIMITS.len(), "{peak:?}");
    for limit in LIMITS {
        let u = num(&v["peak_usage"], limit);
        assert!(u <= 1.0, "{limit} used {u}");
    }

    // The ends: the shots as `cinepilot shot` composes them.
    for (end, expected) in [("from", from), ("to", to)] {
        let e = &v[end];
        assert_eq!(e["shot"], expected["shot"], "{end}: {e}");
        for key in ["look_from", "look_at"] {
            assert_eq!(vec3(e, key), vec3(expected, key), "{end} {key}");
        }
        assert_eq!(num(e, "fov_deg"), num(expected, "fov_deg"), "{end} fov");
    }

    // The samples: every field, t from 0 to exactly the duration, 1 / rate apart.
    let s = samples(v);
    assert_eq!(
        s.len(),
        (duration * rate_hz).ceil() as usize + 1,
        "samples over {duration} s"
    );
    let vectors = ["look_from", "velocity", "acceleration", "jerk", "look_at"];
    let numbers = [
        "t",
        "yaw_deg",
        "yaw_rate_deg_s",
        "gimbal_pitch_deg",
        "gimbal_rate_deg_s",
        "view_pitch_deg",
        "fov_deg",
    ];
    for (i, x) in s.iter().enumerate() {
        for key in vectors {
            vec3(x, key);
        }
        for key in numbers {
            num(x, key);
        }
        let t = num(x, "t");
        if i + 1 < s.len() {
            assert!((t - i as f64 / rate_hz).abs() <= 1e-9, "sample {i} at {t}");
        }
        if i > 0 {
            assert!(t > num(&s[i - 1], "t"), "t not increasing at sample {i}");
        }
    }
    assert_eq!(num(&s[0], "t"), 0.0);
    assert_eq!(num(s.last().unwrap(), "t"), duration);

    // At rest at the start and end poses.
    for (x, pose) in [(&s[0], from), (s.last().unwrap(), to)] {
        for key in ["velocity", "acceleration", "jerk"] {
            assert!(norm(vec3(x, key)) < 1e-9, "{key} at an end: {x}");
        }
        assert!(
            close(vec3(x, "look_from"), vec3(pose, "look_from"), 1e-9),
            "{x} vs {pose}"
        );
        assert!(
            close(vec3(x, "look_at"), vec3(pose, "look_at"), 1e-9),
            "{x} vs {pose}"
        );
        assert!(
            (num(x, "fov_deg") - num(pose, "fov_deg")).abs() < 1e-9,
            "{x} vs {pose}"
        );
    }

    // The limits, recomputed sample by sample.
    let slack = 1.0 + 1e-9;
    for x in s {
        let p = vec3(x, "look_from");
        let vel = vec3(x, "velocity");
        let acc = vec3(x, "acceleration");
        let what = format!("at t = {}", num(x, "t"));
        assert!(vel[0].hypot(vel[1]) <= solo.speed * slack, "speed {what}");
        assert!(vel[2] <= solo.climb * slack, "climb {what}");
        assert!(-vel[2] <= solo.descent * slack, "descent {what}");
        assert!(norm(acc) <= solo.accel * slack, "acceleration {what}");
        let thrust = [
            acc[0] + solo.drag * vel[0],
            acc[1] + solo.drag * vel[1],
            acc[2] + solo.drag * vel[2] + G,
        ];
        let tilt = thrust[0].hypot(thrust[1]).atan2(thrust[2]).to_degrees();
        assert!(tilt <= solo.tilt_deg * slack, "tilt {tilt} {what}");
        let twr = norm(thrust) / G;
        assert!(
            twr >= solo.twr.0 / slack && twr <= solo.twr.1 * slack,
            "thrust {twr} {what}"
        );
        let yaw_rate = num(x, "yaw_rate_deg_s").abs();
        assert!(
            yaw_rate <= solo.yaw_deg_s.min(solo.cine_yaw_deg_s) * slack,
            "yaw rate {what}"
        );
        let gimbal_rate = num(x, "gimbal_rate_deg_s").abs();
        assert!(
            gimbal_rate <= solo.gimbal_deg_s.min(solo.cine_gimbal_deg_s) * slack,
            "gimbal rate {what}"
        );
        let pitch = num(x, "gimbal_pitch_deg");
        assert!(
            pitch >= solo.gimbal_deg.0 - 1e-9 && pitch <= solo.gimbal_deg.1 + 1e-9,
            "gimbal pitch {pitch} {what}"
        );
        // The gimbal follows the view, held at its stop when the view passes it by <= 2 deg.
        let view = num(x, "view_pitch_deg");
        let held = view.clamp(solo.gimbal_deg.0, solo.gimbal_deg.1);
        assert!(
            (pitch - held).abs() < 1e-9,
            "pitch {pitch} for view {view} {what}"
        );
        assert!((view - held).abs() <= 2.0 + 1e-9, "view {view} {what}");
        // Yaw and view pitch are the direction from look-from to look-at.
        let d = sub(vec3(x, "look_at"), p);
        let yaw = d[1].atan2(d[0]).to_degrees();
        assert!((num(x, "yaw_deg") - yaw).abs() < 1e-9, "yaw {what}");
        let view_pitch = d[2].atan2(d[0].hypot(d[1])).to_degrees();
        assert!((view - view_pitch).abs() < 1e-9, "view pitch {what}");
        assert!(
            p[2] >= solo.altitude.0 / slack && p[2] <= solo.altitude.1 * slack,
            "altitude {what}"
        );
        assert!(p[0].hypot(p[1]) <= solo.distance * slack, "distance {what}");
    }

    // The printed derivatives belong to the printed path (central differences at the rate,
    // coarse: the step is 1 / rate).
    let dt = 1.0 / rate_hz;
    let peak_of = |key: &str| s.iter().map(|x| norm(vec3(x, key))).fold(0.0, f64::max);
    for (of, key) in [
        ("look_from", "velocity"),
        ("velocity", "acceleration"),
        ("acceleration", "jerk"),
    ] {
        let scale = peak_of(key);
        for i in 1..s.len() - 2 {
            let diff = sub(vec3(&s[i + 1], of), vec3(&s[i - 1], of)).map(|d| d / (2.0 * dt));
            assert!(
                close(diff, vec3(&s[i], key), 0.02 * scale + 1e-6),
                "{key} at sample {i}: {:?} vs the difference of {of} {diff:?}",
                vec3(&s[i], key)
            );
        }
    }
}

// ---- the tests ------------------------------------------------------------------------------

#[test]
fn apex_to_internal_prints_the_planned_trajectory() {
    let v = planned(&["--scene", DUET, "--from", "apex", "--to", "internal"]);
    let apex = shot(&["--scene", DUET, "--shot", "apex"]);
    let internal = shot(&["--scene", DUET, "--shot", "internal"]);
    check_planned(&v, &apex, &internal, 50.0);
    assert_eq!(num(&v, "pace_factor"), solo().pace);
    // The first sample is where the apex shot puts the camera.
    let first = &samples(&v)[0];
    assert!(
        close(vec3(first, "look_from"), vec3(&apex, "look_from"), 1e-9),
        "{first}"
    );
    // Safe all along: every sample outside both people's spheres.
    for x in samples(&v) {
        for p in [ANA, LEO] {
            let d = norm(sub(vec3(x, "look_from"), p));
            assert!(d >= D_MIN - 1e-9, "{d} m from {p:?}: {x}");
        }
    }
}

#[test]
fn other_bundled_transitions_keep_the_limits_too() {
    for (scene, from, to) in [
        (DUET, "apex", "apex-above"),
        (DUET, "close-apex", "external"),
        (CATCH, "internal", "external"),
        ("assets/scenes/graduation.toml", "close-apex", "internal"),
    ] {
        let v = planned(&["--scene", scene, "--from", from, "--to", to]);
        let a = shot(&["--scene", scene, "--shot", from]);
        let b = shot(&["--scene", scene, "--shot", to]);
        check_planned(&v, &a, &b, 50.0);
    }
}

#[test]
fn pace_stretches_the_duration() {
    let base = ["--scene", DUET, "--from", "apex", "--to", "internal"];
    let one = planned(&[&base[..], &["--pace", "1"]].concat());
    let two = planned(&[&base[..], &["--pace", "2"]].concat());
    assert_eq!(num(&one, "pace_factor"), 1.0);
    assert_eq!(num(&two, "pace_factor"), 2.0);
    let (d1, d2) = (num(&one, "duration_s"), num(&two, "duration_s"));
    assert_eq!(d1, num(&one, "shortest_duration_s"));
    assert!(
        (d2 / d1 - 2.0).abs() <= 1e-9,
        "--pace 2 gives {d2} s, --pace 1 {d1} s"
    );
    assert_eq!(one["binding_limit"], two["binding_limit"]);
    // At pace 1 the binding limit is used to the full; at pace 2 far less.
    let limit = one["binding_limit"].as_str().unwrap();
    let (u1, u2) = (
        num(&one["peak_usage"], limit),
        num(&two["peak_usage"], limit),
    );
    assert!((0.98..=1.0).contains(&u1), "{limit} used {u1} at pace 1");
    // (The link-loss rule binds here. Its use is the excursion's reach over its reach plus its
    // clearance, which falls less steeply than a speed's 1 / T where the room is a few
    // centimetres, as on this arrival 1 mm outside Ana's sphere: measured 0.996 -> 0.906.)
    let factor = if limit == "link_loss_rest_point" {
        0.95
    } else {
        0.6
    };
    assert!(
        u2 < factor * u1,
        "{limit} used {u2} at pace 2, {u1} at pace 1"
    );
    let apex = shot(&["--scene", DUET, "--shot", "apex"]);
    let internal = shot(&["--scene", DUET, "--shot", "internal"]);
    check_planned(&one, &apex, &internal, 50.0);
    check_planned(&two, &apex, &internal, 50.0);
}

#[test]
fn rate_sets_the_sample_spacing() {
    let base = ["--scene", DUET, "--from", "apex", "--to", "internal"];
    let fifty = planned(&base);
    let hundred = planned(&[&base[..], &["--rate", "100"]].concat());
    assert_eq!(num(&hundred, "rate_hz"), 100.0);
    let (n50, n100) = (samples(&fifty).len(), samples(&hundred).len());
    let ratio = (n100 - 1) as f64 / (n50 - 1) as f64;
    assert!(
        (ratio - 2.0).abs() < 0.02,
        "{n50} samples at 50 Hz, {n100} at 100 Hz"
    );
    let apex = shot(&["--scene", DUET, "--shot", "apex"]);
    let internal = shot(&["--scene", DUET, "--shot", "internal"]);
    check_planned(&hundred, &apex, &internal, 100.0);
}

#[test]
fn primaries_pick_each_end_s_subject() {
    let v = planned(&[
        "--scene",
        DUET,
        "--from",
        "internal",
        "--to",
        "internal",
        "--primary",
        "Ana",
        "--to-primary",
        "Leo",
    ]);
    let ana = shot(&["--scene", DUET, "--shot", "internal", "--primary", "Ana"]);
    let leo = shot(&["--scene", DUET, "--shot", "internal", "--primary", "Leo"]);
    assert_ne!(vec3(&ana, "look_from"), vec3(&leo, "look_from"));
    check_planned(&v, &ana, &leo, 50.0);

    // --primary alone frames the same subject at both ends.
    let v = planned(&[
        "--scene",
        DUET,
        "--from",
        "internal",
        "--to",
        "external",
        "--primary",
        "Leo",
    ]);
    let external = shot(&["--scene", DUET, "--shot", "external", "--primary", "Leo"]);
    check_planned(&v, &leo, &external, 50.0);
}

#[test]
fn side_puts_both_ends_on_that_side() {
    let v = planned(&[
        "--scene", DUET, "--from", "apex", "--to", "internal", "--side", "-1",
    ]);
    assert_eq!(v["side"], -1, "{}", v["side"]);
    let apex = shot(&["--scene", DUET, "--shot", "apex", "--side", "-1"]);
    let internal = shot(&["--scene", DUET, "--shot", "internal", "--side", "-1"]);
    check_planned(&v, &apex, &internal, 50.0);
}

#[test]
fn bad_arguments_exit_2_naming_the_problem() {
    let base = ["--scene", DUET, "--from", "internal", "--to", "internal"];
    let e = bad_input(&[&base[..], &["--primary", "Zed"]].concat());
    assert_mentions(&e, &["Zed", DUET]);
    let e = bad_input(&[&base[..], &["--to-primary", "Zed"]].concat());
    assert_mentions(&e, &["Zed", DUET]);

    let e = bad_input(&[&base[..], &["--pace", "0.5"]].concat());
    assert_mentions(&e, &["--pace", "0.5"]);
    let e = bad_input(&[&base[..], &["--rate", "0"]].concat());
    assert_mentions(&e, &["--rate"]);

    let e = bad_input(&["--scene", DUET, "--from", "apex", "--to", "dolly"]);
    assert_mentions(&e, &["dolly"]);
    let e = bad_input(&["--scene", DUET, "--from", "dolly", "--to", "apex"]);
    assert_mentions(&e, &["dolly"]);

    let dir = TempDir::new("cli_transition_scene", "bad_arguments");
    let nowhere = dir.0.join("no-such-scene.toml");
    let e = bad_input(&[
        "--scene",
        path_str(&nowhere),
        "--from",
        "apex",
        "--to",
        "internal",
    ]);
    assert_mentions(&e, &[path_str(&nowhere)]);

    // --problem and --scene are two modes: clap refuses both at once, with its usage message.
    let args = [
        "transition",
        "--problem",
        "tests/fixtures/transition/near-antipodal.json",
        "--scene",
        DUET,
        "--from",
        "apex",
        "--to",
        "internal",
    ];
    let out = cinepilot(&args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(out.stdout.is_empty());
    assert_mentions(
        &stderr,
        &["--problem", "--scene", "cannot be used with", "Usage:"],
    );
}

#[test]
fn malformed_vehicle_files_exit_2_naming_the_file_and_the_field() {
    let dir = TempDir::new("cli_transition_scene", "malformed_vehicle");
    let base = [
        "--scene",
        DUET,
        "--from",
        "apex",
        "--to",
        "internal",
        "--vehicle",
    ];

    // The bundled file, copied, is accepted: the edits below are what breaks the others.
    let copy = dir.write("solo.toml", &solo_text());
    planned(&[&base[..], &[path_str(&copy)]].concat());

    let unknown = dir.write(
        "unknown.toml",
        &solo_with(
            "max_climb_rate_m_s",
            "max_climb_rate_m_s = 2.5\nmax_warp_speed = 9.0",
        ),
    );
    let e = bad_input(&[&base[..], &[path_str(&unknown)]].concat());
    assert_mentions(&e, &[path_str(&unknown), "max_warp_speed", "unknown field"]);

    let negative = dir.write(
        "negative.toml",
        &solo_with(
            "max_horizontal_speed_m_s",
            "max_horizontal_speed_m_s = -10.0",
        ),
    );
    let e = bad_input(&[&base[..], &[path_str(&negative)]].concat());
    assert_mentions(
        &e,
        &[path_str(&negative), "max_horizontal_speed_m_s", "positive"],
    );

    let missing = dir.0.join("no-such-vehicle.toml");
    let e = bad_input(&[&base[..], &[path_str(&missing)]].concat());
    assert_mentions(&e, &[path_str(&missing)]);
}

#[test]
fn a_view_past_the_gimbal_stop_exits_3_not_flyable() {
    // Playing catch, apex to external: the camera sags and looks up more than 2 degrees past the
    // Solo gimbal's level stop.
    let v = no_plan(&["--scene", CATCH, "--from", "apex", "--to", "external"]);
    assert_eq!(v["status"], "not_flyable", "{v}");
    assert_mentions(v["reason"].as_str().unwrap(), &["gimbal_pitch_max"]);
    let apex = shot(&["--scene", CATCH, "--shot", "apex"]);
    assert_eq!(vec3(&v["from"], "look_from"), vec3(&apex, "look_from"));
}

#[test]
fn a_path_above_the_geofence_exits_3_not_flyable() {
    let dir = TempDir::new("cli_transition_scene", "low_ceiling");
    let low = dir.write(
        "low-ceiling.toml",
        &solo_with("max_altitude_m", "max_altitude_m = 1.0"),
    );
    let v = no_plan(&[
        "--scene",
        DUET,
        "--from",
        "apex",
        "--to",
        "internal",
        "--vehicle",
        path_str(&low),
    ]);
    assert_eq!(v["status"], "not_flyable", "{v}");
    assert_mentions(v["reason"].as_str().unwrap(), &["max_altitude"]);
}

#[test]
fn no_safe_blend_exits_3_infeasible() {
    let v = no_plan(&[
        "--scene",
        OVERLAPPING,
        "--from",
        "apex",
        "--to",
        "apex-above",
    ]);
    assert_eq!(v["status"], "infeasible", "{v}");
    let blocked = v["blocked"].as_array().expect("blocked is an array");
    assert!(!blocked.is_empty(), "{v}");
    for b in blocked {
        assert!(b["sample"].as_u64().is_some_and(|k| k <= 50), "{b}");
        assert!(b["subject"].as_u64().is_some_and(|i| i <= 1), "{b}");
    }
    // Both ends are fine shots: it is the move between them that is blocked.
    for s in ["apex", "apex-above"] {
        let pose = shot(&["--scene", OVERLAPPING, "--shot", s]);
        let end = if s == "apex" { &v["from"] } else { &v["to"] };
        assert_eq!(vec3(end, "look_from"), vec3(&pose, "look_from"));
    }
}

#[test]
fn blend_parameters_are_inputs_of_the_scene_mode_too() {
    let scene = "assets/scenes/dance-duet.toml";
    let base = ["--scene", scene, "--from", "apex", "--to", "internal"];
    let coarse = planned(&[&base[..], &["--samples", "20"]].concat());
    let fine = planned(&[&base[..], &["--samples", "100", "--lambda", "1e-8"]].concat());
    // Both are safe and flyable; the bad values below show the numbers reach the problem.
    for v in [&coarse, &fine] {
        assert!(num(v, "min_clearance_m") >= 0.0, "{v}");
    }
    let message = bad_input(&[&base[..], &["--samples", "0"]].concat());
    assert_mentions(&message, &[scene, "samples", "at least 1"]);
    let message = bad_input(&[&base[..], &["--v-max=-1"]].concat());
    assert_mentions(&message, &[scene, "v_max"]);
}
