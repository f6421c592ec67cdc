//! End-to-end checks of `cinepilot shot` (DESIGN section 7) through the real binary: the JSON
//! schema of every shot type, an independent recomputation of safety and composition with the
//! normative projection of DESIGN section 3, `--primary`, `--side`, `--all`, the exit statuses
//! (0 ok, 2 bad input, 3 no safe shot) with their stderr messages, TOML/JSON equivalence, and the
//! table printed with no subcommand.

use std::path::Path;

use serde_json::Value;

#[path = "support/binary.rs"]
mod binary;
use binary::{assert_mentions, cinepilot, text};

/// Run `shot` with `args`, expect exit 2, nothing on stdout, and return the one error line.
fn bad_input(args: &[&str]) -> String {
    binary::bad_input(&[&["shot"], args].concat())
}

#[path = "support/temp_dir.rs"]
mod temp_dir;
use temp_dir::{TempDir, path_str};

const DUET: &str = "assets/scenes/dance-duet.toml";
const SHOT_TYPES: [&str; 6] = [
    "apex",
    "close-apex",
    "internal",
    "external",
    "apex-above",
    "external-above",
];
const SINGLE: [&str; 3] = ["internal", "external", "external-above"];

// The values of assets/scenes/dance-duet.toml, restated so the checks do not trust the binary's
// reading of the file (`duet_asset_matches_the_constants` keeps them in step with the file).
const ANA: [f64; 3] = [0.0, 0.0, 1.56];
const LEO: [f64; 3] = [1.3, 0.0, 1.71];
const ANA_GAZE: [f64; 3] = [0.9396926, 0.3420201, 0.0];
const LEO_GAZE: [f64; 3] = [-0.9396926, 0.3420201, 0.0];
const D_MIN: f64 = 2.5;
const FOV_MAX_DEG: f64 = 50.0;
const ASPECT: f64 = 1.7777778;
const SCREEN_TOL: f64 = 0.005;

/// dance-duet.toml without its comments: the base every malformed scene is derived from.
/// Line numbers matter: subjects[0] spans lines 5-10, subjects[1] lines 12-17.
const DUET_TOML: &str = "[camera]
fov_max_deg = 50.0
aspect = 1.7777778

[[subjects]]
name = \"Ana\"
position = [0.0, 0.0, 1.56]
gaze = [0.9396926, 0.3420201, 0.0]
height = 1.66
d_min = 2.5

[[subjects]]
name = \"Leo\"
position = [1.3, 0.0, 1.71]
gaze = [-0.9396926, 0.3420201, 0.0]
height = 1.83
d_min = 2.5
";

const DUET_JSON: &str = r#"{"camera": {"fov_max_deg": 50.0, "aspect": 1.7777778},
 "subjects": [
  {"name": "Ana", "position": [0.0, 0.0, 1.56], "gaze": [0.9396926, 0.3420201, 0.0], "height": 1.66, "d_min": 2.5},
  {"name": "Leo", "position": [1.3, 0.0, 1.71], "gaze": [-0.9396926, 0.3420201, 0.0], "height": 1.83, "d_min": 2.5}
 ]}
"#;

// ---- running the binary -------------------------------------------------------------------------

/// Run `shot` with `args`, expect exit 0 and exactly one JSON object on stdout.
fn shot_json(args: &[&str]) -> Value {
    let out = cinepilot(&[&["shot"], args].concat());
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: stderr {}",
        text(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got {stdout}");
    let v: Value = serde_json::from_str(lines[0]).expect("stdout is JSON");
    assert!(v.is_object(), "{v}");
    v
}

/// The `N` of the first "line N" in an error message.
fn line_of(message: &str) -> Option<usize> {
    message.match_indices("line ").find_map(|(i, _)| {
        let digits: String = message[i + 5..]
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        digits.parse().ok()
    })
}

/// `base` with `from` replaced by `to`, insisting that `from` is there.
fn edit(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "{from:?} not in the base scene");
    base.replacen(from, to, 1)
}

/// 1-based line of the first line of `doc` containing `needle`.
/// 1-based line of the last line containing `needle` (edits in these tests touch the later
/// occurrence, e.g. moving the second subject onto the first).
fn line_containing(doc: &str, needle: &str) -> usize {
    doc.lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .last()
        .expect("needle in doc")
        .0
        + 1
}

// ---- geometry, restated from DESIGN section 3 ---------------------------------------------------

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The camera's right vector r = normalize(f x z).
fn right(from: [f64; 3], at: [f64; 3]) -> [f64; 3] {
    unit(cross(unit(sub(at, from)), [0.0, 0.0, 1.0]))
}

/// Screen position of `x` by the normative projection; panics when `x` is behind the camera.
fn project(from: [f64; 3], at: [f64; 3], fov_deg: f64, x: [f64; 3]) -> (f64, f64) {
    let f = unit(sub(at, from));
    let r = unit(cross(f, [0.0, 0.0, 1.0]));
    let u = cross(r, f);
    let d = sub(x, from);
    let (xc, yc, zc) = (dot(d, r), dot(d, u), dot(d, f));
    assert!(zc > 0.0, "{x:?} is behind the camera at {from:?}");
    let th = (fov_deg.to_radians() / 2.0).tan();
    let tv = th / ASPECT;
    (0.5 + 0.5 * (xc / zc) / th, 0.5 - 0.5 * (yc / zc) / tv)
}

/// n = normalize(z x (P_B - P_A)): side +1 is the half-plane n points into.
fn line_normal() -> [f64; 3] {
    unit(cross([0.0, 0.0, 1.0], sub(LEO, ANA)))
}

/// Which side of the line of action `p` is on, +1 or -1.
fn side_of(p: [f64; 3]) -> i64 {
    let s = dot(sub(p, ANA), line_normal());
    assert!(s.abs() > 1e-6, "{p:?} is on the line of action");
    if s > 0.0 { 1 } else { -1 }
}

fn vec3(v: &Value, key: &str) -> [f64; 3] {
    let a = v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not an array: {v}"));
    assert_eq!(a.len(), 3, "{key}: {v}");
    let c: Vec<f64> = a
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("{key} holds a non-number: {v}"))
        })
        .collect();
    assert!(c.iter().all(|x| x.is_finite()), "{key}: {v}");
    [c[0], c[1], c[2]]
}

fn subject(name: &str) -> ([f64; 3], [f64; 3]) {
    match name {
        "Ana" => (ANA, ANA_GAZE),
        "Leo" => (LEO, LEO_GAZE),
        _ => panic!("no subject {name}"),
    }
}

// ---- the schema and the independent checks ------------------------------------------------------

/// Check one composed shot of the duet: DESIGN section 7's fields, the diagnostics, safety and
/// the screen placement, recomputed here.
fn check_shot(v: &Value, shot: &str, primary: Option<&str>) {
    assert_eq!(v["shot"], shot, "{v}");
    assert!(v.get("error").is_none(), "{v}");
    match primary {
        Some(p) => assert_eq!(v["primary"], p, "{v}"),
        None => assert!(
            v.get("primary").is_some_and(Value::is_null),
            "primary must be null: {v}"
        ),
    }
    let from = vec3(v, "look_from");
    let at = vec3(v, "look_at");
    let fov = v["fov_deg"].as_f64().expect("fov_deg is a number");
    assert!(fov > 0.0 && fov <= FOV_MAX_DEG, "fov_deg {fov}");
    let side = v["side"].as_i64().expect("side is an integer");
    assert!(side == 1 || side == -1, "side {side}");
    let cropped = v["cropped"].as_bool().expect("cropped is a bool");
    assert_eq!(
        cropped,
        fov < FOV_MAX_DEG - 1e-9,
        "cropped {cropped} with fov_deg {fov}"
    );

    let subjects = v["subjects"].as_array().expect("subjects is an array");
    assert_eq!(subjects.len(), 2, "{v}");
    for s in subjects {
        assert!(s.get("eye_screen").is_some(), "{s}");
        let clearance = s["clearance_m"].as_f64().expect("clearance_m is a number");
        assert!(clearance >= 0.0, "{s}");
    }
    let warnings = v["warnings"].as_array().expect("warnings is an array");
    assert!(warnings.iter().all(Value::is_string), "{v}");

    // Safety, from the scene's numbers: no look_from within d_min of either subject.
    for p in [ANA, LEO] {
        let d = norm(sub(from, p));
        assert!(d >= D_MIN, "{shot}: look_from {from:?} is {d} m from {p:?}");
    }
    // The camera is on the side it reports, and pitch stays inside (-89, 89) degrees.
    assert_eq!(side_of(from), side, "{shot}: look_from {from:?}");
    let f = unit(sub(at, from));
    assert!(
        f[2].abs() < 89f64.to_radians().sin(),
        "{shot}: pitch of {f:?}"
    );

    // Composition, by the normative projection.
    match primary {
        None => {
            let mean = [
                0.5 * (ANA[0] + LEO[0]),
                0.5 * (ANA[1] + LEO[1]),
                0.5 * (ANA[2] + LEO[2]),
            ];
            let (x, y) = project(from, at, fov, mean);
            assert!(
                (x - 0.5).abs() < SCREEN_TOL && (y - 1.0 / 3.0).abs() < SCREEN_TOL,
                "{shot}: mean at ({x}, {y})"
            );
        }
        Some(name) => {
            let (p, gaze) = subject(name);
            let (x, y) = project(from, at, fov, p);
            let third = if shot == "internal" {
                // Lead room: facing screen right (gaze along r) puts the eyes at 1/3.
                if dot(gaze, right(from, at)) > 0.0 {
                    1.0 / 3.0
                } else {
                    2.0 / 3.0
                }
            } else {
                // Over the shoulder: the primary on the third opposite the other subject.
                let other = if name == "Ana" { LEO } else { ANA };
                let (ox, _) = project(from, at, fov, other);
                if ox > 0.5 { 1.0 / 3.0 } else { 2.0 / 3.0 }
            };
            assert!(
                (x - third).abs() < SCREEN_TOL && (y - 1.0 / 3.0).abs() < SCREEN_TOL,
                "{shot} of {name}: eyes at ({x}, {y}), expected ({third}, 1/3)"
            );
            if shot != "internal" {
                let other = if name == "Ana" { LEO } else { ANA };
                check_other_in_frame(shot, from, at, fov, (x, y), other);
            }
        }
    }
}

/// Over the shoulder (issue 14 point 5): the other subject's eye point is inside the frame, in
/// the opposite half, and from above below the primary's.
fn check_other_in_frame(
    shot: &str,
    from: [f64; 3],
    at: [f64; 3],
    fov: f64,
    (px, py): (f64, f64),
    other: [f64; 3],
) {
    let (ox, oy) = project(from, at, fov, other);
    assert!(
        (0.0..=1.0).contains(&ox) && (0.0..=1.0).contains(&oy),
        "{shot}: the other subject's eyes at ({ox}, {oy}), out of frame"
    );
    assert!((ox - 0.5) * (px - 0.5) < 0.0, "{shot}: ({ox}, {oy})");
    if shot == "external-above" {
        assert!(
            oy > py,
            "{shot}: the other subject's eyes at y {oy} above {py}"
        );
    }
}

fn default_primary(shot: &str) -> Option<&'static str> {
    SINGLE.contains(&shot).then_some("Ana")
}

// ---- the tests ----------------------------------------------------------------------------------

#[test]
fn duet_asset_matches_the_constants() {
    let doc: toml::Table =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(DUET))
            .unwrap()
            .parse()
            .unwrap();
    let asset: toml::Table = DUET_TOML.parse().unwrap();
    assert_eq!(doc, asset, "DUET_TOML must restate {DUET}");
    let subjects = doc["subjects"].as_array().unwrap();
    let num = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
    for (s, (name, pos, gaze)) in subjects
        .iter()
        .zip([("Ana", ANA, ANA_GAZE), ("Leo", LEO, LEO_GAZE)])
    {
        assert_eq!(s["name"].as_str(), Some(name));
        let p: Vec<f64> = s["position"].as_array().unwrap().iter().map(num).collect();
        let g: Vec<f64> = s["gaze"].as_array().unwrap().iter().map(num).collect();
        assert_eq!(p, pos);
        assert_eq!(g, gaze);
        assert_eq!(num(&s["d_min"]), D_MIN);
    }
    assert_eq!(num(&doc["camera"]["fov_max_deg"]), FOV_MAX_DEG);
    assert_eq!(num(&doc["camera"]["aspect"]), ASPECT);
}

#[test]
fn every_shot_type_prints_the_documented_object() {
    for shot in SHOT_TYPES {
        let v = shot_json(&["--scene", DUET, "--shot", shot]);
        check_shot(&v, shot, default_primary(shot));
        // Both people face north (sum of gaze . n > 0): the session starts on side +1.
        assert_eq!(v["side"], 1, "{v}");
    }
}

#[test]
fn primary_picks_the_framed_subject() {
    for shot in SINGLE {
        let ana = shot_json(&["--scene", DUET, "--shot", shot]);
        let leo = shot_json(&["--scene", DUET, "--shot", shot, "--primary", "Leo"]);
        check_shot(&leo, shot, Some("Leo"));
        assert_ne!(
            ana["look_from"], leo["look_from"],
            "{shot}: --primary Leo moved nothing"
        );
        let explicit_ana = shot_json(&["--scene", DUET, "--shot", shot, "--primary", "Ana"]);
        assert_eq!(
            explicit_ana, ana,
            "{shot}: the default primary is the first subject"
        );
    }
    // Two-subject shots have no primary.
    let apex = shot_json(&["--scene", DUET, "--shot", "apex", "--primary", "Leo"]);
    check_shot(&apex, "apex", None);
}

#[test]
fn side_flips_the_camera_across_the_line_of_action() {
    for shot in SHOT_TYPES {
        let default = shot_json(&["--scene", DUET, "--shot", shot]);
        let plus = shot_json(&["--scene", DUET, "--shot", shot, "--side", "+1"]);
        assert_eq!(
            plus, default,
            "{shot}: --side +1 is the session's default side here"
        );
        let minus = shot_json(&["--scene", DUET, "--shot", shot, "--side", "-1"]);
        assert_eq!(minus["side"], -1, "{minus}");
        check_shot(&minus, shot, default_primary(shot));
        assert_eq!(side_of(vec3(&default, "look_from")), 1);
        assert_eq!(side_of(vec3(&minus, "look_from")), -1, "{shot}: {minus}");
    }
}

#[test]
fn all_prints_every_shot_once_per_primary() {
    let out = cinepilot(&["shot", "--scene", DUET, "--all"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let lines: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect();
    assert_eq!(lines.len(), 9, "{stdout}");
    let mut seen: Vec<(String, Option<String>)> = Vec::new();
    for v in &lines {
        let shot = v["shot"].as_str().expect("shot").to_owned();
        let primary = v["primary"].as_str().map(str::to_owned);
        check_shot(v, &shot, primary.as_deref());
        // Each line is what the single-shot command prints.
        let mut args = vec!["--scene", DUET, "--shot", shot.as_str()];
        if let Some(p) = &primary {
            args.extend(["--primary", p.as_str()]);
        }
        assert_eq!(&shot_json(&args), v, "{args:?}");
        seen.push((shot, primary));
    }
    let mut expected: Vec<(String, Option<String>)> = Vec::new();
    for shot in SHOT_TYPES {
        if SINGLE.contains(&shot) {
            expected.push((shot.into(), Some("Ana".into())));
            expected.push((shot.into(), Some("Leo".into())));
        } else {
            expected.push((shot.into(), None));
        }
    }
    seen.sort();
    expected.sort();
    assert_eq!(seen, expected);
}

#[test]
fn malformed_toml_scenes_exit_2_naming_file_field_and_line() {
    let dir = TempDir::new("cli_shot", "malformed_toml");
    // subjects[1] without gaze: reported on the subjects[1] table (lines 12-16 once gaze is gone).
    let missing = edit(DUET_TOML, "gaze = [-0.9396926, 0.3420201, 0.0]\n", "");
    let path = dir.write("missing.toml", &missing);
    let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&path), "subjects[1].gaze", "missing"]);
    let line = line_of(&e).expect("a line for a missing field");
    assert!((12..=16).contains(&line), "line {line}: {e}");

    let wrong_type = edit(DUET_TOML, "height = 1.66", "height = \"tall\"");
    let path = dir.write("type.toml", &wrong_type);
    let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&path), "subjects[0].height", "invalid type"]);
    assert_eq!(
        line_of(&e),
        Some(line_containing(&wrong_type, "\"tall\"")),
        "{e}"
    );

    let syntax = edit(
        DUET_TOML,
        "d_min = 2.5\n\n[[subjects]]",
        "d_min = 2.5 2.5\n\n[[subjects]]",
    );
    let path = dir.write("syntax.toml", &syntax);
    let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&path)]);
    assert_eq!(
        line_of(&e),
        Some(line_containing(&syntax, "2.5 2.5")),
        "{e}"
    );

    // Validation failures: file and field named, the problem described.
    let cases = [
        (
            "unit.toml",
            "gaze = [-0.9396926, 0.3420201, 0.0]",
            "gaze = [1.0, 1.0, 0.0]",
            ["subjects[1].gaze", "unit"],
        ),
        (
            "nan.toml",
            "height = 1.83",
            "height = nan",
            ["subjects[1].height", "finite"],
        ),
        (
            "apart.toml",
            "position = [1.3, 0.0, 1.71]",
            "position = [0.0, 0.0, 1.56]",
            ["subjects[1].position", "apart"],
        ),
        (
            "fov.toml",
            "fov_max_deg = 50.0",
            "fov_max_deg = 180",
            ["camera.fov_max_deg", "180"],
        ),
    ];
    for (name, from, to, needles) in cases {
        let path = dir.write(name, &edit(DUET_TOML, from, to));
        let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
        assert_mentions(&e, &[path_str(&path)]);
        assert_mentions(&e, &needles);
    }
}

/// DESIGN section 7 and `files`' contract: every bad input file names the line where the format
/// gives one, validation errors included.
#[test]
fn toml_validation_errors_carry_the_line() {
    let dir = TempDir::new("cli_shot", "validation_lines");
    let cases = [
        (
            "unit.toml",
            "gaze = [-0.9396926, 0.3420201, 0.0]",
            "gaze = [1.0, 1.0, 0.0]",
        ),
        ("nan.toml", "height = 1.83", "height = nan"),
        (
            "apart.toml",
            "position = [1.3, 0.0, 1.71]",
            "position = [0.0, 0.0, 1.56]",
        ),
        ("fov.toml", "fov_max_deg = 50.0", "fov_max_deg = 180"),
    ];
    for (name, from, to) in cases {
        let doc = edit(DUET_TOML, from, to);
        let path = dir.write(name, &doc);
        let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
        assert_eq!(line_of(&e), Some(line_containing(&doc, to)), "{e}");
    }
}

#[test]
fn malformed_json_scenes_name_the_field() {
    let dir = TempDir::new("cli_shot", "malformed_json");
    let unit_gaze = edit(
        DUET_JSON,
        "\"gaze\": [-0.9396926, 0.3420201, 0.0]",
        "\"gaze\": [1.0, 1.0, 0.0]",
    );
    let path = dir.write("unit.json", &unit_gaze);
    let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&path), "subjects[1].gaze", "unit"]);

    let wrong_type = edit(DUET_JSON, "\"height\": 1.66", "\"height\": \"tall\"");
    let path = dir.write("type.json", &wrong_type);
    let e = bad_input(&["--scene", path_str(&path), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&path), "subjects[0].height", "invalid type"]);
    assert_eq!(
        line_of(&e),
        Some(line_containing(&wrong_type, "\"tall\"")),
        "{e}"
    );
}

#[test]
fn bad_paths_and_arguments_exit_2() {
    let dir = TempDir::new("cli_shot", "bad_paths");
    let yaml = dir.write("scene.yaml", DUET_TOML);
    let e = bad_input(&["--scene", path_str(&yaml), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&yaml), ".toml or .json"]);

    let nowhere = dir.0.join("no-such-scene.toml");
    let e = bad_input(&["--scene", path_str(&nowhere), "--shot", "apex"]);
    assert_mentions(&e, &[path_str(&nowhere), "cannot read"]);

    let e = bad_input(&["--scene", DUET, "--shot", "dolly"]);
    assert_mentions(&e, &["dolly", "unknown shot"]);

    let e = bad_input(&["--scene", DUET, "--shot", "internal", "--primary", "Zed"]);
    assert_mentions(&e, &["Zed", DUET]);

    let e = bad_input(&["--scene", DUET, "--shot", "apex", "--side", "0"]);
    assert_mentions(&e, &["+1 or -1"]);
}

#[test]
fn no_safe_shot_exits_3_with_an_error_object() {
    let out = cinepilot(&[
        "shot",
        "--scene",
        "assets/scenes/selfie-pair.toml",
        "--shot",
        "external",
    ]);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(
        out.status.code(),
        Some(3),
        "stdout {stdout} stderr {stderr}"
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    let v: Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(v["shot"], "external", "{v}");
    let error = v["error"].as_str().expect("an error string");
    assert!(!error.is_empty());
    assert!(v.get("look_from").is_none(), "no pose with an error: {v}");
    let messages: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(messages.len(), 1, "{stderr}");
    assert_mentions(messages[0], &["error:", error]);
}

#[test]
fn toml_and_json_scenes_give_identical_output() {
    let dir = TempDir::new("cli_shot", "toml_json");
    let toml_path = dir.write("duet.toml", DUET_TOML);
    let json_path = dir.write("duet.json", DUET_JSON);
    for shot in SHOT_TYPES {
        let from_asset = cinepilot(&["shot", "--scene", DUET, "--shot", shot]);
        let from_toml = cinepilot(&["shot", "--scene", path_str(&toml_path), "--shot", shot]);
        let from_json = cinepilot(&["shot", "--scene", path_str(&json_path), "--shot", shot]);
        assert_eq!(
            from_json.status.code(),
            Some(0),
            "{}",
            text(&from_json.stderr)
        );
        assert!(!from_json.stdout.is_empty());
        assert_eq!(text(&from_toml.stdout), text(&from_asset.stdout), "{shot}");
        assert_eq!(text(&from_json.stdout), text(&from_toml.stdout), "{shot}");
    }
}

#[test]
fn the_table_subcommand_prints_a_table_of_every_shot() {
    let out = cinepilot(&["table"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    for shot in SHOT_TYPES {
        let rows = stdout
            .lines()
            .filter(|l| l.split_whitespace().next() == Some(shot))
            .count();
        let expected = if SINGLE.contains(&shot) { 2 } else { 1 };
        assert_eq!(rows, expected, "rows of {shot} in\n{stdout}");
    }
}

/// The graduation's subjects, restated (checked against the file below).
const DEAN: [f64; 3] = [0.0, 0.0, 2.52];
const GRADUATE: [f64; 3] = [1.1, 0.0, 1.92];
const GRADUATION: &str = "assets/scenes/graduation.toml";

#[test]
fn external_above_turns_its_pitch_where_its_own_cannot_frame_both() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(GRADUATION)).unwrap();
    assert!(
        doc.contains("position = [0.0, 0.0, 2.52]") && doc.contains("position = [1.1, 0.0, 1.92]")
    );
    assert!(doc.contains("fov_max_deg = 64.4") && doc.contains("aspect = 1.7777778"));
    let args = [
        "--scene",
        GRADUATION,
        "--shot",
        "external-above",
        "--primary",
        "Graduate",
    ];
    // The graduate, with the dean 0.6 m higher on the stage: at -40 degrees the dean's eyes are
    // not below the graduate's, so the bundled range turns the camera steeper.
    let v = shot_json(&args);
    let pitch = v["pitch_deg"].as_f64().unwrap();
    assert!(
        (-55.0..=-25.0).contains(&pitch) && (pitch + 40.0).abs() > 1.0,
        "pitch {pitch}"
    );
    let (from, at) = (vec3(&v, "look_from"), vec3(&v, "look_at"));
    let fov = v["fov_deg"].as_f64().unwrap();
    assert!(fov <= 64.4);
    let (gx, gy) = project(from, at, fov, GRADUATE);
    assert!((gx - 2.0 / 3.0).abs() < SCREEN_TOL && (gy - 1.0 / 3.0).abs() < SCREEN_TOL);
    check_other_in_frame("external-above", from, at, fov, (gx, gy), DEAN);

    // A library without the range (files written before it existed still load) keeps -40
    // degrees, where nothing frames both: exit 3 with the reason, never a pose with the dean
    // out of frame.
    let dir = TempDir::new("cli_shot", "no_pitch_range");
    let library =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shots.toml"))
            .unwrap();
    let fixed: String = library
        .lines()
        .filter(|l| !l.starts_with("phi_range_deg"))
        .map(|l| format!("{l}\n"))
        .collect();
    let path = dir.write("shots.toml", &fixed);
    let out = cinepilot(&[&["--shots", path_str(&path), "shot"][..], &args[..]].concat());
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let v: Value = serde_json::from_str(text(&out.stdout).trim()).unwrap();
    assert!(v.get("look_from").is_none(), "{v}");
    assert_mentions(
        v["error"].as_str().unwrap(),
        &["at pitch -40.0°", "Dean", "outside its part of the frame"],
    );
}

#[test]
fn external_above_of_people_far_apart_exits_3_with_the_reason() {
    // Playing catch 8 m apart: from above, no pitch of the range frames the other player.
    for primary in ["Sam", "Jo"] {
        let out = cinepilot(&[
            "shot",
            "--scene",
            "assets/scenes/playing-catch.toml",
            "--shot",
            "external-above",
            "--primary",
            primary,
        ]);
        let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
        assert_eq!(out.status.code(), Some(3), "{stdout} {stderr}");
        let v: Value = serde_json::from_str(stdout.trim()).unwrap();
        assert!(v.get("look_from").is_none(), "{v}");
        let error = v["error"].as_str().unwrap();
        assert_mentions(
            error,
            &[
                "at any pitch from -55.0° to -25.0°",
                "y in [0.333, 0.920]",
                "outside its part of the frame",
            ],
        );
        assert_mentions(&stderr, &["error:", error]);
    }
}
